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

use crate::compile::{Diagnostic, Severity, OUTPUT_KIND};
use crate::graph::{is_valid_id, Exposed, Graph, GraphRef, Node, NodeId, ParamValue, Source};
use crate::node::{ParamKind, Slider};
use crate::nodes;
use crate::value::ValueType;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The node type of an instance.
pub const SUBGRAPH_KIND: &str = "subgraph";

/// The parameter every instance has, added to every seed inside.
pub const SEED: &str = "seed";

/// How deeply subgraphs may nest.
pub const MAX_DEPTH: usize = 16;

/// The library shipped with Patina: `graphs/library/*.ron`, built in.
static BUILTIN: &[(&str, &str)] = &[
    ("brick_wall", include_str!("../../../graphs/library/brick_wall.ron")),
    ("rust_layer", include_str!("../../../graphs/library/rust_layer.ron")),
    ("wood_planks", include_str!("../../../graphs/library/wood_planks.ron")),
    ("tiled_floor", include_str!("../../../graphs/library/tiled_floor.ron")),
];

/// Where [`GraphRef::Library`] names are looked up: the user's folders first (in order),
/// then the library shipped with Patina.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Library {
    /// Folders of `<name>.ron` graphs.
    pub dirs: Vec<PathBuf>,
}

/// A graph the library offers.
#[derive(Clone, Debug, PartialEq)]
pub struct LibraryEntry {
    /// The name a `Library(..)` reference uses.
    pub name: String,
    /// The graph's `doc`.
    pub doc: String,
    /// Its file, or `None` for a graph shipped with Patina.
    pub file: Option<PathBuf>,
}

static NO_FOLDERS: Library = Library { dirs: Vec::new() };

/// A shipped graph by name, parsed (or why not).
type Shipped = (&'static str, Result<Arc<Graph>, String>);

/// The shipped graphs, parsed once.
fn shipped() -> &'static [Shipped] {
    static PARSED: std::sync::OnceLock<Vec<Shipped>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| {
        BUILTIN
            .iter()
            .map(|(name, text)| {
                let origin = format!("library/{name}.ron");
                (*name, crate::file::from_str(text, &origin).map(Arc::new).map_err(|e| e.to_string()))
            })
            .collect()
    })
}

impl Library {
    /// The shipped library alone.
    pub fn builtin() -> &'static Library {
        &NO_FOLDERS
    }

    /// Every graph on offer, by name (a user's graph hides a shipped one of the same name).
    pub fn entries(&self) -> Vec<LibraryEntry> {
        let mut found: BTreeMap<String, LibraryEntry> = BTreeMap::new();
        for (name, graph) in shipped() {
            let doc = graph.as_ref().map(|g| g.doc.clone()).unwrap_or_default();
            found.insert(name.to_string(), LibraryEntry { name: name.to_string(), doc, file: None });
        }
        for dir in self.dirs.iter().rev() {
            let Ok(read) = std::fs::read_dir(dir) else { continue };
            let mut files: Vec<PathBuf> = read.flatten().map(|e| e.path()).collect();
            files.sort();
            for path in files.into_iter().filter(|p| p.extension().is_some_and(|e| e == "ron")) {
                let Some(name) = path.file_stem().map(|s| s.to_string_lossy().into_owned()) else { continue };
                if !is_valid_id(&name) {
                    continue;
                }
                let doc = crate::file::load(&path).map(|g| g.doc).unwrap_or_default();
                found.insert(name.clone(), LibraryEntry { name, doc, file: Some(path) });
            }
        }
        found.into_values().collect()
    }

    /// The graph called `name`, with the folder its own file references are relative to.
    fn load(&self, name: &str) -> Result<(Arc<Graph>, Option<PathBuf>, String), String> {
        for dir in &self.dirs {
            let path = dir.join(format!("{name}.ron"));
            if path.is_file() {
                let graph = crate::file::load(&path).map_err(|e| e.to_string())?;
                return Ok((Arc::new(graph), Some(dir.clone()), path.display().to_string()));
            }
        }
        match shipped().iter().find(|(n, _)| *n == name) {
            Some((_, graph)) => Ok((graph.clone()?, None, format!("library/{name}.ron"))),
            None => {
                let known: Vec<String> = self.entries().into_iter().map(|e| e.name).collect();
                Err(format!("there is no library graph `{name}` (the library has: {})", known.join(", ")))
            }
        }
    }
}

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
}

