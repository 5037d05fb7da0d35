//! Gradient noise (Perlin 1985 / 2002) on a hashed lattice, 2D and 3D, any smoothing,
//! optionally periodic. Zero at every lattice point; see the `bounded` tests for its range.

use super::hash::{lattice, PRIME_X, PRIME_Y, PRIME_Z};
use super::{floor_i, lerp, smooth, wrap, Smoothing};

/// Settings shared by a batch of gradient-noise evaluations.
#[derive(Clone, Copy, Debug)]
pub struct LatticeParams {
    /// Already passed through [`super::hash::seed_hash`].
    pub seed: u32,
    /// Lattice period in cells (tiling); 0 disables it.
    pub period: i32,
    /// The interpolation polynomial.
    pub smoothing: Smoothing,
}

/// Perlin's 2002 gradient choice: 12 cube edges (4 repeated), picked by the low 4 bits.
/// Written as tests of those bits (`h & 8 == 0` is `h & 15 < 8`, `h & 12 == 0` is
/// `h & 15 < 4`), each one mask instruction in the SIMD copies, with no `h & 15` first.
#[inline(always)]
pub fn grad3(h: u32, x: f32, y: f32, z: f32) -> f32 {
    let u = if h & 8 == 0 { x } else { y };
    // `h & 13 == 12` is `h & 15` being 12 or 14.
    let v = if h & 12 == 0 {
        y
    } else if h & 13 == 12 {
        x
    } else {
        z
    };
    // Negation as a sign-bit flip: the same bits as `-u`, without a select (bit 0 of `h`
    // flips `u`, bit 1 flips `v`).
    let u = f32::from_bits(u.to_bits() ^ (h << 31));
    let v = f32::from_bits(v.to_bits() ^ ((h & 2) << 30));
    u + v
}

/// 2D gradients: the 4 diagonals `(+-1, +-1)` and the 4 axes, picked by the low 3 bits.
#[inline(always)]
pub fn grad2(h: u32, x: f32, y: f32) -> f32 {
    let h = h & 7;
    let sx = if h & 1 == 0 { x } else { -x };
    let sy = if h & 2 == 0 { y } else { -y };
    if h < 4 {
        sx + sy
    } else if h & 2 == 0 {
        sx
    } else {
        if h & 1 == 0 {
            y
        } else {
            -y
        }
    }
}

/// 3D gradient noise at one point.
#[inline(always)]
pub fn gradient3(x: f32, y: f32, z: f32, p: &LatticeParams) -> f32 {
    gradient3_k(p.smoothing as u8, x, y, z, p.seed, p.period)
}

/// 2D gradient noise at one point.
#[inline(always)]
pub fn gradient2(x: f32, y: f32, p: &LatticeParams) -> f32 {
    gradient2_k(p.smoothing as u8, x, y, p.seed, p.period)
}

/// The 3D lattice cell around a point, shared by gradient and value noise: the per-axis
/// hash terms of its two corners on each axis, `[x0, x1, y0, y1, z0, z1]` (the z terms
/// carry the seed; a corner's hash is the xor of one term per axis), and the fractions.
#[inline(always)]
pub fn cell3(x: f32, y: f32, z: f32, seed: u32, period: i32) -> ([u32; 6], [f32; 3]) {
    let (ix, iy, iz) = (floor_i(x), floor_i(y), floor_i(z));
    let f = [x - ix as f32, y - iy as f32, z - iz as f32];
    let h = [
        (wrap(ix, period) as u32).wrapping_mul(PRIME_X),
        (wrap(ix + 1, period) as u32).wrapping_mul(PRIME_X),
        (wrap(iy, period) as u32).wrapping_mul(PRIME_Y),
        (wrap(iy + 1, period) as u32).wrapping_mul(PRIME_Y),
        (wrap(iz, period) as u32).wrapping_mul(PRIME_Z) ^ seed,
        (wrap(iz + 1, period) as u32).wrapping_mul(PRIME_Z) ^ seed,
    ];
    (h, f)
}

