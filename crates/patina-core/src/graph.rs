//! The graph model: nodes, their parameters and the wires between them.
//!
//! This is what a graph file holds and what the editor edits. It knows nothing of the
//! node library's meaning (that is [`crate::compile`]'s job), of egui or of wgpu, so it
//! can hold anything a file says, even nodes this build does not know, and lose none of it.

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

/// A node's stable id inside its graph (letters, digits, `_` and `-`). Wires name nodes
/// by this id, so it never changes once a node exists.
pub type NodeId = String;

/// A whole texture graph. Any graph can also be used inside another as a `subgraph`
/// node (see [`crate::subgraph`]): its `graph_input*` and `graph_output` nodes are the
/// instance's ports, and `params` the parameters an instance shows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Graph {
    /// What the graph makes, shown where it is offered as a subgraph.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub doc: String,
    /// Words the library's search finds the graph by (`masonry`, `brick`, `wear`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tags: Vec<String>,
    /// Exposed parameters: what an instance of this graph may set, by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub params: BTreeMap<String, Exposed>,
    /// Named sets of values for the exposed parameters (`"clean red"`, `"old soot-stained"`):
    /// what the inspector applies to an instance at once and `patina bake --values NAME`
    /// bakes. A preset sets some or all of them; the rest keep their defaults.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub presets: BTreeMap<String, Preset>,
    /// The nodes by id. A `BTreeMap` so that files are written in a stable order.
    pub nodes: BTreeMap<NodeId, Node>,
    /// Graphs embedded in this one by name, for `subgraph` nodes that name them with
    /// [`GraphRef::Embedded`]: a file that travels alone.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub subgraphs: BTreeMap<String, Graph>,
    /// Where things sit on the canvas. Kept apart from `nodes` so that moving a node
    /// is a diff in this section only and can never change the texture.
    #[serde(default, skip_serializing_if = "Layout::is_empty")]
    pub layout: Layout,
}

impl Graph {
    /// Whether `self` and `other` make the same texture as written: everything but the
    /// layout (moving a node or a frame changes nothing to compile, bake or preview).
    pub fn same_content(&self, other: &Graph) -> bool {
        self.nodes == other.nodes
            && self.subgraphs == other.subgraphs
            && self.params == other.params
            && self.presets == other.presets
            && self.tags == other.tags
            && self.doc == other.doc
    }
}

/// A preset: values for some of a graph's exposed parameters, by name.
pub type Preset = BTreeMap<String, ParamValue>;

/// The canvas's arrangement: node positions, frames and comments. Nothing here changes
/// the texture.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    /// Where each node sits.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub nodes: BTreeMap<NodeId, Position>,
    /// Titled boxes around groups of nodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<Frame>,
    /// Free text on the canvas.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<Comment>,
    /// How the graph was last looked at in the editor, so it reopens as it was left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<View>,
}

impl Layout {
    /// Whether there is nothing to write.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty() && self.frames.is_empty() && self.comments.is_empty() && self.view.is_none()
    }
}

/// The editor's previews as they were when the graph was saved. Names are the editor's
/// own (a channel, a mesh, a mapping); one it does not know keeps its default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct View {
    /// Which preview shows: `"2d"` or `"3d"`.
    pub preview: String,
    /// The material channel the 2D preview shows when no node is selected (`base_color`...).
    pub channel: String,
    /// The 2D preview's magnification.
    pub zoom: f32,
    /// How many times the 2D preview repeats the texture across: 1, 2 or 3.
    pub tiles: u32,
    /// The 3D preview's mesh (`sphere`, `plane`, ...).
    pub mesh: String,
    /// How the 3D preview maps the texture onto it (`mesh uv`, `tri-planar`, ...).
    pub mapping: String,
    /// The key light's angle around the vertical and its elevation, in degrees.
    pub light: [f32; 2],
    /// The 3D preview's background colour (linear RGB).
    pub background: [f32; 3],
}

