//! A graph as MaterialX 1.39 standard nodes (`--materialx hybrid` and `procedural`): the
//! nodes with a counterpart become that counterpart, wired as in the graph, so the
//! material stays editable in any MaterialX tool; in hybrid mode every other node's output
//! is baked by Patina (a 16-bit PNG, scaled into [0, 1] and back) and read back through a
//! `tiledimage`.
//!
//! [`fidelity`] says, for every node type, what becomes of it: `Exact` nodes compute the
//! same formula (f32 rounding aside) and are translated in both modes; `Approximate` ones
//! (noise: MaterialX has its own) only in procedural mode, baked in hybrid; the rest are
//! baked, and refuse procedural mode. Subgraph instances are translated through the nodes
//! they hold: as a node of their own `nodedef`, what it bakes read through inputs each
//! instance sets ([`subgraph`]); node by node (the program is flat) where a transform or a
//! warp moves them.

use super::valid_name;
use crate::graph::Exposed;
use crate::ir::{Binding, CompiledNode, ParamVal, Program};
use crate::value::{ValueType, LUMINANCE};
pub use fidelity::{fidelity, node_table, Fidelity};
pub use interface::Interface;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// How a MaterialX export writes the graph.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// Every channel a baked image.
    Baked,
    /// The nodes with a faithful counterpart translated; the rest baked and read as images.
    #[default]
    Hybrid,
    /// Only MaterialX nodes, approximate ones (noise) included; a graph with a node that has
    /// no counterpart is refused.
    Procedural,
}

impl Mode {
    /// Every mode, in the order the command line lists them.
    pub const ALL: [Mode; 3] = [Mode::Hybrid, Mode::Baked, Mode::Procedural];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Baked => "baked",
            Mode::Hybrid => "hybrid",
            Mode::Procedural => "procedural",
        }
    }

    /// The mode called `name`.
    pub fn from_name(name: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Why a graph cannot be exported in procedural mode.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("node `{node}` ({kind}) has no MaterialX counterpart: export with --materialx hybrid, which bakes it")]
pub struct NoCounterpart {
    /// The node's id.
    pub node: String,
    /// Its type.
    pub kind: &'static str,
}

impl From<NoCounterpart> for crate::bake::BakeError {
    fn from(e: NoCounterpart) -> Self {
        crate::bake::BakeError::NoCounterpart { node: e.node, kind: e.kind }
    }
}

/// A node output the document reads as an image Patina bakes.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// The node (index into the program's nodes) and its output.
    pub node: usize,
    /// Which output.
    pub output: usize,
    /// Its type.
    pub ty: ValueType,
    /// The file name, beside the document.
    pub file: String,
}

/// The translated part of a document: the nodegraph's nodes (XML), and the images they read.
#[derive(Clone, Debug, Default)]
pub struct Translation {
    /// The nodes, indented for a nodegraph.
    pub xml: String,
    /// The images to bake.
    pub images: Vec<Image>,
    /// The nodegraph's interface: the exposed parameters translated nodes read.
    pub interface: Vec<Interface>,
    /// The `nodedef`s and their nodegraphs of the subgraphs translated as nodes of their own
    /// (see [`subgraph`]), written before the material's nodegraph.
    pub definitions: String,
    /// Each definition's node category and what it holds, to write each once.
    defined: Vec<(String, String)>,
}

/// A value in the document: a node's output of a type, or a constant.
#[derive(Clone, Debug)]
enum Operand {
    Node(String, ValueType),
    Value(Vec<f32>, ValueType),
}

impl Operand {
    fn ty(&self) -> ValueType {
        match self {
            Operand::Node(_, ty) | Operand::Value(_, ty) => *ty,
        }
    }

    /// Its MaterialX type and the attribute an input reading it has.
    fn attr(&self) -> (&'static str, Attr) {
        match self {
            Operand::Node(node, ty) => (mx_type(*ty), Attr::Node(node.clone())),
            Operand::Value(v, ty) => (mx_type(*ty), Attr::Value(values(v))),
        }
    }
}

