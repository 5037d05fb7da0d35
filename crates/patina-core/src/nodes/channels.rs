//! Splitting a colour into channels and combining channels into a colour or vector.

use crate::node::{color_out, float, required_in, scalar_in, scalar_out, vec3_out, NodeDef};
use crate::value::ValueType;

/// The split node.
pub static SPLIT: NodeDef = NodeDef {
    id: "split",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Split channels",
    category: crate::node::Category::Color,
    doc: "A colour's r, g, b, a as numbers (a vector wired in gives x, y, z and a = 1).",
    params: &[],
    inputs: &[required_in("color", "The colour or vector to split.", ValueType::Color, 0.0)],
    outputs: &[
        scalar_out("r", "Red, or x."),
        scalar_out("g", "Green, or y."),
        scalar_out("b", "Blue, or z."),
        scalar_out("a", "Alpha."),
    ],
    wgsl: include_str!("../../../../shaders/nodes/split.wgsl"),
    eval: |call| {
        let c = call.take("color");
        for ch in 0..4 {
            call.out(ch).channel_mut(0).copy_from_slice(c.channel(ch));
        }
    },
};

/// The combine node.
pub static COMBINE: NodeDef = NodeDef {
    id: "combine",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Combine channels",
    category: crate::node::Category::Color,
    doc: "Builds a colour `(r, g, b, a)` and a vector `(r, g, b)` from four numbers.",
    params: &[
        float("r", "`r` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("g", "`g` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("b", "`b` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("a", "`a` when its input is not connected.", 1.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
    ],
    inputs: &[
        scalar_in("r", "Red, or x."),
        scalar_in("g", "Green, or y."),
        scalar_in("b", "Blue, or z."),
        scalar_in("a", "Alpha."),
    ],
    outputs: &[color_out("color", "`(r, g, b, a)`."), vec3_out("vector", "`(r, g, b)`.")],
    wgsl: include_str!("../../../../shaders/nodes/combine.wgsl"),
    eval: |call| {
        let parts = ["r", "g", "b", "a"].map(|n| call.take(n));
        for (ch, p) in parts.iter().enumerate() {
            call.out(0).channel_mut(ch).copy_from_slice(p.channel(0));
            if ch < 3 {
                call.out(1).channel_mut(ch).copy_from_slice(p.channel(0));
            }
        }
    },
};
