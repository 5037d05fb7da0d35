//! The translation checked by evaluating it: a small interpreter of the MaterialX nodes the
//! exact translations write, run at points of the texture and compared with Patina's own
//! evaluation of the same node, for every node type the table calls exact, with random
//! parameters and inputs that vary over the texture.

use super::*;
use crate::graph::{Graph, Node, ParamValue, Source};
use crate::node::ParamKind;
use std::collections::HashMap;

/// A node of the document: its category and inputs (name, where from).
struct MxNode {
    category: String,
    inputs: HashMap<String, From>,
}

enum From {
    Node(String),
    Value(Vec<f32>),
    Interface(String),
}

/// The nodes of a translation's XML, by name (the writer's one-input-per-line layout).
fn parse(xml: &str) -> HashMap<String, MxNode> {
    let attr = |line: &str, name: &str| {
        let key = format!(r#" {name}=""#);
        let start = line.find(&key)? + key.len();
        Some(line[start..][..line[start..].find('"')?].to_string())
    };
    let mut nodes = HashMap::new();
    let mut current: Option<(String, MxNode)> = None;
    for line in xml.lines().map(str::trim) {
        if line.starts_with("<input ") {
            let rest = line;
            let from = if let Some(n) = attr(rest, "nodename") {
                From::Node(n)
            } else if let Some(i) = attr(rest, "interfacename") {
                From::Interface(i)
            } else {
                let v = attr(rest, "value").expect("an input with a value");
                From::Value(v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
            };
            current.as_mut().expect("an input inside a node").1.inputs.insert(attr(rest, "name").expect("named"), from);
        } else if line.starts_with("</") {
            let (name, node) = current.take().expect("a node to close");
            nodes.insert(name, node);
        } else if let Some(rest) = line.strip_prefix('<') {
            let category = rest.split(' ').next().expect("a category").to_string();
            let node = MxNode { category, inputs: HashMap::new() };
            let name = attr(rest, "name").expect("a named node");
            if line.ends_with("/>") {
                nodes.insert(name, node);
            } else {
                current = Some((name, node));
            }
        }
    }
    nodes
}

/// What the document computes at one point: each node's value at `(u, v)` in Patina's
/// texture coordinates (MaterialX's `texcoord` has v growing upwards).
struct Run<'a> {
    nodes: &'a HashMap<String, MxNode>,
    interface: &'a [Interface],
    uv: [f32; 2],
}

impl Run<'_> {
    fn input(&self, node: &MxNode, name: &str) -> Vec<f32> {
        match node.inputs.get(name) {
            Some(From::Node(n)) => self.eval(n),
            Some(From::Value(v)) => v.clone(),
            Some(From::Interface(i)) => {
                let i = self.interface.iter().find(|x| &x.name == i).expect("a declared interface input");
                i.value.split(',').filter_map(|x| x.trim().parse().ok()).collect()
            }
            None => panic!("{}: no input `{name}`", node.category),
        }
    }

    fn eval(&self, name: &str) -> Vec<f32> {
        let node = &self.nodes[name];
        let input = |k: &str| self.input(node, k);
        // Both operands to the wider one's width (a float is spread).
        let pair = |a: Vec<f32>, b: Vec<f32>| -> (Vec<f32>, Vec<f32>) {
            let n = a.len().max(b.len());
            let wide = |x: Vec<f32>| if x.len() == 1 { vec![x[0]; n] } else { x };
            (wide(a), wide(b))
        };
        let binary = |f: &dyn Fn(f32, f32) -> f32| {
            let (a, b) = pair(input("in1"), input("in2"));
            a.iter().zip(&b).map(|(a, b)| f(*a, *b)).collect::<Vec<f32>>()
        };
        let unary = |f: &dyn Fn(f32) -> f32| input("in").into_iter().map(f).collect::<Vec<f32>>();
        let choose = |test: &dyn Fn(f32, f32) -> bool| {
            if test(input("value1")[0], input("value2")[0]) {
                input("in1")
            } else {
                input("in2")
            }
        };
        match node.category.as_str() {
            "constant" => input("value"),
            "texcoord" => vec![self.uv[0], 1.0 - self.uv[1]],
            "add" => binary(&|a, b| a + b),
            "subtract" => binary(&|a, b| a - b),
            "multiply" => binary(&|a, b| a * b),
            "divide" => binary(&|a, b| a / b),
            "min" => binary(&|a, b| a.min(b)),
            "max" => binary(&|a, b| a.max(b)),
            "power" => binary(&|a, b| a.powf(b)),
            "modulo" => binary(&|a, b| a - b * (a / b).floor()),
            "absval" => unary(&|a| a.abs()),
            "sin" => unary(&|a| a.sin()),
            "cos" => unary(&|a| a.cos()),
            "floor" => unary(&|a| a.floor()),
            "sqrt" => unary(&|a| a.sqrt()),
            "ifequal" => choose(&|a, b| a == b),
            "ifgreater" => choose(&|a, b| a > b),
            "ifgreatereq" => choose(&|a, b| a >= b),
            "mix" => {
                let t = input("mix")[0];
                let (fg, bg) = pair(input("fg"), input("bg"));
                fg.iter().zip(&bg).map(|(f, b)| b * (1.0 - t) + f * t).collect()
            }
            "smoothstep" => {
                let (x, low, high) = (input("in")[0], input("low")[0], input("high")[0]);
                let t = ((x - low) / (high - low)).clamp(0.0, 1.0);
                vec![if x >= high {
                    1.0
                } else if x <= low {
                    0.0
                } else {
                    t * t * (3.0 - 2.0 * t)
                }]
            }
            "extract" => vec![input("in")[input("index")[0] as usize]],
            "dotproduct" => {
                let (a, b) = (input("in1"), input("in2"));
                vec![a[0] * b[0] + a[1] * b[1] + a[2] * b[2]]
            }
            "combine3" => ["in1", "in2", "in3"].iter().map(|k| input(k)[0]).collect(),
            "combine4" => ["in1", "in2", "in3", "in4"].iter().map(|k| input(k)[0]).collect(),
            "rgbtohsv" => {
                let c = input("in");
                let [h, s, v] = crate::kernels::hsv::rgb_to_hsv(c[0], c[1], c[2]);
                vec![h, s, v, c[3]]
            }
            "hsvtorgb" => {
                let c = input("in");
                // MaterialX's own rule: pure grey below a saturation of 0.0001.
                let [r, g, b] = if c[1] < 1e-4 { [c[2]; 3] } else { crate::kernels::hsv::hsv_to_rgb(c[0], c[1], c[2]) };
                vec![r, g, b, c[3]]
            }
            other => panic!("the check does not know `{other}`"),
        }
    }
}

