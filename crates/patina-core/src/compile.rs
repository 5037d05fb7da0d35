//! Validation: from a [`Graph`] (anything a file may say) to a [`Program`] (a graph the
//! evaluator can run), with diagnostics keyed by node id.
//!
//! Every problem in a graph becomes a [`Diagnostic`] here; nothing downstream of a
//! `Program` has to handle bad input.

use crate::graph::{is_valid_id, Graph, NodeId, ParamValue};
use crate::node::{InputDef, InputDefault, InputType, NodeDef, OutputType, ParamKind};
use crate::nodes;
use crate::subgraph::{self, Context};
use crate::value::ValueType;
use std::collections::BTreeMap;
use std::fmt;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The graph still evaluates; something is probably not what the author meant.
    Warning,
    /// The graph cannot be evaluated.
    Error,
}

/// One problem found in a graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// The node it is about, or `None` for the graph as a whole.
    pub node: Option<NodeId>,
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, naming the parameter or port.
    pub message: String,
}

impl Severity {
    /// `error` or `warning`, as messages begin.
    pub fn name(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let level = self.severity.name();
        match &self.node {
            Some(n) => write!(f, "{level}: node `{n}`: {}", self.message),
            None => write!(f, "{level}: {}", self.message),
        }
    }
}

/// A parameter value after validation, typed by its declaration.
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
    pub costs: crate::cost::Costs,
    /// Each top-level subgraph instance's output ports and the flattened nodes behind
    /// them (see [`crate::subgraph`]); empty for a graph without instances.
    pub instances: BTreeMap<NodeId, Vec<(String, crate::graph::Source)>>,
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

/// How deeply field inputs may nest (a warp of a warp of ...): each level is a nested
/// evaluation of its subgraph.
pub const MAX_FIELD_DEPTH: usize = 64;

/// The node type id of the material output node.
pub const OUTPUT_KIND: &str = "output";

/// All diagnostics of a graph, errors first then warnings, each group in node order.
pub fn validate(graph: &Graph) -> Vec<Diagnostic> {
    match compile(graph) {
        Ok(p) => p.warnings,
        Err(d) => d,
    }
}

/// [`validate`] with subgraph references resolved in `cx`.
pub fn validate_in(graph: &Graph, cx: &Context) -> Vec<Diagnostic> {
    match compile_in(graph, cx) {
        Ok(p) => p.warnings,
        Err(d) => d,
    }
}

/// Validates `graph` and compiles it, or returns every diagnostic (errors and warnings).
/// Its subgraphs resolve in the working folder and the shipped library; see [`compile_in`].
pub fn compile(graph: &Graph) -> Result<Program, Vec<Diagnostic>> {
    compile_costed(graph, &Context::default()).0
}

/// [`compile`] with subgraph references resolved in `cx` (the graph file's folder, the
/// user's library folders).
pub fn compile_in(graph: &Graph, cx: &Context) -> Result<Program, Vec<Diagnostic>> {
    compile_costed(graph, cx).0
}

/// [`compile_in`], plus what each node costs per pixel (see [`crate::cost`]) by node id,
/// even when the graph does not compile (for nodes that got that far): what the editor
/// shows of the selected node. An instance's cost is its first output's.
pub fn compile_costed(graph: &Graph, cx: &Context) -> (Result<Program, Vec<Diagnostic>>, BTreeMap<NodeId, f64>) {
    let mut costs = BTreeMap::new();
    let needs_flat = subgraph::has_instances(graph)
        || !graph.nodes.values().any(|n| n.kind == OUTPUT_KIND)
        || !cx.overrides.is_empty();
    if !needs_flat {
        return (compile_into(graph, &mut costs), costs);
    }
    let mut set = graph.clone();
    let mut diags = subgraph::apply_overrides(&mut set, cx.overrides);
    let mut flat = match subgraph::flatten(&set, cx) {
        Ok(flat) => flat,
        Err(d) => return (Err(diags.into_iter().chain(d).collect()), costs),
    };
    diags.extend(subgraph::apply_inner_overrides(&mut flat.graph, cx.overrides));
    if !diags.is_empty() {
        return (Err(diags), costs);
    }
    let mut result = compile_into(&flat.graph, &mut costs);
    for (id, outputs) in &flat.instances {
        if let Some((_, src)) = outputs.first() {
            if let Some(&c) = costs.get(&src.node) {
                costs.insert(id.clone(), c);
            }
        }
    }
    if let Ok(p) = &mut result {
        p.instances = flat.instances;
    }
    (result, costs)
}

