// The 3D preview: appended to a graph's module (src/preview3d.rs).

struct PatinaView {
    view_proj: mat4x4<f32>,
    camera: vec4<f32>,
    light0: vec4<f32>,
    light1: vec4<f32>,
    background: vec4<f32>,
    // x displacement scale, y normal strength, z finite-difference step, w alpha cut-off
    // (< 0 opaque, 0 blended, > 0 cut-out threshold).
    settings: vec4<f32>,
    // x mapping (0 mesh uv, 1 cylindrical, 2 spherical, 3 planar, 4 solid, 5 tri-planar;
    // read through `patina_mapping_mode`, which the baked module makes a constant),
    // y normal taps (5), z projections (3 for tri-planar, else 1).
    mapping: vec4<u32>,
    // x cylinder height, y planar scale, z tri-planar exponent.
    mapping_f: vec4<f32>,
}

@group(0) @binding(1) var<uniform> patina_view: PatinaView;

struct PatinaVertex {
    @location(0) p: vec3<f32>,
    @location(1) n: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

struct PatinaVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) p: vec3<f32>,
    @location(1) n: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

fn patina_add_material(acc: PatinaMaterial, m: PatinaMaterial, w: f32) -> PatinaMaterial {
    return PatinaMaterial(
        acc.base_color + m.base_color * w,
        acc.height + m.height * w,
        acc.roughness + m.roughness * w,
        acc.metallic + m.metallic * w,
        acc.alpha + m.alpha * w,
        acc.occlusion + m.occlusion * w,
    );
}

// The context projection `k` of the preview's mapping gives the graph (the mapping node's
// formulas; tri-planar has three projections, every other mapping one).
fn patina_project(ctx: PatinaContext, k: u32) -> PatinaContext {
    let mode = patina_mapping_mode();
    let p = ctx.p;
    var uv = ctx.uv;
    if (mode == 4u) {
        return ctx;
    } else if (mode == 0u) {
        // Mesh uv: the point is (u, v, 0).
    } else if (mode == 1u) {
        uv = vec2<f32>(patina_atan2(p.y, p.x) * 0.15915494 + 0.5, p.z / patina_view.mapping_f.x + 0.5);
    } else if (mode == 2u) {
        let around = patina_atan2(p.y, p.x) * 0.15915494 + 0.5;
        uv = vec2<f32>(around, patina_atan2(p.z, sqrt(p.x * p.x + p.y * p.y)) * 0.31830987 + 0.5);
    } else if (mode == 3u || (mode == 5u && k == 0u)) {
        uv = p.xy / patina_view.mapping_f.y + 0.5;
    } else if (mode == 5u && k == 1u) {
        uv = p.xz / patina_view.mapping_f.y + 0.5;
    } else if (mode == 5u) {
        uv = p.yz / patina_view.mapping_f.y + 0.5;
    }
    var c = ctx;
    c.p = vec3<f32>(uv, 0.0);
    c.uv = uv;
    return c;
}

// The material at a surface point under the preview's mapping. The graph is called from a
// single place inside a loop whose bound is a uniform, so that a shader compiler cannot
// inline the whole graph once per projection (lavapipe takes minutes on that).
fn patina_surface(ctx: PatinaContext) -> PatinaMaterial {
    var w = vec3<f32>(1.0, 0.0, 0.0);
    if (patina_mapping_mode() == 5u) {
        w = patina_triplanar_weights(ctx.n, patina_view.mapping_f.z, 0.0);
    }
    var acc = PatinaMaterial(vec4<f32>(0.0), 0.0, 0.0, 0.0, 0.0, 0.0);
    for (var k = 0u; k < patina_view.mapping.z; k++) {
        acc = patina_add_material(acc, patina_material(patina_project(ctx, k)), w[k]);
    }
    return acc;
}

@vertex
fn patina_vs(v: PatinaVertex) -> PatinaVarying {
    _ = patina_params[0];
    let n = normalize(v.n);
    var p = v.p;
    if (patina_view.settings.x != 0.0) {
        p = p + n * patina_surface(PatinaContext(v.p, n, v.uv)).height * patina_view.settings.x;
    }
    return PatinaVarying(patina_view.view_proj * vec4<f32>(p, 1.0), v.p, n, v.uv);
}

