// Fractal::eval in fractal.rs, step by step. `combine` is declared by each node of the
// family just before this text (0 fBm, 1 turbulence, 2 ridged).
let st = sin($p.rotation * 0.017453292);
let ct = cos($p.rotation * 0.017453292);
var c = 1.0;
var s = 0.0;
var a = $p.amplitude;
var lambda = $p.wavelength;
var period = f32($p.period);
var acc = 0.0;
for (var k = 0; k < $p.octaves; k++) {
    // MIN_WAVELENGTH in fractal.rs: finer octaves add nothing.
    if (lambda < 1.0e-6) {
        break;
    }
    let inv = 1.0 / lambda;
    let q = vec3<f32>((c * ctx.p.x - s * ctx.p.y) * inv, (s * ctx.p.x + c * ctx.p.y) * inv, ctx.p.z * inv);
    var n = 0.0;
    if ($connected.source) {
        var at = ctx;
        at.p = q;
        n = $sample.source(at);
    } else {
        n = patina_fractal_basis($enum.basis, $enum.smoothing, q, patina_seed_hash($seed.seed + u32(k)), i32(floor(period + 0.5)));
    }
    acc += a * patina_fractal_combine(combine, n);
    a *= $p.gain;
    lambda /= $p.lacunarity;
    period *= $p.lacunarity;
    let c_next = c * ct - s * st;
    s = s * ct + c * st;
    c = c_next;
}
return $out(acc);
