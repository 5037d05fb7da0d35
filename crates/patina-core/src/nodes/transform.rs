//! Transform: re-samples its input at a scaled, rotated and translated point.

use glam::Vec3;

use crate::node::{
    InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, ParamDef, ParamKind, Sampling, Slider, Taps,
};

const fn vec3_param(name: &'static str, doc: &'static str, default: [f32; 3], min: f32, max: f32) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Vec3 { default, min, max }, slider: Slider::PLAIN }
}

/// The transform node.
pub static TRANSFORM: NodeDef = NodeDef {
    id: "transform",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Transform",
    category: crate::node::Category::Transform,
    doc: "Evaluates `source` at `p' = R (s * p) + t`: scale (per axis) first, then rotate \
          (Euler degrees, X then Y then Z), then translate. Scaling by 2 makes features \
          twice as small, like doubling a frequency.",
    params: &[
        vec3_param("scale", "Per-axis scale of the point.", [1.0, 1.0, 1.0], -1.0e4, 1.0e4),
        ParamDef {
            name: "rotate",
            doc: "Euler angles in degrees, applied X, Y, then Z.",
            kind: ParamKind::Rotation { default: [0.0, 0.0, 0.0] },
            slider: crate::node::Slider::PLAIN,
        },
        vec3_param("translate", "Offset added last.", [0.0, 0.0, 0.0], -1.0e4, 1.0e4),
    ],
    inputs: &[InputDef {
        name: "source",
        doc: "The field to re-sample.",
        ty: InputType::Any,
        sampling: Sampling::Field(Taps::Fixed(1)),
        default: InputDefault::Required(0.0),
    }],
    outputs: &[OutputDef {
        name: "value",
        doc: "`source` at the transformed point.",
        ty: OutputType::Widest(&["source"]),
    }],
    wgsl: include_str!("../../../../shaders/nodes/transform.wgsl"),
    eval: |call| {
        let (s, t) = (Vec3::from(call.vec3("scale")), Vec3::from(call.vec3("translate")));
        // Built once by `compile`; the WGSL twin reads the same matrix.
        let m = call.rotation("rotate");
        let b = call.batch();
        let n = b.len();
        let mut q = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for i in 0..n {
            let p = m * (Vec3::new(b.p[0][i], b.p[1][i], b.p[2][i]) * s) + t;
            for (c, v) in q.iter_mut().zip(p.to_array()) {
                c[i] = v;
            }
        }
        let v = call.sample("source", &b.with_points(q));
        call.set_out(0, v);
    },
};