/// Where a MaterialX input's value comes from: a node, a value as written, or an input of
/// the nodegraph's interface.
#[derive(Clone)]
enum Attr {
    Node(String),
    Value(String),
    Interface(String),
    /// Output `.1` of a node with several (a subgraph's).
    Output(String, String),
}

fn mx_type(ty: ValueType) -> &'static str {
    match ty {
        ValueType::Scalar => "float",
        ValueType::Vec3 => "vector3",
        ValueType::Color => "color4",
    }
}

fn values(v: &[f32]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ")
}

/// Translates what the Output node's inputs `inputs` (indices in its declaration) read,
/// in `mode` (not [`Mode::Baked`]); images are named `{stem}_node_{node}_{output}.png`
/// (apart from the preset's `{graph}_{channel}` maps). The graph's `exposed` parameters
/// that translated nodes read become the interface's inputs. Returns the translation and,
/// for each input, the MaterialX node that gives its value (of the input's Patina type).
pub fn translate(
    program: &Program,
    mode: Mode,
    stem: &str,
    inputs: &[usize],
    exposed: &BTreeMap<String, Exposed>,
) -> Result<(Translation, Vec<String>), NoCounterpart> {
    let mut w = Writer::new(program, mode, stem, exposed, "");
    let mut names = Vec::new();
    for &k in inputs {
        let v = w.input(program.output, k)?;
        names.push(w.named(v));
    }
    Ok((w.out, names))
}

/// Whether `node`, of a kind with a counterpart, has one with these
/// parameters and wires.
fn counterpart(node: &CompiledNode) -> bool {
    match node.def.id {
        // A fractal re-sampling a wired source is a field, not a point.
        "fbm" | "turbulence" | "ridged" => matches!(node.inputs[0], Binding::Builtin),
        // `worleynoise3d` measures Euclidean distances only.
        "voronoi" => matches!(node.param("metric"), Some(ParamVal::Enum(0))),
        _ => true,
    }
}

/// Placeholders of an image's scale and offset in a translation's XML (see [`finish`]).
const SPAN: &str = "@SPAN";
const LOW: &str = "@LOW";

/// The values `data` of image `k` of `translation` scaled into [0, 1] (in place), its
/// scale and offset written into the XML: the lowest and highest value, or 0 and 1 when
/// all are in [0, 1] already.
pub fn finish(translation: &mut Translation, k: usize, data: &mut [f32]) {
    let finite = data.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (low, span) = if lo >= 0.0 && hi <= 1.0 || lo > hi {
        (0.0, 1.0)
    } else if hi > lo {
        (lo, hi - lo)
    } else {
        (lo, 1.0)
    };
    if (low, span) != (0.0, 1.0) {
        data.iter_mut().for_each(|v| *v = (*v - low) / span);
    }
    translation.xml = translation
        .xml
        .replace(&format!("{SPAN}{k}@"), &format!("{span:?}"))
        .replace(&format!("{LOW}{k}@"), &format!("{low:?}"));
}

/// The values of `image` over a `width x height` bake's texel centres, interleaved: what
/// its `tiledimage` reads (after [`finish`]).
pub fn bake_image(program: &Program, image: &Image, width: u32, height: u32) -> Vec<f32> {
    use rayon::prelude::*;
    let comps = image.ty.channels();
    let u: Vec<f32> = (0..width).map(|x| (x as f32 + 0.5) / width as f32).collect();
    let mut data = vec![0.0; width as usize * height as usize * comps];
    data.par_chunks_mut(width as usize * comps).enumerate().for_each(|(y, row)| {
        let v = (y as f32 + 0.5) / height as f32;
        for (i, u) in u.chunks(crate::value::MAX_LANES).enumerate() {
            let batch = crate::value::Batch::flat(u.to_vec(), vec![v; u.len()]);
            let out = &program.eval_node(image.node, &batch)[image.output];
            for c in 0..comps {
                for (x, &value) in out.channel(c).iter().enumerate() {
                    row[(i * crate::value::MAX_LANES + x) * comps + c] = value;
                }
            }
        }
    });
    data
}

