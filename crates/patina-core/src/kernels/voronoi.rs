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

/// Lanes per block of the batch kernels: the 3 x 3 (x 3) search runs cell by cell over a
/// block's lanes held in fixed-size arrays, so LLVM turns each lane loop into SIMD.
const BLOCK: usize = 16;

#[inline(always)]
fn cells2_batch_k<const M: u8, const TILE: bool>(x: &[f32], y: &[f32], p: &CellParams, out: &mut [Cells]) {
    let n = out.len();
    let (x, y) = (&x[..n], &y[..n]);
    let mut start = 0;
    while start < n {
        let m = BLOCK.min(n - start);
        // A short last block repeats its last point in the unused lanes.
        let lane = |v: &[f32], l: usize| v[start + l.min(m - 1)];
        let bx: [f32; BLOCK] = std::array::from_fn(|l| lane(x, l));
        let by: [f32; BLOCK] = std::array::from_fn(|l| lane(y, l));
        cells2_block::<M, TILE>(&bx, &by, p, &mut out[start..start + m]);
        start += m;
    }
}

/// [`cells2`] for one block of lanes: the 3 x 3 cells across all lanes, then the outer
/// ring lane by lane where it is needed, in `cells2`'s order (the same bits).
#[inline(always)]
fn cells2_block<const M: u8, const TILE: bool>(x: &[f32; BLOCK], y: &[f32; BLOCK], p: &CellParams, out: &mut [Cells]) {
    // Without tiling the period is 0 and `wrap` folds away, leaving a branch-free loop.
    let period = if TILE { p.period } else { 0 };
    let ix: [i32; BLOCK] = std::array::from_fn(|l| floor_i(x[l]));
    let iy: [i32; BLOCK] = std::array::from_fn(|l| floor_i(y[l]));
    let fx: [f32; BLOCK] = std::array::from_fn(|l| x[l] - ix[l] as f32);
    let fy: [f32; BLOCK] = std::array::from_fn(|l| y[l] - iy[l] as f32);
    let (mut a, mut b, mut c) = ([f32::MAX; BLOCK], [f32::MAX; BLOCK], [0u32; BLOCK]);
    for dy in -1..=1i32 {
        for dx in -1..=1i32 {
            for l in 0..BLOCK {
                let h = hash2(wrap(ix[l] + dx, period), wrap(iy[l] + dy, period), p.seed);
                let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx[l];
                let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy[l];
                let d = distance_k::<M>(px, py);
                // `consider`, without branches: when d >= a, `b.min(d)` is "d if d < b",
                // and a NaN d leaves b alone.
                let lt = d < a[l];
                b[l] = if lt { a[l] } else { b[l].min(d) };
                a[l] = if lt { d } else { a[l] };
                c[l] = if lt { h } else { c[l] };
            }
        }
    }
    for (l, o) in out.iter_mut().enumerate() {
        let mut cells = Cells { f1: a[l], f2: b[l], cell: c[l] };
        let (fx, fy) = (fx[l], fy[l]);
        let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy);
        if (if p.need_f2 { cells.f2 } else { cells.f1 }) > reach {
            for dy in -2..=2i32 {
                for dx in -2..=2i32 {
                    if dx.abs() == 2 || dy.abs() == 2 {
                        let h = hash2(wrap(ix[l] + dx, period), wrap(iy[l] + dy, period), p.seed);
                        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
                        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
                        consider(&mut cells, distance_k::<M>(px, py), h);
                    }
                }
            }
        }
        *o = cells;
    }
}

/// [`cells3`] over a batch of points, with the same results bit for bit (the 27 cells
/// across a block of lanes, then the outer shell lane by lane where needed).
pub fn cells3_batch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut [Cells]) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut [Cells]) {
        match (p.metric, p.period > 0) {
            (Metric::Euclidean, false) => cells3_batch_k::<0, false>(x, y, z, p, out),
            (Metric::Manhattan, false) => cells3_batch_k::<1, false>(x, y, z, p, out),
            (Metric::Chebyshev, false) => cells3_batch_k::<2, false>(x, y, z, p, out),
            (Metric::Euclidean, true) => cells3_batch_k::<0, true>(x, y, z, p, out),
            (Metric::Manhattan, true) => cells3_batch_k::<1, true>(x, y, z, p, out),
            (Metric::Chebyshev, true) => cells3_batch_k::<2, true>(x, y, z, p, out),
        }
    }
    super::simd_call!(dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut [Cells]))
}

