// Helpers of this node (module level, emitted once per module): twins of invert in src/nodes/adjust.rs.

fn patina_invert_f32(x: f32) -> f32 {
    return 1.0 - x;
}

fn patina_invert_vec3(x: vec3<f32>) -> vec3<f32> {
    return 1.0 - x;
}

fn patina_invert_vec4(x: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(1.0 - x.xyz, x.w);
}

// @body
return $out(patina_invert_$S.value(in_value));