struct Writer<'a> {
    program: &'a Program,
    mode: Mode,
    stem: &'a str,
    out: Translation,
    /// Each node output translated, in each point context (see [`Writer::point`]).
    done: BTreeMap<(usize, usize, usize), Operand>,
    count: usize,
    /// The texture coordinates `(u, v)`, once read ([`Writer::uv`]).
    coords: Option<[Operand; 2]>,
    /// The points nodes are evaluated at: `None`, a flat bake's `(u, v, 0)`, then the
    /// points transform nodes move them to ([`Writer::transform`]).
    points: Vec<Option<Operand>>,
    /// The one the nodes being translated are evaluated at.
    point: usize,
    /// The graph's exposed parameters, and which of them sets each node's parameter.
    exposed: &'a BTreeMap<String, Exposed>,
    exposures: interface::Exposures,
    /// The `constant` node reading each interface input, once made.
    interface_nodes: BTreeMap<String, String>,
    /// Where this writer writes a subgraph's definition: its ports, which stand for what
    /// is outside it.
    body: Option<subgraph::Body>,
    /// Each instance's outputs as a node of its own definition, once tried (`None`: it
    /// has no definition, and its nodes are translated one by one).
    instances: BTreeMap<String, Option<Vec<Operand>>>,
}

impl<'a> Writer<'a> {
    /// A writer of `program`'s nodes, the parameters `exposed` exposes (their bindings'
    /// nodes under `prefix`) as interface inputs.
    fn new(
        program: &'a Program,
        mode: Mode,
        stem: &'a str,
        exposed: &'a BTreeMap<String, Exposed>,
        prefix: &str,
    ) -> Writer<'a> {
        Writer {
            program,
            mode,
            stem,
            out: Translation::default(),
            done: BTreeMap::new(),
            count: 0,
            coords: None,
            points: vec![None],
            point: 0,
            exposed,
            exposures: interface::exposures(exposed, prefix),
            interface_nodes: BTreeMap::new(),
            body: None,
            instances: BTreeMap::new(),
        }
    }
}

