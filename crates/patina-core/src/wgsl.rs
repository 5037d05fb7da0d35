//! WGSL code generation: a validated [`Program`] becomes one WGSL module, checked by naga.
//!
//! Every node type has a WGSL twin (`NodeDef::wgsl`, from `shaders/nodes/<id>.wgsl`): the
//! body of a function, written with a few `$` tokens that this generator fills in:
//!
//! | token | becomes |
//! |---|---|
//! | `in_NAME` | a value input, already converted to the input's type (a function argument) |
//! | `$p.NAME` | a parameter read from the parameter buffer (`patina_f32(12u)`, ...) |
//! | `$seed.NAME` | a seed parameter plus the bake's seed offset (`patina_seed(3u)`) |
//! | `$enum.NAME` | the chosen option's index as a literal (`2u`): enums are structural |
//! | `$count.NAME`, `$base.NAME` | a ramp's stop count (structural) and its first word |
//! | `$sample.NAME` | the function that evaluates field input NAME at another context |
//! | `$connected.NAME` | `true` or `false` |
//! | `$to_out.NAME` | value input NAME converted to the type of output 0 (generic nodes) |
//! | `$S.NAME` | `f32`, `vec3` or `vec4` after the type of input NAME (generic helpers) |
//! | `$out` | the node's output struct, built with its outputs in declaration order |
//! | `$buffer` | a buffer node's output struct read from its image (`shaders/nodes/buffer.wgsl`) |
//!
//! A twin may start with helper functions of its own, at module level, ended by a line
//! `// @body` (see [`split_twin`]): they are emitted once per module that uses the node
//! type, so a node's WGSL stays in its one file.
//!
//! Parameter values never appear in the source: they are words of a storage buffer
//! ([`pack_params`]), so editing a number re-uploads the buffer and recompiles nothing.
//! Only structure (nodes, wires, enum choices, ramp stop counts) changes the text.
//!
//! A buffer node ([`crate::buffer`]) is computed on the CPU; its image is read from one
//! storage buffer of all images (`patina_buffers`, `@group(1) @binding(0)`, declared only
//! when the module has a buffer node), at a place, size and edge mode held in three
//! hidden parameter words after the node's own. Its upstream subgraph is not generated at all.

use crate::diagnostic::{Diagnostic, Severity};
use crate::ir::{Binding, CompiledNode, ParamVal, Program};
use crate::node::{InputDefault, ParamKind, Sampling};
use crate::value::ValueType;
use std::fmt::Write;
use std::ops::Range;

/// The line that ends a twin's module-level helpers and starts its body template.
pub const BODY_MARKER: &str = "// @body\n";

/// A twin's module-level helper functions (empty if it has none) and its body template.
pub fn split_twin(twin: &str) -> (&str, &str) {
    if let Some(body) = twin.strip_prefix(BODY_MARKER) {
        return ("", body);
    }
    match twin.find(&format!("\n{BODY_MARKER}")) {
        Some(at) => (&twin[..at + 1], &twin[at + 1 + BODY_MARKER.len()..]),
        None => ("", twin),
    }
}

/// The context, material, parameter access and helpers every module starts with.
pub const PRELUDE: &str = include_str!("../../../shaders/prelude.wgsl");

/// The shared kernels, twins of `src/kernels/` (and of a few node helpers), in order.
pub const KERNELS: &[(&str, &str)] = &[
    ("hash", include_str!("../../../shaders/kernels/hash.wgsl")),
    ("trig", include_str!("../../../shaders/kernels/trig.wgsl")),
    ("gradient", include_str!("../../../shaders/kernels/gradient.wgsl")),
    ("value_noise", include_str!("../../../shaders/kernels/value_noise.wgsl")),
    ("perlin2002", include_str!("../../../shaders/kernels/perlin2002.wgsl")),
    ("voronoi", include_str!("../../../shaders/kernels/voronoi.wgsl")),
    ("fractal", include_str!("../../../shaders/kernels/fractal.wgsl")),
    ("math", include_str!("../../../shaders/kernels/math.wgsl")),
    ("color", include_str!("../../../shaders/kernels/color.wgsl")),
    ("tiles", include_str!("../../../shaders/kernels/tiles.wgsl")),
];

