// Value noise, twin of src/kernels/value_noise.rs.

fn patina_value_corner(h: u32) -> f32 {
    return patina_to_unit(patina_finalize(h)) * 2.0 - 1.0;
}

fn patina_value3(kind: u32, x: f32, y: f32, z: f32, seed: u32, period: i32) -> f32 {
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
    let u = patina_smooth(kind, fx);
    let v = patina_smooth(kind, fy);
    let w = patina_smooth(kind, fz);
    let nx00 = patina_lerp(patina_value_corner(hx0 ^ hy0 ^ hz0), patina_value_corner(hx1 ^ hy0 ^ hz0), u);
    let nx10 = patina_lerp(patina_value_corner(hx0 ^ hy1 ^ hz0), patina_value_corner(hx1 ^ hy1 ^ hz0), u);
    let nx01 = patina_lerp(patina_value_corner(hx0 ^ hy0 ^ hz1), patina_value_corner(hx1 ^ hy0 ^ hz1), u);
    let nx11 = patina_lerp(patina_value_corner(hx0 ^ hy1 ^ hz1), patina_value_corner(hx1 ^ hy1 ^ hz1), u);
    return patina_lerp(patina_lerp(nx00, nx10, v), patina_lerp(nx01, nx11, v), w);
}
