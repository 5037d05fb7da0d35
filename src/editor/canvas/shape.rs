//! What the canvas draws of each node: its shape (title, colour, ports) from its type
//! or, for a subgraph instance, from its graph's interface, and the colours of types and
//! categories.

use crate::editor::canvas::{CanvasState, HEADER, NODE_WIDTH, REROUTE, ROW, THUMB};
use crate::graph::{Graph, NodeId};
use crate::node::{InputType, NodeDef};
use crate::nodes;
use crate::subgraph::InstanceOutputs;
use crate::value::ValueType;
use egui::Color32;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Each subgraph instance's interface (or why it cannot be read), by node id: what the
/// editor resolved when the graph last changed.
pub type Interfaces = BTreeMap<NodeId, Result<crate::subgraph::Interface, crate::subgraph::SubgraphError>>;

/// What the canvas draws of a node: its title, colour and ports, from its type or, for a
/// subgraph instance, from its graph's interface.
#[derive(Clone, Debug)]
pub struct NodeShape {
    /// The type's label (`fBm`, `brick_wall`).
    pub label: String,
    /// Header colour.
    pub color: Color32,
    /// Input ports in order.
    pub inputs: Vec<PortShape>,
    /// Output ports in order (none on the material output: its channels are not wired on).
    pub outputs: Vec<PortShape>,
    /// The node type, for nodes of the library.
    pub def: Option<&'static NodeDef>,
    /// Whether it is a subgraph instance (double click opens it).
    pub instance: bool,
    /// A reroute point: a dot, not a box.
    pub compact: bool,
}

/// A port as the canvas draws it.
#[derive(Clone, Debug)]
pub struct PortShape {
    /// The port's name.
    pub name: String,
    /// Its type; `None` for a generic port (it takes what is wired in).
    pub ty: Option<ValueType>,
    /// What it means.
    pub doc: String,
    /// Whether the node re-samples it (field inputs).
    pub field: bool,
}

/// The shape of node `id` of `graph`.
pub fn shape_of(graph: &Graph, id: &str, interfaces: &Interfaces) -> NodeShape {
    let node = &graph.nodes[id];
    if let Some(def) = nodes::find(&node.kind) {
        let port = |name: &str, ty: Option<ValueType>, doc: &str, field: bool| PortShape {
            name: name.to_string(),
            ty,
            doc: doc.to_string(),
            field,
        };
        let inputs = def
            .inputs
            .iter()
            .map(|i| {
                let ty = match i.ty {
                    InputType::Fixed(t) => Some(t),
                    InputType::Any => None,
                };
                port(i.name, ty, i.doc, i.sampling.is_field())
            })
            .collect();
        let outputs = if def.id == crate::compile::OUTPUT_KIND {
            Vec::new()
        } else {
            def.outputs.iter().map(|o| port(o.name, None, o.doc, false)).collect()
        };
        return NodeShape {
            label: def.label.to_string(),
            color: category_color(def.category),
            inputs,
            outputs,
            def: Some(def),
            instance: false,
            compact: def.id == "reroute",
        };
    }
    if node.kind != crate::subgraph::SUBGRAPH_KIND {
        return NodeShape {
            label: format!("{} (unknown)", node.kind),
            color: Color32::from_gray(90),
            inputs: Vec::new(),
            outputs: Vec::new(),
            def: None,
            instance: false,
            compact: false,
        };
    }
    instance_shape(graph, id, interfaces.get(id))
}

/// An instance's shape from its interface; when that cannot be read, the ports its wires
/// name (so that no wire disappears from view).
pub(super) fn instance_shape(
    graph: &Graph,
    id: &str,
    interface: Option<&Result<crate::subgraph::Interface, crate::subgraph::SubgraphError>>,
) -> NodeShape {
    let port =
        |p: &crate::subgraph::Port| PortShape { name: p.name.clone(), ty: p.ty, doc: p.doc.clone(), field: false };
    let color = category_color(crate::node::Category::Graph);
    if let Some(Ok(i)) = interface {
        return NodeShape {
            label: i.label.clone(),
            color: Color32::from_rgb(60, 110, 140),
            inputs: i.inputs.iter().map(port).collect(),
            outputs: i.outputs.iter().map(port).collect(),
            def: None,
            instance: true,
            compact: false,
        };
    }
    let loose = |name: &str| PortShape { name: name.to_string(), ty: None, doc: String::new(), field: false };
    let inputs = graph.nodes[id].inputs.keys().map(|n| loose(n)).collect();
    let mut outputs: BTreeSet<String> = BTreeSet::new();
    for n in graph.nodes.values() {
        for s in n.inputs.values().filter(|s| s.node == id) {
            outputs.insert(s.output.clone().unwrap_or_else(|| "value".into()));
        }
    }
    NodeShape {
        label: "subgraph (unreadable)".into(),
        color,
        inputs,
        outputs: outputs.iter().map(|n| loose(n)).collect(),
        def: None,
        instance: true,
        compact: false,
    }
}

