// Helpers of this node (module level, emitted once per module): twins of levels in src/nodes/adjust.rs.

fn patina_levels_f32(x: f32, in_black: f32, in_white: f32, gamma: f32, out_black: f32, out_white: f32) -> f32 {
    let span = in_white - in_black;
    var t = patina_clamp01((x - in_black) / span);
    if (span == 0.0) {
        t = select(1.0, 0.0, x < in_black);
    }
    if (t > 0.0) {
        t = pow(t, 1.0 / gamma);
    } else {
        t = 0.0;
    }
    return out_black + t * (out_white - out_black);
}

fn patina_levels_vec3(x: vec3<f32>, ib: f32, iw: f32, g: f32, ob: f32, ow: f32) -> vec3<f32> {
    return vec3<f32>(patina_levels_f32(x.x, ib, iw, g, ob, ow), patina_levels_f32(x.y, ib, iw, g, ob, ow), patina_levels_f32(x.z, ib, iw, g, ob, ow));
}

fn patina_levels_vec4(x: vec4<f32>, ib: f32, iw: f32, g: f32, ob: f32, ow: f32) -> vec4<f32> {
    return vec4<f32>(patina_levels_vec3(x.xyz, ib, iw, g, ob, ow), x.w);
}

// @body
return $out(patina_levels_$S.value(in_value, $p.in_black, $p.in_white, $p.gamma, $p.out_black, $p.out_white));
