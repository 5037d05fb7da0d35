//! Transform: re-samples its input at a scaled, rotated and translated point.

use crate::node::{
    InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, ParamDef, ParamKind, Sampling, Taps,
};

const fn vec3_param(name: &'static str, doc: &'static str, default: [f32; 3], min: f32, max: f32) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Vec3 { default, min, max } }
}

/// Rotation matrix `Rz * Ry * Rx` for Euler angles in degrees, row-major.
pub fn euler_matrix(deg: [f32; 3]) -> [[f32; 3]; 3] {
    let [a, b, c] = deg.map(f32::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    [
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ]
}

/// The transform node.
pub static TRANSFORM: NodeDef = NodeDef {
    id: "transform",
    discontinuity: None,
    buffer: None,
    label: "Transform",
    category: crate::node::Category::Transform,
    doc: "Evaluates `source` at `p' = R (s * p) + t`: scale (per axis) first, then rotate \
          (Euler degrees, X then Y then Z), then translate. Scaling by 2 makes features \
          twice as small, like doubling a frequency.",
    params: &[
        vec3_param("scale", "Per-axis scale of the point.", [1.0, 1.0, 1.0], -1.0e4, 1.0e4),
        vec3_param("rotate", "Euler angles in degrees, applied X, Y, then Z.", [0.0, 0.0, 0.0], -360.0, 360.0),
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
        let (s, t) = (call.vec3("scale"), call.vec3("translate"));
        let m = euler_matrix(call.vec3("rotate"));
        let b = call.batch();
        let n = b.len();
        let mut q = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for i in 0..n {
            let p = [b.p[0][i] * s[0], b.p[1][i] * s[1], b.p[2][i] * s[2]];
            for (r, row) in m.iter().enumerate() {
                q[r][i] = row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + t[r];
            }
        }
        let v = call.sample("source", &b.with_points(q));
        call.set_out(0, v);
    },
};
