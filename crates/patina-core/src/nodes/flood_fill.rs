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

/// The 4-connected regions of `inside`, wrapping across the edges when `periodic`: each
/// texel's region (`u32::MAX` outside) and how many times its unwrapped position went
/// round the image (so a shape across the edge has one box), and the regions.
struct Regions {
    label: Vec<u32>,
    turns: Vec<[i8; 2]>,
    found: Vec<Region>,
}

fn regions(inside: &[bool], size: usize, periodic: bool) -> Regions {
    let mut fill = Filler {
        inside,
        size: size as i64,
        periodic,
        label: vec![u32::MAX; inside.len()],
        turns: vec![[0i8; 2]; inside.len()],
        stack: Vec::new(),
    };
    let mut found = Vec::new();
    for start in 0..inside.len() {
        if inside[start] && fill.label[start] == u32::MAX {
            let id = found.len() as u32;
            found.push(fill.region(id, ((start % size) as i64, (start / size) as i64)));
        }
    }
    Regions { label: fill.label, turns: fill.turns, found }
}

/// A scanline flood fill (Heckbert 1990, "A seed fill algorithm"): a run of a row at a
/// time, then the runs it touches in the rows above and below. Positions are unwrapped
/// (`x + turns * size`) so a shape across the edge has one box.
struct Filler<'a> {
    inside: &'a [bool],
    size: i64,
    periodic: bool,
    label: Vec<u32>,
    turns: Vec<[i8; 2]>,
    stack: Vec<(i64, i64)>,
}

impl Filler<'_> {
    /// The texel at unwrapped `(ux, uy)` and its turns, or `None` off a non-tiling image.
    #[inline(always)]
    fn at(&self, ux: i64, uy: i64) -> Option<(usize, [i8; 2])> {
        let n = self.size;
        // Mostly on the image itself: no division there.
        let turns = |u: i64| if (0..n).contains(&u) { 0 } else { u.div_euclid(n) };
        let (tx, ty) = (turns(ux), turns(uy));
        if !self.periodic && (tx != 0 || ty != 0) {
            return None;
        }
        let (x, y) = (ux - tx * n, uy - ty * n);
        let turn = |t: i64| t.clamp(i8::MIN as i64, i8::MAX as i64) as i8;
        Some(((y * n + x) as usize, [turn(tx), turn(ty)]))
    }

    /// Whether unwrapped `(ux, uy)` is inside and not yet filled.
    #[inline(always)]
    fn open(&self, ux: i64, uy: i64) -> bool {
        self.at(ux, uy).is_some_and(|(i, _)| self.inside[i] && self.label[i] == u32::MAX)
    }

    /// Fills region `id` from `start` and returns its box.
    fn region(&mut self, id: u32, start: (i64, i64)) -> Region {
        let mut region = Region { min: start, max: start };
        self.stack.push(start);
        while let Some((ux, uy)) = self.stack.pop() {
            if !self.open(ux, uy) {
                continue;
            }
            // The run through the seed, at most one period long (a row that wraps
            // round on itself stops where it started).
            let (mut l, mut r) = (ux, ux);
            while r - l + 1 < self.size && self.open(l - 1, uy) {
                l -= 1;
            }
            while r - l + 1 < self.size && self.open(r + 1, uy) {
                r += 1;
            }
            for u in l..=r {
                let (i, turn) = self.at(u, uy).expect("the run is on the image");
                self.label[i] = id;
                self.turns[i] = turn;
            }
            region.min = (region.min.0.min(l), region.min.1.min(uy));
            region.max = (region.max.0.max(r), region.max.1.max(uy));
            // The starts of the open runs above and below, within the run's columns.
            for vy in [uy - 1, uy + 1] {
                let mut was_open = false;
                for u in l..=r {
                    let open = self.open(u, vy);
                    if open && !was_open {
                        self.stack.push((u, vy));
                    }
                    was_open = open;
                }
            }
        }
        region
    }
}

/// The flood fill node.
pub static FLOOD_FILL: NodeDef = NodeDef {
    id: "flood_fill",
    discontinuity: None,
    buffer: Some(flood_fill),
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
    let inside: Vec<bool> = job.raster("mask").channel(0).iter().map(|&m| m >= 0.5).collect();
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
    let Regions { label, turns, found } = regions(inside, size, periodic);
    let (seed, fixed, random, wanted) = (look.seed, look.angle.to_radians(), look.random_angle, look.wanted);
    let looks: Vec<Look> = found.iter().map(|r| Look::of(r, size, seed, fixed, random)).collect();
    let mut image = BufferImage::new(size, 7).wrapping(periodic);
    let n = size as i64;
    // Rows in parallel, all seven planes of a row in one pass over its labels.
    let mut planes = image.data.chunks_mut(size * size).map(|p| p.chunks_mut(size)).collect::<Vec<_>>();
    let rows: Vec<Vec<&mut [f32]>> = (0..size).map(|_| planes.iter_mut().filter_map(|p| p.next()).collect()).collect();
    rows.into_par_iter().enumerate().for_each(|(y, mut row)| {
        let labels = &label[y * size..][..size];
        let mut x = 0;
        // Run by run of one label: the constant planes filled, the gradient per texel.
        while x < size {
            let id = labels[x];
            let end = labels[x..].iter().position(|&l| l != id).map_or(size, |k| x + k);
            if let Some(look) = looks.get(id as usize) {
                let constant = [look.value, look.color[0], look.color[1], look.color[2], 1.0];
                for (k, (plane, value)) in row.iter_mut().zip(constant).enumerate() {
                    if wanted[PLANE_OUTPUT[k]] {
                        plane[x..end].fill(value);
                    }
                }
                if wanted[3] {
                    row[6][x..end].fill(look.extent);
                }
                if !wanted[2] {
                    x = end;
                    continue;
                }
                let r = &found[id as usize];
                for (k, o) in row[5][x..end].iter_mut().enumerate() {
                    let turn = turns[y * size + x + k];
                    let ux = (x + k) as i64 + turn[0] as i64 * n;
                    let uy = y as i64 + turn[1] as i64 * n;
                    let (u, v) = ((ux - r.min.0) as f32 + 0.5, (uy - r.min.1) as f32 + 0.5);
                    // Image y runs down: an anticlockwise angle turns towards -y.
                    let along = u * look.cos - v * look.sin;
                    *o = ((along - look.lo) / look.span).clamp(0.0, 1.0);
                }
            }
            x = end;
        }
    });
    image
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
}
