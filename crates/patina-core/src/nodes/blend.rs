//! Blend modes, as in image editors.

use crate::kernels::lerp;
use crate::node::{
    choice, color, color_out, float, scalar_in, InputDef, InputDefault, InputType, NodeDef, Options, Sampling,
};
use crate::value::ValueType;

crate::options! {
    /// The blend modes.
    pub enum Mode {
        /// The layer over the base.
        Normal = "normal",
        /// `base * layer`: darkens.
        Multiply = "multiply",
        /// `1 - (1 - base)(1 - layer)`: lightens.
        Screen = "screen",
        /// Multiply in the darks, screen in the lights (of the base).
        Overlay = "overlay",
        /// `base + layer`, clamped.
        Add = "add",
        /// `base - layer`, clamped.
        Subtract = "subtract",
        /// `|base - layer|`.
        Difference = "difference",
        /// The smaller of the two.
        Darken = "darken",
        /// The larger of the two.
        Lighten = "lighten",
        /// The W3C soft light.
        SoftLight = "soft_light",
    }
}

/// The blend modes, by name.
pub const MODES: &[&str] = Mode::NAMES;

/// One channel of `mode(base, layer)`, before opacity (values in [0, 1]).
#[inline(always)]
pub fn blend_channel(mode: Mode, b: f32, l: f32) -> f32 {
    match mode {
        Mode::Multiply => b * l,
        Mode::Screen => 1.0 - (1.0 - b) * (1.0 - l),
        Mode::Overlay => {
            if b < 0.5 {
                2.0 * b * l
            } else {
                1.0 - 2.0 * (1.0 - b) * (1.0 - l)
            }
        }
        Mode::Add => (b + l).min(1.0),
        Mode::Subtract => (b - l).max(0.0),
        Mode::Difference => (b - l).abs(),
        Mode::Darken => b.min(l),
        Mode::Lighten => b.max(l),
        // The W3C compositing formula, with its sqrt branch.
        Mode::SoftLight => {
            if l <= 0.5 {
                b - (1.0 - 2.0 * l) * b * (1.0 - b)
            } else {
                let d = if b <= 0.25 { ((16.0 * b - 12.0) * b + 4.0) * b } else { b.sqrt() };
                b + (2.0 * l - 1.0) * (d - b)
            }
        }
        Mode::Normal => l,
    }
}

const fn color_in(name: &'static str, doc: &'static str) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ValueType::Color),
        sampling: Sampling::Value,
        default: InputDefault::Param(name),
    }
}

/// The blend node.
pub static BLEND: NodeDef = NodeDef {
    id: "blend",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Blend",
    category: crate::node::Category::Color,
    doc: "Composites `layer` over `base`: `rgb = base + opacity * layer.a * (mode(base, layer) - base)`; \
          the result keeps base's alpha. Modes: normal, multiply, screen, overlay, add, \
          subtract, difference, darken, lighten, soft light.",
    params: &[
        choice("mode", "The blend mode.", "normal", MODES),
        color("base", "`base` when its input is not connected.", [0.5, 0.5, 0.5, 1.0]),
        color("layer", "`layer` when its input is not connected.", [1.0, 1.0, 1.0, 1.0]),
        float("opacity", "`opacity` when its input is not connected.", 1.0, 0.0, 1.0),
    ],
    inputs: &[
        color_in("base", "The lower layer."),
        color_in("layer", "The upper layer."),
        scalar_in("opacity", "How much of the blended result is used."),
    ],
    outputs: &[color_out("color", "The composite.")],
    wgsl: include_str!("../../../../shaders/nodes/blend.wgsl"),
    eval: |call| {
        let mode = call.option::<Mode>("mode");
        let (base, layer, opacity) = (call.take("base"), call.take("layer"), call.take("opacity"));
        let out = call.out(0);
        for c in 0..3 {
            let (b, l) = (base.channel(c), layer.channel(c));
            for (i, o) in out.channel_mut(c).iter_mut().enumerate() {
                let t = opacity.channel(0)[i] * layer.channel(3)[i];
                *o = lerp(b[i], blend_channel(mode, b[i], l[i]), t);
            }
        }
        out.channel_mut(3).copy_from_slice(base.channel(3));
    },
};
