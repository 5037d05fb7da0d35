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
    /// A node's named output (a definition's with several).
    Output(String, String),
    Value(Vec<f32>),
    Interface(String),
}

/// A `nodedef` and its nodegraph: inputs' defaults, nodes, and outputs (name, node).
struct Definition {
    defaults: HashMap<String, Vec<f32>>,
    nodes: HashMap<String, MxNode>,
    outputs: Vec<(String, String)>,
}

fn numbers(text: &str) -> Vec<f32> {
    text.split(',').filter_map(|x| x.trim().parse().ok()).collect()
}

/// The value of attribute `name` on an XML line.
fn attr(line: &str, name: &str) -> Option<String> {
    let key = format!(r#" {name}=""#);
    let start = line.find(&key)? + key.len();
    Some(line[start..][..line[start..].find('"')?].to_string())
}

/// The definitions of a translation's `definitions` XML, by node category.
fn parse_definitions(xml: &str) -> HashMap<String, Definition> {
    let mut defs = HashMap::new();
    let mut lines = xml.lines().map(str::trim).peekable();
    while let Some(line) = lines.next() {
        let Some(category) = line.strip_prefix("<nodedef ").and_then(|l| attr(&format!(" {l}"), "node")) else {
            continue;
        };
        let mut d = Definition { defaults: HashMap::new(), nodes: HashMap::new(), outputs: Vec::new() };
        for line in lines.by_ref().take_while(|l| !l.starts_with("</nodedef")) {
            if line.starts_with("<input ") {
                d.defaults
                    .insert(attr(line, "name").expect("named"), numbers(&attr(line, "value").expect("a default")));
            }
        }
        let graph: Vec<&str> = lines.by_ref().skip(1).take_while(|l| !l.starts_with("</nodegraph")).collect();
        let (outputs, nodes): (Vec<&str>, Vec<&str>) = graph.into_iter().partition(|l| l.starts_with("<output "));
        d.outputs =
            outputs.iter().map(|l| (attr(l, "name").expect("named"), attr(l, "nodename").expect("a node"))).collect();
        d.nodes = parse(&nodes.join("\n"));
        defs.insert(category, d);
    }
    defs
}

/// The nodes of a translation's XML, by name (the writer's one-input-per-line layout).
fn parse(xml: &str) -> HashMap<String, MxNode> {
    let mut nodes = HashMap::new();
    let mut current: Option<(String, MxNode)> = None;
    for line in xml.lines().map(str::trim) {
        if line.starts_with("<input ") {
            let rest = line;
            let from = if let (Some(n), Some(o)) = (attr(rest, "nodename"), attr(rest, "output")) {
                From::Output(n, o)
            } else if let Some(n) = attr(rest, "nodename") {
                From::Node(n)
            } else if let Some(i) = attr(rest, "interfacename") {
                From::Interface(i)
            } else {
                let v = attr(rest, "value").expect("an input with a value");
                From::Value(numbers(&v))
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
    /// The interface inputs' values.
    interface: HashMap<String, Vec<f32>>,
    defs: &'a HashMap<String, Definition>,
    uv: [f32; 2],
}

impl<'a> Run<'a> {
    /// A run of a translation's nodegraph, its interface at the values written.
    fn of(
        nodes: &'a HashMap<String, MxNode>,
        t: &Translation,
        defs: &'a HashMap<String, Definition>,
        uv: [f32; 2],
    ) -> Run<'a> {
        let interface = t.interface.iter().map(|i| (i.name.clone(), numbers(&i.value))).collect();
        Run { nodes, interface, defs, uv }
    }

    fn input(&self, node: &MxNode, name: &str) -> Vec<f32> {
        match node.inputs.get(name) {
            Some(From::Node(n)) => self.eval_output(n, None),
            Some(From::Output(n, o)) => self.eval_output(n, Some(o)),
            Some(From::Value(v)) => v.clone(),
            Some(From::Interface(i)) => self.interface.get(i).expect("a declared interface input").clone(),
            None => panic!("{}: no input `{name}`", node.category),
        }
    }

    /// Output `output` (the only one: `None`) of node `name`: a definition's computed by
    /// its nodegraph, its inputs what the node sets or their defaults.
    fn eval_output(&self, name: &str, output: Option<&str>) -> Vec<f32> {
        let node = &self.nodes[name];
        let Some(def) = self.defs.get(&node.category) else { return self.eval(name) };
        let interface = def
            .defaults
            .iter()
            .map(|(k, v)| (k.clone(), if node.inputs.contains_key(k) { self.input(node, k) } else { v.clone() }))
            .collect();
        let (_, out) = def.outputs.iter().find(|(o, _)| output.is_none_or(|n| n == o)).expect("the output");
        Run { nodes: &def.nodes, interface, defs: self.defs, uv: self.uv }.eval_output(out, None)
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
            "dot" => input("in"),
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
            // Patina's lattice hash at seed 0 where MaterialX has its own: what makes
            // Patina's value noise from the corners the translation reads.
            "cellnoise3d" => {
                let p = input("position");
                let seed = crate::kernels::hash::seed_hash(0);
                let (h, _) = crate::kernels::gradient::cell3(p[0], p[1], p[2], seed, 0);
                vec![crate::kernels::hash::to_unit(crate::kernels::hash::finalize(h[0] ^ h[2] ^ h[4]))]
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
            // What a transform or a warp moves must read the point: a checker.
            _ if k == 0 && (kind == "transform" || kind == "warp") => {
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
                let (nodes, defs) = (parse(&t.xml), HashMap::new());
                let output = p.nodes[p.output].inputs[0].clone();
                let crate::ir::Binding::Wire { node, output } = output else { panic!("the base colour is wired") };
                for k in 0..16 {
                    let uv = [(k % 4) as f32 / 4.0 + 0.13 * rng.next(), (k / 4) as f32 / 4.0 + 0.13 * rng.next()];
                    let ours = |uv: [f32; 2]| {
                        let batch = crate::value::Batch::flat(vec![uv[0]], vec![uv[1]]);
                        let v = p.eval_node(node, &batch)[output].convert(ValueType::Color);
                        (0..4).map(|c| v.channel(c)[0]).collect::<Vec<f32>>()
                    };
                    let theirs = Run::of(&nodes, &t, &defs, uv).eval(&names[0]);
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

/// Translates `graph` in `mode` and checks its base colour and roughness against Patina's
/// at 16 points; returns the translation.
fn check_graph(graph: &Graph, mode: Mode) -> Translation {
    let p = crate::compile::compile(graph).expect("a valid graph");
    let (t, names) = translate(&p, mode, "g", &[0, 2], &graph.params).expect("it translates");
    let (nodes, defs) = (parse(&t.xml), parse_definitions(&t.definitions));
    let mut rng = Rng(11);
    for (k, name) in names.iter().enumerate() {
        let crate::ir::Binding::Wire { node, output } = p.nodes[p.output].inputs[[0, 2][k]].clone() else {
            continue;
        };
        for i in 0..16 {
            let uv = [(i % 4) as f32 / 4.0 + 0.2 * rng.next(), (i / 4) as f32 / 4.0 + 0.2 * rng.next()];
            let batch = crate::value::Batch::flat(vec![uv[0]], vec![uv[1]]);
            let v = &p.eval_node(node, &batch)[output];
            let patina: Vec<f32> = (0..v.ty().channels()).map(|c| v.channel(c)[0]).collect();
            let theirs = Run::of(&nodes, &t, &defs, uv).eval_output(name, None);
            let close = patina.iter().zip(&theirs).all(|(a, b)| (a - b).abs() <= 1e-4 * (1.0 + a.abs()));
            assert!(close, "output {k} at {uv:?}: Patina {patina:?}, MaterialX {theirs:?}\n{}{}", t.definitions, t.xml);
        }
    }
    t
}

fn example(name: &str) -> Graph {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../graphs").join(name);
    crate::file::load(&path).expect("the example loads")
}

#[test]
fn a_subgraph_is_one_definition_and_its_instances_nodes_of_it() {
    let awning = example("awning.ron");
    for mode in [Mode::Hybrid, Mode::Procedural] {
        let t = check_graph(&awning, mode);
        assert!(t.images.is_empty(), "nothing baked");
        assert_eq!(t.definitions.matches("<nodedef ").count(), 1, "{}", t.definitions);
        assert!(t.definitions.contains(r#"<nodedef name="ND_patina_stripes" node="patina_stripes""#));
        // The graph's own default (8 stripes), not an instance's.
        assert!(t.definitions.contains(r#"<input name="stripes" type="float" value="8.0""#), "{}", t.definitions);
        assert_eq!(t.xml.matches(r#"<patina_stripes name=""#).count(), 2, "{}", t.xml);
        // The awning's exposed `band_count` sets the first instance's `stripes`.
        assert!(t.interface.iter().any(|i| i.name == "band_count"));
    }
}

#[test]
fn subgraphs_inside_subgraphs_are_definitions_that_use_definitions() {
    let text = r#"(
        version: 2,
        nodes: {
            "t": (type: "uv"),
            "ramp": (type: "color_ramp", inputs: {"value": "t.u"}),
            "a": (type: "subgraph", graph: Embedded("tinted"), params: {"amount": 0.3}, inputs: {"tint": "ramp"}),
            "b": (type: "subgraph", graph: Embedded("tinted"), params: {"amount": 0.8}),
            "both": (type: "mix", inputs: {"a": "a", "b": "b", "t": "t.v"}),
            "out": (type: "output", inputs: {"base_color": "both", "roughness": "a.lines"}),
        },
        subgraphs: {
            "tinted": (
                params: {"amount": (bind: ["k.value"])},
                nodes: {
                    "tint": (type: "graph_input_color", params: {"default": [1.0, 0.0, 0.0, 1.0]}),
                    "s": (type: "subgraph", graph: Library("stripes"), params: {"stripes": 5}),
                    "k": (type: "value", params: {"value": 0.5}),
                    "m": (type: "mix", inputs: {"a": "s", "b": "tint", "t": "k"}),
                    "color": (type: "graph_output", inputs: {"value": "m"}),
                    "lines": (type: "graph_output", inputs: {"value": "s.mask"}),
                },
            ),
        },
    )"#;
    let g = crate::file::from_str(text, "test").expect("a valid file");
    let t = check_graph(&g, Mode::Hybrid);
    assert!(t.images.is_empty());
    assert_eq!(t.definitions.matches("<nodedef ").count(), 2, "{}", t.definitions);
    let tinted = &t.definitions[t.definitions.find(r#"<nodegraph name="NG_patina_tinted""#).expect("tinted's graph")..];
    assert!(tinted.contains("<patina_stripes name="), "{tinted}");
    assert!(t.definitions.contains(r#"<input name="tint" type="color4" value="1.0, 0.0, 0.0, 1.0" />"#));
    assert_eq!(t.xml.matches("<patina_tinted name=").count(), 2, "{}", t.xml);
}

#[test]
fn an_instance_reads_its_own_images_through_its_definition_and_one_moved_is_node_by_node() {
    // Cobbles' two stones instances hold Voronoi cell values, baked in hybrid mode: each
    // instance its own, which the one definition reads through its inputs.
    let p = crate::compile::compile(&example("cobbles.ron")).expect("a valid graph");
    let (t, _) = translate(&p, Mode::Hybrid, "g", &[0, 2], &BTreeMap::new()).expect("it translates");
    assert_eq!(t.definitions.matches("<nodedef ").count(), 1, "{}", t.definitions);
    assert!(
        t.definitions.contains(
            r#"<tiledimage name="n1_tiledimage" type="float">
      <input name="file" type="filename" interfacename="image0" />"#
        ),
        "{}",
        t.definitions
    );
    let files: Vec<&str> = t.images.iter().map(|i| i.file.as_str()).collect();
    assert_eq!(
        files,
        [
            "g_node_large_tones_value.png",
            "g_node_large_cells_value.png",
            "g_node_small_tones_value.png",
            "g_node_small_cells_value.png",
            "g_node_patches_value.png"
        ]
    );
    assert!(t.xml.contains(r#"<input name="image1" type="filename" value="g_node_small_cells_value.png" />"#));
    assert!(t.xml.contains(r#"<input name="image1_scale" type="float" value="@SPAN3@" />"#), "{}", t.xml);
    let text = r#"(
        version: 2,
        nodes: {
            "s": (type: "subgraph", graph: Library("stripes")),
            "turned": (type: "transform", params: {"rotate": [0.0, 0.0, 30.0]}, inputs: {"source": "s"}),
            "out": (type: "output", inputs: {"base_color": "turned", "roughness": "s.mask"}),
        },
    )"#;
    let t = check_graph(&crate::file::from_str(text, "test").expect("a valid file"), Mode::Hybrid);
    // The mask is read unmoved, through the definition; the turned colour node by node.
    assert_eq!(t.xml.matches("<patina_stripes name=").count(), 1, "{}", t.xml);
    assert!(t.xml.contains("<dotproduct"), "{}", t.xml);
}

#[test]
fn value_noise_reads_its_lattice_corners_and_blends_them_as_patina_does() {
    // With Patina's hash standing for `cellnoise3d`, the translation is Patina's value noise.
    let mut rng = Rng(5);
    for case in 0..30 {
        let smoothing = ["cubic", "quintic", "septic"][case % 3];
        let frequency = 1.0 + 20.0 * rng.next() as f64;
        let text = format!(
            r#"(version: 2, nodes: {{
                "n": (type: "value_noise", params: {{"frequency": {frequency:?}, "smoothing": "{smoothing}", "seed": 0}}),
                "out": (type: "output", inputs: {{"base_color": "n", "roughness": "n.unsigned"}}),
            }})"#
        );
        let t = check_graph(&crate::file::from_str(&text, "test").expect("a valid file"), Mode::Procedural);
        assert_eq!(t.xml.matches("<cellnoise3d ").count(), 8, "{}", t.xml);
    }
}

#[test]
fn an_instance_inside_an_instance_passes_its_images_through_its_definition() {
    let text = r#"(
        version: 2,
        nodes: {
            "a": (type: "subgraph", graph: Embedded("wrap")),
            "out": (type: "output", inputs: {"base_color": "a"}),
        },
        subgraphs: {
            "wrap": (nodes: {
                "s": (type: "subgraph", graph: Embedded("cells")),
                "color": (type: "graph_output", inputs: {"value": "s"}),
            }),
            "cells": (nodes: {
                "tones": (type: "voronoi", params: {"feature": "cell_value"}),
                "ramp": (type: "color_ramp", inputs: {"value": "tones"}),
                "color": (type: "graph_output", inputs: {"value": "ramp"}),
            }),
        },
    )"#;
    let p = crate::compile::compile(&crate::file::from_str(text, "test").expect("a valid file")).expect("compiles");
    let (t, _) = translate(&p, Mode::Hybrid, "g", &[0], &BTreeMap::new()).expect("it translates");
    assert_eq!(t.definitions.matches("<nodedef ").count(), 2, "{}", t.definitions);
    let wrap = &t.definitions[t.definitions.find(r#"<nodegraph name="NG_patina_wrap""#).expect("wrap's graph")..];
    assert!(wrap.contains(r#"<input name="image0" type="filename" interfacename="image0" />"#), "{wrap}");
    assert!(
        t.xml.contains(r#"<input name="image0" type="filename" value="g_node_a_s_tones_value.png" />"#),
        "{}",
        t.xml
    );
    assert_eq!(t.images.len(), 1);
}
