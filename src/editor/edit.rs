//! Graph edits the editor performs: adding, deleting, duplicating, copying and pasting
//! nodes, and wiring with a refusal that says why. Plain functions on the model, so the
//! tests can drive them without a window.

use crate::compile::{compile_in, resolve_param, Diagnostic, Severity};
use crate::graph::{Graph, Node, NodeId, ParamValue, Position, Source};
use crate::node::{NodeDef, ParamKind};
use crate::nodes;
use crate::subgraph::Context;
use std::collections::{BTreeMap, BTreeSet};

/// A node of type `def` with every parameter written out at its default (so that a later
/// change of default never changes a saved graph).
pub fn new_node(def: &NodeDef) -> Node {
    let params = def.params.iter().map(|p| (p.name.to_string(), default_value(&p.kind))).collect();
    Node { kind: def.id.into(), params, ..Node::default() }
}

/// The file value of a parameter's default.
pub fn default_value(kind: &ParamKind) -> ParamValue {
    match resolve_param(kind, None).expect("declared defaults are valid") {
        crate::compile::ParamVal::Float(f) => ParamValue::Float(f as f64),
        crate::compile::ParamVal::Int(i) => ParamValue::Int(i as i64),
        crate::compile::ParamVal::Bool(b) => ParamValue::Bool(b),
        crate::compile::ParamVal::Enum(i) => match kind {
            ParamKind::Enum { options, .. } => ParamValue::Text(options[i].to_string()),
            _ => unreachable!("enum values come from enum kinds"),
        },
        crate::compile::ParamVal::Color(c) => ParamValue::numbers(&c),
        crate::compile::ParamVal::Vec3(v) => ParamValue::numbers(&v),
        crate::compile::ParamVal::Rotation { degrees, .. } => ParamValue::numbers(&degrees),
        crate::compile::ParamVal::Ramp(stops) => ramp_value(&stops),
        crate::compile::ParamVal::Text(t) => ParamValue::Text(t),
        crate::compile::ParamVal::Resolution(r) => resolution_value(r),
    }
}

/// The file value of a buffer size: the number of texels, or the factor as text (`"x1/2"`).
pub fn resolution_value(r: crate::buffer::Resolution) -> ParamValue {
    match r {
        crate::buffer::Resolution::Absolute(n) => ParamValue::Int(n as i64),
        relative => ParamValue::Text(relative.to_string()),
    }
}

/// The file value of ramp stops.
pub fn ramp_value(stops: &[(f32, [f32; 4])]) -> ParamValue {
    ParamValue::List(
        stops
            .iter()
            .map(|(p, c)| ParamValue::List(vec![ParamValue::Float(*p as f64), ParamValue::numbers(c)]))
            .collect(),
    )
}

/// A fresh node id for a node of type `kind`: `kind`, `kind2`, `kind3`, ...
pub fn fresh_id(graph: &Graph, kind: &str, taken: &BTreeSet<NodeId>) -> NodeId {
    let base: String = kind.chars().filter(|c| *c != '_').collect();
    (1..)
        .map(|n| if n == 1 { base.clone() } else { format!("{base}{n}") })
        .find(|id| !graph.nodes.contains_key(id) && !taken.contains(id))
        .expect("an unbounded search finds a free id")
}

/// Adds a node of type `kind` at `pos`; returns its id.
pub fn add_node(graph: &mut Graph, kind: &str, pos: Position) -> Option<NodeId> {
    let def = nodes::find(kind)?;
    let id = fresh_id(graph, kind, &BTreeSet::new());
    graph.nodes.insert(id.clone(), new_node(def));
    graph.layout.nodes.insert(id.clone(), pos);
    place_clear(graph, &BTreeSet::from([id.clone()]));
    Some(id)
}

/// Adds an instance of graph `r` at `pos`, its id made from `name`; returns its id.
pub fn add_instance(graph: &mut Graph, r: crate::graph::GraphRef, name: &str, pos: Position) -> NodeId {
    let id = fresh_id(graph, name, &BTreeSet::new());
    let node = Node { kind: crate::subgraph::SUBGRAPH_KIND.into(), graph: Some(r), ..Node::default() };
    graph.nodes.insert(id.clone(), node);
    graph.layout.nodes.insert(id.clone(), pos);
    place_clear(graph, &BTreeSet::from([id.clone()]));
    id
}

pub use super::placement::place_clear;

/// Splices node `id` into the wire that feeds input `input` of node `to`: the wire's source
/// goes into the first of the node's inputs that takes it, and the first of its outputs
/// that fits goes on into `to`. If no such pair exists the graph is unchanged and the
/// reason returned.
pub fn insert_on_wire(graph: &mut Graph, id: &str, to: &str, input: &str, cx: &Context) -> Result<(), String> {
    let source = graph.nodes.get(to).and_then(|n| n.inputs.get(input)).cloned().ok_or("there is no such wire")?;
    let def = graph.nodes.get(id).and_then(|n| nodes::find(&n.kind)).ok_or("only a library node can be spliced in")?;
    let mut last = String::from("it has no inputs");
    for i in def.inputs {
        let mut tentative = graph.clone();
        if let Err(why) = connect_in(&mut tentative, source.clone(), id, i.name, cx) {
            last = why;
            continue;
        }
        for o in def.outputs {
            let mut done = tentative.clone();
            match connect_in(&mut done, Source::port(id, o.name), to, input, cx) {
                Ok(()) => {
                    *graph = done;
                    return Ok(());
                }
                Err(why) => last = why,
            }
        }
    }
    Err(last)
}

