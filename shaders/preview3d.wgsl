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
    // The baked maps' uv rectangle: u0, v0, du, dv (the baked module's).
    domain: vec4<f32>,
}

// The view, bound twice over one buffer. Arithmetic reads the uniform binding, which a
// software adapter loads once for all pixels. Branches and loop bounds read the storage
// binding: lavapipe folds uniforms that steer control flow into the shader, and so
// recompiled it at every draw (half a core while orbiting).
@group(0) @binding(1) var<uniform> patina_view: PatinaView;
@group(0) @binding(2) var<storage, read> patina_view_flags: PatinaView;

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
    for (var k = 0u; k < patina_view_flags.mapping.z; k++) {
        acc = patina_add_material(acc, patina_material(patina_project(ctx, k)), w[k]);
    }
    return acc;
}

@vertex
fn patina_vs(v: PatinaVertex) -> PatinaVarying {
    _ = patina_params[0];
    let n = normalize(v.n);
    var p = v.p;
    if (patina_view_flags.settings.x != 0.0) {
        p = p + n * patina_surface(PatinaContext(v.p, n, v.uv)).height * patina_view.settings.x;
    }
    return PatinaVarying(patina_view.view_proj * vec4<f32>(p, 1.0), v.p, n, v.uv);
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
    var t = normalize(cross(up, n0));
    var b = cross(n0, t);
    let eps = patina_view.settings.z;
    // Mesh uv reads the graph at the surface's uv, so its taps step in uv (as the bake's
    // normal does), along the surface's directions of +u and +v: the screen derivatives of
    // the point and its uv give them (taken here, in uniform control flow).
    let dp1 = dpdx(in.p);
    let dp2 = dpdy(in.p);
    let duv1 = dpdx(in.uv);
    let duv2 = dpdy(in.uv);
    let det = duv1.x * duv2.y - duv1.y * duv2.x;
    var uv_step = vec2<f32>(0.0);
    if (patina_mapping_mode() == 0u && abs(det) > 1.0e-20) {
        let dpdu = (dp1 * duv2.y - dp2 * duv1.y) / det;
        let dpdv = (dp2 * duv1.x - dp1 * duv2.x) / det;
        let tu = dpdu - n0 * dot(n0, dpdu);
        let tv = dpdv - n0 * dot(n0, dpdv);
        if (dot(tu, tu) > 1.0e-20 && dot(tv, tv) > 1.0e-20) {
            t = normalize(tu);
            b = normalize(tv);
            uv_step = vec2<f32>(eps, eps);
        }
    }
    let offsets = array<vec3<f32>, 5>(vec3<f32>(0.0), t * eps, -t * eps, b * eps, -b * eps);
    let uv_offsets = array<vec2<f32>, 5>(
        vec2<f32>(0.0),
        vec2<f32>(uv_step.x, 0.0),
        vec2<f32>(-uv_step.x, 0.0),
        vec2<f32>(0.0, uv_step.y),
        vec2<f32>(0.0, -uv_step.y),
    );
    var m = PatinaMaterial(vec4<f32>(0.0), 0.0, 0.0, 0.0, 0.0, 0.0);
    var h = array<f32, 5>(0.0, 0.0, 0.0, 0.0, 0.0);
    for (var j = 0u; j < patina_view_flags.mapping.y; j++) {
        var c = ctx;
        c.p = in.p + offsets[j];
        c.uv = in.uv + uv_offsets[j];
        let tap = patina_surface(c);
        if (j == 0u) {
            m = tap;
        }
        h[j] = tap.height;
    }
    let cutoff = patina_view_flags.settings.w;
    if (cutoff > 0.0 && m.alpha < cutoff) {
        discard;
    }
    let inv = 1.0 / (2.0 * eps);
    let nt = patina_normal_from_slopes((h[1] - h[2]) * inv, (h[3] - h[4]) * inv, patina_view.settings.y);
    let n = normalize(t * nt.x + b * nt.y + n0 * nt.z);

    return patina_shade(m, n, in.p, cutoff);
}

// Lights the material `m` at `p` with the normal `n`: two lights, GGX specular, Reinhard
// tone mapping (linear light, for an sRGB target), alpha by the view's mode (`cutoff`,
// the flags' `settings.w`). Written for a software adapter, which pays for every operation
// of every lane: no loop, one division per light, powers as products, light directions
// unit length from the CPU.
fn patina_shade(m: PatinaMaterial, n: vec3<f32>, p: vec3<f32>, cutoff: f32) -> vec4<f32> {
    let base = max(m.base_color.rgb, vec3<f32>(0.0));
    let metallic = patina_clamp01(m.metallic);
    let rough = max(patina_clamp01(m.roughness), 0.04);
    let v = normalize(patina_view.camera.xyz - p);
    let f0 = vec3<f32>(0.04) * (1.0 - metallic) + base * metallic;
    let a = rough * rough;
    let n_dot_v = max(dot(n, v), 0.001);
    let diffuse = base * ((1.0 - metallic) * 0.31830987);
    let surface = PatinaShading(n, v, f0, diffuse, a, n_dot_v * (1.0 - 0.5 * a) + 0.5 * a);
    var color = base * (0.06 + 0.04 * patina_view.background.rgb);
    color += patina_light(surface, patina_view.light0);
    color += patina_light(surface, patina_view.light1);
    // Reinhard tone map; the sRGB target encodes.
    let out = color / (vec3<f32>(1.0) + color);
    var alpha = 1.0;
    if (cutoff == 0.0) {
        alpha = patina_clamp01(m.alpha);
    }
    return vec4<f32>(out, alpha);
}

// What both lights of `patina_shade` share: the normal, the view direction, F0, the
// diffuse albedo over pi, GGX's alpha and Smith's view term's denominator.
struct PatinaShading {
    n: vec3<f32>,
    v: vec3<f32>,
    f0: vec3<f32>,
    diffuse: vec3<f32>,
    a: f32,
    g_v: f32,
}

// One light (`light.xyz` a unit direction, `w` its intensity): GGX distribution, Schlick
// Fresnel, Smith-Schlick visibility, Lambert diffuse.
fn patina_light(s: PatinaShading, light: vec4<f32>) -> vec3<f32> {
    let l = light.xyz;
    let h = normalize(l + s.v);
    let n_dot_l = max(dot(s.n, l), 0.0);
    let x = 1.0 - max(dot(h, s.v), 0.0);
    let x2 = x * x;
    let f = s.f0 + (vec3<f32>(1.0) - s.f0) * (x2 * x2 * x);
    let n_dot_h = max(dot(s.n, h), 0.0);
    let a2 = s.a * s.a;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    let g_l = n_dot_l * (1.0 - 0.5 * s.a) + 0.5 * s.a;
    // D G / (4 n.v n.l) with G = n.l n.v / (g_l g_v): the n.v cancel, n.l stays clamped.
    let k = a2 * n_dot_l / (12.566371 * d * d * g_l * s.g_v * max(n_dot_l, 0.001));
    return ((vec3<f32>(1.0) - f) * s.diffuse + k * f) * (n_dot_l * light.w);
}