impl Default for View {
    fn default() -> View {
        View {
            preview: "2d".into(),
            channel: "base_color".into(),
            zoom: 1.0,
            tiles: 1,
            mesh: "sphere".into(),
            mapping: "mesh uv".into(),
            light: [51.6, 45.8],
            background: [0.03, 0.035, 0.04],
        }
    }
}

/// A titled, coloured box on the canvas. The nodes inside it move with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// The title drawn at its top.
    pub title: String,
    /// Top-left corner.
    pub x: f32,
    /// Top-left corner.
    pub y: f32,
    /// Width in canvas units.
    pub width: f32,
    /// Height in canvas units.
    pub height: f32,
    /// sRGB colour of its fill and title bar.
    #[serde(default = "Frame::default_color")]
    pub color: [u8; 3],
}

impl Frame {
    /// The colour of a new frame.
    pub fn default_color() -> [u8; 3] {
        [70, 80, 100]
    }
}

/// A note on the canvas.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comment {
    /// The note (several lines allowed).
    pub text: String,
    /// Top-left corner.
    pub x: f32,
    /// Top-left corner.
    pub y: f32,
}

/// Which graph a `subgraph` node instances.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum GraphRef {
    /// A graph file, relative to the folder of the graph that uses it (or absolute).
    File(String),
    /// A graph of the library by name: `graphs/library/<name>.ron` shipped with Patina,
    /// or `<name>.ron` in a library folder of the user's.
    Library(String),
    /// A graph in the `subgraphs` section of this file (or of a graph around it).
    Embedded(String),
}

impl fmt::Display for GraphRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GraphRef::File(p) => write!(f, "file `{p}`"),
            GraphRef::Library(n) => write!(f, "library graph `{n}`"),
            GraphRef::Embedded(n) => write!(f, "embedded graph `{n}`"),
        }
    }
}

/// A parameter a graph exposes to its instances: setting it on an instance sets every
/// inner parameter it binds. Its kind (number, integer, choice, colour...) is the kind of
/// the parameters it binds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exposed {
    /// What it changes, for the inspector's tooltip.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub doc: String,
    /// The inner parameters it sets, written `"node.parameter"` (at least one; all of one kind).
    pub bind: Vec<String>,
    /// The value an instance that does not set it gets; `None`: the first bound
    /// parameter's value inside the graph.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default: Option<ParamValue>,
    /// Smallest value an instance may set (numbers), within the inner parameter's range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Largest value an instance may set (numbers), within the inner parameter's range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Whole numbers only (a count: rows, columns, sides), though the inner parameter is a
    /// number with fractions: the inspector steps it by 1.
    #[serde(default, skip_serializing_if = "is_false")]
    pub integer: bool,
}

/// One node: its type, its parameter values and what feeds its inputs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    /// The stable type id from the node library, for example `"gradient_noise_3d"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// For a `subgraph` node: the graph it instances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub graph: Option<GraphRef>,
    /// Parameter values by stable parameter name. Missing parameters take their default.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub params: BTreeMap<String, ParamValue>,
    /// Wires into this node: input port name -> the output that feeds it.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub inputs: BTreeMap<String, Source>,
    /// Muted (bypassed): the node passes its first input that fits each output through, as
    /// if it were not there (written only when set).
    #[serde(default, skip_serializing_if = "is_false")]
    pub muted: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A node's place on the canvas, in canvas units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Position {
    /// Horizontal position.
    pub x: f32,
    /// Vertical position.
    pub y: f32,
}

/// The upstream end of a wire: a node and one of its outputs. Written `"node"` for the
/// node's first output or `"node.output"` for a named one.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Source {
    /// The node the wire comes from.
    pub node: NodeId,
    /// The output port; `None` means the node's first output.
    pub output: Option<String>,
}

impl Source {
    /// A wire from `node`'s first output.
    pub fn node(node: &str) -> Source {
        Source { node: node.to_string(), output: None }
    }

