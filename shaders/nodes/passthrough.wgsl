return $out(in_value);