fn compile_into(graph: &Graph, node_costs: &mut BTreeMap<NodeId, f64>) -> Result<Program, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let (defs, mut params) = node_types(graph, &mut diags);
    let outputs = output_nodes(graph, &mut diags);
    let wires = wires(graph, &defs, &mut diags);
    let order = order(&defs, &wires, &mut diags);
    let mut warnings = Vec::new();
    let typed = Typed { graph, defs: &defs, wires: &wires, order: &order };
    let (compiled, index) = typed.nodes(&mut params, &mut diags, &mut warnings);
    check_field_depth(&compiled, &mut diags);
    // A graph whose pixels would take too long is refused before it runs.
    let costs = crate::cost::costs(&compiled);
    node_costs.extend(compiled.iter().enumerate().map(|(i, n)| (n.id.clone(), costs.worst(i))));
    for d in crate::cost::diagnostics(&compiled, &costs) {
        match d.severity {
            Severity::Error => diags.push(d),
            Severity::Warning => warnings.push(d),
        }
    }
    if diags.iter().any(|d| d.severity == Severity::Error) {
        diags.sort_by(|a, b| b.severity.cmp(&a.severity).then(a.node.cmp(&b.node)));
        diags.extend(warnings);
        return Err(diags);
    }
    let output = index[outputs[0]];
    let buffers = vec![None; compiled.len()];
    let instances = BTreeMap::new();
    let read_outputs = read_outputs(&compiled);
    Ok(Program { nodes: compiled, index, output, seed_offset: 0, warnings, buffers, costs, instances, read_outputs })
}

/// [`Program::read_outputs`] of `nodes`.
fn read_outputs(nodes: &[CompiledNode]) -> Vec<u64> {
    let mut read = vec![0u64; nodes.len()];
    for binding in nodes.iter().flat_map(|n| &n.inputs) {
        if let Binding::Wire { node, output } = binding {
            read[*node] |= output_bit(*output);
        }
    }
    read
}

/// The bit of output `k` in [`Program::read_outputs`].
pub fn output_bit(k: usize) -> u64 {
    1 << k.min(63)
}

/// An error diagnostic on node `node`.
fn error(node: &str, message: String) -> Diagnostic {
    Diagnostic { node: Some(node.to_string()), severity: Severity::Error, message }
}

