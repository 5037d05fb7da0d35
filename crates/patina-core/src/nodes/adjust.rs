//! Tone adjustments on any type: invert and levels (colour alpha is left alone).

use crate::eval::Eval;
use crate::kernels::clamp01;
use crate::node::{float, Discontinuity, InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, Sampling};
use crate::value::ValueType;

pub(crate) const ANY_VALUE: &[InputDef] = &[InputDef {
    name: "value",
    doc: "A number, vector or colour.",
    ty: InputType::Any,
    sampling: Sampling::Value,
    default: InputDefault::Required(0.0),
}];

pub(crate) const SAME_OUT: &[OutputDef] =
    &[OutputDef { name: "value", doc: "The adjusted value.", ty: OutputType::Widest(&["value"]) }];

/// Applies `f` to every channel of input `value` except a colour's alpha.
pub(crate) fn per_channel(call: &mut Eval<'_>, f: impl Fn(f32) -> f32) {
    let v = call.take("value");
    let ty = v.ty();
    let tone = if ty == ValueType::Color { 3 } else { ty.channels() };
    let out = call.out(0);
    for c in 0..ty.channels() {
        for (o, x) in out.channel_mut(c).iter_mut().zip(v.channel(c)) {
            *o = if c < tone { f(*x) } else { *x };
        }
    }
}

/// The invert node.
pub static INVERT: NodeDef = NodeDef {
    id: "invert",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Invert",
    category: crate::node::Category::Color,
    doc: "`1 - x` per channel (a colour keeps its alpha).",
    params: &[],
    inputs: ANY_VALUE,
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/invert.wgsl"),
    eval: |call| per_channel(call, |x| 1.0 - x),
};

/// Levels: `t = clamp((x - in_black) / (in_white - in_black), 0, 1)^(1 / gamma)`, then
/// `out_black + t (out_white - out_black)`.
pub fn levels(x: f32, in_black: f32, in_white: f32, gamma: f32, out_black: f32, out_white: f32) -> f32 {
    let span = in_white - in_black;
    let t = if span == 0.0 {
        if x < in_black {
            0.0
        } else {
            1.0
        }
    } else {
        clamp01((x - in_black) / span)
    };
    let t = if t <= 0.0 { 0.0 } else { t.powf(1.0 / gamma) };
    out_black + t * (out_white - out_black)
}

/// The levels node.
pub static LEVELS: NodeDef = NodeDef {
    id: "levels",
    discontinuity: Some(Discontinuity::moving("equal input black and white make a step")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Levels",
    category: crate::node::Category::Color,
    doc: "Photo-editor levels per channel: `t = clamp((x - in_black) / (in_white - in_black), 0, 1)^(1 / gamma)`, \
          output `out_black + t (out_white - out_black)` (a colour keeps its alpha).",
    params: &[
        float("in_black", "Input value mapped to out_black.", 0.0, -1.0e3, 1.0e3).soft(0.0, 1.0),
        float("in_white", "Input value mapped to out_white.", 1.0, -1.0e3, 1.0e3).soft(0.0, 1.0),
        float("gamma", "Mid-tone curve; above 1 brightens.", 1.0, 0.01, 100.0).soft(0.1, 10.0).log(),
        float("out_black", "Darkest output.", 0.0, -1.0e3, 1.0e3).soft(0.0, 1.0),
        float("out_white", "Brightest output.", 1.0, -1.0e3, 1.0e3).soft(0.0, 1.0),
    ],
    inputs: ANY_VALUE,
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/levels.wgsl"),
    eval: |call| {
        let (ib, iw, g) = (call.float("in_black"), call.float("in_white"), call.float("gamma"));
        let (ob, ow) = (call.float("out_black"), call.float("out_white"));
        per_channel(call, |x| levels(x, ib, iw, g, ob, ow));
    },
};
