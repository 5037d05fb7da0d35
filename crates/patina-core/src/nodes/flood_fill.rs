//! Flood fill: the connected shapes of a mask, each with a random value and colour, a
//! gradient across it and its size (Substance's flood fill to random grayscale, colour,
//! gradient and bounding-box size, in one node).

use crate::buffer::{BufferError, BufferImage, BufferJob, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{color_out, field_in, flag, float, resolution, scalar_out, seed, NodeDef};
use crate::value::ValueType;
use std::collections::VecDeque;

/// A shape found by the fill: its texels with their unwrapped positions, and its bounding box.
struct Region {
    texels: Vec<(usize, i64, i64)>,
    min: (i64, i64),
    max: (i64, i64),
}

/// The 4-connected regions of `inside`, wrapping across the edges when `periodic`.
fn regions(inside: &[bool], size: usize, periodic: bool) -> Vec<Region> {
    let mut seen = vec![false; inside.len()];
    let mut out = Vec::new();
    let n = size as i64;
    for start in 0..inside.len() {
        if !inside[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let (sx, sy) = ((start % size) as i64, (start / size) as i64);
        let mut region = Region { texels: Vec::new(), min: (sx, sy), max: (sx, sy) };
        let mut queue = VecDeque::from([(start, sx, sy)]);
        while let Some((i, x, y)) = queue.pop_front() {
            region.texels.push((i, x, y));
            region.min = (region.min.0.min(x), region.min.1.min(y));
            region.max = (region.max.0.max(x), region.max.1.max(y));
            for (dx, dy) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                let (ux, uy) = (x + dx, y + dy);
                let (wx, wy) = if periodic { (ux.rem_euclid(n), uy.rem_euclid(n)) } else { (ux, uy) };
                if wx < 0 || wy < 0 || wx >= n || wy >= n {
                    continue;
                }
                let j = (wy * n + wx) as usize;
                if inside[j] && !seen[j] {
                    seen[j] = true;
                    queue.push_back((j, ux, uy));
                }
            }
        }
        out.push(region);
    }
    out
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
        resolution(512),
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
    let found = regions(&inside, size, periodic);
    job.progress(0.5);
    let seed = seed_hash(job.seed("seed"));
    let (fixed, random) = (job.float("angle").to_radians(), job.flag("random_angle"));
    let mut image = BufferImage::new(size, 7).wrapping(periodic);
    let plane = size * size;
    for r in &found {
        // The shape's corner, in 1/1024 of the texture: the same shape at another resolution
        // lands on the same cell, so it draws the same random numbers.
        let corner = |v: i64| ((v as f32 + 0.5) / size as f32 * 1024.0).floor() as i32;
        let h = hash2(corner(r.min.0.rem_euclid(size as i64)), corner(r.min.1.rem_euclid(size as i64)), seed);
        let angle = if random { to_unit(rehash(h, 5)) * std::f32::consts::TAU } else { fixed };
        let (s, c) = angle.sin_cos();
        // The gradient's span: the box's corners projected on the direction.
        let (w, hgt) = ((r.max.0 - r.min.0 + 1) as f32, (r.max.1 - r.min.1 + 1) as f32);
        let span = (w * c.abs() + hgt * s.abs()).max(1.0);
        let lo =
            [(0.0, 0.0), (w, 0.0), (0.0, hgt), (w, hgt)].iter().map(|(x, y)| x * c - y * s).fold(f32::MAX, f32::min);
        let value = 1.0 - to_unit(h);
        let color = [to_unit(rehash(h, 2)), to_unit(rehash(h, 3)), to_unit(rehash(h, 4))];
        let extent = w.max(hgt) / size as f32;
        for &(i, x, y) in &r.texels {
            let (u, v) = ((x - r.min.0) as f32 + 0.5, (y - r.min.1) as f32 + 0.5);
            // Image y runs down: an anticlockwise angle turns towards -y.
            let along = u * c - v * s;
            let d = &mut image.data;
            d[i] = value;
            d[plane + i] = color[0];
            d[2 * plane + i] = color[1];
            d[3 * plane + i] = color[2];
            d[4 * plane + i] = 1.0;
            d[5 * plane + i] = ((along - lo) / span).clamp(0.0, 1.0);
            d[6 * plane + i] = extent;
        }
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_wrap_across_edges_when_periodic() {
        // Two columns of texels at x = 0 and x = 3 of a 4 x 4 image: one shape when it wraps.
        let size = 4;
        let inside: Vec<bool> = (0..16).map(|i| i % 4 == 0 || i % 4 == 3).collect();
        assert_eq!(regions(&inside, size, true).len(), 1);
        assert_eq!(regions(&inside, size, false).len(), 2);
        let one = &regions(&inside, size, true)[0];
        assert_eq!(one.max.0 - one.min.0 + 1, 2, "its box is two texels wide, across the edge");
    }
}
