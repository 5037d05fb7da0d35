//! Flood fill: the connected shapes of a mask, each with a random value and colour, a
//! gradient across it and its size (Substance's flood fill to random grayscale, colour,
//! gradient and bounding-box size, in one node).

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{color_out, field_in, flag, float, resolution, scalar_out, seed, NodeDef};
use crate::value::ValueType;
use rayon::prelude::*;

/// A shape found by the fill: its bounding box, in unwrapped texel coordinates.
struct Region {
    min: (i64, i64),
    max: (i64, i64),
}

/// A run of inside texels of one row, `x0..x1`.
#[derive(Clone, Copy)]
struct Run {
    x0: u32,
    x1: u32,
}

/// The 4-connected regions of `inside`, wrapping across the edges when `periodic`, found
/// run by run (a two-pass labelling on runs with a union-find, as in Wu, Otoo and Suzuki
/// 2009, instead of a per-texel fill): each row's runs, each run's region and how many
/// times its unwrapped position went round the image (so a shape across the edge has one
/// box), and the regions.
struct Regions {
    /// `runs[rows[y]..rows[y + 1]]` are row `y`'s runs.
    rows: Vec<usize>,
    runs: Vec<Run>,
    /// Each run's region, an index into `found`.
    region: Vec<u32>,
    /// Each run's turns round the image, in x and y.
    turns: Vec<[i32; 2]>,
    found: Vec<Region>,
}

fn regions(inside: &[bool], size: usize, periodic: bool) -> Regions {
    let (rows, runs) = row_runs(inside, size);
    let mut sets = Sets::new(runs.len());
    for y in 0..size {
        if y > 0 {
            sets.join_rows(&runs, rows[y - 1]..rows[y], rows[y]..rows[y + 1], [0, 0]);
        }
        let row = rows[y]..rows[y + 1];
        // A run reaching the right edge continues at the left one, a turn further on.
        if periodic && row.len() > 1 && runs[row.start].x0 == 0 && runs[row.end - 1].x1 as usize == size {
            sets.join(row.end - 1, row.start, [1, 0]);
        }
    }
    if periodic && size > 1 {
        sets.join_rows(&runs, rows[size - 1]..rows[size], rows[0]..rows[1], [0, 1]);
    }
    let (region, turns, found) = sets.regions(&runs, &rows, size);
    Regions { rows, runs, region, turns, found }
}

/// The runs of inside texels of every row, in order, with each row's first run: bands of
/// rows found in parallel, then put end to end.
fn row_runs(inside: &[bool], size: usize) -> (Vec<usize>, Vec<Run>) {
    const BAND: usize = 64;
    let bands: Vec<(Vec<usize>, Vec<Run>)> = inside
        .par_chunks(size * BAND)
        .map(|band| {
            let (mut rows, mut runs) = (Vec::with_capacity(BAND), Vec::new());
            for row in band.chunks_exact(size) {
                rows.push(runs.len());
                runs_of(row, &mut runs);
            }
            (rows, runs)
        })
        .collect();
    let mut rows = Vec::with_capacity(size + 1);
    let mut runs = Vec::with_capacity(bands.iter().map(|b| b.1.len()).sum());
    for (starts, band) in bands {
        rows.extend(starts.iter().map(|s| s + runs.len()));
        runs.extend(band);
    }
    rows.push(runs.len());
    (rows, runs)
}

/// The runs of inside texels of `row`, in order, onto `runs`.
fn runs_of(row: &[bool], runs: &mut Vec<Run>) {
    let size = row.len();
    let mut x = 0;
    while x < size {
        let x0 = next_change(row, x, false);
        if x0 == size {
            break;
        }
        let x1 = next_change(row, x0, true);
        runs.push(Run { x0: x0 as u32, x1: x1 as u32 });
        x = x1;
    }
}

/// The first texel from `from` on that is not `now`, or the row's length: 32 texels at a
/// time where they all are.
#[inline]
fn next_change(row: &[bool], from: usize, now: bool) -> usize {
    // SAFETY: a `bool` is one byte, 0 or 1.
    let bytes = unsafe { std::slice::from_raw_parts(row.as_ptr() as *const u8, row.len()) };
    let all = if now { 0x0101_0101_0101_0101u64 } else { 0 };
    let word = |x: usize| u64::from_le_bytes(bytes[x..x + 8].try_into().unwrap_or_default());
    let mut x = from;
    while x + 32 <= row.len() {
        let same = (word(x) ^ all) | (word(x + 8) ^ all) | (word(x + 16) ^ all) | (word(x + 24) ^ all);
        if same != 0 {
            break;
        }
        x += 32;
    }
    x + row[x..].iter().position(|&v| v != now).unwrap_or(row.len() - x)
}

