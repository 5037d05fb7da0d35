return $out(min(max(in_value, $p.min), $p.max));