#[inline(always)]
fn gradient3_k(kind: u8, x: f32, y: f32, z: f32, seed: u32, period: i32) -> f32 {
    let ([hx0, hx1, hy0, hy1, hz0, hz1], [fx, fy, fz]) = cell3(x, y, z, seed, period);
    let n000 = grad3(lattice(hx0 ^ hy0 ^ hz0), fx, fy, fz);
    let n100 = grad3(lattice(hx1 ^ hy0 ^ hz0), fx - 1.0, fy, fz);
    let n010 = grad3(lattice(hx0 ^ hy1 ^ hz0), fx, fy - 1.0, fz);
    let n110 = grad3(lattice(hx1 ^ hy1 ^ hz0), fx - 1.0, fy - 1.0, fz);
    let n001 = grad3(lattice(hx0 ^ hy0 ^ hz1), fx, fy, fz - 1.0);
    let n101 = grad3(lattice(hx1 ^ hy0 ^ hz1), fx - 1.0, fy, fz - 1.0);
    let n011 = grad3(lattice(hx0 ^ hy1 ^ hz1), fx, fy - 1.0, fz - 1.0);
    let n111 = grad3(lattice(hx1 ^ hy1 ^ hz1), fx - 1.0, fy - 1.0, fz - 1.0);
    let (u, v, w) = (smooth(kind, fx), smooth(kind, fy), smooth(kind, fz));
    let nx00 = lerp(n000, n100, u);
    let nx10 = lerp(n010, n110, u);
    let nx01 = lerp(n001, n101, u);
    let nx11 = lerp(n011, n111, u);
    lerp(lerp(nx00, nx10, v), lerp(nx01, nx11, v), w)
}

#[inline(always)]
fn gradient2_k(kind: u8, x: f32, y: f32, seed: u32, period: i32) -> f32 {
    let (ix, iy) = (floor_i(x), floor_i(y));
    let (fx, fy) = (x - ix as f32, y - iy as f32);
    let hx0 = (wrap(ix, period) as u32).wrapping_mul(PRIME_X) ^ seed;
    let hx1 = (wrap(ix + 1, period) as u32).wrapping_mul(PRIME_X) ^ seed;
    let hy0 = (wrap(iy, period) as u32).wrapping_mul(PRIME_Y);
    let hy1 = (wrap(iy + 1, period) as u32).wrapping_mul(PRIME_Y);
    let n00 = grad2(lattice(hx0 ^ hy0), fx, fy);
    let n10 = grad2(lattice(hx1 ^ hy0), fx - 1.0, fy);
    let n01 = grad2(lattice(hx0 ^ hy1), fx, fy - 1.0);
    let n11 = grad2(lattice(hx1 ^ hy1), fx - 1.0, fy - 1.0);
    let (u, v) = (smooth(kind, fx), smooth(kind, fy));
    lerp(lerp(n00, n10, u), lerp(n01, n11, u), v)
}