    /// A wire from `node`'s output `output`.
    pub fn port(node: &str, output: &str) -> Source {
        Source { node: node.to_string(), output: Some(output.to_string()) }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.output {
            Some(o) => write!(f, "{}.{}", self.node, o),
            None => write!(f, "{}", self.node),
        }
    }
}

impl std::str::FromStr for Source {
    type Err = String;
    fn from_str(s: &str) -> Result<Source, String> {
        let (node, output) = match s.split_once('.') {
            Some((n, o)) => (n, Some(o)),
            None => (s, None),
        };
        if !is_valid_id(node) {
            return Err(format!("`{s}` is not a wire source: expected `node` or `node.output`"));
        }
        if let Some(o) = output {
            if !is_valid_id(o) {
                return Err(format!("`{s}` has an invalid output name `{o}`"));
            }
        }
        Ok(Source { node: node.to_string(), output: output.map(str::to_string) })
    }
}

impl Serialize for Source {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Source {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Source, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(de::Error::custom)
    }
}

/// Whether `s` may be a node id or a port name: non-empty ASCII letters, digits, `_`, `-`.
pub fn is_valid_id(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

/// A parameter value as the file holds it, before the node library gives it a type.
///
/// Untyped on purpose: a file with an unknown node or a parameter this build does not
/// know keeps its values through load and save. [`crate::compile`] reads them against
/// each parameter's declaration.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// An integer literal such as `7`.
    Int(i64),
    /// A number with a fractional part or exponent, such as `4.0` (also `NaN`, `inf`).
    Float(f64),
    /// `true` or `false`.
    Bool(bool),
    /// A string: enum choices such as `"quintic"`.
    Text(String),
    /// A list: colours `[r, g, b, a]`, vectors `[x, y, z]`, ramp stops `[[pos, [r, g, b, a]], ...]`.
    List(Vec<ParamValue>),
}

impl ParamValue {
    /// The value as a number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            ParamValue::Int(i) => Some(i as f64),
            ParamValue::Float(f) => Some(f),
            _ => None,
        }
    }

    /// A list of numbers, as colours and vectors are written.
    pub fn numbers(values: &[f32]) -> ParamValue {
        ParamValue::List(values.iter().map(|&v| ParamValue::Float(v as f64)).collect())
    }
}

/// The value as a graph file writes it: `8`, `0.5`, `true`, `"quintic"`, `[1.0, 0.0, 0.0, 1.0]`.
impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&ron::to_string(self).map_err(|_| fmt::Error)?)
    }
}

impl Serialize for ParamValue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ParamValue::Int(i) => s.serialize_i64(*i),
            ParamValue::Float(f) => s.serialize_f64(*f),
            ParamValue::Bool(b) => s.serialize_bool(*b),
            ParamValue::Text(t) => s.serialize_str(t),
            ParamValue::List(items) => items.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for ParamValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<ParamValue, D::Error> {
        struct ParamVisitor;
        impl<'de> Visitor<'de> for ParamVisitor {
            type Value = ParamValue;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number, a bool, a string or a list")
            }
            fn visit_bool<E>(self, v: bool) -> Result<ParamValue, E> {
                Ok(ParamValue::Bool(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<ParamValue, E> {
                Ok(ParamValue::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ParamValue, E> {
                i64::try_from(v).map(ParamValue::Int).map_err(|_| E::custom(format!("integer {v} is too large")))
            }
            fn visit_f64<E>(self, v: f64) -> Result<ParamValue, E> {
                Ok(ParamValue::Float(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<ParamValue, E> {
                Ok(ParamValue::Text(v.to_string()))
            }
            fn visit_string<E>(self, v: String) -> Result<ParamValue, E> {
                Ok(ParamValue::Text(v))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<ParamValue, A::Error> {
                let mut items = Vec::new();
                while let Some(item) = seq.next_element()? {
                    items.push(item);
                }
                Ok(ParamValue::List(items))
            }
        }
        d.deserialize_any(ParamVisitor)
    }
}
