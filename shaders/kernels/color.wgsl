// Colour operations, twins of src/nodes/blend.rs, adjust.rs and bake.rs.

fn patina_blend_channel(mode: u32, b: f32, l: f32) -> f32 {
    switch mode {
        case 1u: { return b * l; }
        case 2u: { return 1.0 - (1.0 - b) * (1.0 - l); }
        case 3u: {
            if (b < 0.5) {
                return 2.0 * b * l;
            }
            return 1.0 - 2.0 * (1.0 - b) * (1.0 - l);
        }
        case 4u: { return min(b + l, 1.0); }
        case 5u: { return max(b - l, 0.0); }
        case 6u: { return abs(b - l); }
        case 7u: { return min(b, l); }
        case 8u: { return max(b, l); }
        case 9u: {
            if (l <= 0.5) {
                return b - (1.0 - 2.0 * l) * b * (1.0 - b);
            }
            var d = sqrt(b);
            if (b <= 0.25) {
                d = ((16.0 * b - 12.0) * b + 4.0) * b;
            }
            return b + (2.0 * l - 1.0) * (d - b);
        }
        default: { return l; }
    }
}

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

fn patina_invert_f32(x: f32) -> f32 {
    return 1.0 - x;
}

fn patina_invert_vec3(x: vec3<f32>) -> vec3<f32> {
    return 1.0 - x;
}

fn patina_invert_vec4(x: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(1.0 - x.xyz, x.w);
}

fn patina_srgb_encode(c0: f32) -> f32 {
    let c = patina_clamp01(c0);
    if (c <= 0.0031308) {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

fn patina_normal_from_slopes(dhdx: f32, dhdy: f32, strength: f32) -> vec3<f32> {
    let x = -strength * dhdx;
    let y = -strength * dhdy;
    let inv = 1.0 / sqrt(x * x + y * y + 1.0);
    return vec3<f32>(x * inv, y * inv, inv);
}
