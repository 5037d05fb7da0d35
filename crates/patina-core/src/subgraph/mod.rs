//! Subgraphs: a graph used as a node of another.
//!
//! A `subgraph` node names a graph ([`GraphRef`]: a file, a library graph or one embedded
//! in the file). That graph's `graph_input*` nodes are the instance's input ports, its
//! `graph_output` nodes its outputs (both named by their node ids, in id order), and its
//! exposed `params` the instance's parameters, plus a `seed` that offsets every seed
//! inside so that two instances differ.
//!
//! [`flatten`] replaces every instance by the nodes of its graph, ids prefixed with the
//! instance's path (`wall/mortar`), before [`crate::compile`] sees the graph: so the
//! evaluator, the WGSL generator, buffer caching and costs have no subgraph case. A
//! missing graph, graphs that use each other in a loop, a wire to a port the graph no
//! longer has, are errors on the instance; the graph model keeps the wire.

mod interface;
mod library;
mod overrides;
mod presets;

pub use interface::{interface, output_type, ExposedParam, InstanceOutputs, Interface, Port};
pub use library::{Library, LibraryEntry};
pub use overrides::{apply_inner_overrides, apply_overrides, Override};
pub use presets::{apply_preset, current_preset, preset, set_instance_preset, PresetError};

use crate::diagnostic::Diagnostic;
use crate::file::LoadError;
use crate::graph::{is_valid_id, Exposed, Graph, GraphRef, Node, NodeId, ParamValue, Source};
use crate::ir::OUTPUT_KIND;
use crate::node::{ParamKind, Registry};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The node type of an instance.
pub const SUBGRAPH_KIND: &str = "subgraph";

/// The parameter every instance has, added to every seed inside.
pub const SEED: &str = "seed";

/// How deeply subgraphs may nest.
pub const MAX_DEPTH: usize = 16;

/// Where the references of a graph resolve: the folder of its file (for
/// [`GraphRef::File`]), the library, and the graphs around it whose embedded
/// `subgraphs` it may name (innermost last; the graph's own come first).
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The folder of the graph's file; `None` for a graph never saved (the working folder).
    pub dir: Option<&'a Path>,
    /// The library.
    pub library: &'a Library,
    /// Graphs around this one (when it is itself an embedded graph being edited).
    pub outer: &'a [Graph],
    /// Parameter values set for this compile only (`patina bake --set`).
    pub overrides: &'a [Override],
    /// The graph's own preset to apply for this compile only (`patina bake --values NAME`),
    /// before the overrides.
    pub values: Option<&'a str>,
    /// The node types a graph's `type`s name (the shipped [`crate::nodes::REGISTRY`] by
    /// default): compiling and flattening look nodes up here and nowhere else.
    pub registry: Registry,
}

