//! Example-based synthesis by image quilting (Efros and Freeman 2001): a larger texture
//! made of square patches of a small example image, each chosen to match what is already
//! laid down in its overlap and joined to it along a minimum-error boundary cut.

use crate::buffer::{read_image, BufferError, BufferImage, BufferJob, Resolution, EMBEDDED_PREFIX, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{color_out, float, int, resolution, NodeDef, ParamDef, ParamKind};
use rayon::prelude::*;
use std::path::Path;

/// An example image in linear RGB, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Example {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` linear RGB pixels.
    pub pixels: Vec<[f32; 3]>,
}

/// The largest example side accepted (the search visits every patch position of it).
pub const MAX_EXAMPLE_SIDE: u32 = 1024;

pub use crate::kernels::srgb_decode;

impl Example {
    /// Reads a PNG (or any format the `image` crate decodes) as sRGB.
    pub fn load(path: &Path) -> Result<Example, ExampleError> {
        Example::from_image(read_image("", path)?)
    }

    /// The example a parameter names: a `data:image/png;base64,` URI holding the file
    /// itself, or a path (already resolved against the graph's folder).
    pub fn from_param(text: &str, path: &Path) -> Result<Example, ExampleError> {
        Example::from_image(read_image(text, path)?)
    }

    fn from_image(image: image::DynamicImage) -> Result<Example, ExampleError> {
        let (width, height) = (image.width(), image.height());
        if width > MAX_EXAMPLE_SIDE || height > MAX_EXAMPLE_SIDE {
            return Err(ExampleError::TooLarge { width, height });
        }
        if width < 4 || height < 4 {
            return Err(ExampleError::TooSmall { width, height });
        }
        let lut: Vec<f32> = (0..256).map(|i| srgb_decode(i as f32 / 255.0)).collect();
        let rgb = image.to_rgb8();
        let pixels = rgb.pixels().map(|p| [lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]]).collect();
        Ok(Example { width: rgb.width() as usize, height: rgb.height() as usize, pixels })
    }

    /// The built-in example used when no image is chosen: 64 x 64 staggered bricks, each
    /// its own shade, with grainy faces and mortar joints.
    pub fn builtin() -> Example {
        let side = 64;
        let mut pixels = Vec::with_capacity(side * side);
        for y in 0..side {
            for x in 0..side {
                let row = y / 8;
                let shifted = x + if row % 2 == 1 { 8 } else { 0 };
                let brick = shifted / 16;
                let mortar = y % 8 == 7 || shifted % 16 == 15;
                let grain = to_unit(hash2(x as i32, y as i32, 7)) * 0.06;
                let px = if mortar {
                    [0.32 + grain, 0.30 + grain, 0.27 + grain]
                } else {
                    let shade = to_unit(hash2(brick as i32 % 4, row as i32, 3));
                    [0.30 + 0.25 * shade + grain, 0.08 + 0.06 * shade + grain * 0.5, 0.04 + 0.03 * shade]
                };
                pixels.push(px);
            }
        }
        Example { width: side, height: side, pixels }
    }

    fn at(&self, x: usize, y: usize) -> [f32; 3] {
        self.pixels[y * self.width + x]
    }
}

/// How to quilt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quilting {
    /// Output side in pixels.
    pub size: usize,
    /// Patch side in pixels (clamped to the example and the output).
    pub patch: usize,
    /// Overlap between neighbouring patches in pixels (clamped to half a patch).
    pub overlap: usize,
    /// Picks among the good matches.
    pub seed: u32,
    /// Whether the output wraps (its last patches are matched and cut against the first).
    pub tileable: bool,
    /// Patches whose overlap error is within `(1 + tolerance)` of the best are equally likely.
    pub tolerance: f32,
}

/// The most patch positions compared per placement; larger examples are searched at a
/// seeded subset of positions.
const MAX_CANDIDATES: usize = 4096;