impl NodeShape {
    /// The index of input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    /// The index of output `name` (`None`: the first).
    pub fn output_index(&self, name: Option<&str>) -> Option<usize> {
        match name {
            None => (!self.outputs.is_empty()).then_some(0),
            Some(n) => self.outputs.iter().position(|p| p.name == n),
        }
    }

    /// The height of the node's box in canvas units.
    pub fn height(&self) -> f32 {
        if self.compact {
            return REROUTE;
        }
        HEADER + THUMB + 8.0 + self.inputs.len().max(self.outputs.len()) as f32 * ROW + 6.0
    }

    /// The width of the node's box in canvas units.
    pub fn width(&self) -> f32 {
        if self.compact {
            REROUTE
        } else {
            NODE_WIDTH
        }
    }
}

/// Colour of a port type.
pub fn type_color(t: ValueType) -> Color32 {
    match t {
        ValueType::Scalar => Color32::from_gray(170),
        ValueType::Vec3 => Color32::from_rgb(90, 150, 240),
        ValueType::Color => Color32::from_rgb(240, 170, 60),
    }
}

/// The height of a node's box in canvas units.
pub fn node_height(def: &NodeDef) -> f32 {
    HEADER + THUMB + 8.0 + def.inputs.len().max(def.outputs.len()) as f32 * ROW + 6.0
}

/// The shape drawn last frame for node `id`, else the one its type gives.
pub(super) fn last_shape(state: &CanvasState, graph: &Graph, id: &str) -> Option<Arc<NodeShape>> {
    match state.shapes.get(id) {
        Some(s) => Some(s.clone()),
        None => graph.nodes.contains_key(id).then(|| Arc::new(shape_of(graph, id, &Interfaces::new()))),
    }
}

/// A node as the canvas titles it: its type's label, with its id where that differs
/// (`fBm · grain`).
pub(super) fn node_label(state: &CanvasState, graph: &Graph, id: &str) -> String {
    match last_shape(state, graph, id) {
        Some(s) => title(&s, id),
        None => id.to_string(),
    }
}

/// The header title of node `id` of shape `shape`: the type's label, with the id where
/// it differs.
pub(super) fn title(shape: &NodeShape, id: &str) -> String {
    match shape.def {
        Some(d) if d.id == id => d.label.to_string(),
        _ if shape.label == id => shape.label.clone(),
        _ => format!("{} · {id}", shape.label),
    }
}

pub(super) fn category_color(category: crate::node::Category) -> Color32 {
    let [r, g, b] = category.rgb();
    Color32::from_rgb(r, g, b)
}

/// The type of output `o` of node `id`, as the canvas colours its port and wires: the
/// core's [`crate::subgraph::output_type`], an instance's from the ports its shape shows
/// (its interface's).
pub(super) fn output_type(state: &CanvasState, graph: &Graph, id: &str, o: usize) -> ValueType {
    crate::subgraph::output_type(graph, id, o, nodes::REGISTRY, &Drawn(&state.shapes))
}

/// Instances' output ports as the canvas drew them (from their interfaces).
struct Drawn<'a>(&'a BTreeMap<NodeId, Arc<NodeShape>>);

impl InstanceOutputs for Drawn<'_> {
    fn index(&self, node: &str, name: &str) -> Option<usize> {
        self.0.get(node)?.output_index(Some(name))
    }

    fn ty(&self, node: &str, output: usize) -> Option<ValueType> {
        self.0.get(node)?.outputs.get(output)?.ty
    }
}