impl Writer<'_> {
    /// A new MaterialX node of `category` and type `ty` reading `inputs`; its operand.
    fn node(&mut self, category: &str, ty: ValueType, inputs: &[(&str, &Operand)]) -> Operand {
        let inputs: Vec<(&str, &str, Attr)> = inputs
            .iter()
            .map(|(name, v)| {
                let (t, attr) = v.attr();
                (*name, t, attr)
            })
            .collect();
        Operand::Node(self.raw(category, mx_type(ty), &inputs), ty)
    }

    /// A new MaterialX node of `category` and MaterialX type `ty` (also those Patina has
    /// not: `vector2`, `integer`) with `inputs` (name, type, source); its name.
    fn raw(&mut self, category: &str, ty: &str, inputs: &[(&str, &str, Attr)]) -> String {
        self.count += 1;
        let name = format!("n{}_{category}", self.count);
        let x = &mut self.out.xml;
        if inputs.is_empty() {
            let _ = writeln!(x, r#"    <{category} name="{name}" type="{ty}" />"#);
            return name;
        }
        let _ = writeln!(x, r#"    <{category} name="{name}" type="{ty}">"#);
        for (input, t, attr) in inputs {
            let _ = match attr {
                Attr::Node(node) => writeln!(x, r#"      <input name="{input}" type="{t}" nodename="{node}" />"#),
                Attr::Value(v) => writeln!(x, r#"      <input name="{input}" type="{t}" value="{v}" />"#),
                Attr::Interface(i) => writeln!(x, r#"      <input name="{input}" type="{t}" interfacename="{i}" />"#),
                Attr::Output(node, o) => {
                    writeln!(x, r#"      <input name="{input}" type="{t}" nodename="{node}" output="{o}" />"#)
                }
            };
        }
        let _ = writeln!(x, "    </{category}>");
        name
    }

    /// `v` as a node's name (a constant becomes a `constant` node).
    fn named(&mut self, v: Operand) -> String {
        let v = match v {
            Operand::Value(..) => self.node("constant", v.ty(), &[("value", &v)]),
            node => node,
        };
        match v {
            Operand::Node(name, _) => name,
            Operand::Value(..) => unreachable!("made a node above"),
        }
    }

    fn float(x: f32) -> Operand {
        Operand::Value(vec![x], ValueType::Scalar)
    }

    fn binary(&mut self, op: &str, a: &Operand, b: &Operand) -> Operand {
        if a.ty() == ValueType::Scalar && b.ty() != ValueType::Scalar {
            // MaterialX's forms of a vector and a float take the float second.
            if matches!(op, "add" | "multiply" | "min" | "max") {
                return self.binary(op, b, a);
            }
            let wide = self.broadcast(a, b.ty());
            return self.binary(op, &wide, b);
        }
        self.node(op, a.ty(), &[("in1", a), ("in2", b)])
    }

    /// Number `x` in every channel of type `ty` (a colour's alpha too).
    fn broadcast(&mut self, x: &Operand, ty: ValueType) -> Operand {
        match x {
            Operand::Value(v, _) => Operand::Value(vec![v[0]; ty.channels()], ty),
            node => self.combine(&vec![node.clone(); ty.channels()]),
        }
    }

    /// `cond ? then : otherwise` where `cond` is `a == b` (`ifequal`) or `a > b` (`ifgreater`).
    fn choose(&mut self, test: &str, a: &Operand, b: &Operand, then: &Operand, otherwise: &Operand) -> Operand {
        self.node(test, then.ty(), &[("value1", a), ("value2", b), ("in1", then), ("in2", otherwise)])
    }

    /// Channel `c` of `v`.
    fn channel(&mut self, v: &Operand, c: usize) -> Operand {
        match v {
            Operand::Value(x, _) => Self::float(x[c]),
            node if node.ty() == ValueType::Scalar => node.clone(),
            Operand::Node(name, ty) => self.extract(name, mx_type(*ty), c),
        }
    }

    /// Channel `c` of MaterialX node `name` of type `ty`.
    fn extract(&mut self, name: &str, ty: &str, c: usize) -> Operand {
        let inputs = [("in", ty, Attr::Node(name.into())), ("index", "integer", Attr::Value(c.to_string()))];
        Operand::Node(self.raw("extract", "float", &inputs), ValueType::Scalar)
    }

    /// `v` converted as Patina converts between types ([`crate::value::Value::convert`]).
    fn convert(&mut self, v: Operand, to: ValueType) -> Operand {
        let from = v.ty();
        if from == to {
            return v;
        }
        let parts: Vec<Operand> = match (from, to) {
            (ValueType::Scalar, _) => {
                let mut p = vec![v.clone(); to.channels()];
                if to == ValueType::Color {
                    p[3] = Self::float(1.0);
                }
                p
            }
            (ValueType::Vec3, ValueType::Color) => {
                let mut p: Vec<Operand> = (0..3).map(|c| self.channel(&v, c)).collect();
                p.push(Self::float(1.0));
                p
            }
            (ValueType::Color, ValueType::Vec3) => (0..3).map(|c| self.channel(&v, c)).collect(),
            (ValueType::Color, ValueType::Scalar) => {
                let mut sum: Option<Operand> = None;
                for (c, w) in LUMINANCE.into_iter().enumerate() {
                    let part = self.channel(&v, c);
                    let term = self.binary("multiply", &Self::float(w), &part);
                    sum = Some(match sum {
                        Some(s) => self.binary("add", &s, &term),
                        None => term,
                    });
                }
                return sum.expect("three channels");
            }
            // Refused by validation; keep x.
            (ValueType::Vec3, ValueType::Scalar) => return self.channel(&v, 0),
            _ => unreachable!("equal types return early"),
        };
        if let (true, Some(values)) = (
            parts.iter().all(|p| matches!(p, Operand::Value(..))),
            parts
                .iter()
                .map(|p| if let Operand::Value(x, _) = p { Some(x[0]) } else { None })
                .collect::<Option<Vec<_>>>(),
        ) {
            return Operand::Value(values, to);
        }
        self.combine(&parts)
    }

    /// A colour of four parts or a vector of three (`combine4`, `combine3`).
    fn combine(&mut self, parts: &[Operand]) -> Operand {
        let (category, ty) =
            if parts.len() == 4 { ("combine4", ValueType::Color) } else { ("combine3", ValueType::Vec3) };
        let inputs: Vec<(&str, &Operand)> = ["in1", "in2", "in3", "in4"].into_iter().zip(parts).collect();
        self.node(category, ty, &inputs)
    }

    /// Input `k` of compiled node `n` as an operand of the input's resolved type.
    fn input(&mut self, n: usize, k: usize) -> Result<Operand, NoCounterpart> {
        let node = &self.program.nodes[n];
        let ty = node.input_types[k];
        match &node.inputs[k] {
            Binding::Constant(v) => {
                let value = Operand::Value(v.clone(), ty);
                Ok(match node.def.inputs[k].default {
                    crate::node::InputDefault::Param(p) => self.param(n, p, value),
                    _ => value,
                })
            }
            Binding::Wire { node: from, output } => {
                let v = self.output(*from, *output)?;
                Ok(self.convert(v, ty))
            }
            // A built-in default the node computes itself: only noise's basis, handled there.
            Binding::Builtin => Ok(Operand::Value(vec![0.0; ty.channels()], ty)),
        }
    }

    /// Input `name` of node `n`.
    fn named_input(&mut self, n: usize, name: &str) -> Result<Operand, NoCounterpart> {
        let k = self.program.nodes[n].def.inputs.iter().position(|i| i.name == name).expect("a declared input");
        self.input(n, k)
    }

    /// Output `o` of compiled node `n`, translated or baked.
    fn output(&mut self, n: usize, o: usize) -> Result<Operand, NoCounterpart> {
        if let Some(v) = self.done.get(&(n, o, self.point)) {
            return Ok(v.clone());
        }
        if let Some(v) = self.outside(n, o)?.or_else(|| self.instance_output(n, o)) {
            self.done.insert((n, o, self.point), v.clone());
            return Ok(v);
        }
        let node = &self.program.nodes[n];
        let translated = match fidelity(node.def.id) {
            Fidelity::Exact(_) => true,
            Fidelity::Approximate(_) => self.mode == Mode::Procedural,
            Fidelity::Baked => false,
        };
        let v = if translated && counterpart(node) {
            self.translated(n, o)?
        } else if self.mode == Mode::Procedural || self.point != 0 {
            // An image holds a node's values at the flat bake's points only.
            return Err(NoCounterpart { node: node.id.clone(), kind: node.def.id });
        } else {
            self.image(n, o)
        };
        self.done.insert((n, o, self.point), v.clone());
        Ok(v)
    }

    /// Output `o` of node `n` as an image Patina bakes, read by a `tiledimage`: a 16-bit PNG
    /// (which every MaterialX build reads) of the values scaled into [0, 1], scaled back
    /// by a `multiply` and an `add` whose factors [`finish`] writes once the image is baked.
    fn image(&mut self, n: usize, o: usize) -> Operand {
        let ty = self.program.nodes[n].output_types[o];
        let [file, span, low] = self.image_inputs(n, o);
        let t = mx_type(ty);
        let image = self.raw("tiledimage", t, &[("file", "filename", file)]);
        let span = self.raw("multiply", t, &[("in1", t, Attr::Node(image)), ("in2", "float", span)]);
        let low = self.raw("add", t, &[("in1", t, Attr::Node(span)), ("in2", "float", low)]);
        Operand::Node(low, ty)
    }

    /// Where the file, scale and offset of the image of output `o` of node `n` come from.
    /// In the material's nodegraph: the file (added to the images to bake) and placeholders
    /// [`finish`] fills. In a definition: inputs of its own (`image{j}`, `image{j}_scale`,
    /// `image{j}_offset`), which each instance sets to its own image.
    pub(super) fn image_inputs(&mut self, n: usize, o: usize) -> [Attr; 3] {
        let node = &self.program.nodes[n];
        let (ty, k) = (node.output_types[o], self.out.images.len());
        if self.body.is_some() {
            self.out.images.push(Image { node: n, output: o, ty, file: String::new() });
            let name = format!("image{k}");
            return [
                Attr::Interface(name.clone()),
                Attr::Interface(format!("{name}_scale")),
                Attr::Interface(format!("{name}_offset")),
            ];
        }
        let mut file = format!("{}_node_{}_{}.png", self.stem, valid_name(&node.id), node.def.outputs[o].name);
        if self.out.images.iter().any(|i| i.file == file) {
            // Two ids alike but for what a MaterialX name cannot hold (`a-b`, `a_b`).
            file = format!("{}_node_{}_{}_{n}.png", self.stem, valid_name(&node.id), node.def.outputs[o].name);
        }
        self.out.images.push(Image { node: n, output: o, ty, file: file.clone() });
        [Attr::Value(super::attribute(&file)), Attr::Value(format!("{SPAN}{k}@")), Attr::Value(format!("{LOW}{k}@"))]
    }

    /// Output `o` of node `n`, whose type translates.
    fn translated(&mut self, n: usize, o: usize) -> Result<Operand, NoCounterpart> {
        let node: &CompiledNode = &self.program.nodes[n];
        let param = |name: &str| node.param(name).cloned();
        Ok(match node.def.id {
            "value" => self.float_param(n, "value", 0.0),
            "color" => {
                let c = match param("color") {
                    Some(ParamVal::Color(c)) => c.to_vec(),
                    _ => vec![0.0, 0.0, 0.0, 1.0],
                };
                self.param(n, "color", Operand::Value(c, ValueType::Color))
            }
            "vector" => {
                let v = match param("vector") {
                    Some(ParamVal::Vec3(v)) => v.to_vec(),
                    _ => vec![0.0; 3],
                };
                self.param(n, "vector", Operand::Value(v, ValueType::Vec3))
            }
            "math" => self.math(n)?,
            "clamp" => {
                let v = self.named_input(n, "value")?;
                let (lo, hi) = (self.float_param(n, "min", 0.0), self.float_param(n, "max", 1.0));
                let low = self.binary("max", &v, &lo);
                self.binary("min", &low, &hi)
            }
            "remap" => self.remap(n)?,
            "smoothstep" => self.smoothstep(n)?,
            "mix" => {
                let (a, b, t) = (self.named_input(n, "a")?, self.named_input(n, "b")?, self.named_input(n, "t")?);
                let ty = node.output_types[0];
                let (a, b) = (self.convert(a, ty), self.convert(b, ty));
                self.node("mix", ty, &[("fg", &b), ("bg", &a), ("mix", &t)])
            }
            "invert" => {
                let v = self.input(n, 0)?;
                let ty = v.ty();
                let (scale, shift) = match ty {
                    ValueType::Color => (vec![-1.0, -1.0, -1.0, 1.0], vec![1.0, 1.0, 1.0, 0.0]),
                    t => (vec![-1.0; t.channels()], vec![1.0; t.channels()]),
                };
                let turned = self.node("multiply", ty, &[("in1", &v), ("in2", &Operand::Value(scale, ty))]);
                self.node("add", ty, &[("in1", &turned), ("in2", &Operand::Value(shift, ty))])
            }
            "color_ramp" => self.ramp(n)?,
            "blend" => self.blend(n)?,
            "quantize" => self.quantize(n)?,
            "levels" => self.levels(n)?,
            "split" => {
                let c = self.named_input(n, "color")?;
                self.channel(&c, o)
            }
            "combine" => {
                let parts = ["r", "g", "b", "a"].map(|k| self.named_input(n, k));
                let parts: Vec<Operand> = parts.into_iter().collect::<Result<_, _>>()?;
                self.combine(&parts[..if o == 0 { 4 } else { 3 }])
            }
            "graph_input" | "graph_input_color" | "graph_input_vector" => self.input(n, 0)?,
            "hsv" => self.hsv(n)?,
            "uv" => self.uv(o),
            "normal" => Operand::Value(vec![0.0, 0.0, 1.0], ValueType::Vec3),
            "position" if self.point == 0 => self.uv(o),
            "position" => {
                let p = self.p();
                if o == 0 {
                    p
                } else {
                    self.channel(&p, o - 1)
                }
            }
            "transform" => self.transform(n)?,
            "warp" => self.warp(n)?,
            "fbm" => self.fbm(n),
            "rings" => self.rings(n),
            "turbulence" | "ridged" => self.fractal_sum(n, node.def.id == "ridged"),
            "checker" => self.checker(n, o),
            "gradient_noise_2d" | "gradient_noise_3d" => self.noise(n, o)?,
            "value_noise" => self.value_noise(n, o)?,
            "sobel_normal" => self.height_to_normal(n, o)?,
            "voronoi" => self.cells(n, o),
            _ => unreachable!("fidelity() lists only the kinds translated here"),
        })
    }

    /// The `uv` node's output `o` (`(u, v, 0)`, `u`, `v`), v growing downwards; the
    /// texture coordinates are read once per document.
    fn uv(&mut self, o: usize) -> Operand {
        let [u, v] = match &self.coords {
            Some(c) => c.clone(),
            None => {
                let tc = self.raw("texcoord", "vector2", &[]);
                let u = self.extract(&tc, "vector2", 0);
                let up = self.extract(&tc, "vector2", 1);
                let v = self.binary("subtract", &Self::float(1.0), &up);
                self.coords = Some([u.clone(), v.clone()]);
                [u, v]
            }
        };
        match o {
            1 => u,
            2 => v,
            3 => Self::float(0.0),
            _ => self.node("combine3", ValueType::Vec3, &[("in1", &u), ("in2", &v), ("in3", &Self::float(0.0))]),
        }
    }

    /// The checker's output `o` (colour, mask): `m = (floor(s x) + floor(s y) + floor(s z))
    /// mod 2` at the point (`(u, v, 0)` in a flat bake, where `z` adds nothing).
    fn checker(&mut self, n: usize, o: usize) -> Operand {
        let node = &self.program.nodes[n];
        let color = |name: &str| match node.param(name) {
            Some(ParamVal::Color(c)) => Operand::Value(c.to_vec(), ValueType::Color),
            _ => Operand::Value(vec![0.0, 0.0, 0.0, 1.0], ValueType::Color),
        };
        let (a, b) = (color("color_a"), color("color_b"));
        let (a, b) = (self.param(n, "color_a", a), self.param(n, "color_b", b));
        let s = self.float_param(n, "scale", 8.0);
        let axes: Vec<Operand> = if self.point == 0 {
            vec![self.uv(1), self.uv(2)]
        } else {
            let p = self.p();
            (0..3).map(|c| self.channel(&p, c)).collect()
        };
        let mut sum: Option<Operand> = None;
        for c in axes {
            let q = self.binary("multiply", &c, &s);
            let f = self.node("floor", ValueType::Scalar, &[("in", &q)]);
            sum = Some(match sum {
                Some(total) => self.binary("add", &total, &f),
                None => f,
            });
        }
        let sum = sum.expect("two or three axes");
        let m = self.binary("modulo", &sum, &Self::float(2.0));
        match o {
            1 => m,
            _ => self.node("mix", ValueType::Color, &[("fg", &b), ("bg", &a), ("mix", &m)]),
        }
    }
}

#[path = "translate_colour.rs"]
mod colour;
#[path = "translate_fidelity.rs"]
mod fidelity;
#[path = "translate_interface.rs"]
mod interface;
#[path = "translate_math.rs"]
mod math;
#[path = "translate_noise.rs"]
mod noise;
#[path = "translate_subgraph.rs"]
mod subgraph;

#[cfg(test)]
#[path = "translate_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "translate_check.rs"]
mod check;
