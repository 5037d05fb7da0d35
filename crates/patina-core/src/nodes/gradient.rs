//! Gradient: linear, radial, angular or diamond ramps from 0 to 1, clamped, repeated or
//! mirrored.

use crate::kernels::{clamp01, trig};
use crate::node::{choice, float, scalar_out, Discontinuity, NodeDef, Options, ParamDef, ParamKind, Slider};

crate::options! {
    /// The gradient's shape.
    pub enum Shape {
        /// Across the direction `angle`.
        Linear = "linear",
        /// Outwards from `center`.
        Radial = "radial",
        /// Around `center`.
        Angular = "angular",
        /// Outwards in a diamond (the sum of the distances along the two axes).
        Diamond = "diamond",
    }
}

crate::options! {
    /// What the gradient does beyond [0, 1].
    pub enum Repeat {
        /// Stays at 0 and 1.
        Clamp = "clamp",
        /// Starts again at 0 (a saw).
        Repeat = "repeat",
        /// Goes back down (a triangle).
        Mirror = "mirror",
    }
}

/// `t` beyond [0, 1] as `repeat` says.
pub fn repeat(t: f32, mode: Repeat) -> f32 {
    match mode {
        Repeat::Clamp => clamp01(t),
        Repeat::Repeat => t - t.floor(),
        Repeat::Mirror => {
            let u = t * 0.5;
            1.0 - ((u - u.floor()) * 2.0 - 1.0).abs()
        }
    }
}

/// The gradient node.
pub static GRADIENT: NodeDef = NodeDef {
    id: "gradient",
    discontinuity: Some(Discontinuity::moving("a repeat's wrap, and the angular gradient's seam behind its angle")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Gradient",
    category: crate::node::Category::Pattern,
    doc: "A ramp over the plane. With `q` the point relative to `center` turned by `-angle` (u \
          along the direction, v across), `t` is `0.5 + u / size` (linear: 0 to 1 over `size` \
          across `center`), `2 |q| / size` (radial: 1 at `size / 2`), `2 (|u| + |v|) / size` \
          (diamond) or `atan2(v, u) / 2pi + 0.5` (angular: once around). Beyond [0, 1] it is \
          clamped, repeated or mirrored.",
    params: &[
        choice("shape", "The ramp's shape.", "linear", Shape::NAMES),
        ParamDef {
            name: "center",
            doc: "Where the ramp is centred (radial, angular and diamond start there).",
            kind: ParamKind::Vec3 { default: [0.5, 0.5, 0.0], min: -1.0e4, max: 1.0e4 },
            slider: Slider::PLAIN,
        },
        float("angle", "The direction, in degrees anticlockwise from +x (image: left to right).", 0.0, -360.0, 360.0),
        float("size", "The distance over which the ramp goes from 0 to 1.", 1.0, 1.0e-4, 1.0e4).soft(0.05, 4.0).log(),
        choice("repeat", "What happens beyond the ramp.", "clamp", Repeat::NAMES),
    ],
    inputs: &[],
    outputs: &[scalar_out("value", "The ramp, in [0, 1].")],
    wgsl: include_str!("../../../../shaders/nodes/gradient.wgsl"),
    eval: |call| {
        let shape: Shape = call.option("shape");
        let mode: Repeat = call.option("repeat");
        let c = call.vec3("center");
        let size = call.float("size");
        let a = call.float("angle").to_radians();
        let (sin, cos) = (a.sin(), a.cos());
        let p = &call.batch().p;
        let n = call.len();
        let mut out = vec![0.0; n];
        for (i, o) in out.iter_mut().enumerate() {
            let (qx, qy) = (p[0][i] - c[0], p[1][i] - c[1]);
            let u = cos * qx + sin * qy;
            let v = cos * qy - sin * qx;
            let t = match shape {
                Shape::Linear => 0.5 + u / size,
                Shape::Radial => 2.0 * (u * u + v * v).sqrt() / size,
                Shape::Diamond => 2.0 * (u.abs() + v.abs()) / size,
                Shape::Angular => trig::atan2(v, u) / std::f32::consts::TAU + 0.5,
            };
            *o = repeat(t, mode);
        }
        call.out(0).channel_mut(0).copy_from_slice(&out);
    },
};
