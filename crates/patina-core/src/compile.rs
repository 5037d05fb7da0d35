//! Validation: from a [`Graph`] (anything a file may say) to a [`Program`] (a graph the
//! evaluator can run), with diagnostics keyed by node id.
//!
//! Every problem in a graph becomes a [`Diagnostic`] here; nothing downstream of a
//! `Program` has to handle bad input. The program's types live in [`crate::ir`], the
//! diagnostics in [`crate::diagnostic`]; both are re-exported here. The node types come
//! from the [`Registry`] in the [`Context`] (the shipped [`crate::nodes::REGISTRY`] by
//! default): no step below names a node.

pub use crate::diagnostic::{Diagnostic, Severity};
pub use crate::ir::{output_bit, Binding, CompiledNode, ParamVal, Program, OUTPUT_KIND};
pub use crate::param::{resolve_param, ParamError};
/// An output's type in the graph as written, before (or without) compiling.
pub use crate::subgraph::output_type;

use crate::graph::{is_valid_id, Graph, NodeId};
use crate::node::{InputDef, InputDefault, InputType, NodeDef, OutputType, Registry};
use crate::subgraph::{self, Context};
use crate::value::ValueType;
use std::collections::BTreeMap;

/// How deeply field inputs may nest (a warp of a warp of ...): each level is a nested
/// evaluation of its subgraph.
pub const MAX_FIELD_DEPTH: usize = 64;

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

/// Every preset of `graph` compiled in `cx`: the problems each would have, said as
/// `preset `NAME`: ...` (a name the graph does not expose, a value out of range or of the
/// wrong kind). Empty when every preset is usable.
pub fn check_presets_in(graph: &Graph, cx: &Context) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for name in graph.presets.keys() {
        // A preset's own errors name it already; those of the graph it makes do not.
        if let Err(e) = subgraph::preset(graph, name) {
            diags.push(Diagnostic { node: None, severity: Severity::Error, message: e.to_string() });
            continue;
        }
        let with = Context { values: Some(name), ..*cx };
        if let Err(found) = compile_in(graph, &with) {
            diags.extend(
                found.into_iter().map(|d| Diagnostic { message: format!("preset `{name}`: {}", d.message), ..d }),
            );
        }
    }
    diags
}

/// [`compile_in`], plus what each node costs per pixel (see [`crate::cost`]) by node id,
/// even when the graph does not compile (for nodes that got that far): what the editor
/// shows of the selected node. An instance's cost is its first output's.
pub fn compile_costed(graph: &Graph, cx: &Context) -> (Result<Program, Vec<Diagnostic>>, BTreeMap<NodeId, f64>) {
    let mut costs = BTreeMap::new();
    let needs_flat = subgraph::has_instances(graph)
        || !graph.nodes.values().any(|n| n.kind == OUTPUT_KIND)
        || !cx.overrides.is_empty()
        || cx.values.is_some();
    if !needs_flat {
        return (compile_into(graph, cx.registry, &mut costs), costs);
    }
    let mut set = graph.clone();
    let mut diags = Vec::new();
    if let Some(name) = cx.values {
        if let Err(e) = subgraph::apply_preset(&mut set, name) {
            diags.push(Diagnostic { node: None, severity: Severity::Error, message: format!("--values: {e}") });
        }
    }
    diags.extend(subgraph::apply_overrides(&mut set, cx.overrides));
    let mut flat = match subgraph::flatten(&set, cx) {
        Ok(flat) => flat,
        Err(d) => return (Err(diags.into_iter().chain(d).collect()), costs),
    };
    diags.extend(subgraph::apply_inner_overrides(&mut flat.graph, cx.overrides));
    if !diags.is_empty() {
        return (Err(diags), costs);
    }
    let mut result = compile_into(&flat.graph, cx.registry, &mut costs);
    for (id, outputs) in &flat.instances {
        if let Some((_, src)) = outputs.first() {
            if let Some(&c) = costs.get(&src.node) {
                costs.insert(id.clone(), c);
            }
        }
    }
    if let Ok(p) = &mut result {
        p.instances = flat.instances;
        p.subgraphs = flat.subgraphs;
    }
    (result, costs)
}

