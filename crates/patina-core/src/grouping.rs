//! Grouping nodes into a subgraph and ungrouping an instance: edits of the graph model
//! that keep the texture the same (the tests bake before and after).
//!
//! [`group`] moves nodes into a new graph embedded in the file and puts an instance in
//! their place; each wire that crossed the selection becomes one of its ports.
//! [`ungroup`] puts an instance's nodes back, with its parameter values, seed and wires.

use crate::compile::{compile_in, Program, OUTPUT_KIND};
use crate::graph::{is_valid_id, Graph, GraphRef, Node, NodeId, ParamValue, Position, Source};
use crate::subgraph::{self, is_input_kind, Context, SEED, SUBGRAPH_KIND};
use crate::value::ValueType;
use std::collections::{BTreeMap, BTreeSet};

/// Why nodes cannot be grouped or an instance ungrouped.
#[derive(Clone, Debug, thiserror::Error)]
pub enum GroupError {
    /// No node that can go into a subgraph is selected.
    #[error("select the nodes to group (the material output stays in its graph)")]
    NothingSelected,
    /// Ungrouping a node that is not an instance.
    #[error("`{0}` is not a subgraph instance")]
    NotAnInstance(String),
    /// The instance's graph cannot be used.
    #[error(transparent)]
    Subgraph(#[from] crate::subgraph::SubgraphError),
}

/// A name among `taken` made from `base` (`base`, `base_2`, ...).
fn unique(base: &str, taken: impl Fn(&str) -> bool) -> String {
    let base: String = base.chars().filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '-').collect();
    let base = if base.is_empty() { "node".to_string() } else { base };
    (1..).map(|n| if n == 1 { base.clone() } else { format!("{base}_{n}") }).find(|n| !taken(n)).expect("unbounded")
}

/// The type a wire from `src` carries, as the compiled graph says (scalar if unknown).
fn source_type(program: Option<&Program>, src: &Source) -> ValueType {
    let Some(p) = program else { return ValueType::Scalar };
    match p.node_of(&src.node, src.output.as_deref()) {
        Some((n, o)) => p.nodes[n].output_types[o],
        None => ValueType::Scalar,
    }
}

fn input_kind(ty: ValueType) -> &'static str {
    match ty {
        ValueType::Scalar => "graph_input",
        ValueType::Vec3 => "graph_input_vector",
        ValueType::Color => "graph_input_color",
    }
}

/// Moves nodes `ids` into a new embedded subgraph and puts an instance of it in their
/// place (the material output stays out). Wires from outside become its inputs (one per
/// source), wires to outside its outputs. Returns the instance's id.
pub fn group(graph: &mut Graph, ids: &BTreeSet<NodeId>, cx: &Context) -> Result<NodeId, GroupError> {
    let ids: BTreeSet<NodeId> =
        ids.iter().filter(|id| graph.nodes.get(*id).is_some_and(|n| n.kind != OUTPUT_KIND)).cloned().collect();
    if ids.is_empty() {
        return Err(GroupError::NothingSelected);
    }
    let program = compile_in(graph, cx).ok();
    let name = unique("group", |n| graph.subgraphs.contains_key(n));
    let inst = unique(&name, |n| graph.nodes.contains_key(n));
    let mut sub = Graph::default();
    for id in &ids {
        sub.nodes.insert(id.clone(), graph.nodes[id].clone());
        if let Some(p) = graph.layout.nodes.get(id) {
            sub.layout.nodes.insert(id.clone(), *p);
        }
    }
    let mut instance =
        Node { kind: SUBGRAPH_KIND.into(), graph: Some(GraphRef::Embedded(name.clone())), ..Node::default() };
    let inputs = cross_in(&mut sub, &ids, program.as_ref(), &mut instance);
    let outputs = cross_out(graph, &mut sub, &ids, &inst);
    place_ports(&mut sub, &inputs, &outputs);
    let at = centroid(graph, &ids);
    for id in &ids {
        graph.nodes.remove(id);
        graph.layout.nodes.remove(id);
    }
    graph.nodes.insert(inst.clone(), instance);
    graph.layout.nodes.insert(inst.clone(), at);
    graph.subgraphs.insert(name, sub);
    Ok(inst)
}

