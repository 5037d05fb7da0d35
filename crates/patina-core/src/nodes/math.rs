//! Maths on numbers: the `math` operator node, clamp, remap, smoothstep, and a generic mix.

use crate::eval::Eval;
use crate::kernels::{clamp01, floor_i, lerp, smooth};
use crate::node::{
    choice, float, scalar_in, scalar_out, Discontinuity, InputDef, InputDefault, InputType, NodeDef, Options,
    OutputDef, OutputType, Sampling,
};

crate::options! {
    /// The operators of the `math` node.
    pub enum Op {
        /// `a + b`.
        Add = "add",
        /// `a - b`.
        Subtract = "subtract",
        /// `a b`.
        Multiply = "multiply",
        /// `a / b` (0 where b is 0).
        Divide = "divide",
        /// The smaller.
        Minimum = "minimum",
        /// The larger.
        Maximum = "maximum",
        /// `a^b` (0 for a base <= 0).
        Power = "power",
        /// Floored `a mod b` (0 where b is 0).
        Modulo = "modulo",
        /// `|a|`.
        Absolute = "absolute",
        /// `sin a`.
        Sine = "sine",
        /// `cos a`.
        Cosine = "cosine",
        /// `floor a`.
        Floor = "floor",
        /// `a - floor a`.
        Fract = "fract",
        /// `sqrt a` (0 for a < 0).
        Sqrt = "sqrt",
    }
}

/// The operators of the `math` node, by name.
pub const OPS: &[&str] = Op::NAMES;

/// `op(a, b)`, with every domain rule spelled out so that the CPU and WGSL agree:
/// division and modulo by 0 give 0; `power` of a negative or zero base gives 0;
/// `sqrt` of a negative gives 0; modulo is floored (`a - b floor(a / b)`).
#[inline(always)]
pub fn apply(op: Op, a: f32, b: f32) -> f32 {
    match op {
        Op::Add => a + b,
        Op::Subtract => a - b,
        Op::Multiply => a * b,
        Op::Divide => {
            if b == 0.0 {
                0.0
            } else {
                a / b
            }
        }
        Op::Minimum => a.min(b),
        Op::Maximum => a.max(b),
        Op::Power => {
            if a <= 0.0 {
                0.0
            } else {
                a.powf(b)
            }
        }
        Op::Modulo => {
            if b == 0.0 {
                0.0
            } else {
                a - b * (a / b).floor()
            }
        }
        Op::Absolute => a.abs(),
        Op::Sine => a.sin(),
        Op::Cosine => a.cos(),
        Op::Floor => floor_i(a) as f32,
        Op::Fract => a - floor_i(a) as f32,
        Op::Sqrt => a.max(0.0).sqrt(),
    }
}

fn binary(call: &mut Eval<'_>, f: impl Fn(f32, f32) -> f32) {
    let (a, b) = (call.take("a"), call.take("b"));
    for ((o, x), y) in call.out(0).channel_mut(0).iter_mut().zip(a.channel(0)).zip(b.channel(0)) {
        *o = f(*x, *y);
    }
}

