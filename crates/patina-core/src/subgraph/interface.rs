//! What an instance shows: its ports and its exposed parameters with the kinds, defaults
//! and ranges of what they bind (the editor's inspector and canvas draw it).

use crate::graph::{Exposed, Graph, GraphRef, Node, ParamValue};
use crate::node::{OutputType, ParamKind, Registry, Slider};
use crate::subgraph::{bind_target, is_input_kind, BindError, Context, Library, Scope, SubgraphError};
use crate::subgraph::{MAX_DEPTH, SEED, SUBGRAPH_KIND};
use crate::value::ValueType;

/// An instance's ports and parameters, as the editor shows them.
#[derive(Clone, Debug, Default)]
pub struct Interface {
    /// The graph's doc.
    pub doc: String,
    /// What `graph` resolved to, for people (`brick_wall`, `parts/bricks.ron`).
    pub label: String,
    /// Input ports in order.
    pub inputs: Vec<Port>,
    /// Output ports in order.
    pub outputs: Vec<Port>,
    /// `seed` first, then the exposed parameters by name.
    pub params: Vec<ExposedParam>,
    /// The graph's presets by name, those that can be applied (see [`super::preset`]).
    pub presets: std::collections::BTreeMap<String, crate::graph::Preset>,
    /// Why each of the others cannot.
    pub preset_errors: Vec<super::PresetError>,
    /// The graph's tags.
    pub tags: Vec<String>,
}

/// A port of an instance.
#[derive(Clone, Debug)]
pub struct Port {
    /// Its name (the inner node's id).
    pub name: String,
    /// Its type where the graph fixes one: an input's declared type, an output's as
    /// [`output_type`] finds it.
    pub ty: Option<ValueType>,
    /// What it means.
    pub doc: String,
}

/// A parameter of an instance.
#[derive(Clone, Debug)]
pub struct ExposedParam {
    /// Its name.
    pub name: String,
    /// What it changes.
    pub doc: String,
    /// Its kind, default (what an instance that does not set it gets) and range.
    pub kind: ParamKind,
    /// How its slider spans it.
    pub slider: Slider,
}

/// The interface of instance `node`, resolved in `cx` (`graph` is the graph holding it,
/// whose embedded subgraphs it may name).
pub fn interface(node: &Node, graph: &Graph, cx: &Context) -> Result<Interface, SubgraphError> {
    let scope = Scope::root(graph, cx);
    let lookup = Lookup { library: cx.library, registry: cx.registry };
    interface_in(node, &scope, lookup, 0)
}

/// Where an interface's references and node types are looked up.
#[derive(Clone, Copy)]
struct Lookup<'a> {
    library: &'a Library,
    registry: Registry,
}

fn interface_in(node: &Node, scope: &Scope, lookup: Lookup, depth: usize) -> Result<Interface, SubgraphError> {
    let r = node.graph.as_ref().ok_or(SubgraphError::NoGraph)?;
    if depth > MAX_DEPTH {
        return Err(SubgraphError::TooDeep);
    }
    let resolved = scope.resolve(r, lookup.library)?;
    let g = &resolved.graph;
    let inputs = g
        .nodes
        .iter()
        .filter(|(_, n)| is_input_kind(&n.kind))
        .map(|(id, n)| Port {
            name: id.clone(),
            ty: lookup.registry.find(&n.kind).and_then(|d| match d.outputs[0].ty {
                crate::node::OutputType::Fixed(t) => Some(t),
                _ => None,
            }),
            doc: match n.params.get("doc") {
                Some(ParamValue::Text(t)) => t.clone(),
                _ => String::new(),
            },
        })
        .collect();
    let nested = Nested { graph: g, scope: &resolved.scope, lookup, depth, outputs: Default::default() };
    let outputs = g
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == "graph_output")
        .map(|(id, _)| {
            let ty = output_type(g, id, 0, lookup.registry, &nested);
            Port { name: id.clone(), ty: Some(ty), doc: String::new() }
        })
        .collect();
    let mut params = vec![ExposedParam {
        name: SEED.into(),
        doc: "Offsets every seed inside, so that two instances differ.".into(),
        kind: ParamKind::Int { default: 0, min: 0, max: i32::MAX },
        slider: Slider { soft: Some((0.0, 100.0)), log: false },
    }];
    for (name, exposed) in &g.params {
        let (kind, slider) = exposed_kind(g, exposed, &resolved.scope, lookup, depth).map_err(|e| {
            SubgraphError::Exposed { what: resolved.what.clone(), name: name.clone(), error: Box::new(e) }
        })?;
        params.push(ExposedParam { name: name.clone(), doc: exposed.doc.clone(), kind, slider });
    }
    let label = match r {
        GraphRef::Embedded(name) => name.clone(),
        _ => resolved.label,
    };
    let (mut presets, mut preset_errors) = (std::collections::BTreeMap::new(), Vec::new());
    for name in g.presets.keys() {
        match super::preset(g, name) {
            Ok(values) => {
                presets.insert(name.clone(), values.clone());
            }
            Err(e) => preset_errors.push(e),
        }
    }
    Ok(Interface { doc: g.doc.clone(), label, inputs, outputs, params, presets, preset_errors, tags: g.tags.clone() })
}