/// A union-find over runs that keeps each run's offset from its parent in turns round the
/// image, so a shape's runs can be placed in one unwrapped frame.
struct Sets {
    parent: Vec<u32>,
    offset: Vec<[i32; 2]>,
}

impl Sets {
    fn new(n: usize) -> Sets {
        Sets { parent: (0..n as u32).collect(), offset: vec![[0; 2]; n] }
    }

    /// The root of run `i` and `i`'s turns from it, pointing every run on the way straight
    /// at the root (no recursion: a chain may be as long as the runs).
    fn find(&mut self, i: usize) -> (usize, [i32; 2]) {
        let mut root = i;
        let mut total = [0, 0];
        while self.parent[root] as usize != root {
            let o = self.offset[root];
            total = [total[0] + o[0], total[1] + o[1]];
            root = self.parent[root] as usize;
        }
        // Again from `i`, each run's offset becoming its whole way to the root.
        let (mut at, mut left) = (i, total);
        while at != root {
            let (next, o) = (self.parent[at] as usize, self.offset[at]);
            self.parent[at] = root as u32;
            self.offset[at] = left;
            left = [left[0] - o[0], left[1] - o[1]];
            at = next;
        }
        (root, total)
    }

    /// Puts runs `a` and `b` in one set, `b` lying `delta` turns from `a`. Runs already
    /// together stay as they are (a shape that goes round the image keeps its first frame).
    fn join(&mut self, a: usize, b: usize, delta: [i32; 2]) {
        let ((ra, oa), (rb, ob)) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        // b = rb + ob = a + delta = ra + oa + delta.
        let d = [oa[0] + delta[0] - ob[0], oa[1] + delta[1] - ob[1]];
        // The earlier run stays the root, so the sets do not depend on the join order.
        if ra < rb {
            self.parent[rb] = ra as u32;
            self.offset[rb] = d;
        } else {
            self.parent[ra] = rb as u32;
            self.offset[ra] = [-d[0], -d[1]];
        }
    }

    /// Joins the runs of one row to the runs of the next that share a column with them.
    fn join_rows(
        &mut self,
        runs: &[Run],
        above: std::ops::Range<usize>,
        below: std::ops::Range<usize>,
        delta: [i32; 2],
    ) {
        let (mut i, mut j) = (above.start, below.start);
        while i < above.end && j < below.end {
            let (a, b) = (runs[i], runs[j]);
            if a.x0 < b.x1 && b.x0 < a.x1 {
                self.join(i, j, delta);
            }
            if a.x1 <= b.x1 {
                i += 1;
            } else {
                j += 1;
            }
        }
    }

    /// Each run's region (numbered in the order of their first runs) and turns, and every
    /// region's unwrapped box.
    fn regions(&mut self, runs: &[Run], rows: &[usize], size: usize) -> (Vec<u32>, Vec<[i32; 2]>, Vec<Region>) {
        let n = size as i64;
        let mut region = vec![u32::MAX; runs.len()];
        let mut turns = vec![[0; 2]; runs.len()];
        let mut found: Vec<Region> = Vec::new();
        for y in 0..size {
            for i in rows[y]..rows[y + 1] {
                let (root, t) = self.find(i);
                if region[root] == u32::MAX {
                    region[root] = found.len() as u32;
                    found.push(Region { min: (i64::MAX, i64::MAX), max: (i64::MIN, i64::MIN) });
                }
                region[i] = region[root];
                turns[i] = t;
                let r = &mut found[region[i] as usize];
                let (x0, x1) = (runs[i].x0 as i64 + t[0] as i64 * n, runs[i].x1 as i64 - 1 + t[0] as i64 * n);
                let uy = y as i64 + t[1] as i64 * n;
                r.min = (r.min.0.min(x0), r.min.1.min(uy));
                r.max = (r.max.0.max(x1), r.max.1.max(uy));
            }
        }
        (region, turns, found)
    }
}