/// Wires into the selection from outside become input nodes (one per source).
fn cross_in(sub: &mut Graph, ids: &BTreeSet<NodeId>, program: Option<&Program>, instance: &mut Node) -> Vec<NodeId> {
    let mut by_source: BTreeMap<Source, NodeId> = BTreeMap::new();
    for id in ids {
        let wires: Vec<(String, Source)> = sub.nodes[id].inputs.clone().into_iter().collect();
        for (port, src) in wires.into_iter().filter(|(_, s)| !ids.contains(&s.node)) {
            let input = match by_source.get(&src) {
                Some(n) => n.clone(),
                None => {
                    let base = match &src.output {
                        Some(o) => format!("{}_{o}", src.node),
                        None => src.node.clone(),
                    };
                    let n = unique(&base, |n| sub.nodes.contains_key(n));
                    let kind = input_kind(source_type(program, &src));
                    sub.nodes.insert(n.clone(), Node { kind: kind.into(), ..Node::default() });
                    instance.inputs.insert(n.clone(), src.clone());
                    by_source.insert(src, n.clone());
                    n
                }
            };
            if let Some(node) = sub.nodes.get_mut(id) {
                node.inputs.insert(port, Source::node(&input));
            }
        }
    }
    by_source.into_values().collect()
}

/// Wires from the selection to outside become output nodes (one per inner source), and
/// the outside consumers read the instance.
fn cross_out(graph: &mut Graph, sub: &mut Graph, ids: &BTreeSet<NodeId>, inst: &str) -> Vec<NodeId> {
    let mut by_source: BTreeMap<Source, NodeId> = BTreeMap::new();
    for (id, node) in graph.nodes.iter_mut().filter(|(id, _)| !ids.contains(*id)) {
        let _ = id;
        for src in node.inputs.values_mut().filter(|s| ids.contains(&s.node)) {
            let output = match by_source.get(src) {
                Some(n) => n.clone(),
                None => {
                    // An output port is a node of the subgraph: never the same name as the
                    // node it reads (`plank_value`, not `plank`).
                    let first =
                        sub.nodes.get(&src.node).and_then(|n| crate::nodes::find(&n.kind)).map(|d| d.outputs[0].name);
                    let port = src.output.as_deref().or(first).unwrap_or("out");
                    let n = unique(&format!("{}_{port}", src.node), |n| sub.nodes.contains_key(n));
                    let mut out = Node { kind: "graph_output".into(), ..Node::default() };
                    out.inputs.insert("value".into(), src.clone());
                    sub.nodes.insert(n.clone(), out);
                    by_source.insert(src.clone(), n.clone());
                    n
                }
            };
            *src = Source::port(inst, &output);
        }
    }
    by_source.into_values().collect()
}

/// Input nodes to the left of the grouped nodes, outputs to their right.
fn place_ports(sub: &mut Graph, inputs: &[NodeId], outputs: &[NodeId]) {
    let ps: Vec<Position> = sub.layout.nodes.values().copied().collect();
    let (min_x, max_x, min_y) =
        ps.iter().fold((f32::MAX, f32::MIN, f32::MAX), |(a, b, c), p| (a.min(p.x), b.max(p.x), c.min(p.y)));
    let (min_x, max_x, min_y) = if ps.is_empty() { (0.0, 0.0, 0.0) } else { (min_x, max_x, min_y) };
    for (k, n) in inputs.iter().enumerate() {
        sub.layout.nodes.insert(n.clone(), Position { x: min_x - 240.0, y: min_y + k as f32 * 160.0 });
    }
    for (k, n) in outputs.iter().enumerate() {
        sub.layout.nodes.insert(n.clone(), Position { x: max_x + 240.0, y: min_y + k as f32 * 160.0 });
    }
}

fn centroid(graph: &Graph, ids: &BTreeSet<NodeId>) -> Position {
    let ps: Vec<Position> = ids.iter().filter_map(|id| graph.layout.nodes.get(id).copied()).collect();
    if ps.is_empty() {
        return Position::default();
    }
    let n = ps.len() as f32;
    Position { x: ps.iter().map(|p| p.x).sum::<f32>() / n, y: ps.iter().map(|p| p.y).sum::<f32>() / n }
}

