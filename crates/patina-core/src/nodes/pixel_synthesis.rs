//! Pixel-based example synthesis with coherent candidates (Ashikhmin 2001), refined over
//! several passes: each output pixel remembers which example pixel it copies, and is
//! chosen among the example pixels that continue its neighbours' sources (plus a few
//! random ones) by the best match of the two neighbourhoods.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{color_out, flag, int, resolution, NodeDef};
use crate::nodes::quilt::{color_image, example_param, Example, EXAMPLE};

/// How to synthesise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelSynthesis {
    /// Output side in pixels.
    pub size: usize,
    /// Half side of the neighbourhood compared (1: 3x3, 3: 7x7).
    pub radius: usize,
    /// Random example positions tried per pixel besides the coherent ones.
    pub random_candidates: u32,
    /// Passes over the image: the first compares the causal (already made) half of the
    /// neighbourhood, the others the whole of it.
    pub passes: u32,
    /// Picks the starting noise and the random candidates.
    pub seed: u32,
    /// Whether the output wraps (neighbourhoods cross the edges).
    pub tileable: bool,
}

/// Synthesises a `size x size` image from `example`, row-major; every pixel is a copy of
/// an example pixel. `None` if `cancel` said so.
pub fn synthesize(
    example: &Example,
    s: &PixelSynthesis,
    progress: &dyn Fn(f32),
    cancel: &dyn Fn() -> bool,
) -> Option<Vec<[f32; 3]>> {
    let n = s.size.max(1);
    let (ew, eh) = (example.width as i32, example.height as i32);
    let r = s.radius.max(1) as i32;
    let seed = seed_hash(s.seed);
    // The example pixel each output pixel copies, starting from seeded noise.
    let mut source: Vec<(i32, i32)> = (0..n * n)
        .map(|k| {
            let h = hash2((k % n) as i32, (k / n) as i32, seed);
            ((to_unit(h) * ew as f32) as i32 % ew, (to_unit(rehash(h, 1)) * eh as f32) as i32 % eh)
        })
        .collect();
    let at = |x: i32, y: i32| -> Option<usize> {
        if s.tileable {
            Some((y.rem_euclid(n as i32) * n as i32 + x.rem_euclid(n as i32)) as usize)
        } else if x >= 0 && y >= 0 && (x as usize) < n && (y as usize) < n {
            Some(y as usize * n + x as usize)
        } else {
            None
        }
    };
    let passes = s.passes.max(1);
    for pass in 0..passes {
        // The neighbourhood: causal (rows above and the left part of this row) in the
        // first pass, where only those pixels are made; whole afterwards.
        let offsets: Vec<(i32, i32)> = (-r..=r)
            .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| (dx, dy) != (0, 0) && (pass > 0 || dy < 0 || (dy == 0 && dx < 0)))
            .collect();
        for y in 0..n as i32 {
            if cancel() {
                return None;
            }
            for x in 0..n as i32 {
                let here = y as usize * n + x as usize;
                let mut candidates: Vec<(i32, i32)> = Vec::with_capacity(offsets.len() + 4);
                if pass > 0 {
                    candidates.push(source[here]);
                }
                for &(dx, dy) in &offsets {
                    if let Some(k) = at(x + dx, y + dy) {
                        let (sx, sy) = source[k];
                        let c = (sx - dx, sy - dy);
                        if c.0 >= 0 && c.1 >= 0 && c.0 < ew && c.1 < eh {
                            candidates.push(c);
                        }
                    }
                }
                for j in 0..s.random_candidates {
                    let h = rehash(hash2(x, y, seed ^ pass.wrapping_mul(0x9e37_79b9)), 10 + j);
                    candidates
                        .push(((to_unit(h) * ew as f32) as i32 % ew, (to_unit(rehash(h, 2)) * eh as f32) as i32 % eh));
                }
                let mut best = (f32::INFINITY, source[here]);
                for &c in &candidates {
                    let (mut sum, mut count) = (0.0f32, 0u32);
                    for &(dx, dy) in &offsets {
                        let (ex, ey) = (c.0 + dx, c.1 + dy);
                        let Some(k) = at(x + dx, y + dy) else { continue };
                        if ex < 0 || ey < 0 || ex >= ew || ey >= eh {
                            continue;
                        }
                        let a = example.pixels[(ey * ew + ex) as usize];
                        let (sx, sy) = source[k];
                        let b = example.pixels[(sy * ew + sx) as usize];
                        sum += (a[0] - b[0]) * (a[0] - b[0])
                            + (a[1] - b[1]) * (a[1] - b[1])
                            + (a[2] - b[2]) * (a[2] - b[2]);
                        count += 1;
                    }
                    // Mean over the pixels compared, so that candidates near the example's
                    // border (fewer pixels) compete fairly; none compared loses.
                    let d = if count == 0 { f32::INFINITY } else { sum / count as f32 };
                    if d < best.0 {
                        best = (d, c);
                    }
                }
                source[here] = best.1;
            }
            progress((pass as f32 + (y + 1) as f32 / n as f32) / passes as f32);
        }
    }
    Some(source.iter().map(|&(sx, sy)| example.pixels[(sy * ew + sx) as usize]).collect())
}

/// The pixel-synthesis node.
pub static PIXEL_SYNTHESIS: NodeDef = NodeDef {
    id: "pixel_synthesis",
    discontinuity: None,
    buffer: Some(compute),
    // Each pass compares neighbourhoods at every texel: about 385 evaluations a texel a
    // pass at the defaults (fitted to `pixel_marble.ron`'s bake on this project's AVX2
    // machine).
    work: crate::node::Work::per(14.0, "passes", 385.0),
    label: "Pixel synthesis (example-based)",
    category: crate::node::Category::Synthesis,
    doc: "Example-based synthesis pixel by pixel (Ashikhmin 2001): each output pixel copies the \
          example pixel whose neighbourhood best matches its own, chosen among the pixels that \
          continue its neighbours' sources plus a few random ones. The first pass compares the \
          already-made half of a `(2 radius + 1)^2` neighbourhood in scanline order; later passes \
          the whole of it. Suits natural, stochastic textures (quilting suits structured ones). \
          Every output pixel is an example pixel; `tileable` wraps the neighbourhoods.",
    params: &[
        EXAMPLE,
        resolution(Resolution::Absolute(256)),
        int("radius", "Half side of the neighbourhood compared (2: 5x5).", 2, 1, 6),
        int("random_candidates", "Random example positions tried per pixel besides the coherent ones.", 2, 0, 32),
        int("passes", "Passes over the image; later ones compare whole neighbourhoods.", 2, 1, 4),
        flag("tileable", "Make the output wrap seamlessly.", true),
        crate::node::seed(),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The synthesised texture (alpha 1).")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let example = example_param(job, "example")?;
    let settings = PixelSynthesis {
        size: job.size(),
        radius: job.int("radius") as usize,
        random_candidates: job.int("random_candidates") as u32,
        passes: job.iterations("passes"),
        seed: job.seed("seed"),
        tileable: job.flag("tileable"),
    };
    let pixels =
        synthesize(&example, &settings, &|f| job.progress(f), &|| job.cancelled()).ok_or(BufferError::Cancelled)?;
    Ok(color_image(job.size(), &pixels).wrapping(settings.tileable))
}
