//! The batch searches behind [`super::cells2_batch`] and [`super::cells3_batch`]: blocks
//! of lanes searched cell by cell in SIMD, with the point-wise searches' results bit for bit.

use super::{feature_offset, CellParams, Metric, ORDER2, ORDER3};
use crate::kernels::hash::{finalize, PRIME_X, PRIME_Y, PRIME_Z};
use crate::kernels::{floor_i, wrap};

/// What a batch search finds, one lane per point, in three arrays (as
/// [`Cells`](super::Cells)).
pub struct CellLanes<'a> {
    /// Distances to the nearest feature points.
    pub f1: &'a mut [f32],
    /// Distances to the second nearest (unspecified unless [`CellParams::need_f2`]).
    pub f2: &'a mut [f32],
    /// Hashes of the nearest points' cells.
    pub cell: &'a mut [u32],
}

/// [`cells2`](super::cells2) over a batch of points (as many as `out` holds), with the same
/// results bit for bit: the 3x3 search runs cell by cell across a block of lanes
/// (branch-free, so it vectorises), skipping a cell when no lane's answer can lie in it,
/// then the outer ring the same way for the lanes that need it, in the same order as
/// `cells2`. (A skipped cell's points are all farther than the lane's F1, or F2 when it is
/// needed, so visiting it changes nothing that is read.) Neighbouring points mostly share
/// their cells, so a block whose points lie within 2 x 2 cells hashes the cells around them
/// once rather than once per point, and a block inside one cell (most blocks of an image)
/// visits its 9 cells with no per-lane choices and no skipping ([`search_one`]).
pub fn cells2_batch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes) {
        by_metric::<2>(x, y, &[], p, out)
    }
    crate::kernels::simd_call!(dispatch(x: &[f32], y: &[f32], p: &CellParams, out: &mut CellLanes))
}

/// [`cells3`](super::cells3) over a batch of points, with the same results bit for bit (the
/// 27 cells across a block of lanes, then the outer shell for the lanes that need it).
pub fn cells3_batch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
    #[inline(always)]
    fn dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes) {
        by_metric::<3>(x, y, z, p, out)
    }
    crate::kernels::simd_call!(dispatch(x: &[f32], y: &[f32], z: &[f32], p: &CellParams, out: &mut CellLanes))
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