/// The flood fill node.
pub static FLOOD_FILL: NodeDef = NodeDef {
    id: "flood_fill",
    discontinuity: None,
    buffer: Some(flood_fill),
    work: crate::node::Work::BUFFER,
    label: "Flood fill",
    category: crate::node::Category::Buffer,
    doc: "Finds the separate shapes of `mask` (where it is at least 0.5; bricks, tiles, cells \
          cut apart by their borders) and gives each its own random `value` and `color`, a \
          `gradient` from 0 to 1 across its bounding box (at `angle`, or a random angle per \
          shape), and its `size` (the larger side of that box, in texture units). A shape that \
          crosses the texture's edge is one shape when `tileable`. Outside the shapes all are 0. \
          The random values follow each shape's position, so they stay the same at any resolution.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("angle", "Direction of the gradient, in degrees anticlockwise from +x.", 0.0, -360.0, 360.0),
        flag("random_angle", "Give each shape's gradient a random direction instead.", false),
        flag("tileable", "The mask repeats over the unit square: shapes continue across its edges.", true),
        seed(),
    ],
    inputs: &[field_in("mask", "The shapes: 1 inside, 0 on the borders between them.", ValueType::Scalar, 0.0)],
    outputs: &[
        scalar_out("value", "A random number in (0, 1] per shape (0 outside)."),
        color_out("color", "A random colour per shape."),
        scalar_out("gradient", "0 to 1 across each shape's bounding box."),
        scalar_out("size", "The larger side of each shape's bounding box, in texture units."),
    ],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn flood_fill(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let inside: Vec<bool> = job.raster("mask").channel(0).par_iter().map(|&m| m >= 0.5).collect();
    let look = FillLook {
        seed: seed_hash(job.seed("seed")),
        angle: job.float("angle"),
        random_angle: job.flag("random_angle"),
        wanted: ["value", "color", "gradient", "size"].map(|o| job.wants(o)),
    };
    Ok(fill(&inside, size, periodic, &look))
}

/// The output each of the first five planes belongs to (value, colour and its alpha).
const PLANE_OUTPUT: [usize; 5] = [0, 1, 1, 1, 1];

/// How [`fill`] draws the shapes' random values and gradients.
#[derive(Clone, Copy, Debug)]
pub struct FillLook {
    /// The seed, already through [`seed_hash`].
    pub seed: u32,
    /// The gradients' direction in degrees, anticlockwise from +x.
    pub angle: f32,
    /// A random direction per shape instead.
    pub random_angle: bool,
    /// Which outputs to write (value, colour, gradient, size); the others' planes stay 0.
    pub wanted: [bool; 4],
}

/// The flood fill of a `size x size` mask (`inside`: the shapes), as the node outputs it:
/// 7 planes (value, colour RGB, 1, gradient, size), 0 outside the shapes.
pub fn fill(inside: &[bool], size: usize, periodic: bool, look: &FillLook) -> BufferImage {
    let regions = regions(inside, size, periodic);
    let (seed, fixed, random) = (look.seed, look.angle.to_radians(), look.random_angle);
    let looks: Vec<Look> = regions.found.iter().map(|r| Look::of(r, size, seed, fixed, random)).collect();
    let mut image = BufferImage::new(size, 7).wrapping(periodic);
    // Bands of rows in parallel, all seven planes of a band in one pass over its runs.
    let band = 16;
    let mut planes = image.data.chunks_mut(size * size).map(|p| p.chunks_mut(size * band)).collect::<Vec<_>>();
    let bands: Vec<Vec<&mut [f32]>> =
        (0..size.div_ceil(band)).map(|_| planes.iter_mut().filter_map(|p| p.next()).collect()).collect();
    bands.into_par_iter().enumerate().for_each(|(b, mut planes)| {
        for y in b * band..((b + 1) * band).min(size) {
            let offset = (y - b * band) * size;
            let mut row: Vec<&mut [f32]> = planes.iter_mut().map(|p| &mut p[offset..offset + size]).collect();
            fill_row(&regions, &looks, look.wanted, y, size, &mut row);
        }
    });
    image
}