/// Mutes the nodes `ids` (each then passes its first fitting input through), or unmutes
/// them when they all are muted already.
pub fn toggle_mute(graph: &mut Graph, ids: &BTreeSet<NodeId>) {
    let all = ids.iter().all(|id| graph.nodes.get(id).is_some_and(|n| n.muted));
    for id in ids {
        if let Some(n) = graph.nodes.get_mut(id) {
            n.muted = !all;
        }
    }
}

/// Removes nodes and every wire that reads from them.
pub fn delete_nodes(graph: &mut Graph, ids: &BTreeSet<NodeId>) {
    for id in ids {
        graph.nodes.remove(id);
        graph.layout.nodes.remove(id);
    }
    for node in graph.nodes.values_mut() {
        node.inputs.retain(|_, s| !ids.contains(&s.node));
    }
}

fn errors(graph: &Graph, cx: &Context) -> Vec<Diagnostic> {
    match compile_in(graph, cx) {
        Ok(_) => Vec::new(),
        Err(d) => d.into_iter().filter(|d| d.severity == Severity::Error).collect(),
    }
}

/// Wires `from` into input `input` of node `to`, unless that would make a cycle or join
/// types that do not convert: then the graph is unchanged and the reason returned.
pub fn connect(graph: &mut Graph, from: Source, to: &str, input: &str) -> Result<(), String> {
    connect_in(graph, from, to, input, &Context::default())
}

/// [`connect`], with the graph's subgraphs resolved in `cx`.
pub fn connect_in(graph: &mut Graph, from: Source, to: &str, input: &str, cx: &Context) -> Result<(), String> {
    if from.node == to {
        return Err("a node cannot feed itself".into());
    }
    let before = errors(graph, cx);
    let mut tentative = graph.clone();
    let node = tentative.nodes.get_mut(to).ok_or_else(|| format!("there is no node `{to}`"))?;
    node.inputs.insert(input.to_string(), from);
    let after = errors(&tentative, cx);
    if let Some(new) = after.iter().find(|d| !before.contains(d)) {
        return Err(new.message.clone());
    }
    *graph = tentative;
    Ok(())
}

/// Removes the wire into input `input` of node `to`.
pub fn disconnect(graph: &mut Graph, to: &str, input: &str) -> Option<Source> {
    graph.nodes.get_mut(to)?.inputs.remove(input)
}

/// The selected nodes as graph-file text (with their layout and the wires among them),
/// for the clipboard: another window or a text editor can read it.
pub fn copy_text(graph: &Graph, ids: &BTreeSet<NodeId>) -> String {
    let mut part = Graph::default();
    for id in ids {
        if let Some(node) = graph.nodes.get(id) {
            let mut node = node.clone();
            node.inputs.retain(|_, s| ids.contains(&s.node));
            part.nodes.insert(id.clone(), node);
            if let Some(p) = graph.layout.nodes.get(id) {
                part.layout.nodes.insert(id.clone(), *p);
            }
        }
    }
    crate::file::to_string(&part)
}

/// Pastes graph-file text: its nodes get fresh ids (wires among them follow), shifted by
/// `offset`. Returns the new ids, or why the text is not a graph.
pub fn paste_text(graph: &mut Graph, text: &str, offset: Position) -> Result<BTreeSet<NodeId>, String> {
    let mut part = crate::file::from_str(text, "clipboard").map_err(|e| e.to_string())?;
    // A graph has one material output: a pasted one joins only a graph without one.
    if graph.nodes.values().any(|n| n.kind == crate::compile::OUTPUT_KIND) {
        part.nodes.retain(|_, n| n.kind != crate::compile::OUTPUT_KIND);
    }
    let mut taken = BTreeSet::new();
    let mut renamed = BTreeMap::new();
    for (id, node) in &part.nodes {
        let fresh = fresh_id(graph, &node.kind, &taken);
        taken.insert(fresh.clone());
        renamed.insert(id.clone(), fresh);
    }
    for (id, node) in part.nodes {
        let mut node = node;
        node.inputs.retain(|_, s| renamed.contains_key(&s.node));
        for s in node.inputs.values_mut() {
            s.node = renamed[&s.node].clone();
        }
        let new = renamed[&id].clone();
        let p = part.layout.nodes.get(&id).copied().unwrap_or_default();
        graph.layout.nodes.insert(new.clone(), Position { x: p.x + offset.x, y: p.y + offset.y });
        graph.nodes.insert(new, node);
    }
    place_clear(graph, &taken);
    Ok(taken)
}

/// Duplicates the selected nodes (Ctrl+D) beside themselves; returns the copies' ids.
pub fn duplicate(graph: &mut Graph, ids: &BTreeSet<NodeId>) -> BTreeSet<NodeId> {
    let text = copy_text(graph, ids);
    paste_text(graph, &text, Position { x: 30.0, y: 30.0 }).unwrap_or_default()
}