/// Why a subgraph reference or an instance cannot be used.
#[derive(Clone, Debug, thiserror::Error)]
pub enum SubgraphError {
    /// An instance whose `graph` is missing.
    #[error("names no graph")]
    NoGraph,
    /// Instances inside instances, deeper than [`MAX_DEPTH`].
    #[error("subgraphs nest more than {MAX_DEPTH} deep")]
    TooDeep,
    /// A graph file (or a shipped graph) that does not load.
    #[error("{0}")]
    Load(Arc<LoadError>),
    /// A library name that no folder and no shipped graph has.
    #[error("there is no library graph `{name}` ({known})")]
    NotInLibrary {
        /// The name.
        name: String,
        /// The nearest names the library has (`did you mean ...?`), or all of them.
        known: String,
    },
    /// An embedded name that the file's `subgraphs` table does not hold.
    #[error("there is no embedded graph `{name}` in this file (it has: {known})")]
    NoEmbedded {
        /// The name.
        name: String,
        /// The embedded graphs there are, comma-separated, or `none`.
        known: String,
    },
    /// An exposed parameter whose binding is broken.
    #[error("{what}'s parameter `{name}` {error}")]
    Exposed {
        /// The reference whose graph exposes it (`library graph `brick_wall``).
        what: String,
        /// The exposed parameter.
        name: String,
        /// What is wrong with its binding.
        error: Box<SubgraphError>,
    },
    /// A binding that names no parameter.
    #[error(transparent)]
    Bind(#[from] BindError),
    /// An instance whose values do not fit its graph (the diagnostics flattening gives).
    #[error("{}", messages(.0))]
    Instance(Vec<Diagnostic>),
}

/// What is wrong with an exposed parameter's binding (`bind: ["node.param"]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BindError {
    /// An exposed parameter with no binding.
    #[error("binds nothing")]
    Nothing,
    /// A binding without a dot.
    #[error("binds `{target}`, which is not `node.parameter`")]
    NotNodeParam {
        /// The binding as written.
        target: String,
    },
    /// A binding to a node the graph does not have.
    #[error("binds `{target}`, but the graph has no node `{node}`")]
    NoNode {
        /// The binding as written.
        target: String,
        /// Its node.
        node: String,
    },
    /// A binding to a parameter the node's type does not have.
    #[error("binds `{target}`, but `{kind}` has no parameter `{param}`")]
    NoParam {
        /// The binding as written.
        target: String,
        /// The node's type.
        kind: String,
        /// Its parameter.
        param: String,
    },
    /// A binding to a parameter that an inner instance does not expose.
    #[error("binds `{target}`, which that subgraph does not expose")]
    NotExposed {
        /// The binding as written.
        target: String,
    },
    /// A binding to a node of a type the registry does not have.
    #[error("binds `{target}`, of unknown type `{kind}`")]
    UnknownType {
        /// The binding as written.
        target: String,
        /// The node's type.
        kind: String,
    },
}

fn messages(diags: &[Diagnostic]) -> String {
    diags.iter().map(|d| d.message.as_str()).collect::<Vec<_>>().join("; ")
}

/// An owned [`Context`], for threads and UI state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Resolver {
    /// The folder of the graph's file.
    pub dir: Option<PathBuf>,
    /// The library.
    pub library: Library,
    /// Graphs around this one, outermost first.
    pub outer: Vec<Graph>,
}

impl Resolver {
    /// The context to resolve in.
    pub fn context(&self) -> Context<'_> {
        Context {
            dir: self.dir.as_deref(),
            library: &self.library,
            outer: &self.outer,
            overrides: &[],
            values: None,
            registry: crate::nodes::REGISTRY,
        }
    }
}

/// The entry point that names the shipped node library: the working folder, the shipped
/// graphs, [`crate::nodes::REGISTRY`].
impl Default for Context<'_> {
    fn default() -> Self {
        Context {
            dir: None,
            library: Library::builtin(),
            outer: &[],
            overrides: &[],
            values: None,
            registry: crate::nodes::REGISTRY,
        }
    }
}

/// A resolved reference: the graph, where its own references resolve, and names for
/// messages and loop detection.
pub(crate) struct Resolved {
    pub(crate) graph: Arc<Graph>,
    /// The reference, for messages (`library graph `brick_wall``).
    pub(crate) what: String,
    pub(crate) scope: Scope,
    key: String,
    pub(crate) label: String,
}

/// The `subgraphs` table of `graph` alone, as a scope holds it.
fn table(graph: &Graph) -> Arc<Graph> {
    Arc::new(Graph { subgraphs: graph.subgraphs.clone(), ..Graph::default() })
}

/// Where references inside a graph resolve.
#[derive(Clone)]
pub(crate) struct Scope {
    dir: Option<PathBuf>,
    /// Graphs whose `subgraphs` are visible, innermost last.
    embedded: Vec<Arc<Graph>>,
}

impl Scope {
    pub(crate) fn root(graph: &Graph, cx: &Context) -> Scope {
        let mut embedded: Vec<Arc<Graph>> = cx.outer.iter().map(table).collect();
        embedded.push(table(graph));
        Scope { dir: cx.dir.map(Path::to_path_buf), embedded }
    }

