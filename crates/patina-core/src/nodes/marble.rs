//! Marble: sine stripes along x deformed by turbulence, wood's classic companion.

use super::fractal::{Combine, Fractal};
use crate::node::{color, color_out, float, int, scalar_out, seed, NodeDef};
use std::f32::consts::TAU;

/// The marble node.
pub static MARBLE: NodeDef = NodeDef {
    id: "marble",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Marble",
    category: crate::node::Category::Pattern,
    doc: "Marble veins: `r = 0.5 (1 + sin(2 pi frequency (p.x + amount * turbulence(p))))`, \
          colour `mix(vein, base, r)`.",
    params: &[
        float("frequency", "Stripes per unit along x.", 3.0, 0.0, 1.0e4).soft(0.5, 20.0).log(),
        float("amount", "How strongly turbulence bends the stripes.", 0.6, 0.0, 10.0).soft(0.0, 2.0),
        float("wavelength", "Wavelength of the turbulence's first octave.", 0.35, 1.0e-4, 1.0e4).soft(0.01, 2.0).log(),
        int("octaves", "Octaves of turbulence.", 6, 1, 16),
        seed(),
        color("vein", "Colour of the veins (r = 0).", [0.18, 0.2, 0.24, 1.0]),
        color("base", "Colour of the stone (r = 1).", [0.92, 0.9, 0.86, 1.0]),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The marble colour."), scalar_out("veins", "`r`, in [0, 1].")],
    wgsl: include_str!("../../../../shaders/nodes/marble.wgsl"),
    eval: |call| {
        let f = Fractal::turbulence(call.int("octaves"), call.float("wavelength"), call.seed("seed"));
        let (freq, amount) = (call.float("frequency"), call.float("amount"));
        let b = call.batch();
        let t = f.eval(b, Combine::Abs, None);
        let r: Vec<f32> =
            (0..call.len()).map(|i| 0.5 * (1.0 + (TAU * freq * (b.p[0][i] + amount * t[i])).sin())).collect();
        super::mix_colors(call, 0, call.color("vein"), call.color("base"), &r);
        call.out(1).channel_mut(0).copy_from_slice(&r);
    },
};