/// What the generated module's entry function computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Root {
    /// `fn patina_material(ctx: PatinaContext) -> PatinaMaterial`: the Output node.
    Material,
    /// `fn patina_root(ctx: PatinaContext) -> vec4<f32>`: one output of one node, padded
    /// with zeros to four channels (what the conformance tests compare).
    Node {
        /// Index into [`Program::nodes`].
        node: usize,
        /// Index into that node's outputs.
        output: usize,
    },
}

/// Where the module reads its parameters from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamSource {
    /// A `var<storage, read> patina_params: array<u32>` at `@group(0) @binding(0)`.
    Buffer,
    /// The current values written into the module as a private array, so that it can be
    /// pasted into another program with no binding to set up (`patina wgsl --standalone`).
    Inline,
}

/// The twin of [`crate::buffer::sample`], added to modules that read buffers.
pub const BUFFER_KERNEL: &str = include_str!("../../../shaders/kernels/buffer.wgsl");

/// A generated module and the map from its text back to the nodes that produced it.
#[derive(Clone, Debug)]
pub struct Module {
    /// The WGSL source.
    pub source: String,
    /// Whether it reads buffer images (`patina_buffers` at `@group(1) @binding(0)`, whose
    /// contents are [`crate::buffer::atlas`]).
    pub uses_buffers: bool,
    /// Byte ranges of the source and the node id whose code they hold.
    spans: Vec<(Range<usize>, String)>,
}

impl Module {
    /// A hand-written module (a node's compute shader), with no nodes to map errors to.
    pub fn plain(source: &str) -> Module {
        Module { source: source.to_string(), uses_buffers: false, spans: Vec::new() }
    }

    /// This module with `text` (an entry point using it) added at the end.
    pub fn with_appended(&self, text: &str) -> Module {
        Module {
            source: format!("{}\n{text}", self.source),
            uses_buffers: self.uses_buffers,
            spans: self.spans.clone(),
        }
    }

    /// The node whose generated code contains byte `offset`, if any.
    pub fn node_at(&self, offset: usize) -> Option<&str> {
        self.spans.iter().find(|(r, _)| r.contains(&offset)).map(|(_, id)| id.as_str())
    }

    /// Parses and validates the module with naga. Errors are diagnostics on the node
    /// whose code caused them (or on no node, for a fault in the shared prelude).
    pub fn validate(&self) -> Result<naga::Module, Vec<Diagnostic>> {
        let module = naga::front::wgsl::parse_str(&self.source).map_err(|e| {
            let offset = e.labels().next().and_then(|(span, _)| span.to_range()).map(|r| r.start);
            vec![self.diagnostic(offset, e.emit_to_string(&self.source))]
        })?;
        let mut validator =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
        validator.validate(&module).map_err(|e| {
            let offset = e.spans().next().and_then(|(span, _)| span.to_range()).map(|r| r.start);
            vec![self.diagnostic(offset, e.emit_to_string(&self.source))]
        })?;
        Ok(module)
    }

    fn diagnostic(&self, offset: Option<usize>, message: String) -> Diagnostic {
        let node = offset.and_then(|o| self.node_at(o)).map(str::to_string);
        let line = offset.map(|o| self.source[..o].lines().count().max(1));
        let place = line.map(|l| format!(" (generated WGSL line {l})")).unwrap_or_default();
        Diagnostic { node, severity: Severity::Error, message: format!("WGSL does not validate{place}: {message}") }
    }
}

/// Where each node's parameters start in the parameter buffer. Word 0 is the seed offset.
/// Depends only on structure, so it is the same for every parameter edit. A buffer node
/// has three more words after its parameters: its image's place in the atlas, its side
/// and whether it wraps.
pub fn layout(program: &Program) -> (Vec<u32>, u32) {
    let mut next = 1u32;
    let bases = program
        .nodes
        .iter()
        .map(|n| {
            let base = next;
            next += n.params.iter().map(param_words).sum::<u32>() + hidden_words(n);
            base
        })
        .collect();
    (bases, next)
}

