//! Tone curves on any type, per channel (a colour keeps its alpha): posterise and the two
//! histogram nodes, which move and squeeze a mask's values the way Substance's do.

use super::adjust::{per_channel, ANY_VALUE, SAME_OUT};
use crate::kernels::clamp01;
use crate::node::{float, int, Discontinuity, NodeDef};

/// `levels` steps: `min(floor(clamp01(x) levels), levels - 1) / (levels - 1)`.
pub fn quantize(x: f32, levels: f32) -> f32 {
    (clamp01(x) * levels).floor().min(levels - 1.0) / (levels - 1.0)
}

/// The quantize (posterise) node.
pub static QUANTIZE: NodeDef = NodeDef {
    id: "quantize",
    discontinuity: Some(Discontinuity::moving("each step is a jump")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Quantize",
    category: crate::node::Category::Color,
    doc: "Posterises into `levels` flat steps from 0 to 1: `min(floor(clamp(x, 0, 1) levels), levels - 1) / (levels - 1)` \
          per channel (a colour keeps its alpha). Terraces from a height, bands from a gradient.",
    params: &[int("levels", "How many steps, the first 0 and the last 1.", 4, 2, 256)],
    inputs: ANY_VALUE,
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/quantize.wgsl"),
    eval: |call| {
        let levels = call.int("levels") as f32;
        per_channel(call, |x| quantize(x, levels))
    },
};

/// Histogram scan: `clamp01((x - (1 - position)) / (1 - contrast) + 0.5)`, a step where
/// contrast is 1.
pub fn histogram_scan(x: f32, position: f32, contrast: f32) -> f32 {
    let threshold = 1.0 - position;
    let width = 1.0 - contrast;
    if width <= 0.0 {
        return if x >= threshold { 1.0 } else { 0.0 };
    }
    clamp01((x - threshold) / width + 0.5)
}

/// The histogram scan node.
pub static HISTOGRAM_SCAN: NodeDef = NodeDef {
    id: "histogram_scan",
    discontinuity: Some(Discontinuity::moving("full contrast makes a step")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Histogram scan",
    category: crate::node::Category::Color,
    doc: "Turns a gradient or a noise into a mask: values around `1 - position` become a ramp \
          `1 - contrast` wide, `clamp((x - (1 - position)) / (1 - contrast) + 0.5, 0, 1)`; raising \
          `position` lets more of the input through, raising `contrast` sharpens the edge (a step at 1).",
    params: &[
        float("position", "How much of the input passes: 0 almost none, 1 almost all.", 0.5, 0.0, 1.0),
        float("contrast", "How sharp the edge is: 0 a ramp as wide as the range, 1 a step.", 0.5, 0.0, 1.0),
    ],
    inputs: ANY_VALUE,
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/histogram_scan.wgsl"),
    eval: |call| {
        let (position, contrast) = (call.float("position"), call.float("contrast"));
        per_channel(call, |x| histogram_scan(x, position, contrast))
    },
};

/// The histogram range node.
pub static HISTOGRAM_RANGE: NodeDef = NodeDef {
    id: "histogram_range",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Histogram range",
    category: crate::node::Category::Color,
    doc: "Squeezes values in [0, 1] into a range `range` wide, placed by `position`: \
          `position (1 - range) + range x`. 0 at position 0 keeps the darks, 1 the lights.",
    params: &[
        float("range", "Width of the output range.", 0.5, 0.0, 1.0),
        float("position", "Where that range sits: 0 at the bottom, 1 at the top.", 0.5, 0.0, 1.0),
    ],
    inputs: ANY_VALUE,
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/histogram_range.wgsl"),
    eval: |call| {
        let (range, position) = (call.float("range"), call.float("position"));
        per_channel(call, |x| position * (1.0 - range) + range * x)
    },
};
