return $out(patina_invert_$S.value(in_value));
