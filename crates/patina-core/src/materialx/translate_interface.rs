//! The graph's exposed parameters as the nodegraph's interface inputs: a translated
//! node's parameter that the graph exposes reads the interface input of that name instead
//! of a value, so the material is edited in a MaterialX tool as in Patina's inspector.
//! Only parameters of translated nodes become inputs (a baked node's are in its image).

use super::{mx_type, values, Attr, Operand, Writer};
use crate::graph::Exposed;
use std::collections::BTreeMap;

/// Which exposed parameter sets each `(node, parameter)`.
pub(super) type Exposures = BTreeMap<(String, String), String>;

/// The exposures of a graph's exposed parameters (`bind: ["node.parameter", ...]`), its
/// nodes' ids under `prefix` (an instance's path and `/`) in the program.
pub(super) fn exposures(exposed: &BTreeMap<String, Exposed>, prefix: &str) -> Exposures {
    let mut by_target = Exposures::new();
    for (name, e) in exposed {
        for target in &e.bind {
            if let Some((node, param)) = target.split_once('.') {
                by_target.insert((format!("{prefix}{node}"), param.to_string()), name.clone());
            }
        }
    }
    by_target
}

/// An input of the nodegraph's interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Interface {
    /// Its name: the exposed parameter's, made a valid MaterialX name.
    pub name: String,
    /// Its MaterialX type.
    pub ty: &'static str,
    /// Its value, as written: the parameter's value in this export.
    pub value: String,
    /// What it changes (the exposed parameter's doc).
    pub doc: String,
}

impl Writer<'_> {
    /// Parameter `name` of node `n`, whose value here is `value`: the value, or where the
    /// graph exposes the parameter a node reading its interface input.
    pub(super) fn param(&mut self, n: usize, name: &str, value: Operand) -> Operand {
        let Operand::Value(v, ty) = &value else { return value };
        match self.interface_node(n, name, mx_type(*ty), values(v)) {
            Some(node) => Operand::Node(node, *ty),
            None => value,
        }
    }

    /// Float parameter `name` of node `n` (`default` if it has none), as [`Writer::param`].
    pub(super) fn float_param(&mut self, n: usize, name: &str, default: f32) -> Operand {
        let v = self.program.nodes[n].float(name).unwrap_or(default);
        self.param(n, name, Self::float(v))
    }

    /// Parameter `name` of node `n` as an input's source of MaterialX type `ty`, its value
    /// written `value`: that value, or where exposed the interface input.
    pub(super) fn param_attr(&mut self, n: usize, name: &str, ty: &'static str, value: String) -> Attr {
        match self.interface_node(n, name, ty, value.clone()) {
            Some(node) => Attr::Node(node),
            None => Attr::Value(value),
        }
    }

    /// Whether parameter `name` of node `n` is exposed.
    pub(super) fn is_exposed(&self, n: usize, name: &str) -> bool {
        self.exposures.contains_key(&(self.program.nodes[n].id.clone(), name.to_string()))
    }

    /// The `constant` node reading interface input `input` of MaterialX type `ty`: one
    /// node per input.
    pub(super) fn interface_constant(&mut self, input: &str, ty: &'static str) -> String {
        if let Some(node) = self.interface_nodes.get(input) {
            return node.clone();
        }
        let node = self.raw("constant", ty, &[("value", ty, Attr::Interface(input.to_string()))]);
        self.interface_nodes.insert(input.to_string(), node.clone());
        node
    }

    /// The `constant` node reading the interface input that parameter `name` of node `n`
    /// is exposed as (declared on first use, with this `value`), if it is exposed with this
    /// type: one node per input.
    fn interface_node(&mut self, n: usize, name: &str, ty: &'static str, value: String) -> Option<String> {
        let id = self.program.nodes[n].id.clone();
        self.interface_node_of(&id, name, ty, value)
    }

    /// [`Writer::interface_node`] of parameter `name` of graph node `id` (an instance's
    /// too).
    pub(super) fn interface_node_of(
        &mut self,
        id: &str,
        name: &str,
        ty: &'static str,
        value: String,
    ) -> Option<String> {
        let exposed = self.exposures.get(&(id.to_string(), name.to_string()))?.clone();
        let input = super::super::valid_name(&exposed);
        if let Some(known) = self.out.interface.iter().find(|i| i.name == input) {
            if known.ty != ty {
                // Bound to parameters of other types (a colour and its grey): keep the value.
                return None;
            }
        } else {
            let doc = self.exposed.get(&exposed).map(|e| e.doc.clone()).unwrap_or_default();
            self.out.interface.push(Interface { name: input.clone(), ty, value, doc });
        }
        Some(self.interface_constant(&input, ty))
    }
}
