//! Colour ramp: a number mapped to a colour through key colours.

use crate::kernels::smooth;
use crate::node::{choice, color_out, required_in, Discontinuity, NodeDef, ParamDef, ParamKind};
use crate::value::ValueType;

/// Interpolation modes.
pub const MODES: &[&str] = &["linear", "constant", "smooth"];

/// The ramp's colour at `v`: find k with `v_k <= v <= v_{k+1}`,
/// `t = (v - v_k) / (v_{k+1} - v_k)`, `c = (1 - t) c_k + t c_{k+1}` (this form hits the
/// stops exactly). Below the first stop or above the last, the end colour.
/// `mode`: 0 linear, 1 constant (`c_k` on `[v_k, v_{k+1})`), 2 smooth (t smoothstepped).
pub fn ramp_at(stops: &[(f32, [f32; 4])], mode: usize, v: f32) -> [f32; 4] {
    let first = stops[0];
    let last = stops[stops.len() - 1];
    if v.is_nan() || v <= first.0 {
        // Also catches NaN, which takes the first colour.
        return first.1;
    }
    if v >= last.0 {
        return last.1;
    }
    for w in stops.windows(2) {
        let ((v0, c0), (v1, c1)) = (w[0], w[1]);
        if v <= v1 && v1 > v0 {
            let mut t = (v - v0) / (v1 - v0);
            match mode {
                1 => return if v < v1 { c0 } else { c1 },
                2 => t = smooth(0, t),
                _ => {}
            }
            return [0, 1, 2, 3].map(|c| (1.0 - t) * c0[c] + t * c1[c]);
        }
    }
    last.1
}

/// The colour ramp node.
pub static COLOR_RAMP: NodeDef = NodeDef {
    id: "color_ramp",
    discontinuity: Some(Discontinuity::moving("the constant interpolation jumps at each stop")),
    buffer: None,
    label: "Colour ramp",
    category: crate::node::Category::Color,
    doc: "Maps a number to a colour through key colours `c_k` at positions `v_k`, with \
          linear, constant or smooth interpolation. Any number of stops.",
    params: &[
        ParamDef {
            name: "stops",
            doc: "The key colours: `[[position, [r, g, b, a]], ...]`, positions in [0, 1].",
            kind: ParamKind::Ramp { default: &[(0.0, [0.0, 0.0, 0.0, 1.0]), (1.0, [1.0, 1.0, 1.0, 1.0])] },
            slider: crate::node::Slider::PLAIN,
        },
        choice("interpolation", "How colours between stops are blended.", "linear", MODES),
    ],
    inputs: &[required_in("value", "The number to map.", ValueType::Scalar, 0.0)],
    outputs: &[color_out("color", "The ramp's colour.")],
    wgsl: include_str!("../../../../shaders/nodes/color_ramp.wgsl"),
    eval: |call| {
        let stops = call.ramp("stops");
        let mode = call.choice("interpolation");
        let v = call.take("value");
        let mut out = call.out(0).channels_mut();
        for (i, &x) in v.channel(0).iter().enumerate() {
            let c = ramp_at(stops, mode, x);
            for ch in 0..4 {
                out[ch][i] = c[ch];
            }
        }
    },
};
