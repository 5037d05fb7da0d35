//! Value noise: random values in `[-1, 1]` at lattice points, smoothly interpolated.

use super::gradient::{cell3, LatticeParams};
use super::hash::{finalize, to_unit};
use super::lerp;

#[inline(always)]
fn corner(h: u32) -> f32 {
    to_unit(finalize(h)) * 2.0 - 1.0
}

/// 3D value noise at one point, in `[-1, 1]`.
#[inline(always)]
pub fn value3(x: f32, y: f32, z: f32, p: &LatticeParams) -> f32 {
    let ([hx0, hx1, hy0, hy1, hz0, hz1], [fx, fy, fz]) = cell3(x, y, z, p.seed, p.period);
    let (u, v, w) = (p.smoothing.apply(fx), p.smoothing.apply(fy), p.smoothing.apply(fz));
    let nx00 = lerp(corner(hx0 ^ hy0 ^ hz0), corner(hx1 ^ hy0 ^ hz0), u);
    let nx10 = lerp(corner(hx0 ^ hy1 ^ hz0), corner(hx1 ^ hy1 ^ hz0), u);
    let nx01 = lerp(corner(hx0 ^ hy0 ^ hz1), corner(hx1 ^ hy0 ^ hz1), u);
    let nx11 = lerp(corner(hx0 ^ hy1 ^ hz1), corner(hx1 ^ hy1 ^ hz1), u);
    lerp(lerp(nx00, nx10, v), lerp(nx01, nx11, v), w)
}
