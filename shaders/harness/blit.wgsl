// Copies the 3D preview's own texture into egui's pass (src/editor/view3d.rs): one
// triangle over the panel, sampled linearly.
@group(0) @binding(0) var picture: texture_2d<f32>;
@group(0) @binding(1) var picture_sampler: sampler;

struct Blit {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn blit_vs(@builtin(vertex_index) i: u32) -> Blit {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return Blit(vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0), uv);
}

@fragment
fn blit_fs(v: Blit) -> @location(0) vec4<f32> {
    return textureSample(picture, picture_sampler, v.uv);
}
