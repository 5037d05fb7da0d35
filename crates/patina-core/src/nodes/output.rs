//! The material output: the channels a graph produces.

use crate::node::{color_out, float, scalar_out, InputDef, InputDefault, InputType, NodeDef, Sampling};
use crate::value::ValueType;

const fn channel(name: &'static str, doc: &'static str, ty: ValueType, default: f32) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ty),
        sampling: Sampling::Value,
        default: InputDefault::Constant(default),
    }
}

/// The output node; a graph has exactly one.
pub static OUTPUT: NodeDef = NodeDef {
    id: "output",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Material output",
    category: crate::node::Category::Output,
    doc: "The material's channels. Unconnected channels take their defaults. The normal \
          channel of a bake is derived from height (see `normal_strength`).",
    params: &[float(
        "normal_strength",
        "Height scale used to derive the normal channel: the surface is `z = normal_strength * height` over the unit square.",
        0.05,
        0.0,
        1.0e3,
    )
    .soft(0.0, 0.5)],
    inputs: &[
        channel("base_color", "Albedo, linear RGBA (written to PNG as sRGB).", ValueType::Color, 0.5),
        channel("height", "Displacement along the normal, in [0, 1].", ValueType::Scalar, 0.0),
        channel("roughness", "Microfacet roughness in [0, 1].", ValueType::Scalar, 0.5),
        channel("metallic", "Metalness in [0, 1].", ValueType::Scalar, 0.0),
        channel("alpha", "Opacity in [0, 1] (cut-outs, impostors).", ValueType::Scalar, 1.0),
        channel(
            "occlusion",
            "Ambient occlusion in [0, 1], 1 where the sky is open (the R of ORM textures).",
            ValueType::Scalar,
            1.0,
        ),
    ],
    outputs: &[
        color_out("base_color", "Albedo."),
        scalar_out("height", "Height."),
        scalar_out("roughness", "Roughness."),
        scalar_out("metallic", "Metallic."),
        scalar_out("alpha", "Alpha."),
        scalar_out("occlusion", "Occlusion."),
    ],
    wgsl: include_str!("../../../../shaders/nodes/output.wgsl"),
    eval: |call| {
        for (i, name) in ["base_color", "height", "roughness", "metallic", "alpha", "occlusion"].into_iter().enumerate() {
            let v = call.take(name);
            call.set_out(i, v);
        }
    },
};