fn patina_ggx(n_dot_h: f32, a: f32) -> f32 {
    let a2 = a * a;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (3.14159265 * d * d);
}

@fragment
fn patina_fs(in: PatinaVarying) -> @location(0) vec4<f32> {
    let n0 = normalize(in.n);
    let ctx = PatinaContext(in.p, n0, in.uv);
    // Normal from height: central differences along a tangent frame, the formula of the
    // bake's normal channel (`normal_from_slopes`) in tangent space. Tap 0 is the point
    // itself; taps 1-4 are +-eps along t and b (one call site, bound from the uniform).
    var up = vec3<f32>(0.0, 0.0, 1.0);
    if (abs(n0.z) > 0.9) {
        up = vec3<f32>(1.0, 0.0, 0.0);
    }
    let t = normalize(cross(up, n0));
    let b = cross(n0, t);
    let eps = patina_view.settings.z;
    let offsets = array<vec3<f32>, 5>(vec3<f32>(0.0), t * eps, -t * eps, b * eps, -b * eps);
    var m = PatinaMaterial(vec4<f32>(0.0), 0.0, 0.0, 0.0, 0.0, 0.0);
    var h = array<f32, 5>(0.0, 0.0, 0.0, 0.0, 0.0);
    for (var j = 0u; j < patina_view.mapping.y; j++) {
        var c = ctx;
        c.p = in.p + offsets[j];
        let tap = patina_surface(c);
        if (j == 0u) {
            m = tap;
        }
        h[j] = tap.height;
    }
    let cutoff = patina_view.settings.w;
    if (cutoff > 0.0 && m.alpha < cutoff) {
        discard;
    }
    let inv = 1.0 / (2.0 * eps);
    let nt = patina_normal_from_slopes((h[1] - h[2]) * inv, (h[3] - h[4]) * inv, patina_view.settings.y);
    let n = normalize(t * nt.x + b * nt.y + n0 * nt.z);

    return patina_shade(m, n, in.p);
}

// Lights the material `m` at `p` with the normal `n`: two lights, GGX specular, Reinhard
// tone mapping, sRGB for the Rgba8Unorm target, alpha by the view's mode.
fn patina_shade(m: PatinaMaterial, n: vec3<f32>, p: vec3<f32>) -> vec4<f32> {
    let cutoff = patina_view.settings.w;
    let base = max(m.base_color.rgb, vec3<f32>(0.0));
    let metallic = patina_clamp01(m.metallic);
    let rough = max(patina_clamp01(m.roughness), 0.04);
    let v = normalize(patina_view.camera.xyz - p);
    let f0 = vec3<f32>(0.04) * (1.0 - metallic) + base * metallic;
    var color = base * (0.06 + 0.04 * patina_view.background.rgb);
    for (var k = 0; k < 2; k++) {
        var light = patina_view.light0;
        if (k == 1) {
            light = patina_view.light1;
        }
        let l = normalize(light.xyz);
        let h = normalize(l + v);
        let n_dot_l = max(dot(n, l), 0.0);
        let n_dot_v = max(dot(n, v), 0.001);
        let f = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - max(dot(h, v), 0.0), 5.0);
        let a = rough * rough;
        let kk = a * 0.5;
        let g = (n_dot_l / (n_dot_l * (1.0 - kk) + kk)) * (n_dot_v / (n_dot_v * (1.0 - kk) + kk));
        let spec = patina_ggx(max(dot(n, h), 0.0), a) * g * f / (4.0 * n_dot_v * max(n_dot_l, 0.001));
        let diffuse = (vec3<f32>(1.0) - f) * (1.0 - metallic) * base / 3.14159265;
        color += (diffuse + spec) * n_dot_l * light.w;
    }
    // Reinhard tone map, then sRGB for the Rgba8Unorm target.
    let mapped = color / (vec3<f32>(1.0) + color);
    let out = vec3<f32>(patina_srgb_encode(mapped.x), patina_srgb_encode(mapped.y), patina_srgb_encode(mapped.z));
    var alpha = 1.0;
    if (cutoff == 0.0) {
        alpha = patina_clamp01(m.alpha);
    }
    return vec4<f32>(out, alpha);
}