/// The kind of an exposed parameter: its first binding's, with the exposed default and range.
fn exposed_kind(
    g: &Graph,
    exposed: &Exposed,
    scope: &Scope,
    lookup: Lookup,
    depth: usize,
) -> Result<(ParamKind, Slider), SubgraphError> {
    let target = exposed.bind.first().ok_or(BindError::Nothing)?;
    let (n, p) = bind_target(g, target, lookup.registry)?;
    let node = &g.nodes[n];
    let (kind, slider) = if node.kind == SUBGRAPH_KIND {
        let inner = interface_in(node, scope, lookup, depth + 1)?;
        let found = inner.params.into_iter().find(|x| x.name == p);
        let x = found.ok_or_else(|| BindError::NotExposed { target: target.clone() })?;
        (x.kind, x.slider)
    } else {
        let unknown = || BindError::UnknownType { target: target.clone(), kind: node.kind.clone() };
        let def = lookup.registry.find(&node.kind).ok_or_else(unknown)?;
        let d = def.param(p).expect("bind_target checked");
        (d.kind, d.slider)
    };
    let value = exposed.default.as_ref().or(node.params.get(p));
    let kind = with_default(kind, value, exposed);
    Ok((whole(kind, exposed), within(slider, &kind)))
}

/// An `integer` exposed number as an integer parameter over the whole numbers of its range.
fn whole(kind: ParamKind, exposed: &Exposed) -> ParamKind {
    match kind {
        ParamKind::Float { default, min, max } if exposed.integer => ParamKind::Int {
            default: (default + 0.5).floor() as i32,
            min: min.ceil().max(i32::MIN as f32) as i32,
            max: max.floor().min(i32::MAX as f32) as i32,
        },
        other => other,
    }
}

/// The inner parameter's slider, its soft range cut to the exposed range (or that range
/// where they do not meet), so the handle never sits pinned beyond an end.
fn within(slider: Slider, kind: &ParamKind) -> Slider {
    let range = match *kind {
        ParamKind::Float { min, max, .. } => (min, max),
        ParamKind::Int { min, max, .. } => (min as f32, max as f32),
        _ => return slider,
    };
    let soft = match slider.soft {
        Some((lo, hi)) if lo.max(range.0) < hi.min(range.1) => (lo.max(range.0), hi.min(range.1)),
        _ if range.1 - range.0 < 1.0e6 => range,
        _ => return slider,
    };
    // A log slider needs a positive range.
    Slider { soft: Some(soft), log: slider.log && soft.0 > 0.0 }
}

/// `kind` with `value` as its default (when it fits) and the exposed range.
fn with_default(kind: ParamKind, value: Option<&ParamValue>, exposed: &Exposed) -> ParamKind {
    let num = value.and_then(ParamValue::as_f64);
    let lo = |m: f64| exposed.min.map_or(m, |x| x.max(m));
    let hi = |m: f64| exposed.max.map_or(m, |x| x.min(m));
    let list = |n: usize| match value {
        Some(ParamValue::List(xs)) if xs.len() == n => xs.iter().map(|x| x.as_f64().map(|f| f as f32)).collect(),
        _ => None,
    };
    match kind {
        ParamKind::Float { default, min, max } => ParamKind::Float {
            default: num.map_or(default, |x| x as f32),
            min: lo(min as f64) as f32,
            max: hi(max as f64) as f32,
        },
        ParamKind::Int { default, min, max } => ParamKind::Int {
            default: num.map_or(default, |x| x as i32),
            min: lo(min as f64) as i32,
            max: hi(max as f64) as i32,
        },
        ParamKind::Bool { default } => ParamKind::Bool {
            default: match value {
                Some(ParamValue::Bool(b)) => *b,
                _ => default,
            },
        },
        ParamKind::Enum { default, options } => ParamKind::Enum {
            default: match value {
                Some(ParamValue::Text(t)) => options.iter().find(|o| **o == t).copied().unwrap_or(default),
                _ => default,
            },
            options,
        },
        ParamKind::Color { default } => {
            let v: Option<Vec<f32>> = list(4);
            ParamKind::Color { default: v.map_or(default, |v| [v[0], v[1], v[2], v[3]]) }
        }
        ParamKind::Vec3 { default, min, max } => {
            let v: Option<Vec<f32>> = list(3);
            ParamKind::Vec3 { default: v.map_or(default, |v| [v[0], v[1], v[2]]), min, max }
        }
        ParamKind::Rotation { default } => {
            let v: Option<Vec<f32>> = list(3);
            ParamKind::Rotation { default: v.map_or(default, |v| [v[0], v[1], v[2]]) }
        }
        other => other,
    }
}