fn hidden_words(n: &CompiledNode) -> u32 {
    if n.def.buffer.is_some() {
        3
    } else {
        0
    }
}

fn param_words(p: &ParamVal) -> u32 {
    match p {
        ParamVal::Float(_) | ParamVal::Int(_) | ParamVal::Bool(_) => 1,
        ParamVal::Enum(_) | ParamVal::Text(_) | ParamVal::Resolution(_) => 0,
        ParamVal::Color(_) => 4,
        ParamVal::Vec3(_) => 3,
        ParamVal::Rotation { .. } => 9,
        ParamVal::Ramp(stops) => 5 * stops.len() as u32,
    }
}

/// The parameter buffer's contents for `program`, in the order of [`layout`].
pub fn pack_params(program: &Program) -> Vec<u32> {
    let mut words = vec![program.seed_offset];
    let places = crate::buffer::atlas_places(program);
    for (node, place) in program.nodes.iter().zip(places) {
        for p in &node.params {
            match p {
                ParamVal::Float(f) => words.push(f.to_bits()),
                ParamVal::Int(i) => words.push(*i as u32),
                ParamVal::Bool(b) => words.push(*b as u32),
                ParamVal::Enum(_) | ParamVal::Text(_) | ParamVal::Resolution(_) => {}
                ParamVal::Color(c) => words.extend(c.iter().map(|x| x.to_bits())),
                ParamVal::Vec3(v) => words.extend(v.iter().map(|x| x.to_bits())),
                // Column-major, as WGSL's mat3x3 reads it.
                ParamVal::Rotation { matrix, .. } => words.extend(matrix.to_cols_array().iter().map(|x| x.to_bits())),
                ParamVal::Ramp(stops) => {
                    for (pos, c) in stops {
                        words.push(pos.to_bits());
                        words.extend(c.iter().map(|x| x.to_bits()));
                    }
                }
            }
        }
        if node.def.buffer.is_some() {
            words.extend(place);
        }
    }
    words
}

/// The WGSL type of a port type.
pub fn wgsl_type(t: ValueType) -> &'static str {
    match t {
        ValueType::Scalar => "f32",
        ValueType::Vec3 => "vec3<f32>",
        ValueType::Color => "vec4<f32>",
    }
}

fn suffix(t: ValueType) -> &'static str {
    match t {
        ValueType::Scalar => "f32",
        ValueType::Vec3 => "vec3",
        ValueType::Color => "vec4",
    }
}

/// `expr` of type `from` converted to `to` by the rules of [`ValueType::converts_to`].
fn convert(expr: &str, from: ValueType, to: ValueType) -> String {
    use ValueType::*;
    match (from, to) {
        _ if from == to => expr.to_string(),
        (Scalar, Vec3) => format!("vec3<f32>({expr})"),
        (Scalar, Color) => format!("vec4<f32>(vec3<f32>({expr}), 1.0)"),
        (Vec3, Color) => format!("vec4<f32>({expr}, 1.0)"),
        (Color, Vec3) => format!("({expr}).xyz"),
        (Color, Scalar) => format!("patina_luminance({expr})"),
        (Vec3, Scalar) => format!("({expr}).x"),
        _ => unreachable!("equal types handled first"),
    }
}

fn float(x: f32) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn literal(lane: &[f32], ty: ValueType) -> String {
    match ty {
        ValueType::Scalar => float(lane[0]),
        _ => format!("{}({})", wgsl_type(ty), lane.iter().map(|&x| float(x)).collect::<Vec<_>>().join(", ")),
    }
}

/// Identifiers: `n<index>_<id>` with the id reduced to `[a-z0-9_]`. The index makes them
/// unique and the prefix keeps them clear of WGSL keywords and reserved words.
fn node_name(index: usize, node: &CompiledNode) -> String {
    let clean: String =
        node.id.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    let mut clean = clean.trim_matches('_').to_string();
    while clean.contains("__") {
        clean = clean.replace("__", "_");
    }
    format!("n{index}_{clean}")
}

