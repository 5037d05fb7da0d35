//! Axial rings: concentric cylinders around the z axis.

use crate::node::{float, scalar_out, NodeDef, ParamDef, ParamKind};
use std::f32::consts::TAU;

/// The rings node.
pub static RINGS: NodeDef = NodeDef {
    id: "rings",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Axial rings",
    category: crate::node::Category::Pattern,
    doc: "Concentric rings around an axis parallel to z: `r = length(p.xy - center.xy)`, \
          `value = 0.5 + 0.5 cos(2 pi frequency r)`.",
    params: &[
        float("frequency", "Rings per unit of radius.", 8.0, 0.0, 1.0e4).soft(1.0, 40.0).log(),
        ParamDef {
            name: "center",
            doc: "A point on the axis.",
            kind: ParamKind::Vec3 { default: [0.5, 0.5, 0.0], min: -1.0e4, max: 1.0e4 },
            slider: crate::node::Slider::PLAIN,
        },
    ],
    inputs: &[],
    outputs: &[scalar_out("value", "In [0, 1]; 1 on the axis.")],
    wgsl: include_str!("../../../../shaders/nodes/rings.wgsl"),
    eval: |call| {
        let f = call.float("frequency");
        let c = call.vec3("center");
        let p = &call.batch().p;
        for (i, o) in call.out(0).channel_mut(0).iter_mut().enumerate() {
            let (dx, dy) = (p[0][i] - c[0], p[1][i] - c[1]);
            let r = (dx * dx + dy * dy).sqrt();
            *o = 0.5 + 0.5 * (TAU * f * r).cos();
        }
    },
};
