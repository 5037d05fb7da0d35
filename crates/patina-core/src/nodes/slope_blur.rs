//! Slope blur: a texture smeared along the slopes of another.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{block_average, edge_near, sobel};
use crate::node::{
    field_in, flag, float, int, resolution, InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType,
    Sampling, Taps,
};
use crate::value::ValueType;
use rayon::prelude::*;

/// The slope blur node.
pub static SLOPE_BLUR: NodeDef = NodeDef {
    id: "slope_blur",
    discontinuity: None,
    buffer: Some(slope_blur),
    work: crate::node::Work::BUFFER,
    label: "Slope blur",
    category: crate::node::Category::Buffer,
    doc: "Smears `source` downhill along the slopes of `slope`: each texel averages `samples` \
          texels of `source` on a path `intensity` long (texture units) that follows the slope's \
          gradient down (uphill with a negative intensity). Flows, drips, eroded and organic \
          looks: bark, leather, rock worn by water. Flat places are left as they are. Where the \
          samples lie 4 texels or more apart, they read `source` averaged over squares of up to \
          half that spacing, as a renderer reads a texture's smaller copies far away.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("intensity", "How long the path is, in texture units (negative: uphill).", 0.02, -1.0, 1.0)
            .soft(-0.1, 0.1),
        int("samples", "Texels averaged along the path (more: smoother).", 16, 1, 128),
        flag("tileable", "The inputs repeat over the unit square: paths continue across the edges.", true),
    ],
    inputs: &[
        InputDef {
            name: "source",
            doc: "What to smear: a number, vector or colour.",
            ty: InputType::Any,
            sampling: Sampling::Field(Taps::Fixed(1)),
            default: InputDefault::Required(0.0),
        },
        field_in("slope", "The height whose slopes the paths follow.", ValueType::Scalar, 0.0),
    ],
    outputs: &[OutputDef { name: "value", doc: "The smeared source.", ty: OutputType::Widest(&["source"]) }],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn slope_blur(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let source = BufferImage::from_values(size, &[&job.raster("source")]).wrapping(periodic);
    let (gx, gy) = sobel(job.raster("slope").channel(0), size, periodic);
    let length = job.float("intensity") * size as f32;
    Ok(smear(&source, &gx, &gy, length, job.int("samples").max(1) as usize))
}

/// `source` smeared along the downhill direction of the slopes `(gx, gy)`: each texel the
/// mean of `steps` texels on a path `length` texels long (uphill when negative; at most
/// the image's side), wrapping or clamping at the edges as `source` does. Steps 4 or more
/// texels apart read `source` averaged over squares of at most half their spacing (see
/// [`Coarse`]).
pub fn smear(source: &BufferImage, gx: &[f32], gy: &[f32], length: f32, steps: usize) -> BufferImage {
    let size = source.size;
    let length = length.clamp(-(size as f32), size as f32);
    // The distance of each step along the path, computed once.
    let along: Vec<f32> = (0..steps).map(|k| length * (k as f32 + 0.5) / steps as f32).collect();
    let channels = source.channels;
    let coarse = Coarse::of(source, length.abs() / steps as f32);
    // Row after row, each row's planes one after the other: for one plane, the image.
    let mut rows = crate::kernels::plane::zeroed(channels * size * size);
    rows.par_chunks_mut(channels * size).enumerate().for_each_init(
        || Path { from: [vec![0.0; size], vec![0.0; size]], dir: [vec![0.0; size], vec![0.0; size]] },
        |path, (y, row)| {
            path.start(&gx[y * size..][..size], &gy[y * size..][..size], y);
            path.march(row, &along, &coarse);
            row.iter_mut().for_each(|s| *s /= steps as f32);
        },
    );
    if channels == 1 {
        return BufferImage::from_planes(size, 1, rows).wrapping(source.wrap);
    }
    let mut image = BufferImage::new(size, channels).wrapping(source.wrap);
    let plane = size * size;
    for (y, row) in rows.chunks_exact(channels * size).enumerate() {
        for (c, part) in row.chunks_exact(size).enumerate() {
            image.data[c * plane + y * size..][..size].copy_from_slice(part);
        }
    }
    image
}

/// The paths of one row's texels: where each starts and goes, and where a step reads.
struct Path {
    from: [Vec<f32>; 2],
    dir: [Vec<f32>; 2],
}

