//! Warp: a domain deformation, `w(p) = p + s t(p)`.

use crate::node::{
    float, required_in, InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, Sampling, Taps,
};
use crate::value::ValueType;

/// The warp node.
pub static WARP: NodeDef = NodeDef {
    id: "warp",
    discontinuity: None,
    buffer: None,
    label: "Warp",
    category: crate::node::Category::Transform,
    doc: "Evaluates `source` at `w(p) = p + strength * offset(p)`. A scalar offset is \
          added to all three axes (Perlin's `p + turbulence(p)`, as in his marble). Identity when \
          strength is 0.",
    params: &[float("strength", "How far points move.", 0.1, -100.0, 100.0).soft(0.0, 1.0)],
    inputs: &[
        InputDef {
            name: "source",
            doc: "The field to re-sample.",
            ty: InputType::Any,
            sampling: Sampling::Field(Taps::Fixed(1)),
            default: InputDefault::Required(0.0),
        },
        required_in("offset", "The displacement `t(p)`, evaluated at the original point.", ValueType::Vec3, 0.0),
    ],
    outputs: &[OutputDef { name: "value", doc: "`source` at the warped point.", ty: OutputType::Widest(&["source"]) }],
    wgsl: include_str!("../../../../shaders/nodes/warp.wgsl"),
    eval: |call| {
        let s = call.float("strength");
        let offset = call.take("offset");
        let b = call.batch();
        let q = [0, 1, 2].map(|c| b.p[c].iter().zip(offset.channel(c)).map(|(p, o)| p + s * o).collect());
        let v = call.sample("source", &b.with_points(q));
        call.set_out(0, v);
    },
};
