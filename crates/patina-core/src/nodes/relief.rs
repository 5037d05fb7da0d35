//! Ambient occlusion and curvature from a height field: what lighting and wear masks read
//! off a surface's shape.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{block_average, edge, edge_near, gaussian_blur, pad_row};
use crate::node::{field_in, flag, float, int, resolution, scalar_out, NodeDef};
use crate::value::ValueType;
use rayon::prelude::*;

const TILEABLE: crate::node::ParamDef =
    flag("tileable", "The height repeats over the unit square: look across its edges.", true);

/// The ambient occlusion node.
pub static AMBIENT_OCCLUSION: NodeDef = NodeDef {
    id: "ambient_occlusion",
    discontinuity: None,
    buffer: Some(ambient_occlusion),
    work: crate::node::Work::BUFFER,
    label: "Ambient occlusion",
    category: crate::node::Category::Buffer,
    doc: "How much of the sky each point of a height field sees (horizon-based, after Bavoil and \
          Sainz 2008): in 8 directions, the steepest rise `s` of the surface within `radius` \
          (heights scaled by `depth`, in texture units) hides `s / sqrt(1 + s^2)` of that direction's \
          sky; the output is 1 minus the average, raised to `contrast`. Each texel of a 4 x 4 tile \
          turns the directions by its own sixteenth of their spacing and the result is averaged \
          over 5 x 5 texels, so every point counts 128 directions, smoothly, with no grain. 1 on \
          open ground, darker in creases, joints and at the foot of walls.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("radius", "How far around a point is looked at, in texture units.", 0.03, 1.0e-3, 0.5)
            .soft(0.005, 0.2)
            .log(),
        float("depth", "How tall a height of 1 is, in texture units.", 0.05, 0.0, 10.0).soft(0.0, 0.5),
        int("samples", "Steps along each direction (more: finer, slower).", 12, 2, 64),
        float("contrast", "Exponent of the result: above 1 darkens the occluded places more.", 1.0, 0.1, 8.0)
            .soft(0.25, 4.0)
            .log(),
        TILEABLE,
    ],
    inputs: &[field_in("height", "The surface's height field.", ValueType::Scalar, 0.0)],
    outputs: &[scalar_out("value", "1 where the sky is open, towards 0 where it is hidden.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

/// How many directions ambient occlusion looks in.
const DIRECTIONS: usize = 8;
/// Fixed-point scale of the march's coordinates (16 bits of a texel).
const FIXED: f32 = 65536.0;
/// How many turns of those directions texels choose from: one per texel of a 4 x 4 tile.
const TURNS: usize = 16;
/// The turn of each texel of a 4 x 4 tile (row by row), in the order of a Bayer matrix:
/// neighbours look between each other's directions.
const TILE: [usize; TURNS] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];

fn ambient_occlusion(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let raster = job.raster("height");
    let look = Occlusion {
        radius: job.float("radius") * size as f32,
        // Heights in texels, like the distances they are compared with.
        depth: job.float("depth") * size as f32,
        steps: job.int("samples").max(2) as usize,
        contrast: job.float("contrast"),
        periodic: job.flag("tileable"),
    };
    Ok(occlusion(raster.channel(0), size, &look))
}

/// What ambient occlusion looks at, in texels.
#[derive(Clone, Copy, Debug)]
pub struct Occlusion {
    /// How far around a texel is looked at.
    pub radius: f32,
    /// How tall a height of 1 is.
    pub depth: f32,
    /// Steps along each direction (at least 2).
    pub steps: usize,
    /// Exponent of the result.
    pub contrast: f32,
    /// Whether the heights wrap round the edges.
    pub periodic: bool,
}

/// The ambient occlusion of the height field `h` (`size x size`), one plane: 1 where the sky
/// is open. Its work per texel is the same at any radius.
///
/// Each texel of a 4 x 4 tile looks in its own turn of the 8 directions ([`TILE`]), and the
/// sky hidden is then averaged over 5 x 5 texels with weights `1/2, 1, 1, 1, 1/2` on each
/// axis, which count every turn once: 128 directions in all, with no noise (interleaved
/// sampling, Keller and Heidrich 2001). Texels across an edge are left out ([`Near`]). The texels of one turn in a row are every fourth,
/// so the steps of a direction read contiguous heights, eight texels at a time.
pub fn occlusion(h: &[f32], size: usize, look: &Occlusion) -> BufferImage {
    let Occlusion { radius, depth, steps, contrast, periodic } = *look;
    let steps = steps.max(2);
    // Heights are read at the level of detail of the steps' spacing (averaged over blocks
    // of `factor` texels): a wide radius at a large size neither aliases small bumps nor
    // strays over memory, and the work per texel stays the same at any size.
    let shift = ((radius / steps as f32).max(1.0).log2().floor() as u32).min(10);
    let (coarse, side) = block_average(h, size, 1 << shift, periodic);
    let march = March::new(radius, depth, steps, shift, size);
    let lines = Lines::new(&coarse, side, march.reach(), shift, periodic);
    let mut hidden = crate::kernels::plane::zeroed(size * size);
    hidden.par_chunks_mut(size).enumerate().for_each_init(
        || Row::new(size),
        |row, (y, out)| row.occlusion(&h[y * size..][..size], y, &march, &lines, out),
    );
    let mut image = BufferImage::new(size, 1).wrapping(periodic);
    let near = Near::new(depth);
    image.data.par_chunks_mut(size).enumerate().for_each_init(
        || Smoothing::new(size),
        |smoothing, (y, out)| {
            smoothing.pad(&hidden, h, size, y, periodic);
            smoothing.row(&near, out);
            if contrast != 1.0 {
                out.iter_mut().for_each(|o| *o = o.powf(contrast));
            }
        },
    );
    image
}

/// The 5 x 5 texels the sky hidden is averaged over (see [`occlusion`]): each one's weight,
/// `1/2, 1, 1, 1, 1/2` on each axis, and the most its height may differ from the centre's
/// tangent plane (a quarter of a texel per texel of distance, in texels: [`BEND`]) for it
/// to count. Across an edge, a pit or a bump the texels stay apart, so those stay sharp;
/// along a smooth surface, sloped or not, they all count.
/// See [`Near`]: how far off the tangent plane a neighbour may be, in texels per texel of
/// distance.
const BEND: f32 = 0.25;

struct Near {
    weight: [f32; 25],
    rise: [f32; 25],
}

impl Near {
    fn new(depth: f32) -> Near {
        let axis = [0.5, 1.0, 1.0, 1.0, 0.5];
        let mut near = Near { weight: [0.0; 25], rise: [0.0; 25] };
        for (t, (w, r)) in near.weight.iter_mut().zip(&mut near.rise).enumerate() {
            let (dx, dy) = (t % 5, t / 5);
            *w = axis[dx] * axis[dy];
            let far = BEND * (((dx as f32 - 2.0).powi(2) + (dy as f32 - 2.0).powi(2)).sqrt()) / depth;
            *r = if far.is_finite() { far } else { f32::MAX };
        }
        near
    }
}

/// One row's average of the sky hidden: the 5 rows around it of the hidden sky and of the
/// heights, each padded with 2 texels on both sides; the sums of weights and of weighted
/// hidden sky.
struct Smoothing {
    hidden: [Vec<f32>; 5],
    heights: [Vec<f32>; 5],
    /// The centre's slopes along x and y (central differences).
    slopes: [Vec<f32>; 2],
    sum: Vec<f32>,
    weights: Vec<f32>,
}

impl Smoothing {
    fn new(size: usize) -> Smoothing {
        let row = || vec![0.0; size + 4];
        Smoothing {
            hidden: std::array::from_fn(|_| row()),
            heights: std::array::from_fn(|_| row()),
            slopes: [vec![0.0; size], vec![0.0; size]],
            sum: vec![0.0; size],
            weights: vec![0.0; size],
        }
    }

    /// The rows around row `y` of the planes `hidden` and `h`.
    fn pad(&mut self, hidden: &[f32], h: &[f32], size: usize, y: usize, periodic: bool) {
        for (i, dy) in (-2..=2).enumerate() {
            pad_row(hidden, size, y as isize + dy, periodic, &mut self.hidden[i]);
            pad_row(h, size, y as isize + dy, periodic, &mut self.heights[i]);
        }
    }

    /// The open sky of the row: 1 minus its average hidden sky over the directions.
    fn row(&mut self, near: &Near, out: &mut [f32]) {
        #[inline(always)]
        fn each(smoothing: &mut Smoothing, near: &Near, out: &mut [f32]) {
            let Smoothing { hidden, heights, slopes, sum, weights } = smoothing;
            let size = out.len();
            sum.fill(0.0);
            weights.fill(0.0);
            let centre = &heights[2][2..size + 2];
            let [sx, sy] = slopes;
            let across = heights[2][1..size + 1].iter().zip(&heights[2][3..size + 3]);
            for (s, (l, r)) in sx.iter_mut().zip(across) {
                *s = (r - l) * 0.5;
            }
            for (s, (u, d)) in sy.iter_mut().zip(heights[1][2..size + 2].iter().zip(&heights[3][2..size + 2])) {
                *s = (d - u) * 0.5;
            }
            for t in 0..25 {
                let (dx, dy) = (t % 5, t / 5);
                let (w, limit) = (near.weight[t], near.rise[t]);
                let (ox, oy) = (dx as f32 - 2.0, dy as f32 - 2.0);
                let taps = hidden[dy][dx..size + dx].iter().zip(&heights[dy][dx..size + dx]);
                let plane = centre.iter().zip(sx.iter()).zip(sy.iter());
                for ((s, ws), ((&sky, &h), ((&c, &gx), &gy))) in
                    sum.iter_mut().zip(weights.iter_mut()).zip(taps.zip(plane))
                {
                    let off = h - (c + gx * ox + gy * oy);
                    let w = if off.abs() <= limit { w } else { 0.0 };
                    *s += w * sky;
                    *ws += w;
                }
            }
            for ((o, &s), &w) in out.iter_mut().zip(&*sum).zip(&*weights) {
                *o = (1.0 - s / w / DIRECTIONS as f32).max(0.0);
            }
        }
        let smoothing = self;
        crate::kernels::simd_call!(each(smoothing: &mut Smoothing, near: &Near, out: &mut [f32]))
    }
}

/// The march of each of [`TURNS`] rotations of the 8 directions, precomputed: for step
/// `k` of direction `d` and each turn, how far its column is from the texel's (see
/// [`March::columns`]) and its row's offset in 1/65536 of a coarse texel; and `depth / r`.
struct March {
    steps: usize,
    /// Each row's position in 1/65536 of a coarse texel, half a texel on: `>> 16` rounds to
    /// the nearest.
    rows: Vec<i32>,
    /// Per step and turn: the column it reads in [`Lines`] is the texel's own plus this.
    columns: Vec<[i32; TURNS]>,
    /// Per step and turn: the offset of its row, in 1/65536 of a coarse texel.
    offsets: Vec<[i32; TURNS]>,
    scale: Vec<f32>,
}

impl March {
    fn new(radius: f32, depth: f32, steps: usize, shift: u32, size: usize) -> March {
        let factor = (1u32 << shift) as f32;
        // Exact: `(2 y + 1) 2^15` over a power of two no larger than 2^10.
        let rows = (0..size).map(|y| ((y as f32 + 0.5) / factor * FIXED).round() as i32).collect();
        let mut columns = vec![[0; TURNS]; DIRECTIONS * steps];
        let mut offsets = vec![[0; TURNS]; DIRECTIONS * steps];
        let mut scale = vec![0.0; DIRECTIONS * steps];
        for turn in 0..TURNS {
            for d in 0..DIRECTIONS {
                let a = (d as f32 + turn as f32 / TURNS as f32) * std::f32::consts::TAU / DIRECTIONS as f32;
                let (dy, dx) = a.sin_cos();
                for k in 1..=steps {
                    let r = (radius * k as f32 / steps as f32).max(1.0);
                    let fixed = |d: f32| (d * r / factor * FIXED).round() as i32;
                    let i = d * steps + k - 1;
                    // The nearest coarse texel to column `x` moved by `ox` (1/65536 of a
                    // coarse texel) is `((x + 1/2) 2^16 / factor + ox) >> 16`, which is
                    // `(x + m) >> shift` with this `m`: read in coarse texels each
                    // stretched back over `factor` columns, it is column `x + m`.
                    columns[i][turn] = ((1 << (15 - shift)) + fixed(dx)) >> (16 - shift);
                    offsets[i][turn] = fixed(dy);
                    scale[i] = depth / r;
                }
            }
        }
        March { steps, rows, columns, offsets, scale }
    }

    /// The farthest a step's column is from its texel's, in texels.
    fn reach(&self) -> usize {
        self.columns.iter().flatten().map(|m| m.unsigned_abs() as usize).max().unwrap_or(0)
    }
}

/// The heights at the steps' level of detail (see [`block_average`]), each coarse texel
/// stretched back over `1 << shift` columns, each row with `margin` more columns on both
/// sides (wrapped or clamped as its edges are), and split into 4 phases by column modulo
/// 4: the texels of one turn in a row, every fourth, then read one phase contiguously.
struct Lines {
    /// Per coarse row, the 4 phases one after the other, each `phase` long.
    h: Vec<f32>,
    side: usize,
    phase: usize,
    margin: usize,
    periodic: bool,
}

impl Lines {
    /// `plane` (`side x side`, coarse texels of `1 << shift` texels) for a march whose
    /// columns are at most `reach` texels from their texel's.
    fn new(plane: &[f32], side: usize, reach: usize, shift: u32, periodic: bool) -> Lines {
        // Whole coarse texels, so that stretching them keeps each where it was.
        let margin = (reach >> shift) + 2;
        let width = (side + 2 * margin) << shift;
        let phase = width.div_ceil(4);
        let mut h = crate::kernels::plane::zeroed(side * 4 * phase);
        h.par_chunks_mut(4 * phase).zip(plane.par_chunks(side)).for_each(|(out, row)| {
            for (p, out) in out.chunks_exact_mut(phase).enumerate() {
                for (t, o) in out.iter_mut().enumerate() {
                    let column = ((4 * t + p) >> shift) as i32 - margin as i32;
                    *o = row[edge_near(column, side as i32, periodic) as usize];
                }
            }
        });
        Lines { h, side, phase, margin: margin << shift, periodic }
    }

    /// The heights read by `count` texels `4 i + first` (`i` from 0) of a row, their
    /// columns moved by `m`, from coarse row `y` (in 1/65536 of a coarse texel, half a
    /// texel on).
    fn read(&self, y: i32, first: usize, m: i32, count: usize) -> &[f32] {
        let row = edge_near(y >> 16, self.side as i32, self.periodic) as usize;
        let column = (first + self.margin).wrapping_add_signed(m as isize);
        let start = row * 4 * self.phase + (column & 3) * self.phase + (column >> 2);
        &self.h[start..][..count]
    }
}

/// One row's march, one turn (every fourth texel) at a time: per texel of the turn its
/// height, the steepest rise of the direction so far and the sky hidden.
struct Row {
    heights: Vec<f32>,
    steepest: Vec<f32>,
    hidden: Vec<f32>,
}

impl Row {
    fn new(size: usize) -> Row {
        let n = size.div_ceil(4);
        Row { heights: vec![0.0; n], steepest: vec![0.0; n], hidden: vec![0.0; n] }
    }

    /// The sky hidden at each texel of row `y` (heights `h`), summed over the directions
    /// in order, into `out`.
    fn occlusion(&mut self, h: &[f32], y: usize, march: &March, lines: &Lines, out: &mut [f32]) {
        for first in 0..4.min(h.len()) {
            let count = (h.len() - first).div_ceil(4);
            for (o, &h) in self.heights.iter_mut().zip(h[first..].iter().step_by(4)) {
                *o = h;
            }
            let turn = TILE[(y & 3) * 4 + first];
            sky(self, count, [march.rows[y], first as i32, turn as i32], march, lines);
            for (o, &hidden) in out[first..].iter_mut().step_by(4).zip(&self.hidden) {
                *o = hidden;
            }
        }
    }
}

/// The sky hidden at the first `count` texels of `row` (one turn's, their heights in it):
/// at = [their row in 1/65536 of a coarse texel, the first's column, the turn]. Every
/// direction and step in one call of the CPU's widest SIMD copy.
fn sky(row: &mut Row, count: usize, at: [i32; 3], march: &March, lines: &Lines) {
    #[inline(always)]
    fn each(row: &mut Row, count: usize, at: [i32; 3], march: &March, lines: &Lines) {
        let [from_y, first, turn] = at;
        let (first, turn) = (first as usize, turn as usize);
        let heights = &row.heights[..count];
        let steepest = &mut row.steepest[..count];
        let hidden = &mut row.hidden[..count];
        hidden.fill(0.0);
        for d in 0..DIRECTIONS {
            steepest.fill(0.0);
            for i in d * march.steps..(d + 1) * march.steps {
                // The nearest coarse texel: the rounding moves a step by at most half its
                // spacing, differently for every step and turn. A march reaches at most
                // half the image away (radius <= 0.5).
                let line = lines.read(from_y + march.offsets[i][turn], first, march.columns[i][turn], count);
                let scale = march.scale[i];
                for ((s, &q), &h0) in steepest.iter_mut().zip(line).zip(heights) {
                    *s = s.max((q - h0) * scale);
                }
            }
            for (hidden, &s) in hidden.iter_mut().zip(&*steepest) {
                *hidden += s / (1.0 + s * s).sqrt();
            }
        }
    }
    crate::kernels::simd_call!(each(row: &mut Row, count: usize, at: [i32; 3], march: &March, lines: &Lines))
}

/// The curvature node.
pub static CURVATURE: NodeDef = NodeDef {
    id: "curvature",
    discontinuity: None,
    buffer: Some(curvature),
    work: crate::node::Work::BUFFER,
    label: "Curvature",
    category: crate::node::Category::Buffer,
    doc: "Where a height field bends: the height smoothed over `radius`, then its Laplacian `k` \
          (second derivative, in texture units), scaled by `radius^2 strength` so that the same \
          shape gives the same result at any size. `convex` is `clamp(-k)`: ridges and edges, \
          where paint wears; `concave` is `clamp(k)`: creases and cavities, where dirt gathers; \
          `curvature` is `0.5 - k / 2`, mid-grey where flat.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("radius", "The size of the bends looked for, in texture units.", 0.01, 1.0e-3, 0.25)
            .soft(0.002, 0.1)
            .log(),
        float("strength", "How strongly a bend shows.", 4.0, 0.0, 1.0e3).soft(0.1, 50.0).log(),
        TILEABLE,
    ],
    inputs: &[field_in("height", "The surface's height field.", ValueType::Scalar, 0.0)],
    outputs: &[
        scalar_out("curvature", "Convex bright, concave dark, 0.5 flat."),
        scalar_out("convex", "1 on ridges and edges."),
        scalar_out("concave", "1 in creases and cavities."),
    ],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn curvature(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let (radius, strength) = (job.float("radius"), job.float("strength"));
    Ok(bends(job.raster("height").channel(0), size, radius, strength, job.flag("tileable")))
}

/// The curvature of the height field `h` (`size x size`) over `radius` (texture units),
/// times `strength`: three planes, curvature, convex and concave (see [`CURVATURE`]).
pub fn bends(h: &[f32], size: usize, radius: f32, strength: f32, periodic: bool) -> BufferImage {
    let smooth = gaussian_blur(h, size, radius * size as f32 * 0.5, periodic);
    // The Laplacian per texel, times size^2 for texture units, times radius^2.
    let scale = (radius * size as f32).powi(2) * strength;
    let plane = size * size;
    let mut image = BufferImage::new(size, 3).wrapping(periodic);
    let (grey, rest) = image.data.split_at_mut(plane);
    let (convex, concave) = rest.split_at_mut(plane);
    let rows = grey.par_chunks_mut(size).zip(convex.par_chunks_mut(size)).zip(concave.par_chunks_mut(size));
    rows.enumerate().for_each_init(
        || vec![0.0; size + 2],
        |mid, (y, ((g, vx), cv))| {
            let n = size as isize;
            let line = |y: isize| &smooth[edge(y, n, periodic) * size..][..size];
            pad_row(&smooth, size, y as isize, periodic, mid);
            bend_row([g, vx, cv], [line(y as isize - 1), mid, line(y as isize + 1)], scale);
        },
    );
    image
}

/// One row of [`bends`]: curvature, convex and concave from the smoothed rows above, at
/// (padded with one texel each side) and below, in the CPU's widest SIMD copy.
fn bend_row(out: [&mut [f32]; 3], rows: [&[f32]; 3], scale: f32) {
    #[inline(always)]
    fn each(out: [&mut [f32]; 3], rows: [&[f32]; 3], scale: f32) {
        let [g, vx, cv] = out;
        let [up, mid, down] = rows;
        let size = g.len();
        let (left, centre, right) = (&mid[..size], &mid[1..size + 1], &mid[2..size + 2]);
        let near = left.iter().zip(right).zip(up).zip(down).zip(centre);
        for (((g, vx), cv), ((((l, r), u), d), c)) in g.iter_mut().zip(vx).zip(cv).zip(near) {
            let lap = l + r + u + d - 4.0 * c;
            let k = (lap * scale).clamp(-1.0, 1.0);
            *g = 0.5 - 0.5 * k;
            *vx = (-k).max(0.0);
            *cv = k.max(0.0);
        }
    }
    crate::kernels::simd_call!(each(out: [&mut [f32]; 3], rows: [&[f32]; 3], scale: f32))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`occlusion`] one texel at a time, straight from its definition: the turn of the
    /// texel's place in its tile, each step's nearest coarse texel found from its position,
    /// then the 5 x 5 average of the texels near its tangent plane.
    fn one_at_a_time(h: &[f32], size: usize, look: &Occlusion) -> Vec<f32> {
        let steps = look.steps;
        let shift = ((look.radius / steps as f32).max(1.0).log2().floor() as u32).min(10);
        let factor = (1u32 << shift) as f32;
        let (coarse, side) = block_average(h, size, 1 << shift, look.periodic);
        let fixed = |d: f32, r: f32| (d * r / factor * FIXED).round() as i32;
        let at = |v: usize| ((v as f32 + 0.5) / factor * FIXED).round() as i32;
        let near = |q: i32| edge_near(q >> 16, side as i32, look.periodic) as usize;
        let mut hidden = vec![0.0f32; size * size];
        for (i, hidden) in hidden.iter_mut().enumerate() {
            let (x, y) = (i % size, i / size);
            let turn = TILE[(y & 3) * 4 + (x & 3)];
            for d in 0..DIRECTIONS {
                let a = (d as f32 + turn as f32 / TURNS as f32) * std::f32::consts::TAU / DIRECTIONS as f32;
                let (dy, dx) = a.sin_cos();
                let mut s = 0.0f32;
                for k in 1..=steps {
                    let r = (look.radius * k as f32 / steps as f32).max(1.0);
                    let q = coarse[near(at(y) + fixed(dy, r)) * side + near(at(x) + fixed(dx, r))];
                    s = s.max((q - h[i]) * (look.depth / r));
                }
                *hidden += s / (1.0 + s * s).sqrt();
            }
        }
        let n = size as isize;
        let e = |v: usize, o: isize| edge(v as isize + o, n, look.periodic);
        let axis = [0.5f32, 1.0, 1.0, 1.0, 0.5];
        (0..size * size)
            .map(|i| {
                let (x, y) = (i % size, i / size);
                let (mut sum, mut weights) = (0.0f32, 0.0f32);
                for t in 0..25 {
                    let (dx, dy) = (t % 5, t / 5);
                    let j = e(y, dy as isize - 2) * size + e(x, dx as isize - 2);
                    let far = BEND * ((dx as f32 - 2.0).powi(2) + (dy as f32 - 2.0).powi(2)).sqrt() / look.depth;
                    let at = |x: isize, y: isize| h[e(i / size, y) * size + e(i % size, x)];
                    let (gx, gy) = ((at(1, 0) - at(-1, 0)) * 0.5, (at(0, 1) - at(0, -1)) * 0.5);
                    let off = h[j] - (h[i] + gx * (dx as f32 - 2.0) + gy * (dy as f32 - 2.0));
                    if off.abs() <= far {
                        sum += axis[dx] * axis[dy] * hidden[j];
                        weights += axis[dx] * axis[dy];
                    }
                }
                let open = (1.0 - sum / weights / DIRECTIONS as f32).max(0.0);
                if look.contrast == 1.0 {
                    open
                } else {
                    open.powf(look.contrast)
                }
            })
            .collect()
    }

    fn bumps(size: usize) -> Vec<f32> {
        (0..size * size)
            .map(|i| {
                let (x, y) = ((i % size) as f32 / size as f32, (i / size) as f32 / size as f32);
                let tau = std::f32::consts::TAU;
                0.5 + 0.3 * (tau * 2.0 * x).sin() * (tau * 3.0 * y).cos() + 0.2 * (tau * (5.0 * x - 4.0 * y)).sin()
            })
            .collect()
    }

    #[test]
    fn occlusion_is_its_definition_one_texel_at_a_time() {
        // Sizes that are and are not multiples of the tile; steps one texel apart and
        // several (coarse heights); edges wrapped and clamped; a contrast.
        for (size, radius, periodic, contrast) in [
            (37, 6.0, true, 1.0),
            (37, 6.0, false, 2.0),
            (64, 40.0, true, 1.0),
            (50, 30.0, false, 0.5),
            (3, 2.0, true, 1.0),
        ] {
            let h = bumps(size);
            let look = Occlusion { radius, depth: size as f32 * 0.2, steps: 5, contrast, periodic };
            let ours = occlusion(&h, size, &look).data;
            let theirs = one_at_a_time(&h, size, &look);
            let same = ours.iter().zip(&theirs).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(
                same,
                "size {size}, radius {radius}, periodic {periodic}: {:?} against {:?}",
                &ours[..8],
                &theirs[..8]
            );
        }
    }

    #[test]
    fn open_ground_is_open_and_a_pit_is_dark() {
        let size = 64;
        let look = Occlusion { radius: 8.0, depth: 16.0, steps: 8, contrast: 1.0, periodic: true };
        let flat = occlusion(&vec![0.3; size * size], size, &look).data;
        assert!(flat.iter().all(|&v| v == 1.0), "flat ground sees the whole sky");
        // A square pit 6 texels wide, 1 deep, in the middle.
        let pit: Vec<f32> = (0..size * size)
            .map(|i| if (29..35).contains(&(i % size)) && (29..35).contains(&(i / size)) { 0.0 } else { 1.0 })
            .collect();
        let open = occlusion(&pit, size, &look).data;
        let (centre, far) = (open[32 * size + 32], open[5 * size + 5]);
        assert!(centre < 0.5 && far == 1.0, "the pit's floor {centre}, open ground {far}");
    }
}
