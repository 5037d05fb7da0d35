//! Automatic layout: where the nodes of a graph written by hand (without positions) go,
//! in columns by their depth, so that wires run left to right.

use crate::editor::canvas::shape::node_height;
use crate::editor::canvas::{HEADER, ROW, THUMB};
use crate::graph::{Graph, NodeId};
use crate::nodes;
use egui::Pos2;
use std::collections::BTreeMap;

/// Where each node sits. Nodes without a layout entry (a graph written by hand) are laid
/// out in columns by their depth in the graph, sources on the left, so that wires run
/// left to right.
pub(crate) fn positions(graph: &Graph) -> BTreeMap<NodeId, Pos2> {
    let missing = graph.nodes.keys().any(|id| !graph.layout.nodes.contains_key(id));
    let auto = if missing { layered(graph) } else { BTreeMap::new() };
    graph
        .nodes
        .keys()
        .map(|id| {
            let p = graph.layout.nodes.get(id).copied().map(|p| Pos2::new(p.x, p.y));
            (id.clone(), p.or_else(|| auto.get(id).copied()).unwrap_or(Pos2::ZERO))
        })
        .collect()
}

/// Column = longest chain of wires from a source (bounded, so a cycle cannot loop),
/// nodes stacked by id within a column.
fn layered(graph: &Graph) -> BTreeMap<NodeId, Pos2> {
    let n = graph.nodes.len();
    let mut depth: BTreeMap<&str, usize> = graph.nodes.keys().map(|id| (id.as_str(), 0)).collect();
    for _ in 0..n {
        let mut changed = false;
        for (id, node) in &graph.nodes {
            for source in node.inputs.values() {
                let Some(&d) = depth.get(source.node.as_str()) else { continue };
                if d + 1 > depth[id.as_str()] && d < n {
                    depth.insert(id, d + 1);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut next_y: BTreeMap<usize, f32> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for (id, node) in &graph.nodes {
        let column = depth[id.as_str()];
        let y = next_y.entry(column).or_insert(0.0);
        out.insert(id.clone(), Pos2::new(column as f32 * 230.0, *y));
        *y += nodes::find(&node.kind).map_or(HEADER + THUMB + 8.0 + 3.0 * ROW + 6.0, node_height) + 30.0;
    }
    out
}
