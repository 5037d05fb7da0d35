// Helpers of this node (module level): twins of histogram_range in src/nodes/tone.rs.

fn patina_histogram_range_f32(x: f32, range: f32, position: f32) -> f32 {
    return position * (1.0 - range) + range * x;
}

fn patina_histogram_range_vec3(x: vec3<f32>, range: f32, position: f32) -> vec3<f32> {
    return vec3<f32>(patina_histogram_range_f32(x.x, range, position), patina_histogram_range_f32(x.y, range, position), patina_histogram_range_f32(x.z, range, position));
}

fn patina_histogram_range_vec4(x: vec4<f32>, range: f32, position: f32) -> vec4<f32> {
    return vec4<f32>(patina_histogram_range_vec3(x.xyz, range, position), x.w);
}

// @body
return $out(patina_histogram_range_$S.value(in_value, $p.range, $p.position));