/// A tiny deterministic generator.
struct Rng(u32);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = crate::kernels::hash::rehash(self.0, 17);
        crate::kernels::hash::to_unit(self.0)
    }

    /// A value for a parameter of `kind`: numbers within their slider's range.
    fn param(&mut self, kind: &ParamKind, soft: Option<(f32, f32)>) -> Option<ParamValue> {
        Some(match *kind {
            ParamKind::Float { min, max, .. } => {
                let (lo, hi) = soft.unwrap_or((min.max(-4.0), max.min(4.0)));
                ParamValue::Float((lo + (hi - lo) * self.next()) as f64)
            }
            ParamKind::Int { min, max, .. } => {
                ParamValue::Int(min as i64 + (self.next() * (max.min(min + 8) - min + 1) as f32) as i64)
            }
            ParamKind::Bool { .. } => ParamValue::Bool(self.next() < 0.5),
            ParamKind::Enum { options, .. } => {
                ParamValue::Text(options[(self.next() * options.len() as f32) as usize % options.len()].into())
            }
            ParamKind::Color { .. } => {
                ParamValue::List((0..4).map(|_| ParamValue::Float(self.next() as f64)).collect())
            }
            ParamKind::Vec3 { .. } => {
                ParamValue::List((0..3).map(|_| ParamValue::Float((4.0 * self.next() - 2.0) as f64)).collect())
            }
            ParamKind::Rotation { .. } => {
                ParamValue::List((0..3).map(|_| ParamValue::Float((360.0 * self.next() - 180.0) as f64)).collect())
            }
            _ => return None,
        })
    }
}