/// The math node.
pub static MATH: NodeDef = NodeDef {
    id: "math",
    discontinuity: Some(Discontinuity::moving("floor, fract and modulo jump at whole numbers")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Math",
    category: crate::node::Category::Math,
    doc: "`op(a, b)` on numbers. One-argument operators (absolute, sine, cosine, floor, \
          fract, sqrt) ignore b. Division or modulo by 0 gives 0; power of a base <= 0 \
          gives 0; sqrt of a negative gives 0; modulo is floored.",
    params: &[
        choice("op", "The operator.", "add", OPS),
        float("a", "`a` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
        float("b", "`b` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
    ],
    inputs: &[scalar_in("a", "First operand."), scalar_in("b", "Second operand.")],
    outputs: &[scalar_out("value", "The result.")],
    wgsl: include_str!("../../../../shaders/nodes/math.wgsl"),
    eval: |call| {
        let op = call.option::<Op>("op");
        binary(call, |a, b| apply(op, a, b));
    },
};

/// The clamp node.
pub static CLAMP: NodeDef = NodeDef {
    id: "clamp",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Clamp",
    category: crate::node::Category::Math,
    doc: "`min(max(value, min), max)`.",
    params: &[
        float("value", "`value` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("min", "Lower bound.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("max", "Upper bound.", 1.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
    ],
    inputs: &[scalar_in("value", "The number to clamp.")],
    outputs: &[scalar_out("value", "The clamped number.")],
    wgsl: include_str!("../../../../shaders/nodes/clamp.wgsl"),
    eval: |call| {
        let (lo, hi) = (call.float("min"), call.float("max"));
        let v = call.take("value");
        for (o, x) in call.out(0).channel_mut(0).iter_mut().zip(v.channel(0)) {
            *o = x.max(lo).min(hi);
        }
    },
};

/// The remap node.
pub static REMAP: NodeDef = NodeDef {
    id: "remap",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Remap",
    category: crate::node::Category::Math,
    doc: "Maps `[from_min, from_max]` linearly onto `[to_min, to_max]`: \
          `t = (value - from_min) / (from_max - from_min)` (0 when the range is empty), \
          optionally clamped to [0, 1], then `to_min + t (to_max - to_min)`.",
    params: &[
        float("value", "`value` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("from_min", "Start of the input range.", -1.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
        float("from_max", "End of the input range.", 1.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
        float("to_min", "Start of the output range.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("to_max", "End of the output range.", 1.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        crate::node::flag("clamp", "Clamp to the output range.", true),
    ],
    inputs: &[scalar_in("value", "The number to remap.")],
    outputs: &[scalar_out("value", "The remapped number.")],
    wgsl: include_str!("../../../../shaders/nodes/remap.wgsl"),
    eval: |call| {
        let (a, b) = (call.float("from_min"), call.float("from_max"));
        let (c, d) = (call.float("to_min"), call.float("to_max"));
        let clamp = call.flag("clamp");
        let v = call.take("value");
        let span = b - a;
        for (o, x) in call.out(0).channel_mut(0).iter_mut().zip(v.channel(0)) {
            let mut t = if span == 0.0 { 0.0 } else { (x - a) / span };
            if clamp {
                t = clamp01(t);
            }
            *o = lerp(c, d, t);
        }
    },
};

/// The smoothstep node.
pub static SMOOTHSTEP: NodeDef = NodeDef {
    id: "smoothstep",
    discontinuity: Some(Discontinuity::moving("equal edges make a step")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Smoothstep",
    category: crate::node::Category::Math,
    doc: "`t = clamp((value - edge0) / (edge1 - edge0), 0, 1)`, then `3t^2 - 2t^3` \
          (a step at edge0 when the edges are equal).",
    params: &[
        float("value", "`value` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("edge0", "Where the output starts to rise from 0.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
        float("edge1", "Where the output reaches 1.", 1.0, -1.0e6, 1.0e6).soft(0.0, 1.0),
    ],
    inputs: &[scalar_in("value", "The number.")],
    outputs: &[scalar_out("value", "In [0, 1].")],
    wgsl: include_str!("../../../../shaders/nodes/smoothstep.wgsl"),
    eval: |call| {
        let (e0, e1) = (call.float("edge0"), call.float("edge1"));
        let v = call.take("value");
        for (o, x) in call.out(0).channel_mut(0).iter_mut().zip(v.channel(0)) {
            *o = if e1 == e0 {
                if *x < e0 {
                    0.0
                } else {
                    1.0
                }
            } else {
                smooth(0, clamp01((x - e0) / (e1 - e0)))
            };
        }
    },
};

const fn any_in(name: &'static str, doc: &'static str) -> InputDef {
    InputDef { name, doc, ty: InputType::Any, sampling: Sampling::Value, default: InputDefault::Param(name) }
}

/// The mix node.
pub static MIX: NodeDef = NodeDef {
    id: "mix",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Mix",
    category: crate::node::Category::Math,
    doc: "`a + t (b - a)` per channel, on numbers, vectors or colours (the output has the \
          wider of the two input types).",
    params: &[
        float("a", "`a` when its input is not connected.", 0.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
        float("b", "`b` when its input is not connected.", 1.0, -1.0e6, 1.0e6).soft(-1.0, 1.0),
        float("t", "`t` when its input is not connected.", 0.5, -1.0e6, 1.0e6).soft(0.0, 1.0),
    ],
    inputs: &[any_in("a", "Value at t = 0."), any_in("b", "Value at t = 1."), scalar_in("t", "The blend factor.")],
    outputs: &[OutputDef { name: "value", doc: "The blend.", ty: OutputType::Widest(&["a", "b"]) }],
    wgsl: include_str!("../../../../shaders/nodes/mix.wgsl"),
    eval: |call| {
        let ty = call.output_type(0);
        let (a, b, t) = (call.take("a").convert(ty), call.take("b").convert(ty), call.take("t"));
        let out = call.out(0);
        for c in 0..ty.channels() {
            let (a, b) = (a.channel(c), b.channel(c));
            for (i, o) in out.channel_mut(c).iter_mut().enumerate() {
                *o = lerp(a[i], b[i], t.channel(0)[i]);
            }
        }
    },
};
