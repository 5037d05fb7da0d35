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
    work: crate::node::Work::ONE,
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

/// The directional warp node.
pub static DIRECTIONAL_WARP: NodeDef = NodeDef {
    id: "directional_warp",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Directional warp",
    category: crate::node::Category::Transform,
    doc: "Pushes `source` along one direction by an amount that varies: evaluates it at \
          `p + strength intensity(p) (cos angle, sin angle, 0)`, so where `intensity` is high the \
          texture slides further (streaks, wood grain flow, wind-blown sand). 0 intensity leaves it.",
    params: &[
        float("strength", "How far a point moves where intensity is 1, in texture units.", 0.05, -100.0, 100.0)
            .soft(0.0, 0.3),
        float("angle", "Direction, in degrees anticlockwise from +x.", 0.0, -360.0, 360.0),
    ],
    inputs: &[
        InputDef {
            name: "source",
            doc: "The field to push.",
            ty: InputType::Any,
            sampling: Sampling::Field(Taps::Fixed(1)),
            default: InputDefault::Required(0.0),
        },
        required_in("intensity", "How far each point moves, evaluated at the original point.", ValueType::Scalar, 0.0),
    ],
    outputs: &[OutputDef { name: "value", doc: "`source` at the pushed point.", ty: OutputType::Widest(&["source"]) }],
    wgsl: include_str!("../../../../shaders/nodes/directional_warp.wgsl"),
    eval: |call| {
        let s = call.float("strength");
        let a = call.float("angle").to_radians();
        let (dy, dx) = a.sin_cos();
        let intensity = call.take("intensity");
        let b = call.batch();
        let k = intensity.channel(0);
        let qx = b.p[0].iter().zip(k).map(|(p, k)| p + s * k * dx).collect();
        let qy = b.p[1].iter().zip(k).map(|(p, k)| p + s * k * dy).collect();
        let v = call.sample("source", &b.with_points([qx, qy, b.p[2].clone()]));
        call.set_out(0, v);
    },
};