#[inline(always)]
fn distance3_k<const M: u8>(dx: f32, dy: f32, dz: f32) -> f32 {
    match M {
        0 => Metric::Euclidean.distance(dx, dy, dz),
        1 => Metric::Manhattan.distance(dx, dy, dz),
        _ => Metric::Chebyshev.distance(dx, dy, dz),
    }
}

#[inline(always)]
fn cells3_batch_k<const M: u8, const TILE: bool>(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut [Cells]) {
    let n = out.len();
    let period = if TILE { p.period } else { 0 };
    let mut start = 0;
    while start < n {
        let m = BLOCK.min(n - start);
        let lane = |v: &[f32], l: usize| v[start + l.min(m - 1)];
        let q: [[f32; BLOCK]; 3] = [x, y, z].map(|v| std::array::from_fn(|l| lane(v, l)));
        let i: [[i32; BLOCK]; 3] = q.map(|v| std::array::from_fn(|l| floor_i(v[l])));
        let f: [[f32; BLOCK]; 3] = std::array::from_fn(|k| std::array::from_fn(|l| q[k][l] - i[k][l] as f32));
        let (mut a, mut b, mut c) = ([f32::MAX; BLOCK], [f32::MAX; BLOCK], [0u32; BLOCK]);
        for dz in -1..=1i32 {
            for dy in -1..=1i32 {
                for dx in -1..=1i32 {
                    for l in 0..BLOCK {
                        let h = hash3(
                            wrap(i[0][l] + dx, period),
                            wrap(i[1][l] + dy, period),
                            wrap(i[2][l] + dz, period),
                            p.seed,
                        );
                        let px = dx as f32 + feature_offset(h, 0, p.jitter) - f[0][l];
                        let py = dy as f32 + feature_offset(h, 1, p.jitter) - f[1][l];
                        let pz = dz as f32 + feature_offset(h, 2, p.jitter) - f[2][l];
                        let d = distance3_k::<M>(px, py, pz);
                        let lt = d < a[l];
                        b[l] = if lt { a[l] } else { b[l].min(d) };
                        a[l] = if lt { d } else { a[l] };
                        c[l] = if lt { h } else { c[l] };
                    }
                }
            }
        }
        for l in 0..m {
            let mut cells = Cells { f1: a[l], f2: b[l], cell: c[l] };
            let (fx, fy, fz) = (f[0][l], f[1][l], f[2][l]);
            let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy).min(fz).min(1.0 - fz);
            if (if p.need_f2 { cells.f2 } else { cells.f1 }) > reach {
                outer_shell3::<M>(&mut cells, [i[0][l], i[1][l], i[2][l]], [fx, fy, fz], period, p);
            }
            out[start + l] = cells;
        }
        start += m;
    }
}

/// The 98 cells of the shell around the 3 x 3 x 3 block, in [`cells3`]'s order.
fn outer_shell3<const M: u8>(c: &mut Cells, i: [i32; 3], f: [f32; 3], period: i32, p: &CellParams) {
    for dz in -2..=2i32 {
        for dy in -2..=2i32 {
            for dx in -2..=2i32 {
                if dx.abs() == 2 || dy.abs() == 2 || dz.abs() == 2 {
                    let h = hash3(wrap(i[0] + dx, period), wrap(i[1] + dy, period), wrap(i[2] + dz, period), p.seed);
                    let px = dx as f32 + feature_offset(h, 0, p.jitter) - f[0];
                    let py = dy as f32 + feature_offset(h, 1, p.jitter) - f[1];
                    let pz = dz as f32 + feature_offset(h, 2, p.jitter) - f[2];
                    consider(c, distance3_k::<M>(px, py, pz), h);
                }
            }
        }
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