/// [`rank_k`] in 2D (`dz = 0`) without its `+ 0` term where that gives the same bits: the
/// Euclidean and Manhattan sums are never `-0`, so adding `+0` changes nothing. (Chebyshev
/// keeps it: `max(NaN, 0)` is 0.)
#[inline(always)]
fn rank2_k<const M: u8>(dx: f32, dy: f32) -> f32 {
    match M {
        0 => dx * dx + dy * dy,
        1 => dx.abs() + dy.abs(),
        _ => rank_k::<M>(dx, dy, 0.0),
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
    let (mut table2, mut table3) = (Cached::<16>::new(), Cached::<64>::new());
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
            cells2_block::<M, TILE, F2>(&q, p, &mut table2, &mut out);
        } else {
            cells3_block::<M, TILE, F2>(&q, p, &mut table3, &mut out);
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
/// prime, xor `extra`) for the cells at offsets -2 to 2 (entry `offset + 2`), shared by
/// the cells of that column, row or layer.
#[inline(always)]
fn axis_terms<const TILE: bool>(i: &Lanes<i32>, prime: u32, extra: u32, p: &CellParams) -> [Lanes<u32>; 5] {
    let period = if TILE { p.period } else { 0 };
    let mut t = [[0u32; BLOCK]; 5];
    for (k, t) in t.iter_mut().enumerate() {
        for l in 0..BLOCK {
            t[l] = (wrap(i[l] + k as i32 - 2, period) as u32).wrapping_mul(prime) ^ extra;
        }
    }
    t
}

/// Per axis, for the cells at offsets -2 to 2 (entry `offset + 2`), the least offset from
/// a block's points to any point of those cells (feature points lie in `[0, 1]` of their
/// cell: `1 + f`, `f`, 0, `1 - f` and `2 - f`), as the term metric `M` adds up (squared
/// for the Euclidean one). Rounding is monotonic, so their sum ([`bound_add`]) stays at or
/// below the search's own rank of any point there.
#[inline(always)]
fn bound_terms<const M: u8>(f: &Lanes<f32>) -> [Lanes<f32>; 5] {
    let mut b = [[0.0f32; BLOCK]; 5];
    for l in 0..BLOCK {
        let t = [1.0 + f[l], f[l], 0.0, 1.0 - f[l], 2.0 - f[l]];
        for (b, t) in b.iter_mut().zip(t) {
            b[l] = if M == 0 { t * t } else { t };
        }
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

/// `kept.min(d)` for a rank `kept` that is never NaN (the nearest so far): `d` when it is
/// less, else `kept` (a NaN `d` too). Written as the choice, one `minps` on x86, where
/// `f32::min` needs two more instructions to return the non-NaN operand; the same result,
/// since ranks are never NaN on the kept side and never `-0`.
#[inline(always)]
fn min_rank(kept: f32, d: f32) -> f32 {
    if d < kept {
        d
    } else {
        kept
    }
}

/// `kept.max(d)` for a rank `kept` that is never NaN, as [`min_rank`]: one `maxps`.
#[inline(always)]
fn max_rank(kept: f32, d: f32) -> f32 {
    if d > kept {
        d
    } else {
        kept
    }
}

/// One lane's nearest ranks so far (`a` F1, `b` F2 when `F2`, `c` F1's cell when `CELL`)
/// after a point at rank `d` in cell `h`, without branches: the same choices as the
/// point-wise search, NaN ranks included (they change nothing). As minima (ranks are never
/// -0, and a NaN rank comes with NaN ranks for every cell, which leave `a` and `b` at
/// their start): no stores under masks.
#[inline(always)]
fn keep<const F2: bool, const CELL: bool>((a, b, c): (&mut f32, &mut f32, &mut u32), d: f32, h: u32) {
    if CELL {
        *c = if d < *a { h } else { *c };
    }
    if F2 {
        *b = min_rank(*b, max_rank(*a, d));
    }
    *a = min_rank(*a, d);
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

    /// [`keep`] for lane `l`, its cell tracked.
    #[inline(always)]
    fn consider(&mut self, l: usize, d: f32, h: u32) {
        keep::<F2, true>((&mut self.a[l], &mut self.b[l], &mut self.c[l]), d, h);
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

    /// The lanes whose answer could lie beyond the 3 x 3 (x 3) block of cells (`reach`:
    /// the least distance of any point there), as the point-wise searches decide it, or
    /// `None` when no lane's could.
    #[inline(always)]
    fn far(&self, reach: &Lanes<f32>, p: &CellParams) -> Option<Lanes<bool>> {
        let limit = if F2 { &self.b } else { &self.a };
        let (mut far, mut any) = ([false; BLOCK], false);
        for l in 0..BLOCK {
            far[l] = p.metric.from_rank(limit[l]) > reach[l];
            any |= far[l];
        }
        any.then_some(far)
    }

    /// [`Nearest::consider`] for the lanes in `far` only: the others keep what they have,
    /// as they would searching alone.
    #[inline(always)]
    fn consider_far(&mut self, l: usize, far: &Lanes<bool>, d: f32, h: u32) {
        self.consider(l, if far[l] { d } else { f32::MAX }, h);
    }

    /// Ends a block's search into `out`: ranks become distances.
    #[inline(always)]
    fn write(&self, p: &CellParams, out: &mut CellLanes) {
        for l in 0..out.f1.len() {
            let f2 = if F2 { p.metric.from_rank(self.b[l]) } else { self.b[l] };
            (out.f1[l], out.f2[l], out.cell[l]) = (p.metric.from_rank(self.a[l]), f2, self.c[l]);
        }
    }
}

/// The ring of 16 cells around the 3 x 3 block, across a block's lanes, for the lanes in
/// `far` (the others are unchanged), in [`cells2`](super::cells2)'s order, skipping the cells no such
/// lane needs.
#[inline(always)]
fn ring2<const M: u8, const TILE: bool, const F2: bool>(
    near: &mut Nearest<F2>,
    far: &Lanes<bool>,
    [ix, iy]: [&Lanes<i32>; 2],
    [fx, fy]: [&Lanes<f32>; 2],
    p: &CellParams,
) {
    let (hx, hy) = (axis_terms::<TILE>(ix, PRIME_X, 0, p), axis_terms::<TILE>(iy, PRIME_Y, p.seed, p));
    let (bx, by) = (bound_terms::<M>(fx), bound_terms::<M>(fy));
    for dy in -2..=2i32 {
        for dx in -2..=2i32 {
            if dx.abs() != 2 && dy.abs() != 2 {
                continue;
            }
            let (kx, ky) = ((dx + 2) as usize, (dy + 2) as usize);
            if near.all_beyond(|l| if far[l] { bound_add::<M>(bx[kx][l], by[ky][l]) } else { f32::INFINITY }) {
                continue;
            }
            for l in 0..BLOCK {
                let h = finalize(hx[kx][l] ^ hy[ky][l]);
                let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx[l];
                let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy[l];
                near.consider_far(l, far, rank_k::<M>(px, py, 0.0), h);
            }
        }
    }
}

/// The shell of 98 cells around the 3 x 3 x 3 block, as [`ring2`] in 3D ([`cells3`](super::cells3)'s
/// order).
#[inline(always)]
fn shell3<const M: u8, const TILE: bool, const F2: bool>(
    near: &mut Nearest<F2>,
    far: &Lanes<bool>,
    [ix, iy, iz]: [&Lanes<i32>; 3],
    [fx, fy, fz]: [&Lanes<f32>; 3],
    p: &CellParams,
) {
    let (hx, hy) = (axis_terms::<TILE>(ix, PRIME_X, 0, p), axis_terms::<TILE>(iy, PRIME_Y, 0, p));
    let hz = axis_terms::<TILE>(iz, PRIME_Z, p.seed, p);
    let (bx, by, bz) = (bound_terms::<M>(fx), bound_terms::<M>(fy), bound_terms::<M>(fz));
    for dz in -2..=2i32 {
        for dy in -2..=2i32 {
            for dx in -2..=2i32 {
                if dx.abs() != 2 && dy.abs() != 2 && dz.abs() != 2 {
                    continue;
                }
                let (kx, ky, kz) = ((dx + 2) as usize, (dy + 2) as usize, (dz + 2) as usize);
                let bound = |l| bound_add::<M>(bound_add::<M>(bx[kx][l], by[ky][l]), bz[kz][l]);
                if near.all_beyond(|l| if far[l] { bound(l) } else { f32::INFINITY }) {
                    continue;
                }
                for l in 0..BLOCK {
                    let h = finalize(hx[kx][l] ^ hy[ky][l] ^ hz[kz][l]);
                    let px = dx as f32 + feature_offset(h, 0, p.jitter) - fx[l];
                    let py = dy as f32 + feature_offset(h, 1, p.jitter) - fy[l];
                    let pz = dz as f32 + feature_offset(h, 2, p.jitter) - fz[l];
                    near.consider_far(l, far, rank_k::<M>(px, py, pz), h);
                }
            }
        }
    }
}

/// [`cells2`](super::cells2) for one block of lanes: the 3 x 3 cells across all lanes
/// (skipping those no lane needs), then the outer ring for the lanes that need it
/// ([`ring2`]), in `cells2`'s order (the same bits). The feature points come from a
/// [`Features`] table when the lanes' cells are close together (as in any image baked at a
/// useful scale), else from hashing each lane's cells.
#[inline(always)]
fn cells2_block<const M: u8, const TILE: bool, const F2: bool>(
    q: &[Lanes<f32>; 3],
    p: &CellParams,
    table: &mut Cached<16>,
    out: &mut CellLanes,
) {
    let ((ix, fx), (iy, fy)) = (split_lanes(&q[0]), split_lanes(&q[1]));
    let mut near = Nearest::<F2>::new();
    match (span(&ix), span(&iy)) {
        (Some((x0, true)), Some((y0, true))) => {
            let t = table.get::<2, TILE>([x0, y0, 0], p);
            search_one::<M, F2, 2, 9, 16>(&mut near, [&fx, &fy, &fy], t, p.need_cell);
        }
        (Some((x0, _)), Some((y0, _))) => {
            let t = table.get::<2, TILE>([x0, y0, 0], p);
            search2::<M, TILE, F2, FROM_TABLE>(&mut near, [&ix, &iy], [&fx, &fy], [x0, y0], t, p);
        }
        // The kept table is passed but not read: no table built per block.
        _ => search2::<M, TILE, F2, FROM_HASH>(&mut near, [&ix, &iy], [&fx, &fy], [0, 0], &table.table, p),
    }
    let mut reach = [0.0f32; BLOCK];
    for l in 0..BLOCK {
        reach[l] = 1.0 + fx[l].min(1.0 - fx[l]).min(fy[l]).min(1.0 - fy[l]);
    }
    if let Some(far) = near.far(&reach, p) {
        ring2::<M, TILE, F2>(&mut near, &far, [&ix, &iy], [&fx, &fy], p);
    }
    near.write(p, out);
}

/// Where a block search takes its feature points from: hashing each lane's cells, or a
/// [`Features`] table picked per lane. (A block whose lanes all lie in one cell takes
/// [`search_one`].)
const FROM_HASH: u8 = 0;
/// See [`FROM_HASH`].
const FROM_TABLE: u8 = 1;

/// The least lattice cell of a block's lanes along one axis, when every lane's cell is
/// that one or the next, and whether all lanes share it.
#[inline(always)]
fn span(i: &Lanes<i32>) -> Option<(i32, bool)> {
    let (mut lo, mut hi) = (i[0], i[0]);
    for &v in i {
        (lo, hi) = (lo.min(v), hi.max(v));
    }
    match hi.wrapping_sub(lo) {
        0 => Some((lo, true)),
        1 => Some((lo, false)),
        _ => None,
    }
}

/// The feature points (offsets in their cells, as [`feature_offset`] gives them) and hashes
/// of the 4 x 4 (x 4) cells around a block whose lanes' cells lie in the 2 x 2 (x 2) cells
/// from `base`: each hashed once, with the same operations as the search per lane, instead
/// of once per lane. Entry `x + 4 y + 16 z` is cell `base - 1 + (x, y, z)`.
struct Features<const N: usize> {
    off: [[f32; N]; 3],
    h: [u32; N],
    /// The 3 x 3 (x 3) cells around `base` in the search's order ([`ORDER2`] or
    /// [`ORDER3`]), in passes of [`GROUP`] cells, for [`search_one`]: each cell's feature
    /// point relative to cell `base` (per axis) and its hash.
    near: [([[f32; GROUP]; 3], [u32; GROUP]); 3],
}

impl<const N: usize> Features<N> {
    #[inline(always)]
    fn empty() -> Features<N> {
        Features { off: [[0.0; N]; 3], h: [0; N], near: [([[0.0; GROUP]; 3], [0; GROUP]); 3] }
    }

    #[inline(always)]
    fn new<const D: usize, const TILE: bool>(base: [i32; 3], p: &CellParams) -> Features<N> {
        let period = if TILE { p.period } else { 0 };
        let mut t = Features::empty();
        let primes = [PRIME_X, PRIME_Y, PRIME_Z];
        for e in 0..N {
            let at = [e % 4, e / 4 % 4, e / 16];
            let mut key = p.seed;
            for a in 0..D {
                let cell = wrap(base[a].wrapping_add(at[a] as i32 - 1), period);
                key ^= (cell as u32).wrapping_mul(primes[a]);
            }
            let h = finalize(key);
            for a in 0..D {
                t.off[a][e] = feature_offset(h, a as u32, p.jitter);
            }
            t.h[e] = h;
        }
        let order: &[[usize; 3]] = if D == 3 { &ORDER3 } else { &ORDER2 };
        for (k, &[kx, ky, kz]) in order.iter().enumerate() {
            let e = kx + 4 * ky + if D == 3 { 16 * kz } else { 0 };
            let (pass, c) = (&mut t.near[k / GROUP], k % GROUP);
            // The cell's own offset plus the point's, as the search adds them first.
            for (a, k) in [kx, ky, kz].into_iter().enumerate().take(D) {
                pass.0[a][c] = (k as f32 - 1.0) + t.off[a][e];
            }
            pass.1[c] = t.h[e];
        }
        t
    }

    /// [`Features::corners`] of the offsets along each axis and of the hashes, for a search
    /// taking its feature points from `SRC` (none read for [`FROM_HASH`]).
    #[inline(always)]
    fn corners_for<const SRC: u8>(&self, e: usize) -> ([[f32; 8]; 3], [u32; 8]) {
        if SRC == FROM_HASH {
            return ([[0.0; 8]; 3], [0; 8]);
        }
        let corners = |a: usize| Features::corners(&self.off[a], e);
        ([corners(0), corners(1), corners(2)], Features::corners(&self.h, e))
    }

    /// The entries of cell `e` (the lanes' least cell's neighbour at some offset) and of
    /// the cells one further along each axis and their combinations (index bit `a` set:
    /// one further along axis `a`), read once for a block's lanes to choose from.
    #[inline(always)]
    fn corners<T: Copy>(v: &[T; N], e: usize) -> [T; 8] {
        let mut c = [v[e]; 8];
        for (k, c) in c.iter_mut().enumerate() {
            let at = e + (k & 1) + 4 * (k >> 1 & 1) + 16 * (k >> 2);
            if at < N {
                *c = v[at];
            }
        }
        c
    }
}

/// A [`Features`] table and the cell it starts from, kept from block to block of a batch
/// (the blocks along an image row mostly share their cells).
struct Cached<const N: usize> {
    base: Option<[i32; 3]>,
    table: Features<N>,
}

impl<const N: usize> Cached<N> {
    #[inline(always)]
    fn new() -> Cached<N> {
        Cached { base: None, table: Features::empty() }
    }

    /// The table from `base`, built unless it is the one kept.
    #[inline(always)]
    fn get<const D: usize, const TILE: bool>(&mut self, base: [i32; 3], p: &CellParams) -> &Features<N> {
        if self.base != Some(base) {
            self.table = Features::new::<D, TILE>(base, p);
            self.base = Some(base);
        }
        &self.table
    }
}

/// Of a cell's [`Features::corners`], the one for a lane one cell further along the axes
/// where `up` is set: a choice between values, branch-free, so the lane loops vectorise.
#[inline(always)]
fn pick<T: Copy>(c: &[T; 8], up: [bool; 3]) -> T {
    let row = |k: usize| if up[0] { c[k + 1] } else { c[k] };
    let layer = |k: usize| if up[1] { row(k + 2) } else { row(k) };
    if up[2] {
        layer(4)
    } else {
        layer(0)
    }
}

/// The 3 x 3 (x 3) search of a block whose lanes all lie in one cell (`D` dimensions,
/// `C` cells): every lane sees the same feature points ([`Features::near`]), so each lane
/// runs through all of them with its nearest ranks in registers, [`GROUP`] at a time (the
/// cell loop has a constant length and unrolls; the lane loop around it vectorises),
/// skipping none: with no per-lane choice of point, visiting a cell costs less than
/// deciding to skip it. The same points in the same order as the point-wise search, so
/// the same bits.
#[inline(always)]
fn search_one<const M: u8, const F2: bool, const D: usize, const C: usize, const N: usize>(
    near: &mut Nearest<F2>,
    f: [&Lanes<f32>; 3],
    t: &Features<N>,
    cell: bool,
) {
    for (c, h) in &t.near[..C / GROUP] {
        // Copies, which nothing the pass writes can alias: LLVM keeps them in registers
        // (reading them through `t` it would reload them for every lane, and not
        // vectorise the lane loop).
        let ([cx, cy, cz], h) = (*c, *h);
        if cell {
            pass::<M, F2, D, true>(near, f, [&cx, &cy, &cz], &h);
        } else {
            pass::<M, F2, D, false>(near, f, [&cx, &cy, &cz], &h);
        }
    }
}

/// One pass of [`search_one`]: [`GROUP`] cells (their feature points `c` relative to the
/// lanes' cell, hashes `h`) over a block's lanes.
#[inline(always)]
fn pass<const M: u8, const F2: bool, const D: usize, const CELL: bool>(
    near: &mut Nearest<F2>,
    f: [&Lanes<f32>; 3],
    c: [&[f32; GROUP]; 3],
    h: &[u32; GROUP],
) {
    for l in 0..BLOCK {
        let (mut a, mut b, mut best) = (near.a[l], near.b[l], near.c[l]);
        for k in 0..GROUP {
            let px = c[0][k] - f[0][l];
            let py = c[1][k] - f[1][l];
            let d = if D == 3 { rank_k::<M>(px, py, c[2][k] - f[2][l]) } else { rank2_k::<M>(px, py) };
            keep::<F2, CELL>((&mut a, &mut b, &mut best), d, h[k]);
        }
        (near.a[l], near.b[l], near.c[l]) = (a, b, best);
    }
}

/// Cells per pass of [`search_one`] over a block's lanes: a loop this long unrolls (27
/// would not, and the lanes would run one by one).
const GROUP: usize = 9;

/// The 3 x 3 search of [`cells2_block`], feature points from `SRC`.
#[inline(always)]
fn search2<const M: u8, const TILE: bool, const F2: bool, const SRC: u8>(
    near: &mut Nearest<F2>,
    [ix, iy]: [&Lanes<i32>; 2],
    [fx, fy]: [&Lanes<f32>; 2],
    [x0, y0]: [i32; 2],
    t: &Features<16>,
    p: &CellParams,
) {
    let hashed =
        |i, prime, extra| if SRC == FROM_HASH { axis_terms::<TILE>(i, prime, extra, p) } else { [[0; BLOCK]; 5] };
    let (hx, hy) = (hashed(ix, PRIME_X, 0), hashed(iy, PRIME_Y, p.seed));
    let (bx, by) = (bound_terms::<M>(fx), bound_terms::<M>(fy));
    for (k, &[kx, ky, _]) in ORDER2.iter().enumerate() {
        if k > 0 && near.all_beyond(|l| bound_add::<M>(bx[kx + 1][l], by[ky + 1][l])) {
            continue;
        }
        let (dx, dy) = (kx as f32 - 1.0, ky as f32 - 1.0);
        let e = kx + 4 * ky;
        let ([cx, cy, _], ch) = t.corners_for::<SRC>(e);
        for l in 0..BLOCK {
            let (ox, oy, h) = if SRC == FROM_HASH {
                let h = finalize(hx[kx + 1][l] ^ hy[ky + 1][l]);
                (feature_offset(h, 0, p.jitter), feature_offset(h, 1, p.jitter), h)
            } else {
                let up = [ix[l] != x0, iy[l] != y0, false];
                (pick::<f32>(&cx, up), pick::<f32>(&cy, up), pick::<u32>(&ch, up))
            };
            let px = dx + ox - fx[l];
            let py = dy + oy - fy[l];
            near.consider(l, rank_k::<M>(px, py, 0.0), h);
        }
    }
}

/// [`cells3`](super::cells3) for one block of lanes (the 27 cells across all lanes,
/// skipping those no lane needs, then the outer shell for the lanes that need it), feature
/// points as in [`cells2_block`].
#[inline(always)]
fn cells3_block<const M: u8, const TILE: bool, const F2: bool>(
    q: &[Lanes<f32>; 3],
    p: &CellParams,
    table: &mut Cached<64>,
    out: &mut CellLanes,
) {
    let ((ix, fx), (iy, fy), (iz, fz)) = (split_lanes(&q[0]), split_lanes(&q[1]), split_lanes(&q[2]));
    let (i, f) = ([&ix, &iy, &iz], [&fx, &fy, &fz]);
    let mut near = Nearest::<F2>::new();
    match (span(&ix), span(&iy), span(&iz)) {
        (Some((x0, true)), Some((y0, true)), Some((z0, true))) => {
            let t = table.get::<3, TILE>([x0, y0, z0], p);
            search_one::<M, F2, 3, 27, 64>(&mut near, f, t, p.need_cell);
        }
        (Some((x0, _)), Some((y0, _)), Some((z0, _))) => {
            let t = table.get::<3, TILE>([x0, y0, z0], p);
            search3::<M, TILE, F2, FROM_TABLE>(&mut near, i, f, [x0, y0, z0], t, p);
        }
        _ => search3::<M, TILE, F2, FROM_HASH>(&mut near, i, f, [0; 3], &table.table, p),
    }
    let mut reach = [0.0f32; BLOCK];
    for l in 0..BLOCK {
        reach[l] = 1.0 + fx[l].min(1.0 - fx[l]).min(fy[l]).min(1.0 - fy[l]).min(fz[l]).min(1.0 - fz[l]);
    }
    if let Some(far) = near.far(&reach, p) {
        shell3::<M, TILE, F2>(&mut near, &far, i, f, p);
    }
    near.write(p, out);
}

/// The 3 x 3 x 3 search of [`cells3_block`], feature points from `SRC`.
#[inline(always)]
fn search3<const M: u8, const TILE: bool, const F2: bool, const SRC: u8>(
    near: &mut Nearest<F2>,
    [ix, iy, iz]: [&Lanes<i32>; 3],
    [fx, fy, fz]: [&Lanes<f32>; 3],
    [x0, y0, z0]: [i32; 3],
    t: &Features<64>,
    p: &CellParams,
) {
    let hashed =
        |i, prime, extra| if SRC == FROM_HASH { axis_terms::<TILE>(i, prime, extra, p) } else { [[0; BLOCK]; 5] };
    let (hx, hy, hz) = (hashed(ix, PRIME_X, 0), hashed(iy, PRIME_Y, 0), hashed(iz, PRIME_Z, p.seed));
    let (bx, by, bz) = (bound_terms::<M>(fx), bound_terms::<M>(fy), bound_terms::<M>(fz));
    for (k, &[kx, ky, kz]) in ORDER3.iter().enumerate() {
        if k > 0 && near.all_beyond(|l| bound_add::<M>(bound_add::<M>(bx[kx + 1][l], by[ky + 1][l]), bz[kz + 1][l])) {
            continue;
        }
        let (dx, dy, dz) = (kx as f32 - 1.0, ky as f32 - 1.0, kz as f32 - 1.0);
        let e = kx + 4 * ky + 16 * kz;
        let ([cx, cy, cz], ch) = t.corners_for::<SRC>(e);
        for l in 0..BLOCK {
            let (ox, oy, oz, h) = if SRC == FROM_HASH {
                let h = finalize(hx[kx + 1][l] ^ hy[ky + 1][l] ^ hz[kz + 1][l]);
                (feature_offset(h, 0, p.jitter), feature_offset(h, 1, p.jitter), feature_offset(h, 2, p.jitter), h)
            } else {
                let up = [ix[l] != x0, iy[l] != y0, iz[l] != z0];
                let o = |c: &[f32; 8]| pick::<f32>(c, up);
                (o(&cx), o(&cy), o(&cz), pick::<u32>(&ch, up))
            };
            let px = dx + ox - fx[l];
            let py = dy + oy - fy[l];
            let pz = dz + oz - fz[l];
            near.consider(l, rank_k::<M>(px, py, pz), h);
        }
    }
}
