// Colour operations shared by the bake and the preview: twins of bake.rs. (The preview
// draws through an sRGB view, so no shader encodes sRGB itself.)

fn patina_normal_from_slopes(dhdx: f32, dhdy: f32, strength: f32) -> vec3<f32> {
    let x = -strength * dhdx;
    let y = -strength * dhdy;
    let inv = 1.0 / sqrt(x * x + y * y + 1.0);
    return vec3<f32>(x * inv, y * inv, inv);
}
