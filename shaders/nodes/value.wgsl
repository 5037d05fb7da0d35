return $out($p.value);