/// A graph of node `kind` with random parameters, its inputs wired to things that vary over
/// the texture (`u` and `v`, colour ramps of them, the position), read by the Output
/// node's base colour from output `o`.
fn graph_of(kind: &str, o: usize, rng: &mut Rng) -> Graph {
    let def = crate::nodes::REGISTRY.iter().find(|d| d.id == kind).expect("a registered kind");
    let mut g = Graph::default();
    let mut node = Node { kind: kind.into(), ..Node::default() };
    for p in def.params {
        if let Some(v) = rng.param(&p.kind, p.slider.soft) {
            node.params.insert(p.name.into(), v);
        }
    }
    g.nodes.insert("uv".into(), Node { kind: "uv".into(), ..Node::default() });
    for axis in ["u", "v"] {
        let mut ramp = Node { kind: "color_ramp".into(), ..Node::default() };
        ramp.inputs.insert("value".into(), Source::port("uv", axis));
        let stops = (0..3).map(|k| {
            ParamValue::List(vec![
                ParamValue::Float(k as f64 / 2.0),
                rng.param(&ParamKind::Color { default: [0.0; 4] }, None).expect("a colour"),
            ])
        });
        ramp.params.insert("stops".into(), ParamValue::List(stops.collect()));
        g.nodes.insert(format!("ramp_{axis}"), ramp);
    }
    for (k, input) in def.inputs.iter().enumerate() {
        let from = match input.ty {
            // What a transform moves must read the point: a checker.
            _ if kind == "transform" => {
                g.nodes.insert("board".into(), Node { kind: "checker".into(), ..Node::default() });
                Source::node("board")
            }
            crate::node::InputType::Fixed(ValueType::Color) => {
                Source::node(if k % 2 == 0 { "ramp_u" } else { "ramp_v" })
            }
            crate::node::InputType::Fixed(ValueType::Vec3) => Source::node("uv"),
            _ => Source::port("uv", if k % 2 == 0 { "u" } else { "v" }),
        };
        if rng.next() < 0.8 {
            node.inputs.insert(input.name.into(), from);
        }
    }
    g.nodes.insert("n".into(), node);
    let from = if o == 0 { Source::node("n") } else { Source::port("n", def.outputs[o].name) };
    g.nodes.insert(
        "out".into(),
        Node { kind: "output".into(), inputs: [("base_color".into(), from)].into(), ..Node::default() },
    );
    g
}

#[test]
fn exact_translations_compute_what_patina_computes() {
    let mut rng = Rng(7);
    let mut checked = 0;
    for def in crate::nodes::REGISTRY.iter().filter(|d| matches!(fidelity(d.id), Fidelity::Exact(_))) {
        for o in 0..def.outputs.len() {
            for case in 0..40 {
                let g = graph_of(def.id, o, &mut rng);
                let Ok(p) = crate::compile::compile(&g) else { continue };
                let (t, names) =
                    translate(&p, Mode::Hybrid, "g", &[0], &BTreeMap::new()).expect("exact nodes translate");
                assert!(t.images.is_empty(), "{}: nothing baked", def.id);
                let nodes = parse(&t.xml);
                let output = p.nodes[p.output].inputs[0].clone();
                let crate::ir::Binding::Wire { node, output } = output else { panic!("the base colour is wired") };
                for k in 0..16 {
                    let uv = [(k % 4) as f32 / 4.0 + 0.13 * rng.next(), (k / 4) as f32 / 4.0 + 0.13 * rng.next()];
                    let ours = |uv: [f32; 2]| {
                        let batch = crate::value::Batch::flat(vec![uv[0]], vec![uv[1]]);
                        let v = p.eval_node(node, &batch)[output].convert(ValueType::Color);
                        (0..4).map(|c| v.channel(c)[0]).collect::<Vec<f32>>()
                    };
                    let theirs = Run { nodes: &nodes, interface: &t.interface, uv }.eval(&names[0]);
                    let patina = ours(uv);
                    let close =
                        |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| (a - b).abs() <= 1e-4 * (1.0 + a.abs()));
                    if close(&patina, &theirs) {
                        continue;
                    }
                    // A point beside a jump (a floor, a step, a hue's wrap) may fall either side.
                    let near = [[1e-4, 0.0], [-1e-4, 0.0], [0.0, 1e-4], [0.0, -1e-4]];
                    let jumps = near.iter().any(|d| !close(&ours([uv[0] + d[0], uv[1] + d[1]]), &patina));
                    assert!(
                        jumps,
                        "{} output {o}, case {case}, at {uv:?}: Patina {patina:?}, MaterialX {theirs:?}\n{:#?}\n{}",
                        def.id, g.nodes["n"], t.xml
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 400, "only {checked} graphs compiled");
}
