//! Cellular noise (Worley 1996): distances to jittered feature points, one per lattice
//! cell, hashed from the cell so the pattern is coherent and needs no storage.

use super::hash::{finalize, hash2, hash3, rehash, to_unit, PRIME_X, PRIME_Y, PRIME_Z};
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

/// What a batch search finds, one lane per point, in three arrays (as [`Cells`]).
pub struct CellLanes<'a> {
    /// Distances to the nearest feature points.
    pub f1: &'a mut [f32],
    /// Distances to the second nearest (unspecified unless [`CellParams::need_f2`]).
    pub f2: &'a mut [f32],
    /// Hashes of the nearest points' cells.
    pub cell: &'a mut [u32],
}

impl CellLanes<'_> {
    fn set(&mut self, l: usize, c: Cells) {
        (self.f1[l], self.f2[l], self.cell[l]) = (c.f1, c.f2, c.cell);
    }
}

/// [`cells2`] over a batch of points (as many as `out` holds), with the same results bit
/// for bit: the 3x3 search runs cell by cell across a block of lanes (branch-free, so it
/// vectorises), skipping a cell when no lane's answer can lie in it, and only the few
/// lanes that need the outer ring visit it one by one, in the same order as `cells2`. (A
/// skipped cell's points are all farther than the lane's F1, or F2 when it is needed, so
/// visiting it changes nothing that is read.)
pub fn cells2_batch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes) {
        by_metric::<2>(x, y, &[], p, out)
    }
    super::simd_call!(dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes))
}

/// [`cells3`] over a batch of points, with the same results bit for bit (the 27 cells
/// across a block of lanes, then the outer shell lane by lane where needed).
pub fn cells3_batch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
        by_metric::<3>(x, y, z, p, out)
    }
    super::simd_call!(dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes))
}

/// The batch search with the metric, tiling and F2 resolved at compile time (each choice
/// its own loop without branches on them).
#[inline(always)]
fn by_metric<const D: u8>(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
    #[inline(always)]
    fn by_tiling<const D: u8, const M: u8>(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
        match (p.period > 0, p.need_f2) {
            (false, false) => blocks::<D, M, false, false>(x, y, z, p, out),
            (false, true) => blocks::<D, M, false, true>(x, y, z, p, out),
            (true, false) => blocks::<D, M, true, false>(x, y, z, p, out),
            (true, true) => blocks::<D, M, true, true>(x, y, z, p, out),
        }
    }
    match p.metric {
        Metric::Euclidean => by_tiling::<D, 0>(x, y, z, p, out),
        Metric::Manhattan => by_tiling::<D, 1>(x, y, z, p, out),
        Metric::Chebyshev => by_tiling::<D, 2>(x, y, z, p, out),
    }
}

/// [`Metric::rank`] for metric number `M` (its declaration order), resolved at compile time.
#[inline(always)]
fn rank_k<const M: u8>(dx: f32, dy: f32, dz: f32) -> f32 {
    match M {
        0 => Metric::Euclidean.rank(dx, dy, dz),
        1 => Metric::Manhattan.rank(dx, dy, dz),
        _ => Metric::Chebyshev.rank(dx, dy, dz),
    }
}

/// Lanes per block of the batch kernels: the 3 x 3 (x 3) search runs cell by cell over a
/// block's lanes held in fixed-size arrays, so LLVM turns each lane loop into SIMD.
const BLOCK: usize = 16;

/// A block's lanes of one value.
type Lanes<T> = [T; BLOCK];

/// Runs the `D`-dimensional search (metric `M`, tiling `TILE`, exact F2 `F2`) over the
/// points a block of lanes at a time (`z` is empty in 2D). A short last block repeats its
/// last point in the unused lanes. (Plain loops throughout: `array::from_fn` is not
/// inlined into the SIMD copies.)
#[inline(always)]
fn blocks<const D: u8, const M: u8, const TILE: bool, const F2: bool>(
    x: &[f32],
    y: &[f32],
    z: &[f32],
    p: &CellParams,
    out: &mut CellLanes,
) {
    let n = out.f1.len();
    let mut start = 0;
    while start < n {
        let m = BLOCK.min(n - start);
        let mut q = [[0.0f32; BLOCK]; 3];
        for (q, v) in q.iter_mut().zip([x, y, z]).take(D as usize) {
            if m == BLOCK {
                q.copy_from_slice(&v[start..start + BLOCK]);
            } else {
                for (l, q) in q.iter_mut().enumerate() {
                    *q = v[start + l.min(m - 1)];
                }
            }
        }
        let mut out = CellLanes {
            f1: &mut out.f1[start..start + m],
            f2: &mut out.f2[start..start + m],
            cell: &mut out.cell[start..start + m],
        };
        if D == 2 {
            cells2_block::<M, TILE, F2>(&q, p, &mut out);
        } else {
            cells3_block::<M, TILE, F2>(&q, p, &mut out);
        }
        start += m;
    }
}

