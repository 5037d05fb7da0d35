// Value noise, twin of src/kernels/value_noise.rs.

fn patina_value_corner(h: u32) -> f32 {
    return patina_to_unit(patina_finalize(h)) * 2.0 - 1.0;
}

fn patina_value3(kind: u32, x: f32, y: f32, z: f32, seed: u32, period: i32) -> f32 {
    let ix = patina_floor_i(x);
    let iy = patina_floor_i(y);
    let iz = patina_floor_i(z);
    let fx = x - f32(ix);
    let fy = y - f32(iy);
    let fz = z - f32(iz);
    let hx0 = bitcast<u32>(patina_wrap(ix, period)) * PATINA_PRIME_X;
    let hx1 = bitcast<u32>(patina_wrap(ix + 1, period)) * PATINA_PRIME_X;
    let hy0 = bitcast<u32>(patina_wrap(iy, period)) * PATINA_PRIME_Y;
    let hy1 = bitcast<u32>(patina_wrap(iy + 1, period)) * PATINA_PRIME_Y;
    let hz0 = (bitcast<u32>(patina_wrap(iz, period)) * PATINA_PRIME_Z) ^ seed;
    let hz1 = (bitcast<u32>(patina_wrap(iz + 1, period)) * PATINA_PRIME_Z) ^ seed;
    let u = patina_smooth(kind, fx);
    let v = patina_smooth(kind, fy);
    let w = patina_smooth(kind, fz);
    let nx00 = patina_lerp(patina_value_corner(hx0 ^ hy0 ^ hz0), patina_value_corner(hx1 ^ hy0 ^ hz0), u);
    let nx10 = patina_lerp(patina_value_corner(hx0 ^ hy1 ^ hz0), patina_value_corner(hx1 ^ hy1 ^ hz0), u);
    let nx01 = patina_lerp(patina_value_corner(hx0 ^ hy0 ^ hz1), patina_value_corner(hx1 ^ hy0 ^ hz1), u);
    let nx11 = patina_lerp(patina_value_corner(hx0 ^ hy1 ^ hz1), patina_value_corner(hx1 ^ hy1 ^ hz1), u);
    return patina_lerp(patina_lerp(nx00, nx10, v), patina_lerp(nx01, nx11, v), w);
}
