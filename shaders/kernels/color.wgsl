// Colour operations shared by the bake and the preview: twins of bake.rs.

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
