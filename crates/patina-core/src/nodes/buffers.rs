//! General-purpose buffer nodes: cache, Gaussian blur and a Sobel normal map.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::image::{gaussian_blur, sobel};
use crate::kernels::normal::normal_from_slopes;
use crate::node::{
    field_in, float, resolution, vec3_out, InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, Sampling,
    Taps,
};
use crate::value::ValueType;

const ANY_SOURCE: &[InputDef] = &[InputDef {
    name: "source",
    doc: "What to rasterise: a number, vector or colour.",
    ty: InputType::Any,
    sampling: Sampling::Field(Taps::Fixed(1)),
    default: InputDefault::Required(0.0),
}];

const TILEABLE: crate::node::ParamDef = crate::node::flag(
    "tileable",
    "The input repeats over the unit square: sample (and blur) across the edges, so a tileable \
     input stays tileable. Off: the edges are clamped.",
    true,
);

const SAME_OUT: &[OutputDef] =
    &[OutputDef { name: "value", doc: "The buffered value.", ty: OutputType::Widest(&["source"]) }];

/// The cache node.
pub static CACHE: NodeDef = NodeDef {
    id: "cache",
    discontinuity: None,
    buffer: Some(cache),
    work: crate::node::Work::BUFFER,
    label: "Cache",
    category: crate::node::Category::Buffer,
    doc: "Freezes an expensive upstream subgraph: rasterises `source` once at `resolution` and \
          is read bilinearly from then on (wrapping), so downstream edits and re-sampling nodes do \
          not re-evaluate it. Recomputed only when something upstream changes.",
    params: &[resolution(Resolution::OUTPUT), TILEABLE],
    inputs: ANY_SOURCE,
    outputs: SAME_OUT,
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn cache(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let value = job.raster("source");
    Ok(BufferImage::from_values(job.size(), &[&value]).wrapping(job.flag("tileable")))
}

/// The blur node.
pub static BLUR: NodeDef = NodeDef {
    id: "blur",
    discontinuity: None,
    buffer: Some(blur),
    work: crate::node::Work::BUFFER,
    label: "Blur",
    category: crate::node::Category::Buffer,
    doc: "Separable Gaussian blur of `source` rasterised at `resolution`: standard deviation \
          `radius` in texture units (1 = the whole texture), truncated at 3 sigma, wrapping at \
          the edges when `tileable` (a tileable input stays tileable), else repeating the edge texels.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("radius", "Standard deviation, in texture units.", 0.01, 0.0, 0.25).soft(0.0, 0.05),
        TILEABLE,
    ],
    inputs: ANY_SOURCE,
    outputs: SAME_OUT,
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn blur(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let mut image = BufferImage::from_values(size, &[&job.raster("source")]).wrapping(periodic);
    let sigma = job.float("radius") * size as f32;
    for c in 0..image.channels {
        let blurred = gaussian_blur(image.plane(c), size, sigma, periodic);
        image.plane_mut(c).copy_from_slice(&blurred);
        job.progress((c + 1) as f32 / image.channels as f32);
    }
    Ok(image)
}

/// The Sobel normal-map node.
pub static SOBEL_NORMAL: NodeDef = NodeDef {
    id: "sobel_normal",
    discontinuity: None,
    buffer: Some(sobel_normal),
    work: crate::node::Work::BUFFER,
    label: "Normal map (Sobel)",
    category: crate::node::Category::Buffer,
    doc: "A normal map from a height buffer: `height` rasterised at `resolution`, slopes by the \
          3x3 Sobel operator (wrapping), then `normalize(-strength dh/du, -strength dh/dv, 1)` \
          like `normal_from_height`. Also as a colour `0.5 + 0.5 n`.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("strength", "Height scale: larger tilts the normals more.", 0.05, 0.0, 1.0e3).soft(0.0, 2.0),
        TILEABLE,
    ],
    inputs: &[field_in("height", "The height field.", ValueType::Scalar, 0.0)],
    outputs: &[vec3_out("normal", "The unit normal."), crate::node::color_out("color", "`0.5 + 0.5 n`, alpha 1.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn sobel_normal(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let height = job.raster("height");
    let periodic = job.flag("tileable");
    let (dx, dy) = sobel(height.channel(0), size, periodic);
    let strength = job.float("strength");
    let mut image = BufferImage::new(size, 7).wrapping(periodic);
    for i in 0..size * size {
        let n = normal_from_slopes(dx[i], dy[i], strength);
        for c in 0..3 {
            image.data[c * size * size + i] = n[c];
            image.data[(3 + c) * size * size + i] = 0.5 + 0.5 * n[c];
        }
        image.data[6 * size * size + i] = 1.0;
    }
    Ok(image)
}

/// The auto levels node.
pub static AUTO_LEVELS: NodeDef = NodeDef {
    id: "auto_levels",
    discontinuity: None,
    buffer: Some(auto_levels),
    work: crate::node::Work::BUFFER,
    label: "Auto levels",
    category: crate::node::Category::Buffer,
    doc: "Stretches a number over the whole of [0, 1]: `source` rasterised at `resolution`, then \
          `(x - min) / (max - min)` with the image's own darkest and lightest values (0.5 \
          everywhere for a flat image). Makes the most of a mask whose values sit in a narrow band.",
    params: &[resolution(Resolution::OUTPUT), TILEABLE],
    inputs: &[field_in("source", "The number to stretch.", ValueType::Scalar, 0.0)],
    outputs: &[crate::node::scalar_out("value", "The stretched number, in [0, 1].")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn auto_levels(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let value = job.raster("source");
    let (lo, hi) = crate::kernels::image::range(value.channel(0));
    let mut image = BufferImage::new(size, 1).wrapping(job.flag("tileable"));
    for (o, x) in image.plane_mut(0).iter_mut().zip(value.channel(0)) {
        *o = if hi > lo { (x - lo) / (hi - lo) } else { 0.5 };
    }
    Ok(image)
}