/// Node type by node id, for the nodes whose type is known.
type Defs<'g> = BTreeMap<&'g str, &'static NodeDef>;
/// Wires by consumer id: (input index, source id, source output index).
type Wires<'g> = BTreeMap<&'g str, Vec<(usize, &'g str, usize)>>;

/// Step 1: node ids, types and parameters, checked against their declarations (a bad
/// value is reported and replaced by the default, so later steps still run).
fn node_types<'g>(graph: &'g Graph, diags: &mut Vec<Diagnostic>) -> (Defs<'g>, BTreeMap<&'g str, Vec<ParamVal>>) {
    let mut defs: BTreeMap<&str, &'static NodeDef> = BTreeMap::new();
    let mut params: BTreeMap<&str, Vec<ParamVal>> = BTreeMap::new();
    for (id, node) in &graph.nodes {
        // Flattened subgraph nodes have paths (`wall/mortar`) of valid ids.
        if !id.split('/').all(is_valid_id) {
            diags.push(error(id, "node ids may only hold letters, digits, `_` and `-`".into()));
            continue;
        }
        let Some(def) = nodes::find(&node.kind) else {
            diags.push(error(id, format!("unknown node type `{}` (see `patina nodes`)", node.kind)));
            continue;
        };
        for name in node.params.keys() {
            if def.param(name).is_none() {
                let known: Vec<_> = def.params.iter().map(|p| p.name).collect();
                diags.push(error(
                    id,
                    format!("unknown parameter `{name}` for `{}` (it has: {})", def.id, known.join(", ")),
                ));
            }
        }
        let mut values = Vec::with_capacity(def.params.len());
        for p in def.params {
            match resolve_param(&p.kind, node.params.get(p.name)) {
                Ok(v) => values.push(v),
                Err(m) => {
                    diags.push(error(id, format!("parameter `{}`: {m}", p.name)));
                    values.push(resolve_param(&p.kind, None).expect("defaults are valid"));
                }
            }
        }
        defs.insert(id, def);
        params.insert(id, values);
    }

    (defs, params)
}

/// Step 2: the one output node.
fn output_nodes<'g>(graph: &'g Graph, diags: &mut Vec<Diagnostic>) -> Vec<&'g str> {
    let outputs: Vec<&str> =
        graph.nodes.iter().filter(|(_, n)| n.kind == OUTPUT_KIND).map(|(id, _)| id.as_str()).collect();
    match outputs.len() {
        0 => diags.push(Diagnostic {
            node: None,
            severity: Severity::Error,
            message: "the graph has no `output` node".into(),
        }),
        1 => {}
        _ => {
            for id in &outputs[1..] {
                diags.push(error(id, format!("a graph has one `output` node; `{}` is the first", outputs[0])));
            }
        }
    }

    outputs
}

/// Step 3: wires, each naming a real port of a real node.
fn wires<'g>(graph: &'g Graph, defs: &Defs<'g>, diags: &mut Vec<Diagnostic>) -> Wires<'g> {
    let mut wires: BTreeMap<&str, Vec<(usize, &str, usize)>> = BTreeMap::new();
    for (id, node) in &graph.nodes {
        let Some(def) = defs.get(id.as_str()) else { continue };
        let mut ws = Vec::new();
        for (port, source) in &node.inputs {
            let Some(input) = def.input_index(port) else {
                let known: Vec<_> = def.inputs.iter().map(|p| p.name).collect();
                diags.push(error(id, format!("`{}` has no input `{port}` (it has: {})", def.id, known.join(", "))));
                continue;
            };
            let Some(src_def) = defs.get(source.node.as_str()) else {
                if !graph.nodes.contains_key(&source.node) {
                    diags.push(error(
                        id,
                        format!("input `{port}` is wired to `{source}`, but there is no node `{}`", source.node),
                    ));
                }
                continue;
            };
            let output = match &source.output {
                None => 0,
                Some(o) => match src_def.output_index(o) {
                    Some(i) => i,
                    None => {
                        let known: Vec<_> = src_def.outputs.iter().map(|p| p.name).collect();
                        diags.push(error(
                            id,
                            format!(
                                "input `{port}` is wired to `{source}`, but node `{}` ({}) has no output `{o}` (it has: {})",
                                source.node,
                                src_def.id,
                                known.join(", ")
                            ),
                        ));
                        continue;
                    }
                },
            };
            ws.push((input, source.node.as_str(), output));
        }
        wires.insert(id, ws);
    }

    wires
}

/// Step 4: topological order, reporting cycles (an empty order then).
fn order<'g>(defs: &Defs<'g>, wires: &Wires<'g>, diags: &mut Vec<Diagnostic>) -> Vec<&'g str> {
    let order = match topological_order(defs, wires) {
        Ok(order) => order,
        Err(cycle) => {
            let path = cycle.join(" -> ");
            for id in &cycle[..cycle.len() - 1] {
                diags.push(error(id, format!("this node is part of a cycle: {path}")));
            }
            Vec::new()
        }
    };
    order
}