/// Row `y` of the seven planes, run by run: the constant planes filled, the gradient per
/// texel.
fn fill_row(regions: &Regions, looks: &[Look], wanted: [bool; 4], y: usize, size: usize, row: &mut [&mut [f32]]) {
    let n = size as i64;
    for i in regions.rows[y]..regions.rows[y + 1] {
        let Run { x0, x1 } = regions.runs[i];
        let (x0, x1) = (x0 as usize, x1 as usize);
        let id = regions.region[i] as usize;
        let look = &looks[id];
        let constant = [look.value, look.color[0], look.color[1], look.color[2], 1.0];
        for (k, (plane, value)) in row.iter_mut().zip(constant).enumerate() {
            if wanted[PLANE_OUTPUT[k]] {
                plane[x0..x1].fill(value);
            }
        }
        if wanted[3] {
            row[6][x0..x1].fill(look.extent);
        }
        if !wanted[2] {
            continue;
        }
        let r = &regions.found[id];
        let turn = regions.turns[i];
        let v = (y as i64 + turn[1] as i64 * n - r.min.1) as f32 + 0.5;
        // The texel's column in the box, as i32 (a box is narrower than 2^24 texels, so
        // the conversions are exact) for conversions in SIMD.
        let left = (turn[0] as i64 * n - r.min.0) as i32;
        for (x, o) in (x0 as i32..x1 as i32).zip(&mut row[5][x0..x1]) {
            let u = (x + left) as f32 + 0.5;
            // Image y runs down: an anticlockwise angle turns towards -y.
            let along = u * look.cos - v * look.sin;
            *o = ((along - look.lo) / look.span).clamp(0.0, 1.0);
        }
    }
}

/// What a shape's texels are given: its random value and colour, its gradient's
/// direction and span, its size.
struct Look {
    value: f32,
    color: [f32; 3],
    cos: f32,
    sin: f32,
    lo: f32,
    span: f32,
    extent: f32,
}