fn compile_into(
    graph: &Graph,
    registry: Registry,
    node_costs: &mut BTreeMap<NodeId, f64>,
) -> Result<Program, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let (defs, mut params) = node_types(graph, registry, &mut diags);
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
    let subgraphs = BTreeMap::new();
    Ok(Program {
        nodes: compiled,
        index,
        output,
        seed_offset: 0,
        warnings,
        buffers,
        costs,
        instances,
        subgraphs,
        read_outputs,
    })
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

/// Node type by node id, for the nodes whose type is known.
type Defs<'g> = BTreeMap<&'g str, &'static NodeDef>;
/// Wires by consumer id: (input index, source id, source output index).
type Wires<'g> = BTreeMap<&'g str, Vec<(usize, &'g str, usize)>>;

/// Step 1: node ids, types and parameters, checked against their declarations (a bad
/// value is reported and replaced by the default, so later steps still run).
fn node_types<'g>(
    graph: &'g Graph,
    registry: Registry,
    diags: &mut Vec<Diagnostic>,
) -> (Defs<'g>, BTreeMap<&'g str, Vec<ParamVal>>) {
    let mut defs: BTreeMap<&str, &'static NodeDef> = BTreeMap::new();
    let mut params: BTreeMap<&str, Vec<ParamVal>> = BTreeMap::new();
    for (id, node) in &graph.nodes {
        // Flattened subgraph nodes have paths (`wall/mortar`) of valid ids.
        if !id.split('/').all(is_valid_id) {
            diags.push(Diagnostic::error(id, "node ids may only hold letters, digits, `_` and `-`"));
            continue;
        }
        let Some(def) = registry.find(&node.kind) else {
            diags.push(Diagnostic::error(id, format!("unknown node type `{}` (see `patina nodes`)", node.kind)));
            continue;
        };
        for name in node.params.keys() {
            if def.param(name).is_none() {
                let known: Vec<_> = def.params.iter().map(|p| p.name).collect();
                diags.push(Diagnostic::error(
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
                    diags.push(Diagnostic::error(id, format!("parameter `{}`: {m}", p.name)));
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
                diags.push(Diagnostic::error(
                    id,
                    format!("a graph has one `output` node; `{}` is the first", outputs[0]),
                ));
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
                diags.push(Diagnostic::error(
                    id,
                    format!("`{}` has no input `{port}` (it has: {})", def.id, known.join(", ")),
                ));
                continue;
            };
            let Some(src_def) = defs.get(source.node.as_str()) else {
                if !graph.nodes.contains_key(&source.node) {
                    diags.push(Diagnostic::error(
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
                        diags.push(Diagnostic::error(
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
                diags.push(Diagnostic::error(id, format!("this node is part of a cycle: {path}")));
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
                let plugged = self.wires[id].iter().find(|w| w.0 == i);
                // A wire from a muted node comes from what that node passes through.
                let wire = plugged.and_then(|&(_, src, output)| bypass(&compiled, index[src], output, self.graph));
                let (binding, ty) = match wire {
                    Some((src, output)) => {
                        let src_ty = compiled[src].output_types[output];
                        let ty = self.wired_type(id, input, src_ty, diags);
                        (Binding::Wire { node: src, output }, ty)
                    }
                    None => {
                        if let Some(&(_, src, _)) = plugged {
                            // Wired, but to a muted node that has nothing to pass on.
                            let muted = muted_source(&compiled, index[src], self.graph);
                            warnings.push(Diagnostic::warning(
                                id,
                                format!(
                                    "input `{}` gets nothing from muted `{muted}`: it uses its default",
                                    input.name
                                ),
                            ));
                        }
                        let mut quiet = Vec::new();
                        unwired(id, def, input, &node_params, if plugged.is_some() { &mut quiet } else { warnings })
                    }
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
                    diags.push(Diagnostic::error(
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
        } else if crate::ir::is_passthrough(n.def.id) {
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

/// The muted node a wire from `node` stops at (through reroutes and other muted nodes).
fn muted_source<'c>(compiled: &'c [CompiledNode], mut node: usize, graph: &Graph) -> &'c str {
    loop {
        let n = &compiled[node];
        if graph.nodes.get(&n.id).is_some_and(|n| n.muted) {
            return &n.id;
        }
        match n.inputs.first() {
            Some(Binding::Wire { node: src, .. }) => node = *src,
            _ => return &n.id,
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
            warnings.push(Diagnostic::warning(id, format!("input `{}` is not connected; using {c}", input.name)));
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
            diags.push(Diagnostic::error(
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