    pub(crate) fn resolve(&self, r: &GraphRef, library: &Library) -> Result<Resolved, SubgraphError> {
        match r {
            GraphRef::File(p) => {
                let path = match &self.dir {
                    Some(d) => d.join(p),
                    None => PathBuf::from(p),
                };
                let graph = crate::file::load(&path).map_err(|e| SubgraphError::Load(Arc::new(e)))?;
                let key = std::fs::canonicalize(&path).unwrap_or(path.clone()).display().to_string();
                let dir = path.parent().map(Path::to_path_buf);
                Ok(Resolved {
                    scope: Scope::of_file(&graph, dir),
                    graph: Arc::new(graph),
                    key,
                    label: p.clone(),
                    what: r.to_string(),
                })
            }
            GraphRef::Library(name) => {
                let (graph, dir, origin) = library.load(name)?;
                Ok(Resolved {
                    scope: Scope::of_file(&graph, dir),
                    graph,
                    key: origin,
                    label: name.clone(),
                    what: r.to_string(),
                })
            }
            GraphRef::Embedded(name) => {
                // The table it is found in identifies it (for loops), not the depth.
                let found = self.embedded.iter().enumerate().rev().find_map(|(i, g)| Some((i, g.subgraphs.get(name)?)));
                let Some((found_in, graph)) = found else {
                    let known: Vec<&String> = self.embedded.iter().flat_map(|g| g.subgraphs.keys()).collect();
                    let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
                    let known = if known.is_empty() { "none".to_string() } else { known.join(", ") };
                    return Err(SubgraphError::NoEmbedded { name: name.clone(), known });
                };
                let mut scope = self.clone();
                scope.embedded.push(table(graph));
                let key = format!("embedded:{name}@{found_in}");
                Ok(Resolved {
                    graph: Arc::new(graph.clone()),
                    scope,
                    key,
                    label: format!("{name} (embedded)"),
                    what: r.to_string(),
                })
            }
        }
    }

    fn of_file(graph: &Graph, dir: Option<PathBuf>) -> Scope {
        Scope { dir, embedded: vec![table(graph)] }
    }
}

/// A graph with every instance replaced by its nodes, and where each top-level
/// instance's outputs now come from.
#[derive(Clone, Debug, Default)]
pub struct Flat {
    /// The flattened graph (no `subgraph` nodes; inner ids are paths like `wall/mortar`).
    pub graph: Graph,
    /// Top-level instance id -> its output ports and the flattened sources behind them.
    pub instances: BTreeMap<NodeId, Vec<(String, Source)>>,
    /// Every instance, nested ones included, by path.
    pub subgraphs: BTreeMap<NodeId, crate::ir::Instance>,
}

/// Replaces every `subgraph` node of `graph` by its graph's nodes, or returns the errors
/// (each on the instance or node it is about, by path). A graph without a material
/// output but with graph outputs gets one, so a subgraph previews and bakes alone.
pub fn flatten(graph: &Graph, cx: &Context) -> Result<Flat, Vec<Diagnostic>> {
    let mut f = Flattener::new(cx);
    let scope = Scope::root(graph, cx);
    let ports = f.expand(graph, &scope, "", 0, true);
    if f.diags.is_empty() {
        let instances = ports.instances.into_iter().map(|(id, p)| (id.to_string(), p)).collect();
        let flat = Graph { nodes: f.out, ..Graph::default() };
        Ok(Flat { graph: preview_output(flat, f.registry), instances, subgraphs: f.subgraphs })
    } else {
        Err(f.diags)
    }
}

/// Whether `graph` has any instance (a graph without one compiles as it is).
pub fn has_instances(graph: &Graph) -> bool {
    graph.nodes.values().any(|n| n.kind == SUBGRAPH_KIND)
}

