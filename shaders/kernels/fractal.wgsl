// The built-in basis of the fractal nodes, twin of `basis` in src/nodes/fractal.rs.
// basis: 0 gradient_3d, 1 gradient_2d, 2 value, 3 perlin_2002.

fn patina_fractal_basis(basis: u32, kind: u32, q: vec3<f32>, seed: u32, period: i32) -> f32 {
    if (basis == 1u) {
        return patina_gradient2(kind, q.x, q.y, seed, period);
    }
    if (basis == 2u) {
        return patina_value3(kind, q.x, q.y, q.z, seed, period);
    }
    if (basis == 3u) {
        return patina_perlin2002(q.x, q.y, q.z, patina_perlin_seed_offset(seed));
    }
    return patina_gradient3(kind, q.x, q.y, q.z, seed, period);
}

// combine: 0 sum (fBm), 1 |n| (turbulence), 2 (1 - |n|)^2 (ridged).
fn patina_fractal_combine(combine: u32, n: f32) -> f32 {
    if (combine == 1u) {
        return abs(n);
    }
    if (combine == 2u) {
        let r = 1.0 - abs(n);
        return r * r;
    }
    return n;
}

// `Fractal::turbulence` (wood, marble): gradient 3D, a_0 = 1, beta = 2, gain 1/2, no rotation.
fn patina_turbulence(p: vec3<f32>, octaves: i32, wavelength: f32, seed: u32) -> f32 {
    var a = 1.0;
    var lambda = wavelength;
    var acc = 0.0;
    for (var k = 0; k < octaves; k++) {
        if (lambda < 1.0e-6) {
            break;
        }
        let inv = 1.0 / lambda;
        let q = vec3<f32>((1.0 * p.x - 0.0 * p.y) * inv, (0.0 * p.x + 1.0 * p.y) * inv, p.z * inv);
        let n = patina_gradient3(1u, q.x, q.y, q.z, patina_seed_hash(seed + u32(k)), 0);
        acc += a * abs(n);
        a *= 0.5;
        lambda /= 2.0;
    }
    return acc;
}
