//! Ambient occlusion and curvature from a height field: what lighting and wear masks read
//! off a surface's shape.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{edge, edge_near, gaussian_blur, pad_row};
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
    label: "Ambient occlusion",
    category: crate::node::Category::Buffer,
    doc: "How much of the sky each point of a height field sees (horizon-based, after Bavoil and \
          Sainz 2008): in 8 directions (turned by a random angle at each texel), the steepest rise `s` of the surface within `radius` \
          (heights scaled by `depth`, in texture units) hides `s / sqrt(1 + s^2)` of that direction's \
          sky; the output is 1 minus the average, raised to `contrast`. 1 on open ground, darker in \
          creases, joints and at the foot of walls.",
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
/// How many turns of those directions texels choose from.
const TURNS: usize = 16;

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
pub fn occlusion(h: &[f32], size: usize, look: &Occlusion) -> BufferImage {
    let Occlusion { radius, depth, steps, contrast, periodic } = *look;
    let steps = steps.max(2);
    // Heights are read at the level of detail of the steps' spacing (averaged over blocks
    // of `factor` texels): a wide radius at a large size neither aliases small bumps nor
    // strays over memory, and the work per texel stays the same at any size.
    let factor = 1usize << ((radius / steps as f32).max(1.0).log2().floor() as u32).min(10);
    let (coarse, side) = block_average(h, size, factor, periodic);
    let march = March::new(radius, depth, steps, factor, size);
    let coarse = Coarse::new(&coarse, side, march.reach(), periodic);
    let mut image = BufferImage::new(size, 1).wrapping(periodic);
    image.data.par_chunks_mut(size).enumerate().for_each_init(
        || Row::new(size),
        |row, (y, out)| {
            row.occlusion(&h[y * size..][..size], y, &march, &coarse);
            let open = row.out.iter().map(|hidden| (1.0 - hidden / DIRECTIONS as f32).max(0.0));
            if contrast == 1.0 {
                out.iter_mut().zip(open).for_each(|(o, open)| *o = open);
            } else {
                out.iter_mut().zip(open).for_each(|(o, open)| *o = open.powf(contrast));
            }
        },
    );
    image
}

/// The march of each of [`TURNS`] rotations of the 8 directions, precomputed: for step
/// `k` of direction `d`, the offsets in 1/65536 of a coarse texel for every turn, and
/// `depth / r`. Each texel takes one turn by a hash of its position: fine noise rather
/// than the star-shaped streaks one fixed set draws.
struct March {
    steps: usize,
    /// Each column's (and row's) position in 1/65536 of a coarse texel, half a texel on:
    /// `>> 16` rounds to the nearest.
    columns: Vec<i32>,
    offsets: Vec<[[i32; TURNS]; 2]>,
    scale: Vec<f32>,
}

impl March {
    fn new(radius: f32, depth: f32, steps: usize, factor: usize, size: usize) -> March {
        let to_coarse = 1.0 / factor as f32;
        let columns = (0..size).map(|x| (((x as f32 + 0.5) * to_coarse - 0.5 + 0.5) * FIXED).round() as i32).collect();
        let mut offsets = vec![[[0; TURNS]; 2]; DIRECTIONS * steps];
        let mut scale = vec![0.0; DIRECTIONS * steps];
        for turn in 0..TURNS {
            for d in 0..DIRECTIONS {
                let a = (d as f32 + turn as f32 / TURNS as f32) * std::f32::consts::TAU / DIRECTIONS as f32;
                let (dy, dx) = a.sin_cos();
                for k in 1..=steps {
                    let r = (radius * k as f32 / steps as f32).max(1.0);
                    let fixed = |d: f32| (d * r / factor as f32 * FIXED).round() as i32;
                    let i = d * steps + k - 1;
                    offsets[i][0][turn] = fixed(dx);
                    offsets[i][1][turn] = fixed(dy);
                    scale[i] = depth / r;
                }
            }
        }
        March { steps, columns, offsets, scale }
    }

