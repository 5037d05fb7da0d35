//! Ambient occlusion and curvature from a height field: what lighting and wear masks read
//! off a surface's shape.

use crate::buffer::{BufferError, BufferImage, BufferJob, SAMPLE_WGSL};
use crate::kernels::image::{edge, gaussian_blur};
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
        resolution(512),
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
    let h = job.raster("height").channel(0).to_vec();
    let radius = job.float("radius") * size as f32;
    // Heights in texels, like the distances they are compared with.
    let depth = job.float("depth") * size as f32;
    let steps = job.int("samples").max(2) as usize;
    let contrast = job.float("contrast");
    // The march of each of `TURNS` rotations of the 8 directions, precomputed: texel
    // offsets and `depth / r` per step. Each texel takes one rotation by a hash of its
    // position: fine noise rather than the star-shaped streaks one fixed set draws.
    let marches: Vec<Vec<(i64, i64, f32)>> = (0..TURNS)
        .map(|turn| {
            let mut m = Vec::with_capacity(DIRECTIONS * steps);
            for d in 0..DIRECTIONS {
                let a = (d as f32 + turn as f32 / TURNS as f32) * std::f32::consts::TAU / DIRECTIONS as f32;
                let (dy, dx) = a.sin_cos();
                for k in 1..=steps {
                    let r = (radius * k as f32 / steps as f32).max(1.0);
                    m.push(((dx * r).round() as i64, (dy * r).round() as i64, depth / r));
                }
            }
            m
        })
        .collect();
    let rows: Vec<Vec<f32>> = (0..size)
        .into_par_iter()
        .map(|y| {
            (0..size)
                .map(|x| {
                    let h0 = h[y * size + x];
                    let turn = crate::kernels::hash::hash2(x as i32, y as i32, 0x5eed) as usize % TURNS;
                    let mut hidden = 0.0;
                    for dir in marches[turn].chunks(steps) {
                        let mut steepest = 0.0f32;
                        for &(dx, dy, scale) in dir {
                            let q = at(&h, size, periodic, x as i64 + dx, y as i64 + dy);
                            steepest = steepest.max((q - h0) * scale);
                        }
                        hidden += steepest / (1.0 + steepest * steepest).sqrt();
                    }
                    (1.0 - hidden / DIRECTIONS as f32).max(0.0).powf(contrast)
                })
                .collect()
        })
        .collect();
    let mut image = BufferImage::new(size, 1).wrapping(periodic);
    image.data.copy_from_slice(&rows.concat());
    Ok(image)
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
        resolution(512),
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
    let h = job.raster("height").channel(0).to_vec();
    let smooth = gaussian_blur(&h, size, radius * size as f32 * 0.5, periodic);
    // The Laplacian per texel, times size^2 for texture units, times radius^2.
    let scale = (radius * size as f32).powi(2) * strength;
    let plane = size * size;
    let mut image = BufferImage::new(size, 3).wrapping(periodic);
    for y in 0..size as i64 {
        for x in 0..size as i64 {
            let c = at(&smooth, size, periodic, x, y);
            let lap = at(&smooth, size, periodic, x - 1, y)
                + at(&smooth, size, periodic, x + 1, y)
                + at(&smooth, size, periodic, x, y - 1)
                + at(&smooth, size, periodic, x, y + 1)
                - 4.0 * c;
            let k = (lap * scale).clamp(-1.0, 1.0);
            let i = y as usize * size + x as usize;
            image.data[i] = 0.5 - 0.5 * k;
            image.data[plane + i] = (-k).max(0.0);
            image.data[2 * plane + i] = k.max(0.0);
        }
    }
    Ok(image)
}