impl Path {
    /// The paths of row `y`, downhill along the slopes `(gx, gy)`.
    fn start(&mut self, gx: &[f32], gy: &[f32], y: usize) {
        for (x, (gx, gy)) in gx.iter().zip(gy).enumerate() {
            let g = (gx * gx + gy * gy).sqrt();
            let (dx, dy) = if g > 1e-12 { (-gx / g, -gy / g) } else { (0.0, 0.0) };
            // An infinite slope gives a NaN direction, whose positions round to 0: that
            // path stays on column (or row) 0.
            self.from[0][x] = if dx.is_nan() { 0.0 } else { x as f32 };
            self.from[1][x] = if dy.is_nan() { 0.0 } else { y as f32 };
            self.dir[0][x] = if dx.is_nan() { 0.0 } else { dx };
            self.dir[1][x] = if dy.is_nan() { 0.0 } else { dy };
        }
    }

    /// The sums along each path of the row (after [`Path::start`]) of every plane of
    /// `source`, into `row` (plane after plane): a step at each of the distances `along`,
    /// all in one call of the CPU's widest SIMD copy. The row goes in chunks of [`CHUNK`]
    /// texels, each through every step, so that what a step reads and writes beside the
    /// source stays in the first-level cache.
    fn march(&mut self, row: &mut [f32], along: &[f32], source: &Coarse<'_>) {
        #[inline(always)]
        fn each(paths: &mut Path, row: &mut [f32], along: &[f32], source: &Coarse<'_>) {
            let n = source.size;
            let plane = (n >> source.shift) * (n >> source.shift);
            let mut at = [[0i32; CHUNK]; 2];
            for start in (0..n).step_by(CHUNK) {
                let len = CHUNK.min(n - start);
                for &t in along {
                    paths.step(&mut at, start..start + len, t, source);
                    for (sums, data) in row.chunks_exact_mut(n).zip(source.data.chunks_exact(plane)) {
                        for (s, &at) in sums[start..][..len].iter_mut().zip(&at[0][..len]) {
                            // SAFETY: `step` clamps `at` into `0..plane`, and `plane == data.len()`.
                            *s += unsafe { *data.get_unchecked(at as usize) };
                        }
                    }
                }
            }
        }
        let paths = self;
        crate::kernels::simd_call!(each(paths: &mut Path, row: &mut [f32], along: &[f32], source: &Coarse<'_>))
    }

    /// Where the paths of the texels of columns `cols` read, `t` texels along: their
    /// index into the plane of `source` they read, into `at[0]`. The columns, then the
    /// rows, each in loops simple enough to run in SIMD.
    #[inline(always)]
    fn step(&self, at: &mut [[i32; CHUNK]; 2], cols: std::ops::Range<usize>, t: f32, source: &Coarse<'_>) {
        let (n, periodic, shift) = (source.size as i32, source.wrap, source.shift);
        let len = cols.len();
        for (axis, q) in at.iter_mut().enumerate() {
            let q = &mut q[..len];
            let (from, dir) = (&self.from[axis][cols.clone()], &self.dir[axis][cols.clone()]);
            for ((q, f), d) in q.iter_mut().zip(from).zip(dir) {
                *q = round(f + d * t);
            }
            // Paths are at most one side long (`smear` clamps them).
            q.iter_mut().for_each(|q| *q = edge_near(*q, n, periodic));
        }
        let [qx, qy] = at;
        let m = n >> shift;
        for (qx, qy) in qx[..len].iter_mut().zip(&qy[..len]) {
            // Both coordinates are on the image; the clamp makes it certain.
            *qx = ((*qx >> shift) + (qy >> shift) * m).clamp(0, m * m - 1);
        }
    }
}

/// Texels of a row that go through every step together (see [`Path::march`]).
const CHUNK: usize = 256;

/// The planes a path reads: the source itself, or where the steps lie far apart, its
/// averages over squares of `2^shift` texels (a level of detail, as in mip mapping), so
/// that the reads stay in the cache.
struct Coarse<'a> {
    size: usize,
    shift: u32,
    wrap: bool,
    data: std::borrow::Cow<'a, [f32]>,
}

impl<'a> Coarse<'a> {
    /// The level for steps `spacing` texels apart: squares of 2, 4 or 8 texels, at most half
    /// the spacing (the source itself below 4 texels), on sides they divide.
    fn of(source: &'a BufferImage, spacing: f32) -> Coarse<'a> {
        let n = source.size;
        let mut shift = 0;
        while shift < 3 && spacing >= (4u32 << shift) as f32 && n % (2usize << shift) == 0 {
            shift += 1;
        }
        let data = if shift == 0 {
            std::borrow::Cow::Borrowed(&source.data[..])
        } else {
            let planes = (0..source.channels).map(|c| block_average(source.plane(c), n, 1 << shift, source.wrap).0);
            std::borrow::Cow::Owned(planes.flat_map(|p| p.into_owned()).collect())
        };
        Coarse { size: n, shift, wrap: source.wrap, data }
    }
}

/// `v` to the nearest whole number, halves away from zero, as `f32::round` then `as`
/// give it for the paths' positions (finite, `|v|` below 2^24). Written to vectorise:
/// `f32::round` is a call the SIMD copies cannot inline, and the saturating `as i32` is
/// lowered lane by lane (see `kernels::floor_i`).
#[inline(always)]
#[allow(clippy::manual_clamp)] // `clamp` would keep a NaN, which the conversion must never see.
fn round(v: f32) -> i32 {
    const MOST: f32 = 16_777_216.0;
    let c = v.max(-MOST).min(MOST);
    // SAFETY: `c` is finite (`max` drops a NaN) and well inside i32's range.
    let whole = unsafe { c.to_int_unchecked::<i32>() };
    let rest = c - whole as f32;
    whole + (rest >= 0.5) as i32 - (rest <= -0.5) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smear of `source` computed texel by texel from its definition: each path's steps
    /// rounded to the nearest texel, wrapped or clamped, and read from the level of detail
    /// (the mean of the square of `2^shift` texels holding that texel).
    fn one_texel_at_a_time(
        source: &BufferImage,
        gx: &[f32],
        gy: &[f32],
        length: f32,
        steps: usize,
        shift: u32,
    ) -> Vec<f32> {
        let n = source.size as i64;
        let k = 1i64 << shift;
        let level = |c: usize, qx: i64, qy: i64| {
            let (x0, y0) = (qx / k * k, qy / k * k);
            let plane = source.plane(c);
            let mut sum = 0.0f32;
            for y in y0..y0 + k {
                for x in x0..x0 + k {
                    sum += plane[(y * n + x) as usize];
                }
            }
            sum / (k * k) as f32
        };
        let on = |q: i64| if source.wrap { q.rem_euclid(n) } else { q.clamp(0, n - 1) };
        let mut out = vec![0.0; source.channels * (n * n) as usize];
        for c in 0..source.channels {
            for y in 0..n {
                for x in 0..n {
                    let i = (y * n + x) as usize;
                    let (gx, gy) = (gx[i], gy[i]);
                    let g = (gx * gx + gy * gy).sqrt();
                    let (dx, dy) = if g > 1e-12 { (-gx / g, -gy / g) } else { (0.0, 0.0) };
                    let mut sum = 0.0;
                    for s in 0..steps {
                        let t = length * (s as f32 + 0.5) / steps as f32;
                        let qx = on((x as f32 + dx * t).round() as i64);
                        let qy = on((y as f32 + dy * t).round() as i64);
                        sum += level(c, qx, qy);
                    }
                    out[c * (n * n) as usize + i] = sum / steps as f32;
                }
            }
        }
        out
    }

    fn rolling(n: usize, phase: f32) -> Vec<f32> {
        (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f32 / n as f32, (i / n) as f32 / n as f32);
                let tau = std::f32::consts::TAU;
                (tau * (2.0 * x + y + phase)).sin() * (tau * 3.0 * y).cos() + 0.3 * (tau * (5.0 * x - 4.0 * y)).sin()
            })
            .collect()
    }