/// Graph outputs named like the material's channels feed them; otherwise the first
/// output is the colour.
fn preview_output(mut graph: Graph, registry: Registry) -> Graph {
    if graph.nodes.values().any(|n| n.kind == OUTPUT_KIND) {
        return graph;
    }
    let outputs: Vec<NodeId> = graph
        .nodes
        .iter()
        .filter(|(id, n)| n.kind == "graph_output" && !id.contains('/'))
        .map(|(id, _)| id.clone())
        .collect();
    let Some(first) = outputs.first() else { return graph };
    let channels = registry.find(OUTPUT_KIND).map_or(&[][..], |d| d.inputs);
    let mut out = Node { kind: OUTPUT_KIND.into(), ..Node::default() };
    for id in &outputs {
        if channels.iter().any(|c| c.name == id) {
            out.inputs.insert(id.clone(), Source::node(id));
        }
    }
    if out.inputs.is_empty() {
        out.inputs.insert("base_color".into(), Source::node(first));
    }
    let mut name = OUTPUT_KIND.to_string();
    while graph.nodes.contains_key(&name) {
        name.push('_');
    }
    graph.nodes.insert(name, out);
    graph
}

/// What an expanded graph offers its instance.
#[derive(Default)]
struct Ports<'g> {
    /// `graph_input*` node ids (flattened), by port name.
    inputs: BTreeMap<String, NodeId>,
    /// Output port name -> flattened source, in port order.
    outputs: Vec<(String, Source)>,
    /// This graph's own instances and their ports (the top level's are returned).
    instances: BTreeMap<&'g str, Vec<(String, Source)>>,
}

struct Flattener<'a> {
    library: &'a Library,
    registry: Registry,
    out: BTreeMap<NodeId, Node>,
    /// Every instance expanded, by path.
    subgraphs: BTreeMap<NodeId, crate::ir::Instance>,
    diags: Vec<Diagnostic>,
    /// The graphs being expanded, outermost first: (key, label).
    chain: Vec<(String, String)>,
    /// The folder the flattened graph's file paths are read from.
    root_dir: Option<PathBuf>,
}

/// Whether `kind` is one of a subgraph's input nodes.
pub fn is_input_kind(kind: &str) -> bool {
    matches!(kind, "graph_input" | "graph_input_color" | "graph_input_vector")
}