    /// The largest column offset of a step, in 1/65536 of a coarse texel.
    fn reach(&self) -> i32 {
        self.offsets.iter().flat_map(|o| o[0]).map(i32::abs).max().unwrap_or(0)
    }
}

/// The heights at the steps' level of detail (see [`block_average`]), each row with
/// `margin` more texels on both sides, wrapped or clamped as its edges are: a step then
/// reads its column with no wrapping of its own.
struct Coarse {
    h: Vec<f32>,
    side: usize,
    /// From one row to the next: `side + 2 margin`.
    stride: usize,
    margin: usize,
    periodic: bool,
}

impl Coarse {
    /// `plane` (`side x side`) padded for a march whose column offsets are at most
    /// `reach` (in 1/65536 of a coarse texel).
    fn new(plane: &[f32], side: usize, reach: i32, periodic: bool) -> Coarse {
        // A texel's column is in `0..side` (in 1/65536, half a texel on), so a step's is
        // within `reach` (rounded down) and one more of it.
        let margin = (reach >> 16) as usize + 2;
        let stride = side + 2 * margin;
        let mut h = crate::kernels::plane::zeroed(stride * side);
        for (row, out) in plane.chunks_exact(side).zip(h.chunks_exact_mut(stride)) {
            for (j, o) in out.iter_mut().enumerate() {
                *o = row[edge_near(j as i32 - margin as i32, side as i32, periodic) as usize];
            }
        }
        Coarse { h, side, stride, margin, periodic }
    }
}

/// One row's march. The row's texels are grouped by turn, so that within a group every
/// texel's step has the same offsets and reads the same coarse row: each pass over a group
/// is a simple loop over its texels (each simple enough to run in SIMD), per texel its
/// position and height, the steepest rise of the direction so far, and the sky hidden.
struct Row {
    /// The row's texels in order of turn, and where each turn's group starts.
    order: Vec<u32>,
    starts: [usize; TURNS + 1],
    /// Per texel of `order`: its column in 1/65536 of a coarse texel, its height, the
    /// steepest rise so far and the sky hidden.
    from: Vec<i32>,
    heights: Vec<f32>,
    steepest: Vec<f32>,
    hidden: Vec<f32>,
    /// The row's hidden sky in texel order.
    out: Vec<f32>,
}

impl Row {
    fn new(size: usize) -> Row {
        Row {
            order: vec![0; size],
            starts: [0; TURNS + 1],
            from: vec![0; size],
            heights: vec![0.0; size],
            steepest: vec![0.0; size],
            hidden: vec![0.0; size],
            out: vec![0.0; size],
        }
    }

    /// The sky hidden at each texel of row `y` (heights `h`), summed over the directions
    /// in order, as a texel at a time would, into `out`.
    fn occlusion(&mut self, h: &[f32], y: usize, march: &March, coarse: &Coarse) {
        self.group(y);
        // Columns of the padded coarse rows.
        let margin = (coarse.margin as i32) << 16;
        for (j, &x) in self.order.iter().enumerate() {
            self.from[j] = march.columns[x as usize] + margin;
            self.heights[j] = h[x as usize];
        }
        sky(self, march.columns[y], march, coarse);
        for (&x, &hidden) in self.order.iter().zip(&self.hidden) {
            self.out[x as usize] = hidden;
        }
    }

    /// The row's texels sorted by their turn (a hash of the position), into `order` and
    /// `starts`.
    fn group(&mut self, y: usize) {
        let turn = |x: usize| (crate::kernels::hash::hash2(x as i32, y as i32, 0x5eed) % TURNS as u32) as usize;
        let mut counts = [0usize; TURNS + 1];
        for x in 0..self.order.len() {
            counts[turn(x) + 1] += 1;
        }
        for t in 0..TURNS {
            counts[t + 1] += counts[t];
        }
        self.starts = counts;
        for x in 0..self.order.len() {
            let t = turn(x);
            self.order[counts[t]] = x as u32;
            counts[t] += 1;
        }
    }
}

