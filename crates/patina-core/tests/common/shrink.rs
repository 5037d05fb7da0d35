//! Shrinking a failing graph to a small one that still fails (greedy delta debugging):
//! what a random test writes for a person to read and for the regression corpus.

use patina_core::graph::Graph;

/// `graph` made as small as it can be while `fails` still holds of it: nodes removed one
/// at a time (the wires they fed dropped, so those inputs take their defaults), then
/// wires dropped, parameters reset to their defaults and muted nodes unmuted, over and
/// over until a whole pass changes nothing. `fails` must hold of `graph` itself.
pub fn shrink(graph: &Graph, fails: impl Fn(&Graph) -> bool) -> Graph {
    let mut best = graph.clone();
    loop {
        let before = size(&best);
        for id in best.nodes.keys().filter(|id| *id != "out").cloned().collect::<Vec<_>>() {
            let mut smaller = best.clone();
            smaller.nodes.remove(&id);
            for node in smaller.nodes.values_mut() {
                node.inputs.retain(|_, source| source.node != id);
            }
            if fails(&smaller) {
                best = smaller;
            }
        }
        for (id, input) in wires(&best) {
            let mut smaller = best.clone();
            smaller.nodes.get_mut(&id).expect("a node").inputs.remove(&input);
            if fails(&smaller) {
                best = smaller;
            }
        }
        for id in best.nodes.keys().cloned().collect::<Vec<_>>() {
            let node = &best.nodes[&id];
            if node.params.is_empty() && !node.muted {
                continue;
            }
            let mut smaller = best.clone();
            let node = smaller.nodes.get_mut(&id).expect("a node");
            node.params.clear();
            node.muted = false;
            if fails(&smaller) {
                best = smaller;
            }
        }
        if size(&best) == before {
            return best;
        }
    }
}

/// Every wire of `graph`: the node it goes into and the input.
fn wires(graph: &Graph) -> Vec<(String, String)> {
    graph.nodes.iter().flat_map(|(id, n)| n.inputs.keys().map(move |i| (id.clone(), i.clone()))).collect()
}

/// How much there is of `graph`: nodes, wires, set parameters and muted nodes.
fn size(graph: &Graph) -> usize {
    graph.nodes.values().map(|n| 1 + n.inputs.len() + n.params.len() + n.muted as usize).sum()
}
