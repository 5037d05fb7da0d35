//! Ageing and weathering, the phenomenological way texture artists do it (Dorsey 1996
//! simulates; these imitate): masks grown from the shape of a height input, broken up
//! by noise, plus flow streaks simulated down the texture.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::clamp01;
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::kernels::image::{gaussian_blur, periodic_noise, range};
use crate::node::{field_in, float, int, resolution, scalar_out, seed, NodeDef, ParamDef};
use crate::value::ValueType;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

const HEIGHT: &[crate::node::InputDef] =
    &[field_in("height", "The surface's height field (cavities are low, edges high).", ValueType::Scalar, 0.0)];

const RADIUS: ParamDef =
    float("radius", "Size of the cavities and edges looked for, in texture units.", 0.01, 0.001, 0.2);

/// The height input rasterised, and its local mean: a Gaussian of `radius`.
fn height_and_mean(job: &BufferJob<'_>) -> (Vec<f32>, Vec<f32>) {
    let size = job.size();
    let h = job.raster("height").channel(0).to_vec();
    let mean = gaussian_blur(&h, size, job.float("radius") * size as f32, true);
    (h, mean)
}

/// How far each texel of height `h` lies below (`sign = 1`, cavities) or above
/// (`sign = -1`, edges) its local `mean`, divided by the 98th percentile of that depth and
/// clamped, so that the result is in `[0, 1]` whatever the height's scale (a few extreme
/// texels, such as the tips of a corner, do not set the scale).
fn relief(h: &[f32], mean: &[f32], sign: f32) -> Vec<f32> {
    normalise(mean.iter().zip(h).map(|(m, x)| (sign * (m - x)).max(0.0)).collect())
}

/// `plane` divided by its 98th percentile and clamped to `[0, 1]` (NaN becomes 0).
fn normalise(mut plane: Vec<f32>) -> Vec<f32> {
    let mut sorted: Vec<f32> = plane.iter().copied().filter(|x| x.is_finite()).collect();
    if sorted.is_empty() {
        return vec![0.0; plane.len()];
    }
    let k = (sorted.len() - 1) * 98 / 100;
    let (_, &mut top, _) = sorted.select_nth_unstable_by(k, f32::total_cmp);
    let top = if top > 0.0 { top } else { range(&plane).1 };
    let inv = if top > 0.0 { 1.0 / top } else { 0.0 };
    plane.iter_mut().for_each(|x| *x = clamp01(*x * inv));
    plane
}

/// `t` through the smooth step from `edge - width` to `edge + width`.
fn soft_threshold(t: f32, edge: f32, width: f32) -> f32 {
    let x = clamp01((t - (edge - width)) / (2.0 * width).max(1e-6));
    x * x * (3.0 - 2.0 * x)
}

fn scalar_image(size: usize, plane: Vec<f32>) -> BufferImage {
    BufferImage::from_planes(size, 1, plane)
}

