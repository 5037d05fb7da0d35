//! Constants: a number, a colour, a vector.

use crate::eval::Eval;
use crate::node::{color, color_out, float, scalar_out, vec3_out, NodeDef, ParamDef, ParamKind};

/// A constant number.
pub static VALUE: NodeDef = NodeDef {
    id: "value",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Value",
    category: crate::node::Category::Input,
    doc: "A constant number.",
    params: &[float("value", "The number.", 0.5, -1.0e6, 1.0e6).soft(0.0, 1.0)],
    inputs: &[],
    outputs: &[scalar_out("value", "The number.")],
    wgsl: include_str!("../../../../shaders/nodes/value.wgsl"),
    eval: |call| {
        let v = call.float("value");
        call.out(0).channel_mut(0).fill(v);
    },
};

/// A constant colour.
pub static COLOR: NodeDef = NodeDef {
    id: "color",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Colour",
    category: crate::node::Category::Input,
    doc: "A constant linear RGBA colour.",
    params: &[color("color", "The colour.", [0.5, 0.5, 0.5, 1.0])],
    inputs: &[],
    outputs: &[color_out("color", "The colour.")],
    wgsl: include_str!("../../../../shaders/nodes/color.wgsl"),
    eval: |call| {
        let c = call.color("color");
        fill(call, &c);
    },
};

/// A constant vector.
pub static VECTOR: NodeDef = NodeDef {
    id: "vector",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Vector",
    category: crate::node::Category::Input,
    doc: "A constant vector, for offsets and points.",
    params: &[ParamDef {
        name: "vector",
        doc: "The vector.",
        kind: ParamKind::Vec3 { default: [0.0, 0.0, 0.0], min: -1.0e6, max: 1.0e6 },
        slider: crate::node::Slider::PLAIN,
    }],
    inputs: &[],
    outputs: &[vec3_out("vector", "The vector.")],
    wgsl: include_str!("../../../../shaders/nodes/vector.wgsl"),
    eval: |call| {
        let v = call.vec3("vector");
        fill(call, &v);
    },
};

fn fill(call: &mut Eval<'_>, lane: &[f32]) {
    for (c, &x) in lane.iter().enumerate() {
        call.out(0).channel_mut(c).fill(x);
    }
}
