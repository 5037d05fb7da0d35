//! Slope blur: a texture smeared along the slopes of another.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{edge_near, sobel};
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
    label: "Slope blur",
    category: crate::node::Category::Buffer,
    doc: "Smears `source` downhill along the slopes of `slope`: each texel averages `samples` \
          texels of `source` on a path `intensity` long (texture units) that follows the slope's \
          gradient down (uphill with a negative intensity). Flows, drips, eroded and organic \
          looks: bark, leather, rock worn by water. Flat places are left as they are.",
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
/// the image's side), wrapping or clamping at the edges as `source` does.
pub fn smear(source: &BufferImage, gx: &[f32], gy: &[f32], length: f32, steps: usize) -> BufferImage {
    let size = source.size;
    let length = length.clamp(-(size as f32), size as f32);
    // The distance of each step along the path, computed once.
    let along: Vec<f32> = (0..steps).map(|k| length * (k as f32 + 0.5) / steps as f32).collect();
    let channels = source.channels;
    // Row after row, each row's planes one after the other: for one plane, the image.
    let mut rows = crate::kernels::plane::zeroed(channels * size * size);
    rows.par_chunks_mut(channels * size).enumerate().for_each_init(
        || Path {
            from: [vec![0.0; size], vec![0.0; size]],
            dir: [vec![0.0; size], vec![0.0; size]],
            at: [vec![0; size], vec![0; size]],
        },
        |path, (y, row)| {
            path.start(&gx[y * size..][..size], &gy[y * size..][..size], y);
            path.march(row, &along, source);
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
    /// Each texel's column and row read, then the column becomes the texel's index.
    at: [Vec<i32>; 2],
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
    /// all in one call of the CPU's widest SIMD copy.
    fn march(&mut self, row: &mut [f32], along: &[f32], source: &BufferImage) {
        #[inline(always)]
        fn each(paths: &mut Path, row: &mut [f32], along: &[f32], source: &BufferImage) {
            let (n, plane) = (source.size, source.size * source.size);
            for &t in along {
                paths.step(t, n as i32, source.wrap);
                for (sums, data) in row.chunks_exact_mut(n).zip(source.data.chunks_exact(plane)) {
                    for (s, &at) in sums.iter_mut().zip(&paths.at[0]) {
                        // `step` keeps both coordinates on the image; the clamp makes it certain.
                        let at = (at.max(0) as usize).min(plane - 1);
                        // SAFETY: `at < plane == data.len()`.
                        *s += unsafe { *data.get_unchecked(at) };
                    }
                }
            }
        }
        let paths = self;
        crate::kernels::simd_call!(each(paths: &mut Path, row: &mut [f32], along: &[f32], source: &BufferImage))
    }

    /// Where each path reads `t` texels along, on an image of side `n`: the columns, then
    /// the rows, each in a loop simple enough to run in SIMD, into `at[0]`.
    #[inline(always)]
    fn step(&mut self, t: f32, n: i32, periodic: bool) {
        let Path { from, dir, at } = self;
        for (axis, (from, dir)) in from.iter().zip(dir.iter()).enumerate() {
            let q = &mut at[axis];
            for ((q, f), d) in q.iter_mut().zip(from).zip(dir) {
                *q = round(f + d * t);
            }
            // Paths are at most one side long (`smear` clamps them).
            q.iter_mut().for_each(|q| *q = edge_near(*q, n, periodic));
        }
        let [qx, qy] = at;
        for (qx, qy) in qx.iter_mut().zip(&*qy) {
            *qx += qy * n;
        }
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
