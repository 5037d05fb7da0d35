return $out(vec4<f32>(in_r, in_g, in_b, in_a), vec3<f32>(in_r, in_g, in_b));
