//! Flood fill: the connected shapes of a mask, each with a random value and colour, a
//! gradient across it and its size (Substance's flood fill to random grayscale, colour,
//! gradient and bounding-box size, in one node).

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{color_out, field_in, flag, float, resolution, scalar_out, seed, NodeDef};
use crate::value::ValueType;
use rayon::prelude::*;
use std::collections::VecDeque;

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
    let mut label = vec![u32::MAX; inside.len()];
    let mut turns = vec![[0i8; 2]; inside.len()];
    let mut found = Vec::new();
    let n = size as i32;
    // Wrapped coordinates and how many times each went round: no division per texel.
    let mut queue: VecDeque<(i32, i32, [i8; 2])> = VecDeque::new();
    for start in 0..inside.len() {
        if !inside[start] || label[start] != u32::MAX {
            continue;
        }
        let id = found.len() as u32;
        label[start] = id;
        let (sx, sy) = ((start % size) as i64, (start / size) as i64);
        let mut region = Region { min: (sx, sy), max: (sx, sy) };
        queue.push_back((sx as i32, sy as i32, [0, 0]));
        while let Some((x, y, turn)) = queue.pop_front() {
            let (ux, uy) = (x as i64 + turn[0] as i64 * n as i64, y as i64 + turn[1] as i64 * n as i64);
            region.min = (region.min.0.min(ux), region.min.1.min(uy));
            region.max = (region.max.0.max(ux), region.max.1.max(uy));
            for (dx, dy) in [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)] {
                let (mut wx, mut wy, mut t) = (x + dx, y + dy, turn);
                if !(0..n).contains(&wx) || !(0..n).contains(&wy) {
                    if !periodic {
                        continue;
                    }
                    let step = |w: &mut i32, t: &mut i8| match *w {
                        w2 if w2 < 0 => (*w, *t) = (w2 + n, t.saturating_sub(1)),
                        w2 if w2 >= n => (*w, *t) = (w2 - n, t.saturating_add(1)),
                        _ => {}
                    };
                    step(&mut wx, &mut t[0]);
                    step(&mut wy, &mut t[1]);
                }
                let j = wy as usize * size + wx as usize;
                if inside[j] && label[j] == u32::MAX {
                    label[j] = id;
                    turns[j] = t;
                    queue.push_back((wx, wy, t));
                }
            }
        }
        found.push(region);
    }
    Regions { label, turns, found }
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
    };
    Ok(fill(&inside, size, periodic, &look))
}

/// How [`fill`] draws the shapes' random values and gradients.
#[derive(Clone, Copy, Debug)]
pub struct FillLook {
    /// The seed, already through [`seed_hash`].
    pub seed: u32,
    /// The gradients' direction in degrees, anticlockwise from +x.
    pub angle: f32,
    /// A random direction per shape instead.
    pub random_angle: bool,
}

/// The flood fill of a `size x size` mask (`inside`: the shapes), as the node outputs it:
/// 7 planes (value, colour RGB, 1, gradient, size), 0 outside the shapes.
pub fn fill(inside: &[bool], size: usize, periodic: bool, look: &FillLook) -> BufferImage {
    let Regions { label, turns, found } = regions(inside, size, periodic);
    let (seed, fixed, random) = (look.seed, look.angle.to_radians(), look.random_angle);
    let looks: Vec<Look> = found.iter().map(|r| Look::of(r, size, seed, fixed, random)).collect();
    let mut image = BufferImage::new(size, 7).wrapping(periodic);
    let n = size as i64;
    // Plane after plane, rows in parallel: each texel's value from its shape's look.
    for (c, plane) in image.data.chunks_mut(size * size).enumerate() {
        plane.par_chunks_mut(size).enumerate().for_each(|(y, row)| {
            for (x, o) in row.iter_mut().enumerate() {
                let i = y * size + x;
                let Some(look) = looks.get(label[i] as usize) else { continue };
                *o = match c {
                    0 => look.value,
                    1..=3 => look.color[c - 1],
                    4 => 1.0,
                    5 => {
                        let r = &found[label[i] as usize];
                        let turn = turns[i];
                        let (ux, uy) = (x as i64 + turn[0] as i64 * n, y as i64 + turn[1] as i64 * n);
                        let (u, v) = ((ux - r.min.0) as f32 + 0.5, (uy - r.min.1) as f32 + 0.5);
                        // Image y runs down: an anticlockwise angle turns towards -y.
                        let along = u * look.cos - v * look.sin;
                        ((along - look.lo) / look.span).clamp(0.0, 1.0)
                    }
                    _ => look.extent,
                };
            }
        });
    }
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
