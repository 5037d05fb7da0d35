// Bakes a band of rows of the unit square, as `bake::bake_rows` does on the CPU
// (crates/patina-gpu/src/device.rs runs it).
struct PatinaBake {
    width: u32,
    height: u32,
    row0: u32,
    rows: u32,
    normals: u32,
    eps: f32,
    strength: f32,
    pad: u32,
}

@group(0) @binding(1) var<uniform> patina_bake: PatinaBake;
@group(0) @binding(2) var<storage, read_write> patina_color: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> patina_data: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> patina_normal: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> patina_extra: array<vec4<f32>>;

@compute @workgroup_size(8, 8)
fn patina_bake_rows(@builtin(global_invocation_id) id: vec3<u32>) {
    _ = patina_params[0];
    if (id.x >= patina_bake.width || id.y >= patina_bake.rows) {
        return;
    }
    let y = patina_bake.row0 + id.y;
    let u = (f32(id.x) + 0.5) / f32(patina_bake.width);
    let v = (f32(y) + 0.5) / f32(patina_bake.height);
    let ctx = PatinaContext(vec3<f32>(u, v, 0.0), vec3<f32>(0.0, 0.0, 1.0), vec2<f32>(u, v));
    let m = patina_material(ctx);
    let i = id.y * patina_bake.width + id.x;
    patina_color[i] = m.base_color;
    patina_data[i] = vec4<f32>(m.height, m.roughness, m.metallic, m.alpha);
    patina_extra[i] = vec4<f32>(m.occlusion, 0.0, 0.0, 0.0);
    if (patina_bake.normals != 0u) {
        let eps = patina_bake.eps;
        var c = ctx;
        c.p.x = u + eps;
        let xp = patina_material(c).height;
        c.p.x = u + -eps;
        let xm = patina_material(c).height;
        c = ctx;
        c.p.y = v + eps;
        let yp = patina_material(c).height;
        c.p.y = v + -eps;
        let ym = patina_material(c).height;
        let inv = 1.0 / (2.0 * eps);
        let n = patina_normal_from_slopes((xp - xm) * inv, (yp - ym) * inv, patina_bake.strength);
        patina_normal[i] = vec4<f32>(0.5 + 0.5 * n.x, 0.5 - 0.5 * n.y, 0.5 + 0.5 * n.z, 1.0);
    } else {
        patina_normal[0] = patina_normal[0];
    }
}