/// Step 5: types in topological order, and the defaults of unconnected inputs.
struct Typed<'a, 'g> {
    graph: &'g Graph,
    defs: &'a Defs<'g>,
    wires: &'a Wires<'g>,
    order: &'a [&'g str],
}

impl<'g> Typed<'_, 'g> {
    /// Every node compiled, in order, with the index of each id.
    fn nodes(
        &self,
        params: &mut BTreeMap<&'g str, Vec<ParamVal>>,
        diags: &mut Vec<Diagnostic>,
        warnings: &mut Vec<Diagnostic>,
    ) -> (Vec<CompiledNode>, BTreeMap<NodeId, usize>) {
        let index: BTreeMap<NodeId, usize> = self.order.iter().enumerate().map(|(i, id)| (id.to_string(), i)).collect();
        let mut compiled: Vec<CompiledNode> = Vec::with_capacity(self.order.len());
        for id in self.order {
            let def = self.defs[id];
            let node_params = params.remove(id).expect("every typed node has params");
            let mut inputs = Vec::with_capacity(def.inputs.len());
            let mut input_types = Vec::with_capacity(def.inputs.len());
            for (i, input) in def.inputs.iter().enumerate() {
                let wire = self.wires[id].iter().find(|w| w.0 == i);
                // A wire from a muted node comes from what that node passes through.
                let wire = wire.and_then(|&(_, src, output)| bypass(&compiled, index[src], output, self.graph));
                let (binding, ty) = match wire {
                    Some((src, output)) => {
                        let src_ty = compiled[src].output_types[output];
                        let ty = self.wired_type(id, input, src_ty, diags);
                        (Binding::Wire { node: src, output }, ty)
                    }
                    None => unwired(id, def, input, &node_params, warnings),
                };
                inputs.push(binding);
                input_types.push(ty);
            }
            let output_types = output_types(def, &input_types);
            compiled.push(CompiledNode {
                id: id.to_string(),
                def,
                params: node_params,
                inputs,
                input_types,
                output_types,
            });
        }
        (compiled, index)
    }

    /// The type a wired input takes, reporting a source type it cannot convert from.
    fn wired_type(&self, id: &str, input: &InputDef, src_ty: ValueType, diags: &mut Vec<Diagnostic>) -> ValueType {
        match input.ty {
            InputType::Fixed(t) => {
                if !src_ty.converts_to(t) {
                    diags.push(error(
                        id,
                        format!(
                            "input `{}` takes a {} but `{}` gives a {} (use `split` to pick a component)",
                            input.name,
                            t.name(),
                            self.graph.nodes[id].inputs[input.name],
                            src_ty.name()
                        ),
                    ));
                }
                t
            }
            InputType::Any => src_ty,
        }
    }
}

/// Where output `output` of compiled node `node` really comes from: itself, or for a muted
/// node the first of its wired inputs whose source converts to that output's type (through
/// chains of muted nodes); `None` when a muted node has no such input (the consumer then
/// uses its own default). Reroutes and a subgraph's interface nodes are resolved to their
/// wired source too when it has their output's very type (else they convert, as a node).
fn bypass(compiled: &[CompiledNode], mut node: usize, mut output: usize, graph: &Graph) -> Option<(usize, usize)> {
    loop {
        let n = &compiled[node];
        let muted = graph.nodes.get(&n.id).is_some_and(|n| n.muted);
        let want = n.output_types[output];
        if muted {
            (node, output) = n.inputs.iter().find_map(|b| match b {
                Binding::Wire { node: src, output: o } if compiled[*src].output_types[*o].converts_to(want) => {
                    Some((*src, *o))
                }
                _ => None,
            })?;
        } else if nodes::interface::is_passthrough(n.def.id) {
            match n.inputs.first() {
                Some(Binding::Wire { node: src, output: o }) if compiled[*src].output_types[*o] == want => {
                    (node, output) = (*src, *o);
                }
                _ => return Some((node, output)),
            }
        } else {
            return Some((node, output));
        }
    }
}