/// Generates the module for `root`. Fails only on a malformed node template (a bug in
/// Patina, reported on the node).
pub fn generate(program: &Program, root: Root, params: ParamSource) -> Result<Module, Vec<Diagnostic>> {
    let root_node = match root {
        Root::Material => program.output,
        Root::Node { node, .. } => node,
    };
    refuse_costly(program, root_node)?;
    let (bases, words) = layout(program);
    let mut g = Generator { program, bases, source: String::new(), spans: Vec::new(), errors: Vec::new() };
    g.source.push_str("// Generated by Patina from a texture graph: do not edit by hand.\n\n");
    match params {
        ParamSource::Buffer => {
            g.source.push_str("@group(0) @binding(0) var<storage, read> patina_params: array<u32>;\n\n");
        }
        ParamSource::Inline => {
            let values = pack_params(program);
            debug_assert_eq!(values.len() as u32, words);
            let list: Vec<String> = values.iter().map(|w| format!("{w}u")).collect();
            writeln!(
                g.source,
                "var<private> patina_params: array<u32, {words}> = array<u32, {words}>({});\n",
                list.join(", ")
            )
            .expect("write to String");
        }
    }
    let (root_node, entry) = match root {
        Root::Material => (program.output, None),
        Root::Node { node, output } => (node, Some(output)),
    };
    let nodes = reachable(program, root_node);
    let uses_buffers = nodes.iter().any(|&k| program.nodes[k].def.buffer.is_some());
    if uses_buffers {
        g.source.push_str("@group(1) @binding(0) var<storage, read> patina_buffers: array<f32>;\n\n");
    }
    g.source.push_str(PRELUDE);
    for (name, text) in KERNELS {
        writeln!(g.source, "\n// ---- kernels/{name}.wgsl\n{text}").expect("write to String");
    }
    if uses_buffers {
        writeln!(g.source, "\n// ---- kernels/buffer.wgsl\n{BUFFER_KERNEL}").expect("write to String");
    }
    // Each node type's own helpers, once, in order of first use.
    let mut seen: Vec<&str> = Vec::new();
    for &k in &nodes {
        let def = program.nodes[k].def;
        let (helpers, _) = split_twin(def.wgsl);
        if !helpers.is_empty() && !seen.contains(&def.id) {
            seen.push(def.id);
            writeln!(g.source, "\n// ---- helpers of `{}`\n{helpers}", def.id).expect("write to String");
        }
    }
    for k in nodes {
        g.node_function(k);
    }
    let start = g.source.len();
    let (lets, var) = g.scope(root_node);
    let node = &program.nodes[root_node];
    match entry {
        None => {
            let o = |name: &str| format!("{var}.o_{name}");
            writeln!(
                g.source,
                "\nfn patina_material(ctx: PatinaContext) -> PatinaMaterial {{\n{lets}    return PatinaMaterial({}, {}, {}, {}, {}, {});\n}}",
                o("base_color"),
                o("height"),
                o("roughness"),
                o("metallic"),
                o("alpha"),
                o("occlusion")
            )
            .expect("write to String");
        }
        Some(output) => {
            let ty = node.output_types[output];
            let value = format!("{var}.o_{}", node.def.outputs[output].name);
            let padded = match ty {
                ValueType::Scalar => format!("vec4<f32>({value}, 0.0, 0.0, 0.0)"),
                ValueType::Vec3 => format!("vec4<f32>({value}, 0.0)"),
                ValueType::Color => value,
            };
            writeln!(g.source, "\nfn patina_root(ctx: PatinaContext) -> vec4<f32> {{\n{lets}    return {padded};\n}}")
                .expect("write to String");
        }
    }
    g.spans.push((start..g.source.len(), node.id.clone()));
    if g.errors.is_empty() {
        Ok(Module { source: g.source, uses_buffers, spans: g.spans })
    } else {
        Err(g.errors)
    }
}