/// A parameter value set from outside the file: `node.param=value`, where `node` may be a
/// path into a subgraph instance (`wall/bricks`) and `param` an instance's exposed
/// parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The node (a path through instances).
    pub node: String,
    /// The parameter.
    pub param: String,
    /// The value, as a file would hold it.
    pub value: ParamValue,
}

impl std::str::FromStr for Override {
    type Err = String;

    /// `NODE.PARAM=VALUE`; the value is written as in a graph file (`12`, `0.5`, `[1, 0, 0, 1]`,
    /// `"quintic"`), a bare word being taken as text (`quintic`).
    fn from_str(s: &str) -> Result<Override, String> {
        let (target, value) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NODE.PARAM=VALUE"))?;
        let (node, param) = target
            .rsplit_once('.')
            .ok_or_else(|| format!("`{target}` is not NODE.PARAM (a node, a dot, a parameter)"))?;
        if !node.split('/').all(is_valid_id) || !is_valid_id(param) {
            return Err(format!("`{target}` is not NODE.PARAM: ids are letters, digits, `_` and `-`"));
        }
        let value = value.trim();
        let parsed = ron::from_str::<ParamValue>(value)
            .or_else(|_| if is_valid_id(value) { Ok(ParamValue::Text(value.to_string())) } else { Err(()) })
            .map_err(|_| format!("`{value}` is not a value: write a number, true or false, a list [..] or a word"))?;
        Ok(Override { node: node.to_string(), param: param.to_string(), value: parsed })
    }
}

impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let value = ron::to_string(&self.value).unwrap_or_default();
        write!(f, "{}.{}={value}", self.node, self.param)
    }
}

/// Applies `overrides` to `graph`'s own nodes (an instance's exposed parameters too),
/// leaving those inside instances (paths with `/`) for [`apply_inner_overrides`].
pub fn apply_overrides(graph: &mut Graph, overrides: &[Override]) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for o in overrides.iter().filter(|o| !o.node.contains('/')) {
        match graph.nodes.get_mut(&o.node) {
            Some(n) => {
                n.params.insert(o.param.clone(), o.value.clone());
            }
            None => diags.push(Diagnostic {
                node: None,
                severity: Severity::Error,
                message: format!("--set {o}: there is no node `{}`", o.node),
            }),
        }
    }
    diags
}

/// Applies the overrides that reach inside instances to the flattened graph.
pub fn apply_inner_overrides(flat: &mut Graph, overrides: &[Override]) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for o in overrides.iter().filter(|o| o.node.contains('/')) {
        match flat.nodes.get_mut(&o.node) {
            Some(n) => {
                n.params.insert(o.param.clone(), o.value.clone());
            }
            None => diags.push(Diagnostic {
                node: None,
                severity: Severity::Error,
                message: format!(
                    "--set {o}: there is no node `{}` (inside an instance, name a node of its graph; \
                     an instance's exposed parameters are set on the instance itself)",
                    o.node
                ),
            }),
        }
    }
    diags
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
        Context { dir: self.dir.as_deref(), library: &self.library, outer: &self.outer, overrides: &[] }
    }
}

impl Default for Context<'_> {
    fn default() -> Self {
        Context { dir: None, library: Library::builtin(), outer: &[], overrides: &[] }
    }
}

/// A resolved reference: the graph, where its own references resolve, and names for
/// messages and loop detection.
struct Resolved {
    graph: Arc<Graph>,
    /// The reference, for messages (`library graph `brick_wall``).
    what: String,
    scope: Scope,
    key: String,
    label: String,
}

/// The `subgraphs` table of `graph` alone, as a scope holds it.
fn table(graph: &Graph) -> Arc<Graph> {
    Arc::new(Graph { subgraphs: graph.subgraphs.clone(), ..Graph::default() })
}

/// Where references inside a graph resolve.
#[derive(Clone)]
struct Scope {
    dir: Option<PathBuf>,
    /// Graphs whose `subgraphs` are visible, innermost last.
    embedded: Vec<Arc<Graph>>,
}

impl Scope {
    fn root(graph: &Graph, cx: &Context) -> Scope {
        let mut embedded: Vec<Arc<Graph>> = cx.outer.iter().map(table).collect();
        embedded.push(table(graph));
        Scope { dir: cx.dir.map(Path::to_path_buf), embedded }
    }