/// What an unconnected input uses, and its type (warning where the node needs a wire).
fn unwired(
    id: &str,
    def: &NodeDef,
    input: &InputDef,
    params: &[ParamVal],
    warnings: &mut Vec<Diagnostic>,
) -> (Binding, ValueType) {
    let ty = match input.ty {
        InputType::Fixed(t) => t,
        InputType::Any => ValueType::Scalar,
    };
    let binding = match input.default {
        InputDefault::Builtin => Binding::Builtin,
        InputDefault::Constant(c) => Binding::Constant(constant_lane(ty, c)),
        InputDefault::Required(c) => {
            warnings.push(Diagnostic {
                node: Some(id.to_string()),
                severity: Severity::Warning,
                message: format!("input `{}` is not connected; using {c}", input.name),
            });
            Binding::Constant(constant_lane(ty, c))
        }
        InputDefault::Param(name) => {
            let p = def.params.iter().position(|p| p.name == name).expect("declared default param");
            Binding::Constant(param_lane(&params[p], ty))
        }
    };
    (binding, ty)
}

/// The types of a node's outputs, given its inputs' types.
fn output_types(def: &NodeDef, input_types: &[ValueType]) -> Vec<ValueType> {
    def.outputs
        .iter()
        .map(|o| match o.ty {
            OutputType::Fixed(t) => t,
            OutputType::Widest(names) => names
                .iter()
                .map(|n| input_types[def.input_index(n).expect("declared widest input")])
                .max()
                .unwrap_or(ValueType::Scalar),
        })
        .collect()
}

/// Step 6: field nesting. Each field input re-evaluates its subgraph inside its consumer's
/// evaluation, so the nesting depth bounds the evaluator's stack (and its cost).
fn check_field_depth(compiled: &[CompiledNode], diags: &mut Vec<Diagnostic>) {
    let mut depth = vec![0usize; compiled.len()];
    let mut reported = false;
    for (i, node) in compiled.iter().enumerate() {
        for (k, binding) in node.inputs.iter().enumerate() {
            if let Binding::Wire { node: src, .. } = binding {
                let field = node.def.inputs[k].sampling.is_field();
                depth[i] = depth[i].max(depth[*src] + field as usize);
            }
        }
        if depth[i] > MAX_FIELD_DEPTH && !reported {
            reported = true;
            diags.push(error(
                &node.id,
                format!(
                    "re-sampled inputs (warp, transform, fractal or normal sources) nest {} deep here; the limit is {MAX_FIELD_DEPTH}",
                    depth[i]
                ),
            ));
        }
    }
}

/// Depth-first topological sort; on a cycle returns its path, first node repeated at the end.
fn topological_order<'g>(
    defs: &BTreeMap<&'g str, &'static NodeDef>,
    wires: &BTreeMap<&'g str, Vec<(usize, &'g str, usize)>>,
) -> Result<Vec<&'g str>, Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let mut mark: BTreeMap<&str, Mark> = defs.keys().map(|k| (*k, Mark::New)).collect();
    let mut order = Vec::with_capacity(defs.len());
    // Iterative DFS so that a long chain of nodes cannot overflow the stack.
    for &start in defs.keys() {
        if mark[start] != Mark::New {
            continue;
        }
        let mut stack: Vec<(&str, usize)> = vec![(start, 0)];
        mark.insert(start, Mark::Active);
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            let deps = wires.get(node).map(Vec::as_slice).unwrap_or(&[]);
            if let Some(&(_, dep, _)) = deps.get(*next) {
                *next += 1;
                match mark.get(dep).copied() {
                    Some(Mark::New) => {
                        mark.insert(dep, Mark::Active);
                        stack.push((dep, 0));
                    }
                    Some(Mark::Active) => {
                        let from = stack.iter().position(|(n, _)| *n == dep).expect("active is on stack");
                        let mut cycle: Vec<String> = stack[from..].iter().map(|(n, _)| n.to_string()).collect();
                        cycle.push(dep.to_string());
                        // Wires point from consumer to source here; show the data flow.
                        cycle.reverse();
                        return Err(cycle);
                    }
                    _ => {}
                }
            } else {
                mark.insert(node, Mark::Done);
                order.push(node);
                stack.pop();
            }
        }
    }
    Ok(order)
}

