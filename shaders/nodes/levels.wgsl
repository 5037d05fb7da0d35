return $out(patina_levels_$S.value(in_value, $p.in_black, $p.in_white, $p.gamma, $p.out_black, $p.out_white));