/// Quilts `example` into a `size x size` image, row-major. Every output pixel is a copy
/// of an example pixel. `None` if `cancel` said so.
pub fn quilt(
    example: &Example,
    q: &Quilting,
    progress: &dyn Fn(f32),
    cancel: &dyn Fn() -> bool,
) -> Option<Vec<[f32; 3]>> {
    let size = q.size.max(1);
    let p = q.patch.clamp(2, example.width.min(example.height)).min(size.max(2));
    let overlap = q.overlap.clamp(1, p / 2);
    let step = p - overlap;
    // Patch origins along one axis, and the canvas side (the output, or a bit more when
    // not wrapping: the last patch may hang over and is cropped).
    let (origins, canvas): (Vec<usize>, usize) = if q.tileable {
        let n = size.div_ceil(step).max(1);
        ((0..n).map(|k| k * size / n).collect(), size)
    } else {
        let n = (size.saturating_sub(overlap)).div_ceil(step).max(1);
        ((0..n).map(|k| k * step).collect(), (n - 1) * step + p)
    };
    let n = origins.len();
    let wrap = |c: usize| if q.tileable { c % canvas } else { c };
    let mut image = vec![[0.0f32; 3]; canvas * canvas];
    let mut filled = vec![false; canvas * canvas];
    let (cols, rows) = (example.width - p + 1, example.height - p + 1);
    let all = cols * rows;
    let seed = seed_hash(q.seed);
    for (ky, &oy) in origins.iter().enumerate() {
        for (kx, &ox) in origins.iter().enumerate() {
            if cancel() {
                return None;
            }
            let placement = (ky * n + kx) as i32;
            let at = |i: usize, j: usize| wrap(oy + j) * canvas + wrap(ox + i);
            let known: Vec<(usize, usize)> =
                (0..p).flat_map(|j| (0..p).map(move |i| (i, j))).filter(|&(i, j)| filled[at(i, j)]).collect();
            // Candidate patch positions: all, or a seeded subset of a large example.
            let candidates: Vec<usize> = if all <= MAX_CANDIDATES {
                (0..all).collect()
            } else {
                (0..MAX_CANDIDATES as u32)
                    .map(|k| (to_unit(rehash(hash2(placement, k as i32, seed), 5)) * all as f32) as usize % all)
                    .collect()
            };
            let chosen = if known.is_empty() {
                candidates[(to_unit(hash2(placement, -1, seed)) * candidates.len() as f32) as usize % candidates.len()]
            } else {
                // The overlap's pixels and their offsets in the example, gathered once.
                let offsets: Vec<usize> = known.iter().map(|&(i, j)| j * example.width + i).collect();
                let values: Vec<[f32; 3]> = known.iter().map(|&(i, j)| image[at(i, j)]).collect();
                let costs: Vec<f32> = candidates
                    .par_iter()
                    .map(|&c| {
                        let base = (c / cols) * example.width + c % cols;
                        offsets.iter().zip(&values).map(|(o, v)| distance(example.pixels[base + o], *v)).sum()
                    })
                    .collect();
                let best = costs.iter().copied().fold(f32::INFINITY, f32::min);
                let limit = best * (1.0 + q.tolerance) + 1e-9;
                let good: Vec<usize> =
                    candidates.iter().zip(&costs).filter(|(_, &e)| e <= limit).map(|(&c, _)| c).collect();
                good[(to_unit(hash2(placement, -2, seed)) * good.len() as f32) as usize % good.len()]
            };
            let (sx, sy) = (chosen % cols, chosen / cols);
            // The error surface of the overlap, and the cuts through it.
            let err: Vec<f32> = (0..p * p)
                .map(|k| {
                    let (i, j) = (k % p, k / p);
                    if filled[at(i, j)] {
                        distance(example.at(sx + i, sy + j), image[at(i, j)])
                    } else {
                        0.0
                    }
                })
                .collect();
            let last = n > 1 && q.tileable;
            let left = if kx > 0 { origins[kx - 1] + p - ox } else { 0 };
            let top = if ky > 0 { origins[ky - 1] + p - oy } else { 0 };
            let right = if last && kx == n - 1 { (ox + p).saturating_sub(canvas) } else { 0 };
            let bottom = if last && ky == n - 1 { (oy + p).saturating_sub(canvas) } else { 0 };
            let cut_left = (left > 0).then(|| vertical_cut(&err, p, 0..left.min(p)));
            let cut_right = (right > 0).then(|| vertical_cut(&err, p, p - right.min(p)..p));
            let transposed: Vec<f32> = (0..p * p).map(|k| err[(k % p) * p + k / p]).collect();
            let cut_top = (top > 0).then(|| vertical_cut(&transposed, p, 0..top.min(p)));
            let cut_bottom = (bottom > 0).then(|| vertical_cut(&transposed, p, p - bottom.min(p)..p));
            for j in 0..p {
                for i in 0..p {
                    let c = at(i, j);
                    let keep = filled[c]
                        && (cut_left.as_ref().is_some_and(|cut| i < cut[j])
                            || cut_right.as_ref().is_some_and(|cut| i > cut[j])
                            || cut_top.as_ref().is_some_and(|cut| j < cut[i])
                            || cut_bottom.as_ref().is_some_and(|cut| j > cut[i]));
                    if !keep {
                        image[c] = example.at(sx + i, sy + j);
                        filled[c] = true;
                    }
                }
            }
            progress((ky * n + kx + 1) as f32 / (n * n) as f32);
        }
    }
    Some((0..size * size).map(|k| image[(k / size) * canvas + k % size]).collect())
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    let (r, g, bl) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    r * r + g * g + bl * bl
}