/// The sky hidden at each texel of `row` (grouped, with its columns and heights), whose
/// row is `from_y` in 1/65536 of a coarse texel: every direction, step and group in one
/// call of the CPU's widest SIMD copy.
fn sky(row: &mut Row, from_y: i32, march: &March, coarse: &Coarse) {
    #[inline(always)]
    fn each(row: &mut Row, from_y: i32, march: &March, coarse: &Coarse) {
        let Row { starts, from, heights, steepest, hidden, .. } = row;
        let n = coarse.side as i32;
        hidden.fill(0.0);
        for d in 0..DIRECTIONS {
            steepest.fill(0.0);
            for i in d * march.steps..(d + 1) * march.steps {
                for turn in 0..TURNS {
                    // Within a group every texel's step has the same offsets, so it reads
                    // one coarse row. The nearest coarse texel: the rounding moves a step by
                    // at most half its spacing, differently for every step and texel
                    // (jitter, not bands). A march reaches at most half the image away
                    // (radius <= 0.5).
                    let [ox, oy] = [march.offsets[i][0][turn], march.offsets[i][1][turn]];
                    let start = edge_near((from_y + oy) >> 16, n, coarse.periodic) as usize * coarse.stride;
                    let line = &coarse.h[start..][..coarse.stride];
                    let group = starts[turn]..starts[turn + 1];
                    let (f, h0, s) = (&from[group.clone()], &heights[group.clone()], &mut steepest[group]);
                    rise(s, f, h0, line, ox, march.scale[i]);
                }
            }
            for (hidden, &s) in hidden.iter_mut().zip(&*steepest) {
                *hidden += s / (1.0 + s * s).sqrt();
            }
        }
    }
    crate::kernels::simd_call!(each(row: &mut Row, from_y: i32, march: &March, coarse: &Coarse))
}

/// Each texel's steepest rise so far, with the coarse height it reads at column
/// `(from + offset) >> 16` of the padded `line` (relative to its own height `h0`, times
/// `scale`).
#[inline(always)]
fn rise(steepest: &mut [f32], from: &[i32], h0: &[f32], line: &[f32], offset: i32, scale: f32) {
    let last = line.len() as i32 - 1;
    for ((s, &from), h0) in steepest.iter_mut().zip(from).zip(h0) {
        // The margin keeps the column on the line; the clamp makes it certain.
        let q = ((from + offset) >> 16).clamp(0, last) as usize;
        // SAFETY: `q` is in `0..line.len()` (clamped above; lines are never empty).
        let q = unsafe { *line.get_unchecked(q) };
        *s = s.max((q - h0) * scale);
    }
}

/// `plane` averaged over blocks of `factor x factor` texels (wrapping or clamping past its
/// edges), and the new side; `plane` itself for a factor of 1.
fn block_average(plane: &[f32], size: usize, factor: usize, periodic: bool) -> (std::borrow::Cow<'_, [f32]>, usize) {
    if factor <= 1 {
        return (std::borrow::Cow::Borrowed(plane), size);
    }
    let side = size.div_ceil(factor);
    let n = size as isize;
    let mut out = crate::kernels::plane::zeroed(side * side);
    out.par_chunks_mut(side).enumerate().for_each(|(j, row)| {
        for (i, o) in row.iter_mut().enumerate() {
            let mut sum = 0.0;
            for y in j * factor..(j + 1) * factor {
                let line = &plane[edge(y as isize, n, periodic) * size..][..size];
                for x in i * factor..(i + 1) * factor {
                    sum += line[edge(x as isize, n, periodic)];
                }
            }
            *o = sum / (factor * factor) as f32;
        }
    });
    (std::borrow::Cow::Owned(out), side)
}

/// The curvature node.
pub static CURVATURE: NodeDef = NodeDef {
    id: "curvature",
    discontinuity: None,
    buffer: Some(curvature),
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
