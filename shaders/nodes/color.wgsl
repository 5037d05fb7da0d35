return $out($p.color);
