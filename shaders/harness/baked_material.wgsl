// The 3D preview's material read from baked textures (preview3d.rs, `Evaluation::Baked`):
// the graph's channels evaluated on the CPU at the texel centres of a uv rectangle
// (the view's `domain`: u0, v0, du, dv), sampled back with bilinear filtering (the
// sampler repeats the unit square, as a bake tiles when the graph does, and clamps a larger
// rectangle, which covers every uv the mapping reaches). Takes the place of a graph's
// `patina_material`, so the harness's vertex stage and mappings (tri-planar samples three
// times) stay the same. Its own fragment stage reads the normal from a normal map baked
// with the maps (as the bake's normal channel, the picture an engine shows of an export)
// in a tangent frame from screen-space derivatives, instead of four more taps: a frame
// costs two texture reads a pixel.

// Two 8-bit maps (a software adapter pays for each texture read, whatever its channels):
// the colour's sRGB levels with alpha (decoded after filtering, `patina_baked_linear`),
// and the normal as 0.5 + 0.5 n (x, y; z is the rest of a unit vector) with roughness and
// metallic.
// Height, which only the vertex stage reads (displacement), keeps full floats, read at the
// nearest texel.
@group(1) @binding(0) var patina_baked_color: texture_2d<f32>;
@group(1) @binding(1) var patina_baked_surface_map: texture_2d<f32>;
@group(1) @binding(2) var patina_baked_sampler: sampler;
@group(1) @binding(3) var patina_baked_height: texture_2d<f32>;

fn patina_baked_uv(uv: vec2<f32>) -> vec2<f32> {
    return (uv - patina_view.domain.xy) / patina_view.domain.zw;
}

// The material as the vertex stage needs it: the height (for displacement), at the
// nearest texel. (The fragment stage reads the maps in `patina_baked_surface`.)
fn patina_material(ctx: PatinaContext) -> PatinaMaterial {
    let size = vec2<i32>(textureDimensions(patina_baked_height));
    var at = patina_baked_uv(ctx.uv);
    if (all(patina_view_flags.domain == vec4<f32>(0.0, 0.0, 1.0, 1.0))) {
        at = fract(at);
    }
    let texel = clamp(vec2<i32>(floor(at * vec2<f32>(size))), vec2<i32>(0), size - 1);
    let h = textureLoad(patina_baked_height, texel, 0).x;
    return PatinaMaterial(vec4<f32>(0.0, 0.0, 0.0, 1.0), h, 0.0, 0.0, 1.0, 1.0);
}

// The material and the normal at a surface point: each projection's uv (one, or three
// for tri-planar) reads the three maps once. The normal map's tangent `a` (along +u) and
// `b` (+v) are the projection's axes for planar and tri-planar mappings, else the frame
// `t`, `b` the caller derived from the screen-space change of uv. Written without loops
// or indexed local arrays, which software adapters run slowly.
fn patina_baked_surface(ctx: PatinaContext, t: vec3<f32>, b: vec3<f32>) -> PatinaBaked {
    let mode = patina_mapping_mode();
    var acc = patina_baked_projection(PatinaBaked(patina_baked_zero(), vec3<f32>(0.0)), ctx, 0u, 1.0, t, b);
    if (mode == 5u) {
        let w = patina_triplanar_weights(ctx.n, patina_view.mapping_f.z, 0.0);
        acc = patina_baked_projection(PatinaBaked(patina_baked_zero(), vec3<f32>(0.0)), ctx, 0u, w.x, t, b);
        acc = patina_baked_projection(acc, ctx, 1u, w.y, t, b);
        acc = patina_baked_projection(acc, ctx, 2u, w.z, t, b);
    }
    var n = acc.normal;
    if (dot(n, n) < 1e-30) {
        n = ctx.n;
    }
    return PatinaBaked(acc.material, normalize(n));
}

fn patina_baked_zero() -> PatinaMaterial {
    return PatinaMaterial(vec4<f32>(0.0), 0.0, 0.0, 0.0, 0.0, 0.0);
}

// `acc` plus `w` times what projection `k` reads (the normal unnormalised).
fn patina_baked_projection(acc: PatinaBaked, ctx: PatinaContext, k: u32, w: f32, t: vec3<f32>, b: vec3<f32>) -> PatinaBaked {
    let n0 = ctx.n;
    let at = patina_baked_uv(patina_project(ctx, k).uv);
    let c = textureSampleLevel(patina_baked_color, patina_baked_sampler, at, 0.0);
    let d = textureSampleLevel(patina_baked_surface_map, patina_baked_sampler, at, 0.0);
    let nxy = d.xy * 2.0 - 1.0;
    let nt = vec3<f32>(nxy, sqrt(max(1.0 - dot(nxy, nxy), 0.0)));
    var a = t;
    var bb = b;
    let mode = patina_mapping_mode();
    if (mode == 3u || mode == 5u) {
        // Projection 0 is xy, 1 is xz, 2 is yz.
        let along_u = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), k == 2u);
        let along_v = select(vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, 1.0, 0.0), k == 0u);
        a = along_u - n0 * dot(along_u, n0);
        bb = along_v - n0 * dot(along_v, n0);
    }
    let m = acc.material;
    let material = PatinaMaterial(
        m.base_color + w * vec4<f32>(patina_baked_linear(c.rgb), 0.0),
        0.0,
        m.roughness + w * d.z,
        m.metallic + w * d.w,
        m.alpha + w * c.w,
        1.0,
    );
    let normal = acc.normal + w * (a * nt.x + bb * nt.y + n0 * nt.z);
    return PatinaBaked(material, normal);
}

// sRGB levels (filtered) to linear: the sRGB curve's linear toe, then a quintic fitted to
// its power segment, where `pow` would cost a software adapter more than the texture
// read. Encoded back, every 8-bit level comes within 0.06 of itself.
fn patina_baked_linear(c: vec3<f32>) -> vec3<f32> {
    var q = c * 0.104209012 - 0.340822694;
    q = q * c + 0.689104585;
    q = q * c + 0.51383209;
    q = q * c + 0.033238835;
    q = q * c + 0.00090519387;
    return select(q, c * (1.0 / 12.92), c <= vec3<f32>(0.04045));
}

struct PatinaBaked {
    material: PatinaMaterial,
    normal: vec3<f32>,
}

@fragment
fn patina_baked_fs(in: PatinaVarying) -> @location(0) vec4<f32> {
    let n0 = normalize(in.n);
    let ctx = PatinaContext(in.p, n0, in.uv);
    // The tangent frame from the screen-space change of position and uv (Schüler 2013,
    // "Followup: normal mapping without precomputed tangents"), in uniform control flow.
    // A jump across the u seam of an angular mapping is unwrapped.
    let uv = patina_project(ctx, 0u).uv;
    var duv1 = dpdx(uv);
    var duv2 = dpdy(uv);
    duv1.x -= round(duv1.x);
    duv2.x -= round(duv2.x);
    let dp2perp = cross(dpdy(in.p), n0);
    let dp1perp = cross(n0, dpdx(in.p));
    let t = dp2perp * duv1.x + dp1perp * duv2.x;
    let b = dp2perp * duv1.y + dp1perp * duv2.y;
    let scale = inverseSqrt(max(max(dot(t, t), dot(b, b)), 1e-30));
    var s = patina_baked_surface(ctx, t * scale, b * scale);
    s.material.base_color.w = 1.0;
    let cutoff = patina_view_flags.settings.w;
    if (cutoff > 0.0 && s.material.alpha < cutoff) {
        discard;
    }
    return patina_shade(s.material, s.normal, in.p, cutoff);
}