    #[test]
    fn slope_blur_is_its_definition_one_texel_at_a_time() {
        // Sides a square divides and one none does (37: always the texels themselves);
        // spacings below 4 texels, then 4, 8 and 16 or more (squares of 2, 4 and 8).
        for (n, length, steps, shift) in [
            (64, 20.0f32, 16, 0),
            (64, -48.0, 8, 1),
            (64, 64.0, 8, 2),
            (64, -64.0, 4, 3),
            (48, 48.0, 1, 3),
            (37, 37.0, 2, 0),
        ] {
            for wrap in [true, false] {
                let height = rolling(n, 0.0);
                let (gx, gy) = sobel(&height, n, wrap);
                let mut planes = rolling(n, 0.3);
                planes.extend(height.iter().map(|h| h * h));
                planes.extend((0..n * n).map(|i| (i % 7) as f32));
                for channels in [1, 3] {
                    let source =
                        BufferImage::from_planes(n, channels, planes[..channels * n * n].to_vec()).wrapping(wrap);
                    assert_eq!(
                        Coarse::of(&source, length.abs() / steps as f32).shift,
                        shift,
                        "side {n}, length {length}"
                    );
                    let ours = smear(&source, &gx, &gy, length, steps);
                    let theirs = one_texel_at_a_time(&source, &gx, &gy, length, steps, shift);
                    for (i, (a, b)) in ours.data.iter().zip(&theirs).enumerate() {
                        assert_eq!(
                            a.to_bits(),
                            b.to_bits(),
                            "side {n}, length {length}, wrap {wrap}, texel {i}: {a} against {b}"
                        );
                    }
                }
            }
        }
    }
}