impl<'a> Flattener<'a> {
    fn new(cx: &Context<'a>) -> Flattener<'a> {
        let root_dir = cx.dir.map(Path::to_path_buf);
        let (out, diags, chain) = (BTreeMap::new(), Vec::new(), Vec::new());
        let subgraphs = BTreeMap::new();
        Flattener { library: cx.library, registry: cx.registry, out, subgraphs, diags, chain, root_dir }
    }

    fn error(&mut self, node: String, message: String) {
        self.diags.push(Diagnostic::error(&node, message));
    }

    /// Copies `g`'s nodes into `out` under `prefix`, expanding its instances.
    fn expand<'g>(&mut self, g: &'g Graph, scope: &Scope, prefix: &str, seed: i64, root: bool) -> Ports<'g> {
        let mut ports = Ports::default();
        let mut copied = Vec::new();
        for (id, node) in &g.nodes {
            let path = format!("{prefix}{id}");
            if !is_valid_id(id) {
                self.error(path, "node ids may only hold letters, digits, `_` and `-`".into());
            } else if node.kind == SUBGRAPH_KIND {
                // A failed instance is left out: wires from it add no second error.
                if let Some(outputs) = self.instance(node, scope, &path, seed) {
                    ports.instances.insert(id.as_str(), outputs);
                }
            } else if node.graph.is_some() {
                self.error(path, format!("only a `{SUBGRAPH_KIND}` node names a graph, not a `{}`", node.kind));
            } else if node.kind != OUTPUT_KIND || root {
                let mut copy = Node { inputs: BTreeMap::new(), ..node.clone() };
                offset_seed(&mut copy, seed, self.registry);
                if scope.dir != self.root_dir {
                    rebase_paths(&mut copy, scope.dir.as_deref(), self.registry);
                }
                if is_input_kind(&node.kind) {
                    ports.inputs.insert(id.clone(), path.clone());
                } else if node.kind == "graph_output" {
                    ports.outputs.push((id.clone(), Source::node(&path)));
                }
                self.out.insert(path.clone(), copy);
                copied.push((id.as_str(), path));
            }
        }
        for (id, path) in copied {
            for (port, src) in &g.nodes[id].inputs {
                if let Some(flat) = self.remap(g, &ports.instances, prefix, src, &path, port) {
                    if let Some(n) = self.out.get_mut(&path) {
                        n.inputs.insert(port.clone(), flat);
                    }
                }
            }
        }
        self.wire_instances(g, &ports.instances, prefix);
        ports
    }

    /// Expands instance `node` at `path`; returns its outputs (`None` when it failed).
    fn instance(&mut self, node: &Node, scope: &Scope, path: &str, seed: i64) -> Option<Vec<(String, Source)>> {
        let Some(r) = &node.graph else {
            self.error(
                path.into(),
                format!("a `{SUBGRAPH_KIND}` node needs a `graph` (a file, library or embedded graph)"),
            );
            return None;
        };
        if self.chain.len() >= MAX_DEPTH {
            self.error(path.into(), format!("subgraphs nest more than {MAX_DEPTH} deep here"));
            return None;
        }
        let resolved = match scope.resolve(r, self.library) {
            Ok(r) => r,
            Err(m) => {
                self.error(path.into(), format!("cannot use {r}: {m}"));
                return None;
            }
        };
        if let Some(at) = self.chain.iter().position(|(k, _)| *k == resolved.key) {
            let mut names: Vec<&str> = self.chain[at..].iter().map(|(_, l)| l.as_str()).collect();
            names.push(&resolved.label);
            let loop_ = names.join(" uses ");
            self.error(path.into(), format!("subgraphs use each other in a loop: {loop_}"));
            return None;
        }
        let inner = self.bind_params(node, &resolved, path)?;
        let own_seed = node.params.get(SEED).and_then(ParamValue::as_f64).unwrap_or(0.0) as i64;
        self.chain.push((resolved.key.clone(), resolved.label.clone()));
        let prefix = format!("{path}/");
        let ports = self.expand(&inner, &resolved.scope, &prefix, seed + own_seed, false);
        self.chain.pop();
        self.subgraphs.insert(path.to_string(), record(r, &resolved, &inner, &ports));
        for port in node.inputs.keys() {
            if !ports.inputs.contains_key(port) {
                let known: Vec<&str> = ports.inputs.keys().map(String::as_str).collect();
                self.error(
                    path.into(),
                    format!(
                        "input `{port}` is wired, but {r} has no input `{port}` any more (it has: {}); the wire is kept",
                        list(&known)
                    ),
                );
            }
        }
        Some(ports.outputs)
    }

    /// Wires each instance's inputs to the `graph_input*` nodes inside it.
    fn wire_instances(&mut self, g: &Graph, instances: &BTreeMap<&str, Vec<(String, Source)>>, prefix: &str) {
        for (id, node) in &g.nodes {
            if node.kind != SUBGRAPH_KIND || !instances.contains_key(id.as_str()) {
                continue;
            }
            let path = format!("{prefix}{id}");
            for (port, src) in &node.inputs {
                let inner = format!("{path}/{port}");
                if !self.out.get(&inner).is_some_and(|n| is_input_kind(&n.kind)) {
                    continue;
                }
                if let Some(flat) = self.remap(g, instances, prefix, src, &path, port) {
                    if let Some(n) = self.out.get_mut(&inner) {
                        n.inputs.insert("value".into(), flat);
                    }
                }
            }
        }
    }

    /// The flattened source of wire `src` (in `g`, at `prefix`) into `consumer`'s `port`.
    fn remap(
        &mut self,
        g: &Graph,
        instances: &BTreeMap<&str, Vec<(String, Source)>>,
        prefix: &str,
        src: &Source,
        consumer: &str,
        port: &str,
    ) -> Option<Source> {
        let mut src = src.clone();
        for _ in 0..=g.nodes.len() {
            let Some(node) = g.nodes.get(&src.node).filter(|n| n.kind == SUBGRAPH_KIND) else {
                return Some(Source { node: format!("{prefix}{}", src.node), output: src.output });
            };
            if node.muted {
                // A muted instance passes its first wired input through.
                src = node.inputs.values().next()?.clone();
                continue;
            }
            let outputs = instances.get(src.node.as_str())?;
            let found = match &src.output {
                None => outputs.first(),
                Some(o) => outputs.iter().find(|(name, _)| name == o),
            };
            return match found {
                Some((_, flat)) => Some(flat.clone()),
                None => {
                    let known: Vec<&str> = outputs.iter().map(|(n, _)| n.as_str()).collect();
                    self.error(
                        consumer.into(),
                        format!(
                            "input `{port}` is wired to `{src}`, but that subgraph has no such output (it has: {}); the wire is kept",
                            list(&known)
                        ),
                    );
                    None
                }
            };
        }
        None
    }

    /// The instance's graph with its exposed parameters written into the nodes they bind.
    fn bind_params(&mut self, node: &Node, r: &Resolved, path: &str) -> Option<Graph> {
        let mut inner = (*r.graph).clone();
        let mut ok = true;
        for name in node.params.keys() {
            if name != SEED && !inner.params.contains_key(name) {
                let known: Vec<&str> = std::iter::once(SEED).chain(inner.params.keys().map(String::as_str)).collect();
                self.error(path.into(), format!("unknown parameter `{name}`: {} exposes {}", r.what, list(&known)));
                ok = false;
            }
        }
        for (name, exposed) in &r.graph.params {
            let value = node.params.get(name).or(exposed.default.as_ref()).cloned();
            if let Some(v) = &value {
                if let Err(m) = check_range(exposed, v) {
                    self.error(path.into(), format!("parameter `{name}`: {m}"));
                    ok = false;
                    continue;
                }
            }
            for target in &exposed.bind {
                match bind_target(&r.graph, target, self.registry) {
                    Ok((n, p)) => {
                        if let Some(v) = &value {
                            if let Some(inner_node) = inner.nodes.get_mut(n) {
                                inner_node.params.insert(p.to_string(), v.clone());
                            }
                        }
                    }
                    Err(m) => {
                        self.error(path.into(), format!("{}'s parameter `{name}` {m}", r.what));
                        ok = false;
                    }
                }
            }
        }
        ok.then_some(inner)
    }
}