/// Generates a batch function that specialises the kernel per smoothing kind and lets
/// LLVM vectorise the lane loop, in SIMD copies chosen at run time ([`super::simd_call`]).
macro_rules! batch_kernel {
    ($(#[$doc:meta])* $vis:vis $name:ident, $kernel:ident, ($($c:ident),+)) => {
        $(#[$doc])*
        $vis fn $name($($c: &[f32],)+ out: &mut [f32], p: &LatticeParams) {
            #[inline(always)]
            fn run<const K: u8>($($c: &[f32],)+ out: &mut [f32], seed: u32, period: i32) {
                let n = out.len();
                $(let $c = &$c[..n];)+
                if period <= 0 {
                    for i in 0..n {
                        out[i] = $kernel(K, $($c[i],)+ seed, 0);
                    }
                } else {
                    for i in 0..n {
                        out[i] = $kernel(K, $($c[i],)+ seed, period);
                    }
                }
            }
            #[inline(always)]
            fn dispatch($($c: &[f32],)+ out: &mut [f32], p: &LatticeParams) {
                match p.smoothing {
                    Smoothing::Cubic => run::<0>($($c,)+ out, p.seed, p.period),
                    Smoothing::Quintic => run::<1>($($c,)+ out, p.seed, p.period),
                    Smoothing::Septic => run::<2>($($c,)+ out, p.seed, p.period),
                }
            }
            super::simd_call!(dispatch($($c: &[f32],)+ out: &mut [f32], p: &LatticeParams))
        }
    };
}

/// 3D gradient noise over a batch of points.
///
/// A batch whose points all lie on one lattice plane `z = k` (a flat bake puts every
/// texel at `z = 0`) takes the plane's four corners only: there `fz = 0`, so the upper
/// corners' weight `smooth(0)` is zero and the last interpolation gives back its first
/// operand. The value is the same as the full cell's, bit for bit (a zero may come out
/// `+0` where the full sum gives `-0`); it costs half the work.
pub fn gradient3_batch(x: &[f32], y: &[f32], z: &[f32], out: &mut [f32], p: &LatticeParams) {
    match lattice_plane(&z[..out.len()]) {
        Some(k) => {
            let hz = (wrap(k, p.period) as u32).wrapping_mul(PRIME_Z) ^ p.seed;
            plane3_batch(x, y, out, &LatticeParams { seed: hz, ..*p })
        }
        None => cell3_batch(x, y, z, out, p),
    }
}

/// The lattice plane `k` when every one of `z` is the same whole number `k` (`|k| < 2^24`,
/// where f32 still has fractions), else `None`.
pub fn lattice_plane(z: &[f32]) -> Option<i32> {
    let first = *z.first()?;
    let same = z.iter().fold(true, |all, &v| all & (v == first));
    (same && first == first.floor() && first.abs() < 16_777_216.0).then_some(first as i32)
}

/// [`gradient3_k`] on the lattice plane whose z hash term (seed included) is `hz`: its
/// four lower corners with `fz = 0`, as the full cell computes them.
#[inline(always)]
pub fn plane3_k(kind: u8, x: f32, y: f32, hz: u32, period: i32) -> f32 {
    let (ix, iy) = (floor_i(x), floor_i(y));
    let (fx, fy) = (x - ix as f32, y - iy as f32);
    let hx0 = (wrap(ix, period) as u32).wrapping_mul(PRIME_X);
    let hx1 = (wrap(ix + 1, period) as u32).wrapping_mul(PRIME_X);
    let hy0 = (wrap(iy, period) as u32).wrapping_mul(PRIME_Y) ^ hz;
    let hy1 = (wrap(iy + 1, period) as u32).wrapping_mul(PRIME_Y) ^ hz;
    let n000 = grad3(lattice(hx0 ^ hy0), fx, fy, 0.0);
    let n100 = grad3(lattice(hx1 ^ hy0), fx - 1.0, fy, 0.0);
    let n010 = grad3(lattice(hx0 ^ hy1), fx, fy - 1.0, 0.0);
    let n110 = grad3(lattice(hx1 ^ hy1), fx - 1.0, fy - 1.0, 0.0);
    let (u, v) = (smooth(kind, fx), smooth(kind, fy));
    lerp(lerp(n000, n100, u), lerp(n010, n110, u), v)
}

batch_kernel!(
    /// 3D gradient noise over a batch of points, the whole cell.
    cell3_batch, gradient3_k, (x, y, z)
);
batch_kernel!(
    /// 3D gradient noise over a batch of points on one lattice plane; `p.seed` is the
    /// plane's z hash term, seed included.
    plane3_batch, plane3_k, (x, y)
);
batch_kernel!(
    /// 2D gradient noise over a batch of points (`z` is ignored).
    pub gradient2_batch, gradient2_k, (x, y)
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::hash::seed_hash;

    /// The batch gives the point-wise values, on lattice planes (where it takes the plane's
    /// four corners), off them, and with tiling; every smoothing.
    #[test]
    fn the_batch_and_its_plane_shortcut_give_the_point_wise_values() {
        let n = 300;
        let x: Vec<f32> = (0..n).map(|i| i as f32 * 0.037 - 3.0).collect();
        let y: Vec<f32> = (0..n).map(|i| (i as f32 * 0.011).sin() * 4.0).collect();
        for smoothing in [Smoothing::Cubic, Smoothing::Quintic, Smoothing::Septic] {
            for period in [0, 3] {
                let p = LatticeParams { seed: seed_hash(4), period, smoothing };
                for z in [vec![0.0; n], vec![-2.0; n], vec![0.5; n], (0..n).map(|i| (i % 3) as f32).collect()] {
                    let mut out = vec![0.0; n];
                    gradient3_batch(&x, &y, &z, &mut out, &p);
                    for i in 0..n {
                        let one = gradient3(x[i], y[i], z[i], &p);
                        // Equal as numbers (the plane may give +0 where the cell gives -0).
                        assert_eq!(out[i], one, "{smoothing:?} period {period} at ({}, {}, {})", x[i], y[i], z[i]);
                    }
                }
            }
        }
        assert_eq!(lattice_plane(&[2.0, 2.0]), Some(2));
        assert_eq!(lattice_plane(&[2.0, 2.5]), None);
        assert_eq!(lattice_plane(&[0.5]), None);
        assert_eq!(lattice_plane(&[f32::NAN]), None);
        assert_eq!(lattice_plane(&[]), None);
    }
}