/// Where [`output_type`] finds the output ports of an instance: its interface, or what a
/// user interface drew of it.
pub trait InstanceOutputs {
    /// The index of output port `name` of instance `node`.
    fn index(&self, node: &str, name: &str) -> Option<usize>;
    /// The type of output port `output` of instance `node`, where its graph says it.
    fn ty(&self, node: &str, output: usize) -> Option<ValueType>;
}

/// The instances inside a graph whose interface is being read, each resolved once.
struct Nested<'a> {
    graph: &'a Graph,
    scope: &'a Scope,
    lookup: Lookup<'a>,
    depth: usize,
    outputs: std::cell::RefCell<std::collections::BTreeMap<String, Vec<Port>>>,
}

impl Nested<'_> {
    /// What `f` makes of instance `node`'s output ports (none when they cannot be read).
    fn with<T>(&self, node: &str, f: impl FnOnce(&[Port]) -> Option<T>) -> Option<T> {
        let mut outputs = self.outputs.borrow_mut();
        if !outputs.contains_key(node) {
            let ports = self
                .graph
                .nodes
                .get(node)
                .and_then(|n| interface_in(n, self.scope, self.lookup, self.depth + 1).ok().map(|i| i.outputs));
            outputs.insert(node.to_string(), ports.unwrap_or_default());
        }
        f(&outputs[node])
    }
}

impl InstanceOutputs for Nested<'_> {
    fn index(&self, node: &str, name: &str) -> Option<usize> {
        self.with(node, |ports| ports.iter().position(|p| p.name == name))
    }

    fn ty(&self, node: &str, output: usize) -> Option<ValueType> {
        self.with(node, |ports| ports.get(output)?.ty)
    }
}

/// How deeply [`output_type`] follows generic nodes' inputs.
const MAX_TYPE_DEPTH: usize = 64;

/// The type of output `output` of node `node` in `graph` as written (before compiling, so
/// also where it does not compile, as the editor draws it): a fixed type, a generic node's
/// widest wired input, an instance's output port as `instances` gives it (its
/// interface's). `Scalar` where nothing says more (an unknown node, a cycle).
pub fn output_type(
    graph: &Graph,
    node: &str,
    output: usize,
    registry: Registry,
    instances: &dyn InstanceOutputs,
) -> ValueType {
    output_type_at(graph, node, output, registry, instances, 0)
}

fn output_type_at(
    graph: &Graph,
    node: &str,
    output: usize,
    registry: Registry,
    instances: &dyn InstanceOutputs,
    depth: usize,
) -> ValueType {
    let Some(n) = graph.nodes.get(node) else { return ValueType::Scalar };
    if n.kind == SUBGRAPH_KIND {
        return instances.ty(node, output).unwrap_or(ValueType::Scalar);
    }
    let Some(def) = registry.find(&n.kind) else { return ValueType::Scalar };
    match def.outputs.get(output).map(|d| d.ty) {
        Some(OutputType::Fixed(t)) => t,
        Some(OutputType::Widest(names)) if depth < MAX_TYPE_DEPTH => names
            .iter()
            .filter_map(|name| n.inputs.get(*name))
            .map(|s| {
                let index = match (&s.output, graph.nodes.get(&s.node)) {
                    (Some(name), Some(m)) if m.kind == SUBGRAPH_KIND => instances.index(&s.node, name).unwrap_or(0),
                    (Some(name), Some(m)) => registry.find(&m.kind).and_then(|d| d.output_index(name)).unwrap_or(0),
                    _ => 0,
                };
                output_type_at(graph, &s.node, index, registry, instances, depth + 1)
            })
            .max()
            .unwrap_or(ValueType::Scalar),
        _ => ValueType::Scalar,
    }
}