/// The cost check of [`crate::cost`], made again on the program as it is now (a program
/// can be edited in place: more octaves, a longer chain): a shader whose pixels cost more
/// than [`MAX_COST`](crate::cost::MAX_COST) kernel evaluations is never generated, so no
/// pipeline is built for it and no GPU runs into its driver's timeout.
fn refuse_costly(program: &Program, root: usize) -> Result<(), Vec<Diagnostic>> {
    let costs = crate::cost::costs(&program.nodes);
    if costs.worst(root) <= crate::cost::MAX_COST {
        return Ok(());
    }
    let mut errors: Vec<Diagnostic> = crate::cost::diagnostics(&program.nodes, &costs)
        .into_iter()
        .filter(|d| d.severity == Severity::Error)
        .collect();
    if errors.is_empty() {
        errors.push(Diagnostic {
            node: Some(program.nodes[root].id.clone()),
            severity: Severity::Error,
            message: format!(
                "one pixel costs {} kernel evaluations here (the limit is {})",
                crate::cost::format_cost(costs.worst(root)),
                crate::cost::format_cost(crate::cost::MAX_COST)
            ),
        });
    }
    Err(errors)
}

/// Nodes reachable from `root` through any wire, in topological order; a buffer node's
/// inputs are not followed (the GPU reads its image, computed on the CPU).
fn reachable(program: &Program, root: usize) -> Vec<usize> {
    let mut seen = vec![false; root + 1];
    seen[root] = true;
    for i in (0..=root).rev() {
        if seen[i] && program.nodes[i].def.buffer.is_none() {
            for b in &program.nodes[i].inputs {
                if let Binding::Wire { node, .. } = b {
                    seen[*node] = true;
                }
            }
        }
    }
    (0..=root).filter(|&i| seen[i]).collect()
}

struct Generator<'p> {
    program: &'p Program,
    bases: Vec<u32>,
    source: String,
    spans: Vec<(Range<usize>, String)>,
    errors: Vec<Diagnostic>,
}

