//! Cellular noise (Worley 1996): distances to jittered feature points, one per lattice
//! cell, hashed from the cell so the pattern is coherent and needs no storage.

use super::hash::{hash2, hash3, rehash, to_unit};
use super::{floor_i, wrap};

crate::options! {
    /// The distance function between a point and a feature point.
    pub enum Metric {
        /// `sqrt(dx^2 + dy^2 + dz^2)`.
        Euclidean = "euclidean",
        /// `|dx| + |dy| + |dz|`.
        Manhattan = "manhattan",
        /// `max(|dx|, |dy|, |dz|)`.
        Chebyshev = "chebyshev",
    }
}

impl Metric {
    /// The distance for offsets `d`.
    #[inline(always)]
    pub fn distance(self, dx: f32, dy: f32, dz: f32) -> f32 {
        match self {
            Metric::Euclidean => (dx * dx + dy * dy + dz * dz).sqrt(),
            Metric::Manhattan => dx.abs() + dy.abs() + dz.abs(),
            Metric::Chebyshev => dx.abs().max(dy.abs()).max(dz.abs()),
        }
    }
}

/// Settings of a cellular evaluation.
#[derive(Clone, Copy, Debug)]
pub struct CellParams {
    /// Already passed through [`super::hash::seed_hash`].
    pub seed: u32,
    /// Cell period for tiling; 0 disables it.
    pub period: i32,
    /// How far feature points stray from cell centres, in `[0, 1]` (1: anywhere in the cell).
    pub jitter: f32,
    /// The distance function.
    pub metric: Metric,
    /// Search depth needed: `false` stops at F1, `true` also needs an exact F2.
    pub need_f2: bool,
}

/// What a cellular evaluation finds at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cells {
    /// Distance to the nearest feature point.
    pub f1: f32,
    /// Distance to the second nearest.
    pub f2: f32,
    /// Hash of the nearest point's cell (after wrapping), for per-cell values and colours.
    pub cell: u32,
}

/// The feature point of a cell, given the cell's hash: `cell + 0.5 + (r - 0.5) * jitter`.
#[inline(always)]
pub fn feature_offset(h: u32, axis: u32, jitter: f32) -> f32 {
    0.5 + (to_unit(rehash(h, axis)) - 0.5) * jitter
}

#[inline(always)]
fn consider(c: &mut Cells, d: f32, h: u32) {
    if d < c.f1 {
        c.f2 = c.f1;
        c.f1 = d;
        c.cell = h;
    } else if d < c.f2 {
        c.f2 = d;
    }
}

/// 2D cellular noise. Searches the 3x3 block of cells around the point, then the ring of
/// 16 cells around that only when the result could be there (any point in the ring is at
/// least `1 + distance to the block's edge` away, in all three metrics). This makes F1
/// exact for any jitter and F2 exact for jitter <= 0.5.
pub fn cells2(x: f32, y: f32, p: &CellParams) -> Cells {
    let (ix, iy) = (floor_i(x), floor_i(y));
    let (fx, fy) = (x - ix as f32, y - iy as f32);
    let mut c = Cells { f1: f32::MAX, f2: f32::MAX, cell: 0 };
    let visit = |dx: i32, dy: i32, c: &mut Cells| {
        let h = hash2(wrap(ix + dx, p.period), wrap(iy + dy, p.period), p.seed);
        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
        consider(c, p.metric.distance(px, py, 0.0), h);
    };
    for dy in -1..=1 {
        for dx in -1..=1 {
            visit(dx, dy, &mut c);
        }
    }
    let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy);
    if (if p.need_f2 { c.f2 } else { c.f1 }) > reach {
        for dy in -2..=2i32 {
            for dx in -2..=2i32 {
                if dx.abs() == 2 || dy.abs() == 2 {
                    visit(dx, dy, &mut c);
                }
            }
        }
    }
    c
}

/// [`cells2`] over a batch of points, with the same results bit for bit: the 3x3 search
/// runs cell by cell across all lanes (branch-free, so it vectorises), and only the few
/// lanes that need the outer ring visit it one by one, in the same order as `cells2`.
pub fn cells2_batch(x: &[f32], y: &[f32], p: &CellParams, out: &mut [Cells]) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut [Cells]) {
        match (p.metric, p.period > 0) {
            (Metric::Euclidean, false) => cells2_batch_k::<0, false>(x, y, p, out),
            (Metric::Manhattan, false) => cells2_batch_k::<1, false>(x, y, p, out),
            (Metric::Chebyshev, false) => cells2_batch_k::<2, false>(x, y, p, out),
            (Metric::Euclidean, true) => cells2_batch_k::<0, true>(x, y, p, out),
            (Metric::Manhattan, true) => cells2_batch_k::<1, true>(x, y, p, out),
            (Metric::Chebyshev, true) => cells2_batch_k::<2, true>(x, y, p, out),
        }
    }
    super::simd_call!(dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut [Cells]))
}