/// The rust node.
pub static RUST: NodeDef = NodeDef {
    id: "rust",
    discontinuity: None,
    buffer: Some(rust),
    work: crate::node::Work::BUFFER,
    label: "Rust mask",
    category: crate::node::Category::Weathering,
    doc: "Oxidation that starts in cavities and spreads: `c` = depth below the local mean height \
          (Gaussian of `radius`), blurred again by `radius` and normalised to [0, 1] (by its 98th \
          percentile), `r = growth * c + breakup * (n - 0.5)` with \
          `n` a tileable fractal noise of `scale` cells, and the mask is a smooth step of `r` at \
          `1 - coverage` of width `softness`.",
    params: &[
        resolution(Resolution::OUTPUT),
        RADIUS,
        float("coverage", "How much of the surface rusts.", 0.4, 0.0, 1.0),
        float("growth", "How strongly cavities pull rust in.", 1.5, 0.0, 10.0),
        float("breakup", "How much noise breaks the rust's outline.", 0.8, 0.0, 4.0),
        float("scale", "Noise cells across the texture.", 8.0, 1.0, 256.0),
        float("softness", "Width of the mask's edge.", 0.08, 0.0, 1.0),
        seed(),
    ],
    inputs: HEIGHT,
    outputs: &[scalar_out("mask", "1 where rusted.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn rust(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    // Rust spreads out of the cavities: their depth, blurred again over `radius`.
    let (h, mean) = height_and_mean(job);
    let cavity = normalise(gaussian_blur(&relief(&h, &mean, 1.0), size, job.float("radius") * size as f32, true));
    let noise = periodic_noise(size, job.float("scale"), 4, job.seed("seed"));
    let (growth, breakup) = (job.float("growth"), job.float("breakup"));
    let (edge, soft) = (1.0 - job.float("coverage"), job.float("softness"));
    let mask =
        cavity.iter().zip(&noise).map(|(c, n)| soft_threshold(growth * c + breakup * (n - 0.5), edge, soft)).collect();
    Ok(scalar_image(size, mask))
}

/// The dirt node.
pub static DIRT: NodeDef = NodeDef {
    id: "dirt",
    discontinuity: None,
    buffer: Some(dirt),
    work: crate::node::Work::BUFFER,
    label: "Dirt",
    category: crate::node::Category::Weathering,
    doc: "Dirt accumulated in cavities: the depth below the local mean height at `radius` and at \
          `4 radius` (grime gathers in small creases and large hollows), each normalised by its 98th \
          percentile, averaged, times \
          `strength`, clamped, to the power `contrast`.",
    params: &[
        resolution(Resolution::OUTPUT),
        RADIUS,
        float("strength", "How quickly dirt saturates.", 2.0, 0.0, 20.0),
        float("contrast", "Exponent: above 1 keeps dirt to the deepest places.", 1.0, 0.1, 8.0),
    ],
    inputs: HEIGHT,
    outputs: &[scalar_out("mask", "1 where dirty.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn dirt(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let (h, mean) = height_and_mean(job);
    let fine = relief(&h, &mean, 1.0);
    let wide = gaussian_blur(&h, size, 4.0 * job.float("radius") * size as f32, true);
    let coarse = relief(&h, &wide, 1.0);
    let (strength, contrast) = (job.float("strength"), job.float("contrast"));
    let mask = fine.iter().zip(&coarse).map(|(f, c)| clamp01(strength * 0.5 * (f + c)).powf(contrast)).collect();
    Ok(scalar_image(size, mask))
}

/// The edge-wear node.
pub static EDGE_WEAR: NodeDef = NodeDef {
    id: "edge_wear",
    discontinuity: None,
    buffer: Some(edge_wear),
    work: crate::node::Work::BUFFER,
    label: "Edge wear",
    category: crate::node::Category::Weathering,
    doc: "Paint worn off convex edges: `e` = height above the local mean (Gaussian of `radius`, \
          the convex part of the curvature, normalised by its 98th percentile), `w = e + breakup * (n - 0.5)` with a \
          tileable noise `n` of `scale` cells, and the mask is a smooth step of `w` at \
          `1 - amount` of width `softness`.",
    params: &[
        resolution(Resolution::OUTPUT),
        RADIUS,
        float("amount", "How much of the edges is worn.", 0.5, 0.0, 1.0),
        float("breakup", "How much noise chips the wear.", 0.5, 0.0, 4.0),
        float("scale", "Noise cells across the texture.", 32.0, 1.0, 256.0),
        float("softness", "Width of the mask's edge.", 0.05, 0.0, 1.0),
        seed(),
    ],
    inputs: HEIGHT,
    outputs: &[scalar_out("mask", "1 where worn.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn edge_wear(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let (h, mean) = height_and_mean(job);
    let edges = relief(&h, &mean, -1.0);
    let noise = periodic_noise(size, job.float("scale"), 3, job.seed("seed"));
    let breakup = job.float("breakup");
    let (edge, soft) = (1.0 - job.float("amount"), job.float("softness"));
    let mask = edges.iter().zip(&noise).map(|(e, n)| soft_threshold(e + breakup * (n - 0.5), edge, soft)).collect();
    Ok(scalar_image(size, mask))
}

/// The moss node.
pub static MOSS: NodeDef = NodeDef {
    id: "moss",
    discontinuity: None,
    buffer: Some(moss),
    work: crate::node::Work::BUFFER,
    label: "Moss / lichen",
    category: crate::node::Category::Weathering,
    doc: "Moss and lichen where water stays and light falls: `c` = depth below the local mean \
          height (Gaussian of `radius`, normalised by its 98th percentile), `u` = how much the \
          surface faces up the texture (`-dh/dv` of the blurred height, normalised, clamped to \
          [0, 1]), `m = growth c + facing u + breakup (n - 0.5)` with a tileable fractal noise `n` \
          of `scale` cells, then a smooth step of `m` at `1 - coverage` of width `softness`.",
    params: &[
        resolution(Resolution::OUTPUT),
        RADIUS,
        float("coverage", "How much of the surface is overgrown.", 0.4, 0.0, 1.0),
        float("growth", "How strongly cavities hold moss.", 1.0, 0.0, 10.0),
        float("facing", "How strongly slopes facing up the texture (-v) hold moss.", 0.8, 0.0, 10.0),
        float("breakup", "How much noise breaks the growth up.", 1.0, 0.0, 4.0),
        float("scale", "Noise cells across the texture.", 12.0, 1.0, 256.0),
        float("softness", "Width of the mask's edge.", 0.1, 0.0, 1.0),
        seed(),
    ],
    inputs: HEIGHT,
    outputs: &[scalar_out("mask", "1 where overgrown.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn moss(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let (h, mean) = height_and_mean(job);
    let cavity = relief(&h, &mean, 1.0);
    let (_, dv) = crate::kernels::image::sobel(&mean, size, true);
    let up = normalise(dv.iter().map(|d| (-d).max(0.0)).collect());
    let noise = periodic_noise(size, job.float("scale"), 4, job.seed("seed"));
    let (growth, facing, breakup) = (job.float("growth"), job.float("facing"), job.float("breakup"));
    let (edge, soft) = (1.0 - job.float("coverage"), job.float("softness"));
    let mask = (0..size * size)
        .map(|i| soft_threshold(growth * cavity[i] + facing * up[i] + breakup * (noise[i] - 0.5), edge, soft))
        .collect();
    Ok(scalar_image(size, mask))
}

/// The image side at which `streaks`' density is per texel; larger images start fewer
/// drips per texel, as many per length of texture.
const DRIP_REFERENCE: f32 = 512.0;

/// The flow-streaks node.
pub static STREAKS: NodeDef = NodeDef {
    id: "streaks",
    discontinuity: None,
    buffer: Some(streaks),
    work: crate::node::Work::BUFFER,
    label: "Flow streaks",
    category: crate::node::Category::Weathering,
    doc: "Drips (coulures) run down the texture from `source`: each texel starts a drip with \
          probability `density * source` (per texel of a 512-texel image: as many drips per \
          length of texture at any size); a drip flows down (+v) for up to `length` of the \
          texture, wandering sideways by one texel with probability `spread` per step, and leaves \
          `source * (1 - travelled / length)` behind (the strongest drip wins at each texel). \
          The trails are then softened by a Gaussian of `width` texels. Wraps (tileable).",
    params: &[
        resolution(Resolution::OUTPUT),
        float("length", "Longest drip, as a fraction of the texture's height.", 0.3, 0.0, 1.0),
        float("spread", "Chance per step that a drip moves one texel sideways.", 0.15, 0.0, 1.0),
        float("density", "Chance per texel of full source that a drip starts.", 0.01, 0.0, 1.0),
        float("width", "Softening of the trails, in texels.", 0.7, 0.0, 16.0),
        int("samples", "Drips tried per source texel (more gives denser, smoother streaks).", 1, 1, 16),
        seed(),
    ],
    inputs: &[field_in(
        "source",
        "Where drips start and how strong they are (a rust mask...).",
        ValueType::Scalar,
        0.0,
    )],
    outputs: &[scalar_out("mask", "Streak intensity in [0, 1].")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn streaks(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let n = job.size();
    let source = job.raster("source");
    let source = source.channel(0);
    let steps = (job.float("length") * n as f32).round() as usize;
    let (spread, density) = (job.float("spread"), job.float("density"));
    let samples = job.int("samples").max(1) as u32;
    let seed = seed_hash(job.seed("seed"));
    // Drips per texel fall as the image grows, so that as many start per length of the
    // texture at any size (the look stays; at 512 texels it is the given density).
    let density = density * (DRIP_REFERENCE / n as f32).min(1.0);
    // One trail image, every source row in parallel: `max` on the bits of non-negative
    // floats is their `max`, in any order the same result.
    let trail: Vec<AtomicU32> = (0..n * n).map(|_| AtomicU32::new(0)).collect();
    (0..n).into_par_iter().for_each(|y| {
        for x in 0..n {
            let s = clamp01(source[y * n + x]);
            for k in 0..samples {
                let h = rehash(hash2(x as i32, y as i32, seed), k);
                if s <= 0.0 || to_unit(h) >= density * s {
                    continue;
                }
                let mut col = x as isize;
                let mut walk = rehash(h, 101);
                for t in 0..steps {
                    let row = (y + t) % n;
                    let strength = s * (1.0 - t as f32 / steps as f32);
                    let at = row * n + col.rem_euclid(n as isize) as usize;
                    trail[at].fetch_max(strength.to_bits(), Ordering::Relaxed);
                    walk = rehash(walk, t as u32);
                    let r = to_unit(walk);
                    if r < spread * 0.5 {
                        col -= 1;
                    } else if r < spread {
                        col += 1;
                    }
                }
            }
        }
    });
    let trails: Vec<f32> = trail.into_iter().map(|t| f32::from_bits(t.into_inner())).collect();
    job.progress(0.9);
    let soft = gaussian_blur(&trails, n, job.float("width"), true);
    let (_, top) = range(&soft);
    let inv = if top > 0.0 { 1.0 / top } else { 0.0 };
    Ok(scalar_image(n, soft.iter().map(|x| clamp01(x * inv)).collect()))
}
