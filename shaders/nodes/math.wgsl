return $out(patina_math($enum.op, in_a, in_b));