#[inline(always)]
fn distance_k<const M: u8>(dx: f32, dy: f32) -> f32 {
    match M {
        0 => Metric::Euclidean.distance(dx, dy, 0.0),
        1 => Metric::Manhattan.distance(dx, dy, 0.0),
        _ => Metric::Chebyshev.distance(dx, dy, 0.0),
    }
}

#[inline(always)]
fn cells2_batch_k<const M: u8, const TILE: bool>(x: &[f32], y: &[f32], p: &CellParams, out: &mut [Cells]) {
    let n = out.len();
    // Without tiling the period is 0 and `wrap` folds away, leaving a branch-free loop.
    let period = if TILE { p.period } else { 0 };
    let (x, y) = (&x[..n], &y[..n]);
    let (mut f1, mut f2, mut cell) = (vec![f32::MAX; n], vec![f32::MAX; n], vec![0u32; n]);
    let (f1, f2, cell) = (&mut f1[..n], &mut f2[..n], &mut cell[..n]);
    // One lane per iteration with the 3 x 3 cells unrolled into straight-line selects:
    // LLVM vectorises across lanes.
    for i in 0..n {
        let (ix, iy) = (floor_i(x[i]), floor_i(y[i]));
        let (fx, fy) = (x[i] - ix as f32, y[i] - iy as f32);
        let (mut a, mut b, mut c) = (f32::MAX, f32::MAX, 0u32);
        for dy in -1..=1i32 {
            for dx in -1..=1i32 {
                let h = hash2(wrap(ix + dx, period), wrap(iy + dy, period), p.seed);
                let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
                let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
                let d = distance_k::<M>(px, py);
                // `consider`, without branches: when d >= a, `b.min(d)` is "d if d < b",
                // and a NaN d leaves b alone.
                let lt = d < a;
                b = if lt { a } else { b.min(d) };
                a = if lt { d } else { a };
                c = if lt { h } else { c };
            }
        }
        f1[i] = a;
        f2[i] = b;
        cell[i] = c;
    }
    for i in 0..n {
        let mut c = Cells { f1: f1[i], f2: f2[i], cell: cell[i] };
        let (ix, iy) = (floor_i(x[i]), floor_i(y[i]));
        let (fx, fy) = (x[i] - ix as f32, y[i] - iy as f32);
        let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy);
        if (if p.need_f2 { c.f2 } else { c.f1 }) > reach {
            for dy in -2..=2i32 {
                for dx in -2..=2i32 {
                    if dx.abs() == 2 || dy.abs() == 2 {
                        let h = hash2(wrap(ix + dx, period), wrap(iy + dy, period), p.seed);
                        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
                        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
                        consider(&mut c, distance_k::<M>(px, py), h);
                    }
                }
            }
        }
        out[i] = c;
    }
}

/// 3D cellular noise, with the same two-stage search as [`cells2`] (27 cells, then the
/// 98 of the next shell when needed).
pub fn cells3(x: f32, y: f32, z: f32, p: &CellParams) -> Cells {
    let (ix, iy, iz) = (floor_i(x), floor_i(y), floor_i(z));
    let (fx, fy, fz) = (x - ix as f32, y - iy as f32, z - iz as f32);
    let mut c = Cells { f1: f32::MAX, f2: f32::MAX, cell: 0 };
    let visit = |dx: i32, dy: i32, dz: i32, c: &mut Cells| {
        let h = hash3(wrap(ix + dx, p.period), wrap(iy + dy, p.period), wrap(iz + dz, p.period), p.seed);
        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
        let pz = dz as f32 + feature_offset(h, 2, p.jitter) - fz;
        consider(c, p.metric.distance(px, py, pz), h);
    };
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                visit(dx, dy, dz, &mut c);
            }
        }
    }
    let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy).min(fz).min(1.0 - fz);
    if (if p.need_f2 { c.f2 } else { c.f1 }) > reach {
        for dz in -2..=2i32 {
            for dy in -2..=2i32 {
                for dx in -2..=2i32 {
                    if dx.abs() == 2 || dy.abs() == 2 || dz.abs() == 2 {
                        visit(dx, dy, dz, &mut c);
                    }
                }
            }
        }
    }
    c
}
