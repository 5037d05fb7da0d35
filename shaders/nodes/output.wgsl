return $out(in_base_color, in_height, in_roughness, in_metallic, in_alpha, in_occlusion);
