// The tri-planar node in mapping.rs: three samples, weights |n|^mu + noise, normalised.
let mu = $p.blend;
let l = $p.scale;
let amount = $p.seam_noise;
let freq = $p.noise_frequency;
let u = ctx.p.x / l;
let v = ctx.p.y / l;
let w = ctx.p.z / l;
var c = ctx;
c.p = vec3<f32>(u, v, 0.0);
c.uv = vec2<f32>(u, v);
let t_uv = $sample.source(c);
c.p = vec3<f32>(u, w, 0.0);
c.uv = vec2<f32>(u, w);
let t_uw = $sample.source(c);
c.p = vec3<f32>(v, w, 0.0);
c.uv = vec2<f32>(v, w);
let t_vw = $sample.source(c);
var noise = 0.0;
if (amount > 0.0) {
    let g = patina_gradient3(1u, ctx.p.x * freq, ctx.p.y * freq, ctx.p.z * freq, patina_seed_hash($seed.seed), 0);
    noise = amount * (0.5 + 0.5 * g);
}
let wts = patina_triplanar_weights(ctx.n, mu, noise);
return $out(t_uv * wts.x + t_uw * wts.y + t_vw * wts.z);
