return $out(in_color.x, in_color.y, in_color.z, in_color.w);