/// The top-to-bottom path through columns `cols` of the `p x p` error surface `err`
/// (row-major) with the least summed error, moving at most one column per row: the
/// minimum-error boundary cut. Returns the path's column in each row.
pub fn vertical_cut(err: &[f32], p: usize, cols: std::ops::Range<usize>) -> Vec<usize> {
    let w = cols.len();
    let mut cost = vec![0.0f32; w * p];
    for j in 0..p {
        for i in 0..w {
            let e = err[j * p + cols.start + i];
            cost[j * w + i] = if j == 0 {
                e
            } else {
                let lo = i.saturating_sub(1);
                let hi = (i + 1).min(w - 1);
                e + (lo..=hi).map(|k| cost[(j - 1) * w + k]).fold(f32::INFINITY, f32::min)
            };
        }
    }
    let mut path = vec![0; p];
    let last = &cost[(p - 1) * w..];
    let mut i = (0..w).fold(0, |b, k| if last[k] < last[b] { k } else { b });
    for j in (0..p).rev() {
        path[j] = cols.start + i;
        if j > 0 {
            let lo = i.saturating_sub(1);
            let hi = (i + 1).min(w - 1);
            let row = &cost[(j - 1) * w..j * w];
            i = (lo..=hi).fold(lo, |b, k| if row[k] < row[b] { k } else { b });
        }
    }
    path
}

/// The example image path parameter `name` of a synthesis node names: the built-in one
/// when empty, an embedded one, or a file; the error says which and why.
pub fn example_param(job: &BufferJob<'_>, name: &str) -> Result<Example, BufferError> {
    let (text, path) = job.path(name);
    if text.is_empty() {
        return Ok(Example::builtin());
    }
    let example = match text.starts_with(EMBEDDED_PREFIX) {
        true => Example::from_param(text, &path),
        false => Example::load(&path),
    };
    example.map_err(|e| BufferError::read("example image", text, &path, e))
}

/// Why an image cannot be a synthesis example.
#[derive(Debug, thiserror::Error)]
pub enum ExampleError {
    /// The image cannot be read or decoded.
    #[error(transparent)]
    Read(#[from] crate::buffer::ImageReadError),
    /// Larger than [`MAX_EXAMPLE_SIDE`] on a side.
    #[error("it is {width} x {height} pixels; examples may be at most {MAX_EXAMPLE_SIDE} on a side")]
    TooLarge {
        /// Its width in pixels.
        width: u32,
        /// Its height in pixels.
        height: u32,
    },
    /// Smaller than 4 on a side.
    #[error("it is {width} x {height} pixels; examples need at least 4 on a side")]
    TooSmall {
        /// Its width in pixels.
        width: u32,
        /// Its height in pixels.
        height: u32,
    },
}

/// The `example` parameter of the synthesis nodes.
pub const EXAMPLE: ParamDef = ParamDef {
    name: "example",
    doc: "The example image (PNG), relative to the graph file, or embedded in it (`data:image/png;base64,...`); \
          empty uses a built-in brick wall.",
    kind: ParamKind::Path { extensions: &["png"], empty: "built-in" },
    slider: crate::node::Slider::PLAIN,
};

/// The quilting node.
pub static QUILT: NodeDef = NodeDef {
    id: "quilt",
    discontinuity: None,
    buffer: Some(compute),
    // The search of the example for each patch: about 580 evaluations a texel at the
    // defaults (fitted to `quilt_cells.ron`'s bake on this project's AVX2 machine, a
    // 256-texel example; a larger example searches longer).
    work: crate::node::Work { fixed: 580.0, per: None },
    label: "Quilt (example-based)",
    category: crate::node::Category::Synthesis,
    doc: "Example-based synthesis by image quilting (Efros-Freeman 2001): square patches of the \
          example image laid in raster order, `overlap` pixels apart, each picked at random \
          among those whose overlap error is within `tolerance` of the best match, and joined \
          along the minimum-error boundary cut. Every output pixel is an example pixel. \
          `tileable` also matches and cuts the last row and column against the first.",
    params: &[
        EXAMPLE,
        resolution(Resolution::Absolute(256)),
        int("patch", "Patch side in pixels (at most the example's).", 24, 4, 256),
        int("overlap", "Overlap of neighbouring patches in pixels (at most half a patch).", 6, 1, 128),
        float("tolerance", "How much worse than the best match a patch may be and still be chosen.", 0.1, 0.0, 2.0),
        crate::node::flag("tileable", "Make the output wrap seamlessly.", true),
        crate::node::seed(),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The synthesised texture (alpha 1).")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let example = example_param(job, "example")?;
    let settings = Quilting {
        size: job.size(),
        patch: job.int("patch") as usize,
        overlap: job.int("overlap") as usize,
        seed: job.seed("seed"),
        tileable: job.flag("tileable"),
        tolerance: job.float("tolerance"),
    };
    let pixels = quilt(&example, &settings, &|f| job.progress(f), &|| job.cancelled()).ok_or(BufferError::Cancelled)?;
    Ok(color_image(job.size(), &pixels).wrapping(settings.tileable))
}

/// A colour buffer (alpha 1) from `size * size` linear RGB pixels.
pub fn color_image(size: usize, pixels: &[[f32; 3]]) -> BufferImage {
    let n = size * size;
    let mut image = BufferImage::new(size, 4);
    for (k, px) in pixels.iter().enumerate().take(n) {
        for (c, v) in px.iter().enumerate() {
            image.data[c * n + k] = *v;
        }
        image.data[3 * n + k] = 1.0;
    }
    image
}
