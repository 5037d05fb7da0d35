//! Slope blur: a texture smeared along the slopes of another.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{edge, sobel};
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
    let slope = job.raster("slope");
    let (gx, gy) = sobel(slope.channel(0), size, periodic);
    let length = job.float("intensity") * size as f32;
    let steps = job.int("samples").max(1) as usize;
    let n = size as isize;
    let mut image = BufferImage::new(size, source.channels).wrapping(periodic);
    let plane = size * size;
    let rows: Vec<Vec<f32>> = (0..size)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![0.0; source.channels * size];
            for x in 0..size {
                let i = y * size + x;
                let g = (gx[i] * gx[i] + gy[i] * gy[i]).sqrt();
                let (dx, dy) = if g > 1e-12 { (-gx[i] / g, -gy[i] / g) } else { (0.0, 0.0) };
                for k in 0..steps {
                    let t = length * (k as f32 + 0.5) / steps as f32;
                    let qx = edge((x as f32 + dx * t).round() as isize, n, periodic);
                    let qy = edge((y as f32 + dy * t).round() as isize, n, periodic);
                    for c in 0..source.channels {
                        row[c * size + x] += source.data[c * plane + qy * size + qx];
                    }
                }
                for c in 0..source.channels {
                    row[c * size + x] /= steps as f32;
                }
            }
            row
        })
        .collect();
    for (y, row) in rows.iter().enumerate() {
        for c in 0..source.channels {
            image.data[c * plane + y * size..c * plane + (y + 1) * size]
                .copy_from_slice(&row[c * size..(c + 1) * size]);
        }
    }
    Ok(image)
}