fn constant_lane(ty: ValueType, c: f32) -> Vec<f32> {
    match ty {
        ValueType::Color => vec![c, c, c, 1.0],
        _ => vec![c; ty.channels()],
    }
}

/// The lane an unconnected input takes from its parameter, converted to the input's type.
fn param_lane(p: &ParamVal, ty: ValueType) -> Vec<f32> {
    match (p, ty) {
        (ParamVal::Float(f), _) => constant_lane(ty, *f),
        (ParamVal::Int(i), _) => constant_lane(ty, *i as f32),
        (ParamVal::Color(c), ValueType::Color) => c.to_vec(),
        (ParamVal::Color(c), ValueType::Vec3) => c[..3].to_vec(),
        (ParamVal::Color(c), ValueType::Scalar) => {
            vec![crate::value::LUMINANCE.iter().zip(c).map(|(w, x)| w * x).sum()]
        }
        (ParamVal::Vec3(v), ValueType::Color) => vec![v[0], v[1], v[2], 1.0],
        (ParamVal::Vec3(v), _) => v[..ty.channels()].to_vec(),
        _ => constant_lane(ty, 0.0),
    }
}

/// Reads a file value against its declaration; `None` gives the default.
pub fn resolve_param(kind: &ParamKind, value: Option<&ParamValue>) -> Result<ParamVal, String> {
    let number = |v: &ParamValue| -> Result<f64, String> {
        let x = v.as_f64().ok_or_else(|| format!("expected a number, found {}", describe(v)))?;
        if !x.is_finite() {
            return Err(format!("{x} is not a finite number"));
        }
        Ok(x)
    };
    let numbers = |v: &ParamValue, lens: &[usize]| -> Result<Vec<f32>, String> {
        let ParamValue::List(items) = v else {
            return Err(format!("expected a list of {} numbers, found {}", lens[0], describe(v)));
        };
        if !lens.contains(&items.len()) {
            return Err(format!("expected {} numbers, found {}", lens[0], items.len()));
        }
        items.iter().map(|i| number(i).map(|x| x as f32)).collect()
    };
    let in_range = |x: f64, min: f64, max: f64| -> Result<(), String> {
        if x < min || x > max {
            // The bounds are declared as f32: print them as such (0.001, not 0.0010000000474974513).
            Err(format!("{x} is out of range [{}, {}]", min as f32, max as f32))
        } else {
            Ok(())
        }
    };
    Ok(match kind {
        ParamKind::Float { default, min, max } => match value {
            None => ParamVal::Float(*default),
            Some(v) => {
                let x = number(v)?;
                in_range(x, *min as f64, *max as f64)?;
                ParamVal::Float(x as f32)
            }
        },
        ParamKind::Int { default, min, max } => match value {
            None => ParamVal::Int(*default),
            Some(v) => {
                let x = number(v)?;
                if x.fract() != 0.0 {
                    return Err(format!("expected a whole number, found {x}"));
                }
                in_range(x, *min as f64, *max as f64)?;
                ParamVal::Int(x as i32)
            }
        },
        ParamKind::Bool { default } => match value {
            None => ParamVal::Bool(*default),
            Some(ParamValue::Bool(b)) => ParamVal::Bool(*b),
            Some(v) => return Err(format!("expected true or false, found {}", describe(v))),
        },
        ParamKind::Enum { default, options } => {
            let name = match value {
                None => *default,
                Some(ParamValue::Text(t)) => t.as_str(),
                Some(v) => return Err(format!("expected one of {}, found {}", quoted(options), describe(v))),
            };
            match options.iter().position(|o| *o == name) {
                Some(i) => ParamVal::Enum(i),
                None => return Err(format!("`{name}` is not one of {}", quoted(options))),
            }
        }
        ParamKind::Color { default } => match value {
            None => ParamVal::Color(*default),
            Some(v) => ParamVal::Color(color(numbers(v, &[4, 3])?)?),
        },
        ParamKind::Vec3 { default, min, max } => match value {
            None => ParamVal::Vec3(*default),
            Some(v) => {
                let xs = numbers(v, &[3])?;
                for &x in &xs {
                    in_range(x as f64, *min as f64, *max as f64)?;
                }
                ParamVal::Vec3([xs[0], xs[1], xs[2]])
            }
        },
        ParamKind::Rotation { default } => {
            let degrees = match value {
                None => *default,
                Some(v) => {
                    let xs = numbers(v, &[3])?;
                    for &x in &xs {
                        in_range(x as f64, -360.0, 360.0)?;
                    }
                    [xs[0], xs[1], xs[2]]
                }
            };
            ParamVal::Rotation { degrees, matrix: crate::kernels::euler_matrix(degrees) }
        }
        ParamKind::Ramp { default } => {
            let mut stops = match value {
                None => default.to_vec(),
                Some(ParamValue::List(items)) => {
                    let mut stops = Vec::with_capacity(items.len());
                    for (k, item) in items.iter().enumerate() {
                        let ParamValue::List(pair) = item else {
                            return Err(format!(
                                "stop {k}: expected [position, [r, g, b, a]], found {}",
                                describe(item)
                            ));
                        };
                        let [pos, col] = pair.as_slice() else {
                            return Err(format!("stop {k}: expected [position, [r, g, b, a]]"));
                        };
                        let pos = number(pos).map_err(|m| format!("stop {k}: {m}"))?;
                        in_range(pos, 0.0, 1.0).map_err(|m| format!("stop {k}: position {m}"))?;
                        let col = numbers(col, &[4, 3]).and_then(color).map_err(|m| format!("stop {k}: {m}"))?;
                        stops.push((pos as f32, col));
                    }
                    stops
                }
                Some(v) => return Err(format!("expected a list of stops, found {}", describe(v))),
            };
            if stops.is_empty() {
                return Err("a colour ramp needs at least one stop".into());
            }
            stops.sort_by(|a, b| a.0.total_cmp(&b.0));
            ParamVal::Ramp(stops)
        }
        ParamKind::Path { .. } | ParamKind::Text => match value {
            None => ParamVal::Text(String::new()),
            Some(ParamValue::Text(t)) => ParamVal::Text(t.clone()),
            Some(v) => return Err(format!("expected a file path in quotes, found {}", describe(v))),
        },
    })
}

fn color(xs: Vec<f32>) -> Result<[f32; 4], String> {
    if let Some(x) = xs.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(format!("colour channel {x} is out of range [0, 1]"));
    }
    Ok([xs[0], xs[1], xs[2], xs.get(3).copied().unwrap_or(1.0)])
}

fn quoted(options: &[&str]) -> String {
    options.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", ")
}

fn describe(v: &ParamValue) -> String {
    match v {
        ParamValue::Int(i) => format!("the integer {i}"),
        ParamValue::Float(f) => format!("the number {f}"),
        ParamValue::Bool(b) => format!("`{b}`"),
        ParamValue::Text(t) => format!("the string \"{t}\""),
        ParamValue::List(l) => format!("a list of {} items", l.len()),
    }
}
