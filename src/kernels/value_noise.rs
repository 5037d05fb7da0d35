//! Value noise: random values in `[-1, 1]` at lattice points, smoothly interpolated.

use super::gradient::LatticeParams;
use super::hash::{finalize, to_unit, PRIME_X, PRIME_Y, PRIME_Z};
use super::{floor_i, lerp, wrap};

#[inline(always)]
fn corner(h: u32) -> f32 {
    to_unit(finalize(h)) * 2.0 - 1.0
}

/// 3D value noise at one point, in `[-1, 1]`.
#[inline(always)]
pub fn value3(x: f32, y: f32, z: f32, p: &LatticeParams) -> f32 {
    let (ix, iy, iz) = (floor_i(x), floor_i(y), floor_i(z));
    let (fx, fy, fz) = (x - ix as f32, y - iy as f32, z - iz as f32);
    let hx0 = (wrap(ix, p.period) as u32).wrapping_mul(PRIME_X);
    let hx1 = (wrap(ix + 1, p.period) as u32).wrapping_mul(PRIME_X);
    let hy0 = (wrap(iy, p.period) as u32).wrapping_mul(PRIME_Y);
    let hy1 = (wrap(iy + 1, p.period) as u32).wrapping_mul(PRIME_Y);
    let hz0 = (wrap(iz, p.period) as u32).wrapping_mul(PRIME_Z) ^ p.seed;
    let hz1 = (wrap(iz + 1, p.period) as u32).wrapping_mul(PRIME_Z) ^ p.seed;
    let (u, v, w) = (p.smoothing.apply(fx), p.smoothing.apply(fy), p.smoothing.apply(fz));
    let nx00 = lerp(corner(hx0 ^ hy0 ^ hz0), corner(hx1 ^ hy0 ^ hz0), u);
    let nx10 = lerp(corner(hx0 ^ hy1 ^ hz0), corner(hx1 ^ hy1 ^ hz0), u);
    let nx01 = lerp(corner(hx0 ^ hy0 ^ hz1), corner(hx1 ^ hy0 ^ hz1), u);
    let nx11 = lerp(corner(hx0 ^ hy1 ^ hz1), corner(hx1 ^ hy1 ^ hz1), u);
    lerp(lerp(nx00, nx10, v), lerp(nx01, nx11, v), w)
}