impl Generator<'_> {
    /// `let` statements computing `root` and its value-input ancestors at `ctx`, and the
    /// variable holding `root`'s outputs.
    fn scope(&self, root: usize) -> (String, String) {
        let mut needed = vec![false; root + 1];
        needed[root] = true;
        for i in (0..=root).rev() {
            if needed[i] {
                let n = &self.program.nodes[i];
                for (k, b) in n.inputs.iter().enumerate() {
                    if let Binding::Wire { node, .. } = b {
                        if n.def.inputs[k].sampling == Sampling::Value {
                            needed[*node] = true;
                        }
                    }
                }
            }
        }
        let mut lets = String::new();
        for i in (0..=root).filter(|&i| needed[i]) {
            let n = &self.program.nodes[i];
            let mut args = vec!["ctx".to_string()];
            for (k, input) in n.def.inputs.iter().enumerate() {
                if input.sampling == Sampling::Value {
                    args.push(self.input_value(i, k));
                }
            }
            writeln!(lets, "    let v{i} = {}({});", node_name(i, n), args.join(", ")).expect("write to String");
        }
        (lets, format!("v{root}"))
    }

    /// The expression for input `k` of node `i` inside a scope that has computed its sources.
    fn input_value(&self, i: usize, k: usize) -> String {
        let n = &self.program.nodes[i];
        let ty = n.input_types[k];
        match &n.inputs[k] {
            Binding::Wire { node, output } => {
                let src = &self.program.nodes[*node];
                let expr = format!("v{node}.o_{}", src.def.outputs[*output].name);
                convert(&expr, src.output_types[*output], ty)
            }
            Binding::Constant(lane) => match n.def.inputs[k].default {
                // A parameter default reads the buffer, so that editing it recompiles nothing.
                InputDefault::Param(name) => {
                    let p = n.def.params.iter().position(|p| p.name == name).expect("declared default parameter");
                    let (expr, natural) = self.param_expr(i, p);
                    convert(&expr, natural, ty)
                }
                _ => literal(lane, ty),
            },
            Binding::Builtin => literal(&vec![0.0; ty.channels()], ty),
        }
    }

    /// The buffer read of parameter `p` of node `i`, and its natural type.
    fn param_expr(&self, i: usize, p: usize) -> (String, ValueType) {
        let n = &self.program.nodes[i];
        let word = self.bases[i] + n.params[..p].iter().map(param_words).sum::<u32>();
        match &n.params[p] {
            ParamVal::Float(_) => (format!("patina_f32({word}u)"), ValueType::Scalar),
            ParamVal::Int(_) => (format!("f32(patina_i32({word}u))"), ValueType::Scalar),
            ParamVal::Color(_) => (format!("patina_vec4({word}u)"), ValueType::Color),
            ParamVal::Vec3(_) => (format!("patina_vec3({word}u)"), ValueType::Vec3),
            other => (format!("/* {other:?} */ 0.0"), ValueType::Scalar),
        }
    }

    /// Emits the output struct, the function and the field samplers of node `i`.
    fn node_function(&mut self, i: usize) {
        let n = &self.program.nodes[i];
        let name = node_name(i, n);
        let start = self.source.len();
        let mut text = format!("\n// node `{}` ({})\nstruct {name}_out {{\n", n.id, n.def.id);
        for (o, ty) in n.def.outputs.iter().zip(&n.output_types) {
            writeln!(text, "    o_{}: {},", o.name, wgsl_type(*ty)).expect("write to String");
        }
        text.push_str("}\n\n");
        let mut args = vec!["ctx: PatinaContext".to_string()];
        for (k, input) in n.def.inputs.iter().enumerate() {
            if input.sampling == Sampling::Value {
                args.push(format!("in_{}: {}", input.name, wgsl_type(n.input_types[k])));
            }
        }
        writeln!(
            text,
            "fn {name}(ctx: PatinaContext{}) -> {name}_out {{",
            args[1..].iter().map(|a| format!(", {a}")).collect::<String>()
        )
        .expect("write to String");
        let body = self.expand(i, &name);
        for line in body.lines() {
            if line.is_empty() {
                text.push('\n');
            } else {
                writeln!(text, "    {line}").expect("write to String");
            }
        }
        text.push_str("}\n");
        for (k, input) in n.def.inputs.iter().enumerate() {
            if !input.sampling.is_field() || n.def.buffer.is_some() {
                continue;
            }
            let ty = n.input_types[k];
            let body = match &n.inputs[k] {
                Binding::Wire { node, output } => {
                    let (lets, var) = self.scope(*node);
                    let src = &self.program.nodes[*node];
                    let value = format!("{var}.o_{}", src.def.outputs[*output].name);
                    format!("{lets}    return {};\n", convert(&value, src.output_types[*output], ty))
                }
                Binding::Constant(lane) => format!("    return {};\n", literal(lane, ty)),
                Binding::Builtin => format!("    return {};\n", literal(&vec![0.0; ty.channels()], ty)),
            };
            writeln!(text, "\nfn {name}_sample_{}(ctx: PatinaContext) -> {} {{\n{body}}}", input.name, wgsl_type(ty))
                .expect("write to String");
        }
        self.source.push_str(&text);
        self.spans.push((start..self.source.len(), n.id.clone()));
    }

    /// The node's template with its tokens replaced.
    fn expand(&mut self, i: usize, name: &str) -> String {
        let n = &self.program.nodes[i];
        let (_, template) = split_twin(n.def.wgsl);
        let mut out = String::with_capacity(template.len() + 64);
        let mut rest = template;
        while let Some(at) = rest.find('$') {
            out.push_str(&rest[..at]);
            rest = &rest[at + 1..];
            let kind_len = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(rest.len());
            let kind = &rest[..kind_len];
            rest = &rest[kind_len..];
            let arg = if let Some(after) = rest.strip_prefix('.') {
                let len = after.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(after.len());
                rest = &after[len..];
                Some(&after[..len])
            } else {
                None
            };
            match self.token(i, name, kind, arg) {
                Ok(text) => out.push_str(&text),
                Err(message) => {
                    self.errors.push(Diagnostic {
                        node: Some(n.id.clone()),
                        severity: Severity::Error,
                        message: format!("WGSL template of `{}`: {message}", n.def.id),
                    });
                }
            }
        }
        out.push_str(rest);
        out
    }

    fn token(&self, i: usize, name: &str, kind: &str, arg: Option<&str>) -> Result<String, String> {
        let n = &self.program.nodes[i];
        let param = |a: &str| {
            n.def.params.iter().position(|p| p.name == a).ok_or_else(|| format!("`${kind}.{a}`: no parameter `{a}`"))
        };
        let input = |a: &str| n.def.input_index(a).ok_or_else(|| format!("`${kind}.{a}`: no input `{a}`"));
        let word = |p: usize| self.bases[i] + n.params[..p].iter().map(param_words).sum::<u32>();
        match (kind, arg) {
            ("out", None) => Ok(format!("{name}_out")),
            ("buffer", None) => {
                if n.def.buffer.is_none() {
                    return Err("`$buffer` in a node that is not a buffer node".into());
                }
                let w = self.bases[i] + n.params.iter().map(param_words).sum::<u32>();
                let mut plane = 0;
                let mut fields = Vec::new();
                for ty in &n.output_types {
                    let taps: Vec<String> = (0..ty.channels())
                        .map(|_| {
                            plane += 1;
                            format!("patina_buffer_sample({w}u, {}u, ctx.p.xy)", plane - 1)
                        })
                        .collect();
                    fields.push(match ty {
                        ValueType::Scalar => taps[0].clone(),
                        _ => format!("{}({})", wgsl_type(*ty), taps.join(", ")),
                    });
                }
                Ok(format!("{name}_out({})", fields.join(", ")))
            }
            ("p", Some(a)) => {
                let p = param(a)?;
                let w = word(p);
                Ok(match (&n.params[p], &n.def.params[p].kind) {
                    (ParamVal::Float(_), _) => format!("patina_f32({w}u)"),
                    (ParamVal::Int(_), _) => format!("patina_i32({w}u)"),
                    (ParamVal::Bool(_), _) => format!("patina_bool({w}u)"),
                    (ParamVal::Color(_), _) => format!("patina_vec4({w}u)"),
                    (ParamVal::Vec3(_), _) => format!("patina_vec3({w}u)"),
                    (ParamVal::Rotation { .. }, _) => format!("patina_mat3({w}u)"),
                    (ParamVal::Enum(_), ParamKind::Enum { .. }) => {
                        return Err(format!("`$p.{a}` is an enum: use `$enum.{a}`"))
                    }
                    _ => return Err(format!("`$p.{a}` cannot be read directly: use `$base` and `$count`")),
                })
            }
            ("seed", Some(a)) => Ok(format!("patina_seed({}u)", word(param(a)?))),
            ("enum", Some(a)) => match n.params[param(a)?] {
                ParamVal::Enum(k) => Ok(format!("{k}u")),
                _ => Err(format!("`$enum.{a}` is not an enum")),
            },
            ("count", Some(a)) => match &n.params[param(a)?] {
                ParamVal::Ramp(stops) => Ok(format!("{}u", stops.len())),
                _ => Err(format!("`$count.{a}` is not a ramp")),
            },
            ("base", Some(a)) => Ok(format!("{}u", word(param(a)?))),
            ("sample", Some(a)) => {
                let k = input(a)?;
                if !n.def.inputs[k].sampling.is_field() {
                    return Err(format!("`$sample.{a}`: `{a}` is a value input, use `in_{a}`"));
                }
                Ok(format!("{name}_sample_{a}"))
            }
            ("connected", Some(a)) => Ok(matches!(n.inputs[input(a)?], Binding::Wire { .. }).to_string()),
            ("to_out", Some(a)) => {
                let k = input(a)?;
                Ok(convert(&format!("in_{a}"), n.input_types[k], n.output_types[0]))
            }
            ("S", Some(a)) => Ok(suffix(n.input_types[input(a)?]).to_string()),
            _ => Err(format!("unknown token `${kind}{}`", arg.map(|a| format!(".{a}")).unwrap_or_default())),
        }
    }
}
