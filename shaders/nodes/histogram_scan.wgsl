// Helpers of this node (module level): twins of histogram_scan in src/nodes/tone.rs.

fn patina_histogram_scan_f32(x: f32, position: f32, contrast: f32) -> f32 {
    let threshold = 1.0 - position;
    let width = 1.0 - contrast;
    if (width <= 0.0) {
        return select(0.0, 1.0, x >= threshold);
    }
    return patina_clamp01((x - threshold) / width + 0.5);
}

fn patina_histogram_scan_vec3(x: vec3<f32>, position: f32, contrast: f32) -> vec3<f32> {
    return vec3<f32>(patina_histogram_scan_f32(x.x, position, contrast), patina_histogram_scan_f32(x.y, position, contrast), patina_histogram_scan_f32(x.z, position, contrast));
}

fn patina_histogram_scan_vec4(x: vec4<f32>, position: f32, contrast: f32) -> vec4<f32> {
    return vec4<f32>(patina_histogram_scan_vec3(x.xyz, position, contrast), x.w);
}

// @body
return $out(patina_histogram_scan_$S.value(in_value, $p.position, $p.contrast));