/// What a MaterialX export needs of instance `graph` of `r`, expanded into `ports`.
fn record(r: &GraphRef, resolved: &Resolved, graph: &Graph, ports: &Ports) -> crate::ir::Instance {
    let name = match r {
        GraphRef::Library(n) | GraphRef::Embedded(n) => n.clone(),
        GraphRef::File(p) => Path::new(p).file_stem().map_or_else(|| p.clone(), |s| s.to_string_lossy().into()),
    };
    let mut params = graph.params.clone();
    for e in params.values_mut() {
        if e.default.is_none() {
            let first = e.bind.first().and_then(|t| t.split_once('.'));
            e.default = first.and_then(|(n, p)| resolved.graph.nodes.get(n)?.params.get(p).cloned());
        }
    }
    crate::ir::Instance {
        graph: name,
        doc: graph.doc.clone(),
        inputs: ports.inputs.iter().map(|(k, v)| (k.clone(), v.clone())).collect(),
        outputs: ports.outputs.iter().map(|(k, s)| (k.clone(), s.node.clone())).collect(),
        params,
    }
}

fn list(names: &[&str]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// The graph `r` names, as written (in `graph`, resolved in `cx`).
pub fn definition(r: &GraphRef, graph: &Graph, cx: &Context) -> Result<Graph, SubgraphError> {
    let resolved = Scope::root(graph, cx).resolve(r, cx.library)?;
    Ok((*resolved.graph).clone())
}

/// The graph instance `node` (in `graph`) stands for, with its parameter values written
/// into the nodes they bind, and the folder of its file (for a file or a user's library
/// graph): what ungrouping puts back.
pub fn instantiate(node: &Node, graph: &Graph, cx: &Context) -> Result<(Graph, Option<PathBuf>), SubgraphError> {
    let r = node.graph.as_ref().ok_or(SubgraphError::NoGraph)?;
    let scope = Scope::root(graph, cx);
    let resolved = scope.resolve(r, cx.library)?;
    let mut f = Flattener::new(cx);
    match f.bind_params(node, &resolved, "") {
        Some(inner) => Ok((inner, resolved.scope.dir.filter(|_| !matches!(r, GraphRef::Embedded(_))))),
        None => Err(SubgraphError::Instance(f.diags)),
    }
}

/// A subgraph from another folder reads its files (images, examples) from its own folder:
/// its relative paths are made to say so.
fn rebase_paths(node: &mut Node, dir: Option<&Path>, registry: Registry) {
    let (Some(def), Some(dir)) = (registry.find(&node.kind), dir) else { return };
    for p in def.params.iter().filter(|p| matches!(p.kind, ParamKind::Path { .. })) {
        if let Some(ParamValue::Text(t)) = node.params.get_mut(p.name) {
            let relative =
                !t.is_empty() && !t.starts_with(crate::buffer::EMBEDDED_PREFIX) && Path::new(t).is_relative();
            if relative {
                *t = dir.join(&*t).display().to_string();
            }
        }
    }
}

/// Adds `offset` to the node's seed: a library node's `seed` parameter, or an instance's.
pub fn add_seed(node: &mut Node, offset: i64, registry: Registry) {
    if node.kind == SUBGRAPH_KIND && offset != 0 {
        let own = node.params.get(SEED).and_then(ParamValue::as_f64).unwrap_or(0.0) as i64;
        let seed = (own + offset).rem_euclid(i32::MAX as i64 + 1);
        node.params.insert(SEED.into(), ParamValue::Int(seed));
    } else {
        offset_seed(node, offset, registry);
    }
}

/// Adds `offset` to the node's `seed` parameter, if its type has one (wrapping within
/// the parameter's range).
fn offset_seed(node: &mut Node, offset: i64, registry: Registry) {
    if offset == 0 {
        return;
    }
    let Some(def) = registry.find(&node.kind) else { return };
    let Some(p) = def.param(SEED) else { return };
    let base = match node.params.get(SEED) {
        Some(ParamValue::Int(i)) => *i,
        Some(_) => return, // compile reports the bad value
        None => match p.kind {
            ParamKind::Int { default, .. } => default as i64,
            _ => return,
        },
    };
    let seed = (base + offset).rem_euclid(i32::MAX as i64 + 1);
    node.params.insert(SEED.into(), ParamValue::Int(seed));
}

/// `"node.param"` split, checked against the graph.
pub(crate) fn bind_target<'t>(
    graph: &Graph,
    target: &'t str,
    registry: Registry,
) -> Result<(&'t str, &'t str), BindError> {
    let Some((n, p)) = target.split_once('.') else {
        return Err(BindError::NotNodeParam { target: target.to_string() });
    };
    let Some(node) = graph.nodes.get(n) else {
        return Err(BindError::NoNode { target: target.to_string(), node: n.to_string() });
    };
    if node.kind == SUBGRAPH_KIND {
        return Ok((n, p));
    }
    match registry.find(&node.kind) {
        Some(def) if def.param(p).is_none() => {
            Err(BindError::NoParam { target: target.to_string(), kind: def.id.to_string(), param: p.to_string() })
        }
        _ => Ok((n, p)),
    }
}

fn check_range(exposed: &Exposed, v: &ParamValue) -> Result<(), String> {
    let Some(x) = v.as_f64() else { return Ok(()) };
    if let Some(min) = exposed.min.filter(|m| x < *m) {
        return Err(format!("{x} is below the smallest value the subgraph allows, {min}"));
    }
    if let Some(max) = exposed.max.filter(|m| x > *m) {
        return Err(format!("{x} is above the largest value the subgraph allows, {max}"));
    }
    Ok(())
}