impl Look {
    fn of(r: &Region, size: usize, seed: u32, fixed: f32, random: bool) -> Look {
        // The shape's corner, in 1/1024 of the texture: the same shape at another resolution
        // lands on the same cell, so it draws the same random numbers.
        let corner = |v: i64| ((v as f32 + 0.5) / size as f32 * 1024.0).floor() as i32;
        let h = hash2(corner(r.min.0.rem_euclid(size as i64)), corner(r.min.1.rem_euclid(size as i64)), seed);
        let angle = if random { to_unit(rehash(h, 5)) * std::f32::consts::TAU } else { fixed };
        let (sin, cos) = angle.sin_cos();
        // The gradient's span: the box's corners projected on the direction.
        let (w, hgt) = ((r.max.0 - r.min.0 + 1) as f32, (r.max.1 - r.min.1 + 1) as f32);
        let span = (w * cos.abs() + hgt * sin.abs()).max(1.0);
        let lo = [(0.0, 0.0), (w, 0.0), (0.0, hgt), (w, hgt)]
            .iter()
            .map(|(x, y)| x * cos - y * sin)
            .fold(f32::MAX, f32::min);
        Look {
            value: 1.0 - to_unit(h),
            color: [to_unit(rehash(h, 2)), to_unit(rehash(h, 3)), to_unit(rehash(h, 4))],
            cos,
            sin,
            lo,
            span,
            extent: w.max(hgt) / size as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn regions_wrap_across_edges_when_periodic() {
        // Two columns of texels at x = 0 and x = 3 of a 4 x 4 image: one shape when it wraps.
        let size = 4;
        let inside: Vec<bool> = (0..16).map(|i| i % 4 == 0 || i % 4 == 3).collect();
        assert_eq!(regions(&inside, size, true).found.len(), 1);
        assert_eq!(regions(&inside, size, false).found.len(), 2);
        let one = &regions(&inside, size, true).found[0];
        assert_eq!(one.max.0 - one.min.0 + 1, 2, "its box is two texels wide, across the edge");
    }

    /// A texel-by-texel search: each inside texel's region and unwrapped position, and
    /// whether each region meets itself a turn away (goes round the image).
    fn by_texels(inside: &[bool], size: usize, periodic: bool) -> (Vec<usize>, Vec<(i64, i64)>, Vec<bool>) {
        let n = size as i64;
        let mut region = vec![usize::MAX; inside.len()];
        let mut at = vec![(0i64, 0i64); inside.len()];
        let mut round = Vec::new();
        for start in 0..inside.len() {
            if !inside[start] || region[start] != usize::MAX {
                continue;
            }
            let id = round.len();
            round.push(false);
            let mut stack = vec![((start % size) as i64, (start / size) as i64)];
            region[start] = id;
            at[start] = stack[0];
            while let Some((ux, uy)) = stack.pop() {
                for (vx, vy) in [(ux - 1, uy), (ux + 1, uy), (ux, uy - 1), (ux, uy + 1)] {
                    let (x, y) = (vx.rem_euclid(n), vy.rem_euclid(n));
                    if !periodic && (x != vx || y != vy) {
                        continue;
                    }
                    let i = (y * n + x) as usize;
                    if !inside[i] {
                        continue;
                    }
                    if region[i] == usize::MAX {
                        region[i] = id;
                        at[i] = (vx, vy);
                        stack.push((vx, vy));
                    } else if at[i] != (vx, vy) {
                        round[id] = true;
                    }
                }
            }
        }
        (region, at, round)
    }

    #[test]
    fn runs_end_where_a_texel_by_texel_scan_ends_them() {
        let mut state = 3u32;
        for case in 0..300 {
            let len = case % 151 + 1;
            // Long runs: a change every 1 to 100 texels.
            let (mut row, mut now) = (Vec::with_capacity(len), case % 2 == 0);
            while row.len() < len {
                state = rehash(state, 2);
                let run = 1 + (to_unit(state) * 100.0) as usize;
                row.extend(std::iter::repeat_n(now, run.min(len - row.len())));
                now = !now;
            }
            for from in 0..len {
                for now in [false, true] {
                    let scan = (from..len).find(|&x| row[x] != now).unwrap_or(len);
                    assert_eq!(next_change(&row, from, now), scan, "case {case}, from {from}");
                }
            }
        }
    }

    #[test]
    fn runs_find_the_regions_and_boxes_of_a_texel_search() {
        let mut state = 7u32;
        for case in 0..200 {
            let size = [1, 2, 3, 5, 8, 13, 31][case % 7];
            let periodic = case % 2 == 0;
            let density = [0.2, 0.45, 0.55, 0.8][case / 7 % 4];
            let inside: Vec<bool> = (0..size * size)
                .map(|_| {
                    state = rehash(state, 1);
                    to_unit(state) < density
                })
                .collect();
            let found = regions(&inside, size, periodic);
            let (region, at, round) = by_texels(&inside, size, periodic);
            // Each run's region is one of the search's, one to one.
            let mut same: HashMap<u32, usize> = HashMap::new();
            for y in 0..size {
                for i in found.rows[y]..found.rows[y + 1] {
                    let run = found.runs[i];
                    for x in run.x0 as usize..run.x1 as usize {
                        assert!(inside[y * size + x], "case {case}: a run covers an outside texel");
                        let theirs = region[y * size + x];
                        assert_eq!(*same.entry(found.region[i]).or_insert(theirs), theirs, "case {case}");
                    }
                }
            }
            let covered: usize = found.runs.iter().map(|r| (r.x1 - r.x0) as usize).sum();
            assert_eq!(covered, inside.iter().filter(|&&v| v).count(), "case {case}");
            assert_eq!(same.len(), found.found.len(), "case {case}");
            assert_eq!(found.found.len(), round.len(), "case {case}: one to one");
            // A region that does not go round the image has the same box, a whole number of
            // turns away.
            for (&ours, &theirs) in &same {
                if round[theirs] {
                    continue;
                }
                let points: Vec<(i64, i64)> =
                    (0..inside.len()).filter(|&i| region[i] == theirs).map(|i| at[i]).collect();
                let min = (points.iter().map(|p| p.0).min().unwrap(), points.iter().map(|p| p.1).min().unwrap());
                let max = (points.iter().map(|p| p.0).max().unwrap(), points.iter().map(|p| p.1).max().unwrap());
                let r = &found.found[ours as usize];
                let n = size as i64;
                assert_eq!((r.max.0 - r.min.0, r.max.1 - r.min.1), (max.0 - min.0, max.1 - min.1), "case {case}");
                assert_eq!((r.min.0.rem_euclid(n), r.min.1.rem_euclid(n)), (min.0.rem_euclid(n), min.1.rem_euclid(n)));
            }
        }
    }
}
