// Gradient noise, twin of src/kernels/gradient.rs.

fn patina_grad3(h: u32, x: f32, y: f32, z: f32) -> f32 {
    let u = select(y, x, (h & 8u) == 0u);
    let v = select(select(z, x, (h & 13u) == 12u), y, (h & 12u) == 0u);
    let su = bitcast<f32>(bitcast<u32>(u) ^ (h << 31u));
    let sv = bitcast<f32>(bitcast<u32>(v) ^ ((h & 2u) << 30u));
    return su + sv;
}

fn patina_grad2(h0: u32, x: f32, y: f32) -> f32 {
    let h = h0 & 7u;
    let sx = select(-x, x, (h & 1u) == 0u);
    let sy = select(-y, y, (h & 2u) == 0u);
    if (h < 4u) {
        return sx + sy;
    }
    if ((h & 2u) == 0u) {
        return sx;
    }
    return select(-y, y, (h & 1u) == 0u);
}

// `cell3` in gradient.rs: per-axis hash terms of the cell's two corners (lo, hi) and the
// fractions; the z terms carry the seed.
struct PatinaCell3 {
    lo: vec3<u32>,
    hi: vec3<u32>,
    f: vec3<f32>,
}

fn patina_cell3(x: f32, y: f32, z: f32, seed: u32, period: i32) -> PatinaCell3 {
    let ix = patina_floor_i(x);
    let iy = patina_floor_i(y);
    let iz = patina_floor_i(z);
    let f = vec3<f32>(x - f32(ix), y - f32(iy), z - f32(iz));
    let lo = vec3<u32>(
        bitcast<u32>(patina_wrap(ix, period)) * PATINA_PRIME_X,
        bitcast<u32>(patina_wrap(iy, period)) * PATINA_PRIME_Y,
        (bitcast<u32>(patina_wrap(iz, period)) * PATINA_PRIME_Z) ^ seed,
    );
    let hi = vec3<u32>(
        bitcast<u32>(patina_wrap(ix + 1, period)) * PATINA_PRIME_X,
        bitcast<u32>(patina_wrap(iy + 1, period)) * PATINA_PRIME_Y,
        (bitcast<u32>(patina_wrap(iz + 1, period)) * PATINA_PRIME_Z) ^ seed,
    );
    return PatinaCell3(lo, hi, f);
}

fn patina_gradient3(kind: u32, x: f32, y: f32, z: f32, seed: u32, period: i32) -> f32 {
    let cell = patina_cell3(x, y, z, seed, period);
    let fx = cell.f.x;
    let fy = cell.f.y;
    let fz = cell.f.z;
    let hx0 = cell.lo.x;
    let hx1 = cell.hi.x;
    let hy0 = cell.lo.y;
    let hy1 = cell.hi.y;
    let hz0 = cell.lo.z;
    let hz1 = cell.hi.z;
    let n000 = patina_grad3(patina_lattice(hx0 ^ hy0 ^ hz0), fx, fy, fz);
    let n100 = patina_grad3(patina_lattice(hx1 ^ hy0 ^ hz0), fx - 1.0, fy, fz);
    let n010 = patina_grad3(patina_lattice(hx0 ^ hy1 ^ hz0), fx, fy - 1.0, fz);
    let n110 = patina_grad3(patina_lattice(hx1 ^ hy1 ^ hz0), fx - 1.0, fy - 1.0, fz);
    let n001 = patina_grad3(patina_lattice(hx0 ^ hy0 ^ hz1), fx, fy, fz - 1.0);
    let n101 = patina_grad3(patina_lattice(hx1 ^ hy0 ^ hz1), fx - 1.0, fy, fz - 1.0);
    let n011 = patina_grad3(patina_lattice(hx0 ^ hy1 ^ hz1), fx, fy - 1.0, fz - 1.0);
    let n111 = patina_grad3(patina_lattice(hx1 ^ hy1 ^ hz1), fx - 1.0, fy - 1.0, fz - 1.0);
    let u = patina_smooth(kind, fx);
    let v = patina_smooth(kind, fy);
    let w = patina_smooth(kind, fz);
    let nx00 = patina_lerp(n000, n100, u);
    let nx10 = patina_lerp(n010, n110, u);
    let nx01 = patina_lerp(n001, n101, u);
    let nx11 = patina_lerp(n011, n111, u);
    return patina_lerp(patina_lerp(nx00, nx10, v), patina_lerp(nx01, nx11, v), w);
}

fn patina_gradient2(kind: u32, x: f32, y: f32, seed: u32, period: i32) -> f32 {
    let ix = patina_floor_i(x);
    let iy = patina_floor_i(y);
    let fx = x - f32(ix);
    let fy = y - f32(iy);
    let hx0 = (bitcast<u32>(patina_wrap(ix, period)) * PATINA_PRIME_X) ^ seed;
    let hx1 = (bitcast<u32>(patina_wrap(ix + 1, period)) * PATINA_PRIME_X) ^ seed;
    let hy0 = bitcast<u32>(patina_wrap(iy, period)) * PATINA_PRIME_Y;
    let hy1 = bitcast<u32>(patina_wrap(iy + 1, period)) * PATINA_PRIME_Y;
    let n00 = patina_grad2(patina_lattice(hx0 ^ hy0), fx, fy);
    let n10 = patina_grad2(patina_lattice(hx1 ^ hy0), fx - 1.0, fy);
    let n01 = patina_grad2(patina_lattice(hx0 ^ hy1), fx, fy - 1.0);
    let n11 = patina_grad2(patina_lattice(hx1 ^ hy1), fx - 1.0, fy - 1.0);
    let u = patina_smooth(kind, fx);
    let v = patina_smooth(kind, fy);
    return patina_lerp(patina_lerp(n00, n10, u), patina_lerp(n01, n11, u), v);
}
