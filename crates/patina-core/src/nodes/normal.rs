//! Normal from height: finite differences of a height field.

use crate::kernels::normal::normal_from_slopes;
use crate::node::{color_out, float, vec3_out, InputDef, InputDefault, InputType, NodeDef, Sampling, Taps};
use crate::value::ValueType;

/// The normal-from-height node.
pub static NORMAL_FROM_HEIGHT: NodeDef = NodeDef {
    id: "normal_from_height",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Normal from height",
    category: crate::node::Category::Transform,
    doc: "The normal of the surface `z = strength * height(p)`, from central differences \
          `eps` apart in x and y: `normalize(-strength dh/dx, -strength dh/dy, 1)`. Also as a \
          colour encoded `0.5 + 0.5 n` (a tangent-space normal map, +y = +v).",
    params: &[
        float("strength", "Height scale: larger tilts the normals more.", 0.05, 0.0, 1.0e3).soft(0.0, 0.5),
        float("eps", "Finite-difference step.", 0.001, 1.0e-6, 1.0).soft(0.0001, 0.01).log(),
    ],
    inputs: &[InputDef {
        name: "height",
        doc: "The height field, re-sampled around each point.",
        ty: InputType::Fixed(ValueType::Scalar),
        sampling: Sampling::Field(Taps::Fixed(4)),
        default: InputDefault::Required(0.0),
    }],
    outputs: &[vec3_out("normal", "The unit normal."), color_out("color", "`0.5 + 0.5 n`, alpha 1.")],
    wgsl: include_str!("../../../../shaders/nodes/normal_from_height.wgsl"),
    eval: |call| {
        let (strength, eps) = (call.float("strength"), call.float("eps"));
        let (dx, dy) = call.batch().slopes(eps, |b| call.sample("height", b).channel(0).to_vec());
        let normals: Vec<[f32; 3]> = dx.iter().zip(&dy).map(|(x, y)| normal_from_slopes(*x, *y, strength)).collect();
        for c in 0..3 {
            for (i, n) in normals.iter().enumerate() {
                call.out(0).channel_mut(c)[i] = n[c];
                call.out(1).channel_mut(c)[i] = 0.5 + 0.5 * n[c];
            }
        }
        call.out(1).channel_mut(3).fill(1.0);
    },
};
