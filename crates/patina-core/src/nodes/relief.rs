//! Ambient occlusion and curvature from a height field: what lighting and wear masks read
//! off a surface's shape.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{edge, edge_near, gaussian_blur};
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

/// Texel `(x, y)` of `plane`, wrapped or clamped at the edges.
#[inline(always)]
fn at(plane: &[f32], size: usize, periodic: bool, x: i64, y: i64) -> f32 {
    let n = size as isize;
    plane[edge(y as isize, n, periodic) * size + edge(x as isize, n, periodic)]
}

fn ambient_occlusion(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let raster = job.raster("height");
    let h = raster.channel(0);
    let radius = job.float("radius") * size as f32;
    // Heights in texels, like the distances they are compared with.
    let depth = job.float("depth") * size as f32;
    let steps = job.int("samples").max(2) as usize;
    let contrast = job.float("contrast");
    // Heights are read at the level of detail of the steps' spacing (averaged over blocks
    // of `factor` texels): a wide radius at a large size neither aliases small bumps nor
    // strays over memory, and the work per texel stays the same at any size.
    let factor = 1usize << ((radius / steps as f32).max(1.0).log2().floor() as u32).min(10);
    let (coarse, side) = block_average(h, size, factor, periodic);
    let march = March::new(radius, depth, steps, factor);
    let coarse = Coarse { h: &coarse, side, periodic };
    let mut image = BufferImage::new(size, 1).wrapping(periodic);
    image.data.par_chunks_mut(size).enumerate().for_each_init(
        || Row::new(size),
        |row, (y, out)| {
            row.occlusion(&h[y * size..][..size], y, factor, &march, &coarse);
            for (o, hidden) in out.iter_mut().zip(&row.out) {
                let open = (1.0 - hidden / DIRECTIONS as f32).max(0.0);
                *o = if contrast == 1.0 { open } else { open.powf(contrast) };
            }
        },
    );
    Ok(image)
}

/// The march of each of [`TURNS`] rotations of the 8 directions, precomputed: for step
/// `k` of direction `d`, the offsets in 1/65536 of a coarse texel for every turn, and
/// `depth / r`. Each texel takes one turn by a hash of its position: fine noise rather
/// than the star-shaped streaks one fixed set draws.
struct March {
    steps: usize,
    offsets: Vec<[[i32; TURNS]; 2]>,
    scale: Vec<f32>,
}

impl March {
    fn new(radius: f32, depth: f32, steps: usize, factor: usize) -> March {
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
        March { steps, offsets, scale }
    }
}

/// The heights at the steps' level of detail (see [`block_average`]).
struct Coarse<'a> {
    h: &'a [f32],
    side: usize,
    periodic: bool,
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
    fn occlusion(&mut self, h: &[f32], y: usize, factor: usize, march: &March, coarse: &Coarse<'_>) {
        let to_coarse = 1.0 / factor as f32;
        // In 1/65536 of a coarse texel, half a texel on: `>> 16` rounds to the nearest.
        let fixed = |x: usize| (((x as f32 + 0.5) * to_coarse - 0.5 + 0.5) * FIXED).round() as i32;
        self.group(y);
        for (j, &x) in self.order.iter().enumerate() {
            self.from[j] = fixed(x as usize);
            self.heights[j] = h[x as usize];
        }
        let from_y = fixed(y);
        self.hidden.iter_mut().for_each(|v| *v = 0.0);
        for d in 0..DIRECTIONS {
            self.steepest.iter_mut().for_each(|v| *v = 0.0);
            for i in d * march.steps..(d + 1) * march.steps {
                for turn in 0..TURNS {
                    let offsets = [march.offsets[i][0][turn], march.offsets[i][1][turn]];
                    self.step(turn, from_y, offsets, march.scale[i], coarse);
                }
            }
            for (hidden, &s) in self.hidden.iter_mut().zip(&self.steepest) {
                *hidden += s / (1.0 + s * s).sqrt();
            }
        }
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

    /// One step of the texels of one turn: the coarse texel each reads (its offsets, `>> 16`
    /// to the nearest coarse texel, wrapped or clamped) and the steepest rise so far.
    fn step(&mut self, turn: usize, from_y: i32, offsets: [i32; 2], scale: f32, coarse: &Coarse<'_>) {
        let n = coarse.side as i32;
        // The nearest coarse texel: the rounding moves a step by at most half its spacing,
        // differently for every step and texel (jitter, not bands). A march reaches at
        // most half the image away (radius <= 0.5).
        let row = edge_near((from_y + offsets[1]) >> 16, n, coarse.periodic) as usize * coarse.side;
        let line = &coarse.h[row..][..coarse.side];
        let group = self.starts[turn]..self.starts[turn + 1];
        let (from, h0, steepest) = (&self.from[group.clone()], &self.heights[group.clone()], &mut self.steepest[group]);
        rise(steepest, from, h0, line, offsets[0], scale, coarse.periodic)
    }
}

/// Each texel's steepest rise so far, with the coarse height it reads at column
/// `(from + offset) >> 16` of `line` (relative to its own height `h0`, times `scale`), in
/// the CPU's widest SIMD copy.
fn rise(steepest: &mut [f32], from: &[i32], h0: &[f32], line: &[f32], offset: i32, scale: f32, periodic: bool) {
    #[inline(always)]
    fn each(steepest: &mut [f32], from: &[i32], h0: &[f32], line: &[f32], offset: i32, scale: f32, periodic: bool) {
        let n = line.len() as i32;
        for ((s, &from), h0) in steepest.iter_mut().zip(from).zip(h0) {
            let q = edge_near((from + offset) >> 16, n, periodic) as usize;
            // SAFETY: `edge_near` keeps `q` in `0..n` for a line of `n >= 1` texels.
            let q = unsafe { *line.get_unchecked(q) };
            *s = s.max((q - h0) * scale);
        }
    }
    crate::kernels::simd_call!(each(
        steepest: &mut [f32],
        from: &[i32],
        h0: &[f32],
        line: &[f32],
        offset: i32,
        scale: f32,
        periodic: bool,
    ))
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
    let periodic = job.flag("tileable");
    let radius = job.float("radius");
    let strength = job.float("strength");
    let smooth = gaussian_blur(job.raster("height").channel(0), size, radius * size as f32 * 0.5, periodic);
    // The Laplacian per texel, times size^2 for texture units, times radius^2.
    let scale = (radius * size as f32).powi(2) * strength;
    let plane = size * size;
    let mut image = BufferImage::new(size, 3).wrapping(periodic);
    let (grey, rest) = image.data.split_at_mut(plane);
    let (convex, concave) = rest.split_at_mut(plane);
    let rows = grey.par_chunks_mut(size).zip(convex.par_chunks_mut(size)).zip(concave.par_chunks_mut(size));
    rows.enumerate().for_each(|(y, ((g, vx), cv))| {
        let y = y as i64;
        for x in 0..size {
            let xi = x as i64;
            let c = at(&smooth, size, periodic, xi, y);
            let lap = at(&smooth, size, periodic, xi - 1, y)
                + at(&smooth, size, periodic, xi + 1, y)
                + at(&smooth, size, periodic, xi, y - 1)
                + at(&smooth, size, periodic, xi, y + 1)
                - 4.0 * c;
            let k = (lap * scale).clamp(-1.0, 1.0);
            g[x] = 0.5 - 0.5 * k;
            vx[x] = (-k).max(0.0);
            cv[x] = k.max(0.0);
        }
    });
    Ok(image)
}
