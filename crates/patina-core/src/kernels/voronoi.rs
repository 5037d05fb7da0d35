//! Cellular noise (Worley 1996): distances to jittered feature points, one per lattice
//! cell, hashed from the cell so the pattern is coherent and needs no storage.

use super::hash::{hash2, hash3, rehash, to_unit};
use super::{floor_i, wrap};

mod batch;
pub use batch::{cells2_batch, cells3_batch, CellLanes};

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
        self.from_rank(self.rank(dx, dy, dz))
    }

    /// What the search compares: the distance itself, or for the Euclidean metric its
    /// square, which orders the points the same way without a square root per cell.
    #[inline(always)]
    pub fn rank(self, dx: f32, dy: f32, dz: f32) -> f32 {
        match self {
            Metric::Euclidean => dx * dx + dy * dy + dz * dz,
            Metric::Manhattan => dx.abs() + dy.abs() + dz.abs(),
            Metric::Chebyshev => dx.abs().max(dy.abs()).max(dz.abs()),
        }
    }

    /// The distance of a [`Metric::rank`]: its square root for the Euclidean metric.
    /// Rounded square roots keep the order, so the nearest rank gives the nearest distance.
    #[inline(always)]
    pub fn from_rank(self, r: f32) -> f32 {
        match self {
            Metric::Euclidean => r.sqrt(),
            Metric::Manhattan | Metric::Chebyshev => r,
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
    /// Search depth needed: `false` stops at F1 (F2 is then not searched for, and its
    /// value is unspecified), `true` also needs an exact F2.
    pub need_f2: bool,
    /// Whether the nearest point's cell hash is read: `false` leaves it unspecified (the
    /// batch searches then skip tracking it where that saves work).
    pub need_cell: bool,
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

/// The search's ranks turned into distances.
#[inline(always)]
fn finish(c: Cells, metric: Metric) -> Cells {
    Cells { f1: metric.from_rank(c.f1), f2: metric.from_rank(c.f2), cell: c.cell }
}

/// Whether a search that found ranks `c` must also visit the ring (or shell) of cells
/// around the 3 x 3 (x 3) block: any point there is at least `reach` away.
#[inline(always)]
fn needs_ring(c: &Cells, reach: f32, p: &CellParams) -> bool {
    p.metric.from_rank(if p.need_f2 { c.f2 } else { c.f1 }) > reach
}

/// 2D cellular noise. Searches the 3x3 block of cells around the point (nearest first,
/// [`ORDER2`]), then the ring of 16 cells around that only when the result could be there
/// (any point in the ring is at least `1 + distance to the block's edge` away, in all
/// three metrics). This makes F1 exact for any jitter and F2 exact for jitter <= 0.5.
/// Cells are compared by [`Metric::rank`] and the square roots taken once at the end.
pub fn cells2(x: f32, y: f32, p: &CellParams) -> Cells {
    let (ix, iy) = (floor_i(x), floor_i(y));
    let (fx, fy) = (x - ix as f32, y - iy as f32);
    let mut c = Cells { f1: f32::MAX, f2: f32::MAX, cell: 0 };
    let visit = |dx: i32, dy: i32, c: &mut Cells| {
        let h = hash2(wrap(ix + dx, p.period), wrap(iy + dy, p.period), p.seed);
        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
        consider(c, p.metric.rank(px, py, 0.0), h);
    };
    for [kx, ky, _] in ORDER2 {
        visit(kx as i32 - 1, ky as i32 - 1, &mut c);
    }
    let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy);
    if needs_ring(&c, reach, p) {
        for dy in -2..=2i32 {
            for dx in -2..=2i32 {
                if dx.abs() == 2 || dy.abs() == 2 {
                    visit(dx, dy, &mut c);
                }
            }
        }
    }
    finish(c, p.metric)
}

/// The 3 x 3 (x 3) cells around a point's cell (`[x, y, z]` offsets + 1) in the order
/// the searches visit them: the point's own cell, then the cells sharing a side (a face)
/// with it, then an edge, then a corner, each kind in row order. Near cells first make the
/// far ones likelier to be skipped.
const fn near_first<const N: usize>() -> [[usize; 3]; N] {
    let mut order = [[1; 3]; N];
    let mut n = 0;
    let mut sides = 0;
    while sides <= 3 {
        let mut k = 0;
        while k < N {
            let c = [k % 3, k / 3 % 3, k / 9 + if N == 9 { 1 } else { 0 }];
            if (c[0] != 1) as usize + (c[1] != 1) as usize + (c[2] != 1) as usize == sides {
                order[n] = c;
                n += 1;
            }
            k += 1;
        }
        sides += 1;
    }
    order
}

/// [`near_first`] in 2D.
pub const ORDER2: [[usize; 3]; 9] = near_first::<9>();
/// [`near_first`] in 3D.
pub const ORDER3: [[usize; 3]; 27] = near_first::<27>();

/// 3D cellular noise, with the same two-stage search as [`cells2`] (27 cells nearest
/// first, [`ORDER3`], then the 98 of the next shell when needed).
pub fn cells3(x: f32, y: f32, z: f32, p: &CellParams) -> Cells {
    let (ix, iy, iz) = (floor_i(x), floor_i(y), floor_i(z));
    let (fx, fy, fz) = (x - ix as f32, y - iy as f32, z - iz as f32);
    let mut c = Cells { f1: f32::MAX, f2: f32::MAX, cell: 0 };
    let visit = |dx: i32, dy: i32, dz: i32, c: &mut Cells| {
        let h = hash3(wrap(ix + dx, p.period), wrap(iy + dy, p.period), wrap(iz + dz, p.period), p.seed);
        let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx;
        let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy;
        let pz = dz as f32 + feature_offset(h, 2, p.jitter) - fz;
        consider(c, p.metric.rank(px, py, pz), h);
    };
    for [kx, ky, kz] in ORDER3 {
        visit(kx as i32 - 1, ky as i32 - 1, kz as i32 - 1, &mut c);
    }
    let reach = 1.0 + fx.min(1.0 - fx).min(fy).min(1.0 - fy).min(fz).min(1.0 - fz);
    if needs_ring(&c, reach, p) {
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
    finish(c, p.metric)
}