/// The lattice cells of a block's lanes along one axis, and the points' offsets in them.
#[inline(always)]
fn split_lanes(q: &Lanes<f32>) -> (Lanes<i32>, Lanes<f32>) {
    let (mut i, mut f) = ([0i32; BLOCK], [0.0f32; BLOCK]);
    for l in 0..BLOCK {
        i[l] = floor_i(q[l]);
        f[l] = q[l] - i[l] as f32;
    }
    (i, f)
}

/// One axis's term of the cell hash (`hash2` / `hash3`: the wrapped cell times the axis's
/// prime, xor `extra`) for the cells at offsets -1, 0 and 1, shared by the cells of that
/// column, row or layer.
#[inline(always)]
fn axis_terms<const TILE: bool>(i: &Lanes<i32>, prime: u32, extra: u32, p: &CellParams) -> [Lanes<u32>; 3] {
    let period = if TILE { p.period } else { 0 };
    let mut t = [[0u32; BLOCK]; 3];
    for (k, t) in t.iter_mut().enumerate() {
        for l in 0..BLOCK {
            t[l] = (wrap(i[l] + k as i32 - 1, period) as u32).wrapping_mul(prime) ^ extra;
        }
    }
    t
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

/// Per axis, for the cells at offsets -1, 0, 1, the least offset from a block's points to
/// any point of those cells (feature points lie in `[0, 1]` of their cell: `f`, 0 and
/// `1 - f`), as the term metric `M` adds up (squared for the Euclidean one). Rounding keeps
/// their sum ([`bound_add`]) at or below the search's own rank of any point there.
#[inline(always)]
fn bound_terms<const M: u8>(f: &Lanes<f32>) -> [Lanes<f32>; 3] {
    let mut b = [[0.0f32; BLOCK]; 3];
    for l in 0..BLOCK {
        let (lo, hi) = (f[l], 1.0 - f[l]);
        (b[0][l], b[2][l]) = if M == 0 { (lo * lo, hi * hi) } else { (lo, hi) };
    }
    b
}

/// Two axes' [`bound_terms`] combined as metric `M` combines offsets.
#[inline(always)]
fn bound_add<const M: u8>(a: f32, b: f32) -> f32 {
    if M == 2 {
        a.max(b)
    } else {
        a + b
    }
}

/// The nearest ranks so far of a block's lanes (`a` F1, `b` F2 when `F2`, `c` F1's cell).
struct Nearest<const F2: bool> {
    a: Lanes<f32>,
    b: Lanes<f32>,
    c: Lanes<u32>,
}

impl<const F2: bool> Nearest<F2> {
    #[inline(always)]
    fn new() -> Nearest<F2> {
        Nearest { a: [f32::MAX; BLOCK], b: [f32::MAX; BLOCK], c: [0; BLOCK] }
    }

    /// `consider` for lane `l`, without branches: the same choices, NaN ranks included
    /// (they change nothing).
    #[inline(always)]
    fn consider(&mut self, l: usize, d: f32, h: u32) {
        // As minima (ranks are never -0, and a NaN rank comes with NaN ranks for every
        // cell, which leave `a` and `b` at their start): no stores under masks.
        let lt = d < self.a[l];
        self.c[l] = if lt { h } else { self.c[l] };
        if F2 {
            self.b[l] = self.b[l].min(self.a[l].max(d));
        }
        self.a[l] = self.a[l].min(d);
    }

    /// Whether no lane's search can change by visiting a cell whose points are at least
    /// `bound(lane)` away (in rank): then the block skips it.
    #[inline(always)]
    fn all_beyond(&self, bound: impl Fn(usize) -> f32) -> bool {
        let limit = if F2 { &self.b } else { &self.a };
        let mut beyond = true;
        for l in 0..BLOCK {
            beyond &= bound(l) > limit[l];
        }
        beyond
    }

    /// Ends a block's search into `out`: ranks become distances, and the lanes whose
    /// answer could lie beyond the block of cells (`reach`: the least distance of any
    /// point there) search further with `ring`.
    #[inline(always)]
    fn finish(&self, reach: &Lanes<f32>, p: &CellParams, out: &mut CellLanes, mut ring: impl FnMut(usize, &mut Cells)) {
        let m = out.f1.len();
        let mut far = 0u32;
        for l in 0..m {
            let f1 = p.metric.from_rank(self.a[l]);
            let f2 = if F2 { p.metric.from_rank(self.b[l]) } else { self.b[l] };
            (out.f1[l], out.f2[l], out.cell[l]) = (f1, f2, self.c[l]);
            far += ((if F2 { f2 } else { f1 }) > reach[l]) as u32;
        }
        if far == 0 {
            return;
        }
        for l in 0..m {
            if (if F2 { out.f2[l] } else { out.f1[l] }) > reach[l] {
                let mut cells = Cells { f1: self.a[l], f2: self.b[l], cell: self.c[l] };
                ring(l, &mut cells);
                out.set(l, finish(cells, p.metric));
            }
        }
    }
}

/// [`cells2`] for one block of lanes: the 3 x 3 cells across all lanes (skipping those no
/// lane needs), then the outer ring lane by lane where it is needed, in `cells2`'s order
/// (the same bits).
#[inline(always)]
fn cells2_block<const M: u8, const TILE: bool, const F2: bool>(
    q: &[Lanes<f32>; 3],
    p: &CellParams,
    out: &mut CellLanes,
) {
    let period = if TILE { p.period } else { 0 };
    let ((ix, fx), (iy, fy)) = (split_lanes(&q[0]), split_lanes(&q[1]));
    let hx = axis_terms::<TILE>(&ix, PRIME_X, 0, p);
    let hy = axis_terms::<TILE>(&iy, PRIME_Y, p.seed, p);
    let (bx, by) = (bound_terms::<M>(&fx), bound_terms::<M>(&fy));
    let mut near = Nearest::<F2>::new();
    for (k, &[kx, ky, _]) in ORDER2.iter().enumerate() {
        if k > 0 && near.all_beyond(|l| bound_add::<M>(bx[kx][l], by[ky][l])) {
            continue;
        }
        let (dx, dy) = (kx as f32 - 1.0, ky as f32 - 1.0);
        for l in 0..BLOCK {
            let h = finalize(hx[kx][l] ^ hy[ky][l]);
            let px = dx + feature_offset(h, 0, p.jitter) - fx[l];
            let py = dy + feature_offset(h, 1, p.jitter) - fy[l];
            near.consider(l, rank_k::<M>(px, py, 0.0), h);
        }
    }
    let mut reach = [0.0f32; BLOCK];
    for l in 0..BLOCK {
        reach[l] = 1.0 + fx[l].min(1.0 - fx[l]).min(fy[l]).min(1.0 - fy[l]);
    }
    near.finish(&reach, p, out, |l, cells| {
        for dy in -2..=2i32 {
            for dx in -2..=2i32 {
                if dx.abs() == 2 || dy.abs() == 2 {
                    let h = hash2(wrap(ix[l] + dx, period), wrap(iy[l] + dy, period), p.seed);
                    let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx[l];
                    let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy[l];
                    consider(cells, rank_k::<M>(px, py, 0.0), h);
                }
            }
        }
    });
}

/// [`cells3`] for one block of lanes (the 27 cells across all lanes, skipping those no
/// lane needs, then the outer shell lane by lane where needed).
#[inline(always)]
fn cells3_block<const M: u8, const TILE: bool, const F2: bool>(
    q: &[Lanes<f32>; 3],
    p: &CellParams,
    out: &mut CellLanes,
) {
    let period = if TILE { p.period } else { 0 };
    let ((ix, fx), (iy, fy), (iz, fz)) = (split_lanes(&q[0]), split_lanes(&q[1]), split_lanes(&q[2]));
    let hx = axis_terms::<TILE>(&ix, PRIME_X, 0, p);
    let hy = axis_terms::<TILE>(&iy, PRIME_Y, 0, p);
    let hz = axis_terms::<TILE>(&iz, PRIME_Z, p.seed, p);
    let (bx, by, bz) = (bound_terms::<M>(&fx), bound_terms::<M>(&fy), bound_terms::<M>(&fz));
    let mut near = Nearest::<F2>::new();
    for (k, &[kx, ky, kz]) in ORDER3.iter().enumerate() {
        if k > 0 && near.all_beyond(|l| bound_add::<M>(bound_add::<M>(bx[kx][l], by[ky][l]), bz[kz][l])) {
            continue;
        }
        let (dx, dy, dz) = (kx as f32 - 1.0, ky as f32 - 1.0, kz as f32 - 1.0);
        for l in 0..BLOCK {
            let h = finalize(hx[kx][l] ^ hy[ky][l] ^ hz[kz][l]);
            let px = dx + feature_offset(h, 0, p.jitter) - fx[l];
            let py = dy + feature_offset(h, 1, p.jitter) - fy[l];
            let pz = dz + feature_offset(h, 2, p.jitter) - fz[l];
            near.consider(l, rank_k::<M>(px, py, pz), h);
        }
    }
    let mut reach = [0.0f32; BLOCK];
    for l in 0..BLOCK {
        reach[l] = 1.0 + fx[l].min(1.0 - fx[l]).min(fy[l]).min(1.0 - fy[l]).min(fz[l]).min(1.0 - fz[l]);
    }
    near.finish(&reach, p, out, |l, cells| {
        outer_shell3::<M>(cells, [ix[l], iy[l], iz[l]], [fx[l], fy[l], fz[l]], period, p)
    });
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
                    consider(c, rank_k::<M>(px, py, pz), h);
                }
            }
        }
    }
}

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
