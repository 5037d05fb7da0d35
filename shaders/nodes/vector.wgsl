return $out($p.vector);
