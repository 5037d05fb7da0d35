//! A subgraph's interface and the reroute point: nodes that pass a value through.
//!
//! In a graph used as a subgraph (see [`crate::subgraph`]), each `graph_input*` node is
//! one input port of the instance (named by the node's id) and each `graph_output` one
//! output port. Opened on its own, an input gives its `default`. `compile` resolves
//! these nodes (and reroutes) to what they pass through, so they cost nothing.

use crate::node::{
    color, float, InputDef, InputDefault, InputType, NodeDef, OutputDef, OutputType, ParamDef, ParamKind, Sampling,
    Slider,
};
use crate::value::ValueType;

const DOC: ParamDef = ParamDef {
    name: "doc",
    doc: "What the input means, shown on the instance's port.",
    kind: ParamKind::Text,
    slider: Slider::PLAIN,
};

const fn value_in(ty: ValueType) -> InputDef {
    InputDef {
        name: "value",
        doc: "What an instance wires into this port (inside the subgraph, nothing: the default).",
        ty: InputType::Fixed(ty),
        sampling: Sampling::Value,
        default: InputDefault::Param("default"),
    }
}

fn pass(call: &mut crate::eval::Eval<'_>) {
    let v = call.take("value");
    call.set_out(0, v);
}

/// A number input of a subgraph.
pub static GRAPH_INPUT: NodeDef = NodeDef {
    id: "graph_input",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Graph input (number)",
    category: crate::node::Category::Graph,
    doc: "An input port of this graph when it is used as a subgraph, named by this node's id. \
          Gives what the instance wires in, or `default`.",
    params: &[float("default", "The value when nothing is wired in.", 0.0, -1.0e6, 1.0e6).soft(0.0, 1.0), DOC],
    inputs: &[value_in(ValueType::Scalar)],
    outputs: &[OutputDef { name: "value", doc: "The input.", ty: OutputType::Fixed(ValueType::Scalar) }],
    wgsl: include_str!("../../../../shaders/nodes/passthrough.wgsl"),
    eval: pass,
};

/// A colour input of a subgraph.
pub static GRAPH_INPUT_COLOR: NodeDef = NodeDef {
    id: "graph_input_color",
    label: "Graph input (colour)",
    doc: "A colour input port of this graph when it is used as a subgraph, named by this node's \
          id. Gives what the instance wires in, or `default`.",
    params: &[color("default", "The colour when nothing is wired in.", [0.5, 0.5, 0.5, 1.0]), DOC],
    inputs: &[value_in(ValueType::Color)],
    outputs: &[OutputDef { name: "value", doc: "The input.", ty: OutputType::Fixed(ValueType::Color) }],
    ..GRAPH_INPUT
};

/// A vector input of a subgraph.
pub static GRAPH_INPUT_VECTOR: NodeDef = NodeDef {
    id: "graph_input_vector",
    label: "Graph input (vector)",
    doc: "A vector input port of this graph when it is used as a subgraph (an offset, a \
          direction), named by this node's id. Gives what the instance wires in, or `default`.",
    params: &[
        ParamDef {
            name: "default",
            doc: "The vector when nothing is wired in.",
            kind: ParamKind::Vec3 { default: [0.0, 0.0, 0.0], min: -1.0e6, max: 1.0e6 },
            slider: Slider::PLAIN,
        },
        DOC,
    ],
    inputs: &[value_in(ValueType::Vec3)],
    outputs: &[OutputDef { name: "value", doc: "The input.", ty: OutputType::Fixed(ValueType::Vec3) }],
    ..GRAPH_INPUT
};

const ANY_IN: InputDef = InputDef {
    name: "value",
    doc: "What passes through.",
    ty: InputType::Any,
    sampling: Sampling::Value,
    default: InputDefault::Required(0.0),
};

/// An output of a subgraph.
pub static GRAPH_OUTPUT: NodeDef = NodeDef {
    id: "graph_output",
    label: "Graph output",
    doc: "An output port of this graph when it is used as a subgraph, named by this node's id: \
          what is wired into it comes out of the instance. A graph without a material output \
          previews its first output as its colour.",
    params: &[],
    inputs: &[ANY_IN],
    outputs: &[OutputDef { name: "value", doc: "The value wired in.", ty: OutputType::Widest(&["value"]) }],
    ..GRAPH_INPUT
};

/// A reroute point: a bend in a wire, to tidy a canvas.
pub static REROUTE: NodeDef = NodeDef {
    id: "reroute",
    label: "Reroute",
    doc: "A point a wire passes through, to route it around other nodes. Changes nothing and costs nothing.",
    params: &[],
    inputs: &[InputDef { doc: "The wire.", ..ANY_IN }],
    outputs: &[OutputDef { name: "value", doc: "The same wire.", ty: OutputType::Widest(&["value"]) }],
    ..GRAPH_INPUT
};
