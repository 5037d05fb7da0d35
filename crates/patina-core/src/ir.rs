//! The compiled program: what [`compile`](crate::compile) produces and every later pass
//! reads (the evaluator, buffer nodes, costs, WGSL generation), like naga's IR. This
//! module defines data and the few accessors on it; it runs no pass and names none: the
//! passes import it, never the other way round.

use crate::diagnostic::Diagnostic;
use crate::graph::NodeId;
use crate::node::NodeDef;
use crate::value::ValueType;
use std::collections::BTreeMap;

/// The node type id of the material output node.
pub const OUTPUT_KIND: &str = "output";

/// Whether nodes of type `kind` only pass their input through: a subgraph's interface
/// nodes and the reroute point (`nodes::interface`). Compile resolves wires from them to
/// their source when the types agree, so they cost nothing.
pub fn is_passthrough(kind: &str) -> bool {
    matches!(kind, "graph_input" | "graph_input_color" | "graph_input_vector" | "graph_output" | "reroute")
}

/// A parameter value after validation, typed by its declaration (what a file holds,
/// untyped, is a [`crate::graph::ParamValue`]; compiling turns one into the other).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamVal {
    /// A float parameter.
    Float(f32),
    /// An integer parameter.
    Int(i32),
    /// A switch.
    Bool(bool),
    /// The index of the chosen option in the declaration's option list.
    Enum(usize),
    /// A colour.
    Color([f32; 4]),
    /// A vector.
    Vec3([f32; 3]),
    /// A rotation: its Euler angles in degrees as written, and its matrix, built once.
    Rotation {
        /// X, Y, Z angles in degrees.
        degrees: [f32; 3],
        /// `Rz Ry Rx`.
        matrix: glam::Mat3,
    },
    /// Colour-ramp stops sorted by position (at least one).
    Ramp(Vec<(f32, [f32; 4])>),
    /// A file path as written (relative to the graph file), possibly empty.
    Text(String),
    /// A buffer node's image size.
    Resolution(crate::buffer::Resolution),
}

/// Where a compiled input gets its value.
#[derive(Clone, Debug, PartialEq)]
pub enum Binding {
    /// From output `output` of compiled node `node`.
    Wire {
        /// Index into [`Program::nodes`].
        node: usize,
        /// Index into that node's outputs.
        output: usize,
    },
    /// Unconnected: this constant lane (already of the input's resolved type).
    Constant(Vec<f32>),
    /// Unconnected, and the node computes something of its own instead.
    Builtin,
}

/// A node after validation.
#[derive(Clone, Debug)]
pub struct CompiledNode {
    /// The node's id in the graph.
    pub id: NodeId,
    /// Its type.
    pub def: &'static NodeDef,
    /// Parameter values in declaration order.
    pub params: Vec<ParamVal>,
    /// Input bindings in declaration order.
    pub inputs: Vec<Binding>,
    /// The resolved type of each input.
    pub input_types: Vec<ValueType>,
    /// The resolved type of each output.
    pub output_types: Vec<ValueType>,
}

impl CompiledNode {
    /// The value of parameter `name`, if the node declares one.
    pub fn param(&self, name: &str) -> Option<&ParamVal> {
        let i = self.def.params.iter().position(|p| p.name == name)?;
        Some(&self.params[i])
    }

    /// The value of float parameter `name`, if the node has one.
    pub fn float(&self, name: &str) -> Option<f32> {
        let i = self.def.params.iter().position(|p| p.name == name)?;
        match self.params[i] {
            ParamVal::Float(f) => Some(f),
            _ => None,
        }
    }
}

