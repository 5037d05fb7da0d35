//! Wood: concentric rings deformed by turbulence (Perlin 1985).

use super::fractal::{Combine, Fractal};
use crate::node::{color, color_out, float, int, scalar_out, seed, NodeDef, ParamDef, ParamKind};
use std::f32::consts::TAU;

/// The wood node.
pub static WOOD: NodeDef = NodeDef {
    id: "wood",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Wood",
    category: crate::node::Category::Pattern,
    doc: "Wood grain seen across the trunk: concentric rings around `center`, bent by \
          turbulence so they wander like real growth rings (Perlin 1985). With \
          `q = p + amount * turbulence(p)`, `r = 0.5 (1 + sin(2 pi rings length(q.xy - center.xy)))` \
          blends `dark` (r = 0) to `light` (r = 1).",
    params: &[
        float("rings", "Rings per unit of radius.", 12.0, 0.0, 1.0e4).soft(1.0, 40.0).log(),
        ParamDef {
            name: "center",
            doc: "A point on the trunk's axis (parallel to z).",
            kind: ParamKind::Vec3 { default: [0.5, 0.5, 0.0], min: -1.0e4, max: 1.0e4 },
            slider: crate::node::Slider::PLAIN,
        },
        float("amount", "How strongly turbulence bends the rings.", 0.08, 0.0, 10.0).soft(0.0, 2.0),
        float("wavelength", "Wavelength of the turbulence's first octave.", 0.3, 1.0e-4, 1.0e4).soft(0.01, 2.0).log(),
        int("octaves", "Octaves of turbulence.", 4, 1, 16),
        seed(),
        color("dark", "Colour of the late wood (r = 0).", [0.22, 0.09, 0.03, 1.0]),
        color("light", "Colour of the early wood (r = 1).", [0.62, 0.36, 0.16, 1.0]),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The wood colour."), scalar_out("rings", "`r`, in [0, 1].")],
    wgsl: include_str!("../../../../shaders/nodes/wood.wgsl"),
    eval: |call| {
        let f = Fractal::turbulence(call.int("octaves"), call.float("wavelength"), call.seed("seed"));
        let (rings, amount, c) = (call.float("rings"), call.float("amount"), call.vec3("center"));
        let b = call.batch();
        let t = f.eval(b, Combine::Abs, None);
        let r: Vec<f32> = (0..call.len())
            .map(|i| {
                let dx = b.p[0][i] + amount * t[i] - c[0];
                let dy = b.p[1][i] + amount * t[i] - c[1];
                0.5 * (1.0 + (TAU * rings * (dx * dx + dy * dy).sqrt()).sin())
            })
            .collect();
        super::mix_colors(call, 0, call.color("dark"), call.color("light"), &r);
        call.out(1).channel_mut(0).copy_from_slice(&r);
    },
};