    fn resolve(&self, r: &GraphRef, library: &Library) -> Result<Resolved, String> {
        match r {
            GraphRef::File(p) => {
                let path = match &self.dir {
                    Some(d) => d.join(p),
                    None => PathBuf::from(p),
                };
                let graph = crate::file::load(&path).map_err(|e| e.to_string())?;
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
                    return Err(format!(
                        "there is no embedded graph `{name}` in this file (it has: {})",
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    ));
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
}

/// Replaces every `subgraph` node of `graph` by its graph's nodes, or returns the errors
/// (each on the instance or node it is about, by path). A graph without a material
/// output but with graph outputs gets one, so a subgraph previews and bakes alone.
pub fn flatten(graph: &Graph, cx: &Context) -> Result<Flat, Vec<Diagnostic>> {
    let root_dir = cx.dir.map(Path::to_path_buf);
    let mut f = Flattener { library: cx.library, out: BTreeMap::new(), diags: Vec::new(), chain: Vec::new(), root_dir };
    let scope = Scope::root(graph, cx);
    let ports = f.expand(graph, &scope, "", 0, true);
    if f.diags.is_empty() {
        let instances = ports.instances.into_iter().map(|(id, p)| (id.to_string(), p)).collect();
        let flat = Graph { nodes: f.out, ..Graph::default() };
        Ok(Flat { graph: preview_output(flat), instances })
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
fn preview_output(mut graph: Graph) -> Graph {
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
    let channels = &nodes::output::OUTPUT.inputs;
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
    out: BTreeMap<NodeId, Node>,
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
    fn error(&mut self, node: String, message: String) {
        self.diags.push(Diagnostic { node: Some(node), severity: Severity::Error, message });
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
                offset_seed(&mut copy, seed);
                if scope.dir != self.root_dir {
                    rebase_paths(&mut copy, scope.dir.as_deref());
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
                match bind_target(&r.graph, target) {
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

fn list(names: &[&str]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// The graph `r` names, as written (in `graph`, resolved in `cx`).
pub fn definition(r: &GraphRef, graph: &Graph, cx: &Context) -> Result<Graph, String> {
    let resolved = Scope::root(graph, cx).resolve(r, cx.library)?;
    Ok((*resolved.graph).clone())
}

/// The graph instance `node` (in `graph`) stands for, with its parameter values written
/// into the nodes they bind, and the folder of its file (for a file or a user's library
/// graph): what ungrouping puts back.
pub fn instantiate(node: &Node, graph: &Graph, cx: &Context) -> Result<(Graph, Option<PathBuf>), String> {
    let r = node.graph.as_ref().ok_or_else(|| "names no graph".to_string())?;
    let scope = Scope::root(graph, cx);
    let resolved = scope.resolve(r, cx.library)?;
    let root_dir = cx.dir.map(Path::to_path_buf);
    let mut f = Flattener { library: cx.library, out: BTreeMap::new(), diags: Vec::new(), chain: Vec::new(), root_dir };
    match f.bind_params(node, &resolved, "") {
        Some(inner) => Ok((inner, resolved.scope.dir.filter(|_| !matches!(r, GraphRef::Embedded(_))))),
        None => Err(f.diags.into_iter().map(|d| d.message).collect::<Vec<_>>().join("; ")),
    }
}

/// A subgraph from another folder reads its files (images, examples) from its own folder:
/// its relative paths are made to say so.
fn rebase_paths(node: &mut Node, dir: Option<&Path>) {
    let (Some(def), Some(dir)) = (nodes::find(&node.kind), dir) else { return };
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
pub fn add_seed(node: &mut Node, offset: i64) {
    if node.kind == SUBGRAPH_KIND && offset != 0 {
        let own = node.params.get(SEED).and_then(ParamValue::as_f64).unwrap_or(0.0) as i64;
        let seed = (own + offset).rem_euclid(i32::MAX as i64 + 1);
        node.params.insert(SEED.into(), ParamValue::Int(seed));
    } else {
        offset_seed(node, offset);
    }
}

/// Adds `offset` to the node's `seed` parameter, if its type has one (wrapping within
/// the parameter's range).
fn offset_seed(node: &mut Node, offset: i64) {
    if offset == 0 {
        return;
    }
    let Some(def) = nodes::find(&node.kind) else { return };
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
fn bind_target<'t>(graph: &Graph, target: &'t str) -> Result<(&'t str, &'t str), String> {
    let Some((n, p)) = target.split_once('.') else {
        return Err(format!("binds `{target}`, which is not `node.parameter`"));
    };
    let Some(node) = graph.nodes.get(n) else {
        return Err(format!("binds `{target}`, but the graph has no node `{n}`"));
    };
    if node.kind == SUBGRAPH_KIND {
        return Ok((n, p));
    }
    match nodes::find(&node.kind) {
        Some(def) if def.param(p).is_none() => {
            Err(format!("binds `{target}`, but `{}` has no parameter `{p}`", def.id))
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
}

/// A port of an instance.
#[derive(Clone, Debug)]
pub struct Port {
    /// Its name (the inner node's id).
    pub name: String,
    /// Its type where the graph fixes one (inputs).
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
pub fn interface(node: &Node, graph: &Graph, cx: &Context) -> Result<Interface, String> {
    let scope = Scope::root(graph, cx);
    interface_in(node, &scope, cx.library, 0)
}

fn interface_in(node: &Node, scope: &Scope, library: &Library, depth: usize) -> Result<Interface, String> {
    let r = node.graph.as_ref().ok_or_else(|| "names no graph".to_string())?;
    if depth > MAX_DEPTH {
        return Err(format!("subgraphs nest more than {MAX_DEPTH} deep"));
    }
    let resolved = scope.resolve(r, library)?;
    let g = &resolved.graph;
    let inputs = g
        .nodes
        .iter()
        .filter(|(_, n)| is_input_kind(&n.kind))
        .map(|(id, n)| Port {
            name: id.clone(),
            ty: nodes::find(&n.kind).and_then(|d| match d.outputs[0].ty {
                crate::node::OutputType::Fixed(t) => Some(t),
                _ => None,
            }),
            doc: match n.params.get("doc") {
                Some(ParamValue::Text(t)) => t.clone(),
                _ => String::new(),
            },
        })
        .collect();
    let outputs = g
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == "graph_output")
        .map(|(id, _)| Port { name: id.clone(), ty: None, doc: String::new() })
        .collect();
    let mut params = vec![ExposedParam {
        name: SEED.into(),
        doc: "Offsets every seed inside, so that two instances differ.".into(),
        kind: ParamKind::Int { default: 0, min: 0, max: i32::MAX },
        slider: Slider { soft: Some((0.0, 100.0)), log: false },
    }];
    for (name, exposed) in &g.params {
        let (kind, slider) = exposed_kind(g, exposed, &resolved.scope, library, depth)
            .map_err(|m| format!("{}'s parameter `{name}` {m}", resolved.what))?;
        params.push(ExposedParam { name: name.clone(), doc: exposed.doc.clone(), kind, slider });
    }
    let label = match r {
        GraphRef::Embedded(name) => name.clone(),
        _ => resolved.label,
    };
    Ok(Interface { doc: g.doc.clone(), label, inputs, outputs, params })
}

/// The kind of an exposed parameter: its first binding's, with the exposed default and range.
fn exposed_kind(
    g: &Graph,
    exposed: &Exposed,
    scope: &Scope,
    library: &Library,
    depth: usize,
) -> Result<(ParamKind, Slider), String> {
    let target = exposed.bind.first().ok_or_else(|| "binds nothing".to_string())?;
    let (n, p) = bind_target(g, target)?;
    let node = &g.nodes[n];
    let (kind, slider) = if node.kind == SUBGRAPH_KIND {
        let inner = interface_in(node, scope, library, depth + 1)?;
        let found = inner.params.into_iter().find(|x| x.name == p);
        let x = found.ok_or_else(|| format!("binds `{target}`, which that subgraph does not expose"))?;
        (x.kind, x.slider)
    } else {
        let def =
            nodes::find(&node.kind).ok_or_else(|| format!("binds `{target}`, of unknown type `{}`", node.kind))?;
        let d = def.param(p).expect("bind_target checked");
        (d.kind, d.slider)
    };
    let value = exposed.default.as_ref().or(node.params.get(p));
    Ok((with_default(kind, value, exposed), slider))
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