/// A validated graph, ready to evaluate: nodes in topological order (every wire goes from
/// a lower index to a higher one), the output node last among its ancestors.
#[derive(Clone, Debug)]
pub struct Program {
    /// Compiled nodes, topologically sorted.
    pub nodes: Vec<CompiledNode>,
    /// Node id -> index in `nodes`.
    pub index: BTreeMap<NodeId, usize>,
    /// Index of the Output node.
    pub output: usize,
    /// Added to every `seed` parameter (the `--seed` of a bake).
    pub seed_offset: u32,
    /// Warnings found while compiling (the graph is still valid).
    pub warnings: Vec<Diagnostic>,
    /// The images of buffer nodes, by node index, once
    /// [`Program::prepare_buffers`](crate::buffer) has computed them (`None` before: such
    /// a node then reads as zero).
    pub buffers: Vec<Option<std::sync::Arc<crate::buffer::BufferImage>>>,
    /// What each node costs per pixel (see [`crate::cost`]); every node is within
    /// [`crate::cost::MAX_COST`].
    pub costs: Costs,
    /// Each top-level subgraph instance's output ports and the flattened nodes behind
    /// them (see [`crate::subgraph`]); empty for a graph without instances.
    pub instances: BTreeMap<NodeId, Vec<(String, crate::graph::Source)>>,
    /// Every subgraph instance, nested ones included, by its path (`wall`, `wall/inner`):
    /// what a MaterialX export writes as a node of its own definition.
    pub subgraphs: BTreeMap<NodeId, Instance>,
    /// For each node, a bit per output that some wire reads (bit `k` for output `k`; the
    /// last bit stands for any output past it): a kernel may skip computing the others
    /// (see [`crate::eval::Eval::wants`]) unless the node itself is being inspected.
    pub read_outputs: Vec<u64>,
}

impl Program {
    /// Kernel evaluations per pixel of node `node` (per texel of its image for a buffer
    /// node, when that is more).
    pub fn cost(&self, node: usize) -> f64 {
        self.costs.worst(node)
    }

    /// The compiled node behind output `output` (`None`: the first) of graph node `id`:
    /// the node itself, or for a subgraph instance the node its output comes from.
    pub fn node_of(&self, id: &str, output: Option<&str>) -> Option<(usize, usize)> {
        if let Some(&i) = self.index.get(id) {
            let o = match output {
                Some(name) => self.nodes[i].def.output_index(name)?,
                None => 0,
            };
            return Some((i, o));
        }
        let ports = self.instances.get(id)?;
        let (_, src) = match output {
            Some(name) => ports.iter().find(|(n, _)| n == name)?,
            None => ports.first()?,
        };
        self.node_of(&src.node, src.output.as_deref())
    }
}

/// A subgraph instance of a flattened program: the graph it instances and where its ports
/// and parameters went (see [`crate::subgraph::flatten`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Instance {
    /// The graph's name: a library or embedded graph's, a file's stem.
    pub graph: String,
    /// What the graph makes (its `doc`).
    pub doc: String,
    /// Input ports, in id order: name and the flattened `graph_input*` node.
    pub inputs: Vec<(String, NodeId)>,
    /// Output ports, in id order: name and the flattened `graph_output` node.
    pub outputs: Vec<(String, NodeId)>,
    /// The graph's exposed parameters, binds as the graph writes them (relative to it),
    /// each `default` filled in where the graph gives one (its own, or the first bound
    /// parameter's as written).
    pub params: BTreeMap<String, crate::graph::Exposed>,
}

/// The bit of output `k` in [`Program::read_outputs`].
pub fn output_bit(k: usize) -> u64 {
    1 << k.min(63)
}

/// The per-point cost of every node, and the per-texel cost of computing each buffer
/// node's image (0 for point nodes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Costs {
    /// Kernel evaluations to evaluate node `i` afresh at one point.
    pub point: Vec<f64>,
    /// Kernel evaluations per texel of buffer node `i`'s image (0 for point nodes).
    pub raster: Vec<f64>,
    /// `point` with each node's own work weighed (see [`crate::node::Work`]): what the
    /// predicted time counts.
    pub work: Vec<f64>,
    /// `raster` weighed so (the rasterised inputs; the buffer kernel's own work apart).
    pub work_raster: Vec<f64>,
}

impl Costs {
    /// The larger of the two costs of node `i`: what the limits are checked against.
    pub fn worst(&self, i: usize) -> f64 {
        self.point[i].max(self.raster[i])
    }
}
