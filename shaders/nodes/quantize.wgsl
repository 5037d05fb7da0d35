// Helpers of this node (module level): twins of quantize in src/nodes/tone.rs.

fn patina_quantize_f32(x: f32, levels: f32) -> f32 {
    return min(floor(patina_clamp01(x) * levels), levels - 1.0) / (levels - 1.0);
}

fn patina_quantize_vec3(x: vec3<f32>, levels: f32) -> vec3<f32> {
    return vec3<f32>(patina_quantize_f32(x.x, levels), patina_quantize_f32(x.y, levels), patina_quantize_f32(x.z, levels));
}

fn patina_quantize_vec4(x: vec4<f32>, levels: f32) -> vec4<f32> {
    return vec4<f32>(patina_quantize_vec3(x.xyz, levels), x.w);
}

// @body
return $out(patina_quantize_$S.value(in_value, f32($p.levels)));