/// Replaces instance `id` by its graph's nodes, with the instance's parameters and seed
/// written into them and its wires kept: the texture does not change. Returns the ids
/// of the nodes put in.
pub fn ungroup(graph: &mut Graph, id: &str, cx: &Context) -> Result<BTreeSet<NodeId>, GroupError> {
    let node = graph.nodes.get(id).filter(|n| n.kind == SUBGRAPH_KIND).cloned();
    let node = node.ok_or_else(|| GroupError::NotAnInstance(id.to_string()))?;
    let (inner, from_file) = subgraph::instantiate(&node, graph, cx)?;
    let seed = node.params.get(SEED).and_then(ParamValue::as_f64).unwrap_or(0.0) as i64;
    // Fresh ids for the inner nodes.
    let mut rename: BTreeMap<NodeId, NodeId> = BTreeMap::new();
    for inner_id in inner.nodes.keys() {
        let taken = |n: &str| graph.nodes.contains_key(n) && n != id || rename.values().any(|v| v == n);
        let new = if !taken(inner_id) && is_valid_id(inner_id) {
            inner_id.clone()
        } else {
            unique(&format!("{id}_{inner_id}"), taken)
        };
        rename.insert(inner_id.clone(), new);
    }
    // Where each inner source really comes from once the instance is gone.
    let through = |src: &Source| -> Option<Source> {
        match inner.nodes.get(&src.node) {
            Some(n) if is_input_kind(&n.kind) => match node.inputs.get(&src.node) {
                Some(outer) => Some(outer.clone()),
                None => Some(Source::node(&rename[&src.node])),
            },
            _ => Some(Source { node: rename[&src.node].clone(), output: src.output.clone() }),
        }
    };
    let outputs: BTreeMap<String, Option<Source>> = inner
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == "graph_output")
        .map(|(k, n)| (k.clone(), n.inputs.get("value").and_then(&through)))
        .collect();
    let first_output = outputs.keys().next().cloned();
    let at = graph.layout.nodes.get(id).copied().unwrap_or_default();
    let centre = centroid(&inner, &inner.nodes.keys().cloned().collect());
    graph.nodes.remove(id);
    graph.layout.nodes.remove(id);
    let mut added = BTreeSet::new();
    for (inner_id, n) in &inner.nodes {
        let unwired_input = is_input_kind(&n.kind) && !node.inputs.contains_key(inner_id);
        if n.kind == OUTPUT_KIND || n.kind == "graph_output" || (is_input_kind(&n.kind) && !unwired_input) {
            continue;
        }
        let mut copy = if unwired_input { constant_for(n) } else { n.clone() };
        copy.inputs = n.inputs.iter().filter_map(|(port, s)| Some((port.clone(), through(s)?))).collect();
        subgraph::add_seed(&mut copy, seed, cx.registry);
        if let Some(GraphRef::File(p)) = &mut copy.graph {
            if let Some(dir) = from_file.as_ref().filter(|d| Some(d.as_path()) != cx.dir) {
                *p = dir.join(&*p).display().to_string();
            }
        }
        let new = rename[inner_id].clone();
        let p = inner.layout.nodes.get(inner_id).copied().unwrap_or(centre);
        graph.layout.nodes.insert(new.clone(), Position { x: at.x + p.x - centre.x, y: at.y + p.y - centre.y });
        graph.nodes.insert(new.clone(), copy);
        added.insert(new);
    }
    // A file's own embedded graphs come along, for the nodes that name them.
    if from_file.is_some() || matches!(node.graph, Some(GraphRef::Library(_))) {
        for (k, g) in &inner.subgraphs {
            graph.subgraphs.entry(k.clone()).or_insert_with(|| g.clone());
        }
    }
    for n in graph.nodes.values_mut() {
        n.inputs.retain(|_, s| {
            if s.node != id {
                return true;
            }
            let port = s.output.clone().or(first_output.clone()).unwrap_or_default();
            match outputs.get(&port) {
                Some(Some(src)) => {
                    *s = src.clone();
                    true
                }
                _ => false,
            }
        });
    }
    Ok(added)
}

/// A constant node giving an unwired input node's default.
fn constant_for(input: &Node) -> Node {
    let (kind, param) = match input.kind.as_str() {
        "graph_input_color" => ("color", "color"),
        "graph_input_vector" => ("vector", "vector"),
        _ => ("value", "value"),
    };
    let mut n = Node { kind: kind.into(), ..Node::default() };
    let declared = crate::nodes::find(&input.kind).and_then(|d| d.param("default")).and_then(|p| match p.kind {
        crate::node::ParamKind::Float { default, .. } => Some(ParamValue::Float(default as f64)),
        crate::node::ParamKind::Color { default } => Some(ParamValue::numbers(&default)),
        crate::node::ParamKind::Vec3 { default, .. } => Some(ParamValue::numbers(&default)),
        _ => None,
    });
    if let Some(v) = input.params.get("default").cloned().or(declared) {
        n.params.insert(param.into(), v);
    }
    n
}
