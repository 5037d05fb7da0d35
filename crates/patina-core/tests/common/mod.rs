//! Helpers shared by the integration tests.
#![allow(dead_code)]

use patina_core::compile::{self, Program};
use patina_core::graph::{Graph, Node, ParamValue, Source};
use patina_core::value::{Batch, Value};
use std::path::PathBuf;

pub mod shrink;

/// The workspace's top folder, where `graphs/` and the test data (`tests/golden`,
/// `tests/broken`, `tests/snapshots`) live, whichever crate's tests include this module.
pub fn root() -> PathBuf {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    while !dir.join("graphs").is_dir() {
        assert!(dir.pop(), "no graphs/ folder above {}", env!("CARGO_MANIFEST_DIR"));
    }
    dir
}

/// Whether this run writes snapshots instead of comparing them: `UPDATE_SNAPSHOTS=1`, the
/// one bless variable of every snapshot (egui_kittest's pictures read it too).
pub fn blessing() -> bool {
    std::env::var_os("UPDATE_SNAPSHOTS").is_some()
}

/// Where a test leaves what it made for a person to look at (a picture that no longer
/// matches its snapshot): `target/test-output/<name>`, its folder created.
pub fn output_path(name: &str) -> PathBuf {
    let dir = root().join("target/test-output");
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir.join(name)
}

/// `actual` equals the text snapshot `tests/snapshots/<rel>` (or is written there when
/// [`blessing`]); a mismatch names the first line that differs and writes what was made
/// beside the build output to diff against.
pub fn check_text_snapshot(rel: &str, actual: &str) {
    let path = root().join("tests/snapshots").join(rel);
    if blessing() {
        std::fs::create_dir_all(path.parent().expect("a snapshot has a folder")).expect("snapshot folder");
        std::fs::write(&path, actual).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("no snapshot {}; run with UPDATE_SNAPSHOTS=1 and review it", path.display()));
    if expected != actual {
        let made = output_path(&rel.replace('/', "__"));
        std::fs::write(&made, actual).unwrap_or_else(|e| panic!("{}: {e}", made.display()));
        let line = expected.lines().zip(actual.lines()).position(|(a, b)| a != b);
        let line = line.unwrap_or(expected.lines().count().min(actual.lines().count()));
        panic!(
            "{rel} differs from its snapshot from line {}:\n  expected: {}\n  made:     {}\n\
             (what was made: {}; if the change is intended, rerun with UPDATE_SNAPSHOTS=1 and review the diff)",
            line + 1,
            expected.lines().nth(line).unwrap_or("<end>"),
            actual.lines().nth(line).unwrap_or("<end>"),
            made.display()
        );
    }
}

/// The snapshot folder `tests/snapshots/<folder>` holds exactly `names` (file names): a
/// snapshot whose graph or file is gone fails (or is removed when [`blessing`]).
pub fn check_no_stale_snapshots(folder: &str, names: &[String]) {
    let dir = root().join("tests/snapshots").join(folder);
    let mut stale = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("readable entry").path();
        let name = path.file_name().expect("a file name").to_string_lossy().into_owned();
        if !names.contains(&name) {
            if blessing() {
                std::fs::remove_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            } else {
                stale.push(name);
            }
        }
    }
    assert!(stale.is_empty(), "snapshots of nothing in {}: {stale:?}; rerun with UPDATE_SNAPSHOTS=1", dir.display());
}

/// The example graphs shipped in `graphs/`, as (name, path), sorted.
pub fn example_graphs() -> Vec<(String, PathBuf)> {
    let dir = root().join("graphs");
    let mut out: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .expect("graphs/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| (p.file_stem().expect("a file name").to_string_lossy().into_owned(), p))
        .collect();
    out.sort();
    assert!(out.len() >= 9, "expected the example graphs in {}", dir.display());
    out
}

/// One buffer cache per test binary: every example graph's buffers are computed once.
pub fn cache() -> &'static patina_core::buffer::BufferCache {
    static CACHE: std::sync::OnceLock<patina_core::buffer::BufferCache> = std::sync::OnceLock::new();
    CACHE.get_or_init(patina_core::buffer::BufferCache::new)
}

/// Loads and compiles a graph file and computes its buffers at full resolution (paths
/// relative to the file), panicking with its diagnostics.
pub fn program(path: &std::path::Path) -> Program {
    let graph = patina_core::file::load(path).unwrap_or_else(|e| panic!("{e}"));
    let cx = patina_core::subgraph::Context { dir: path.parent(), ..Default::default() };
    let mut program = compile::compile_in(&graph, &cx).unwrap_or_else(|d| panic!("{}: {d:?}", path.display()));
    let env = patina_core::buffer::BufferEnv::new(cache()).with_base_dir(path.parent());
    program.prepare_buffers(&env, None).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    program
}

/// Computes `program`'s buffers small (64 texels, 40 iterations) for the registry-wide
/// sweeps, where every node type and random parameters meet: buffer nodes are then
/// checked on real images, not on zeros.
pub fn prepare_small(program: &mut Program) {
    let env = patina_core::buffer::BufferEnv::new(cache()).with_limits(64, 40);
    program.prepare_buffers(&env, None).unwrap_or_else(|e| panic!("buffers: {e}"));
}

/// A graph holding one node `n` of type `kind` with `params`, wired inputs `inputs`
/// (input -> source), plus any `extra` nodes, and an unconnected output node.
pub fn graph_with(kind: &str, params: &[(&str, ParamValue)], inputs: &[(&str, &str)], extra: &[(&str, Node)]) -> Graph {
    let mut g = Graph::default();
    let node = Node {
        kind: kind.into(),
        params: params.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        inputs: inputs.iter().map(|(k, s)| (k.to_string(), s.parse::<Source>().expect("a test wire"))).collect(),
        ..Default::default()
    };
    g.nodes.insert("n".into(), node);
    for (id, n) in extra {
        g.nodes.insert(id.to_string(), n.clone());
    }
    g.nodes.insert("out".into(), Node { kind: "output".into(), ..Node::default() });
    g
}

/// Every output of node `n` of a one-node graph at the given points.
pub fn eval_single(kind: &str, params: &[(&str, ParamValue)], points: &[[f32; 3]]) -> Vec<Value> {
    let g = graph_with(kind, params, &[], &[]);
    let p = compile::compile(&g).unwrap_or_else(|d| panic!("{kind}: {d:?}"));
    p.eval_node(p.index["n"], &batch(points))
}

/// A batch at explicit points.
pub fn batch(points: &[[f32; 3]]) -> Batch {
    Batch::points(
        points.iter().map(|p| p[0]).collect(),
        points.iter().map(|p| p[1]).collect(),
        points.iter().map(|p| p[2]).collect(),
    )
}

/// A deterministic pseudo-random generator for test data (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    /// The next value in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A value in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next_f32()
    }

    /// `n` random points in the box [lo, hi)^3.
    pub fn points(&mut self, n: usize, lo: f32, hi: f32) -> Vec<[f32; 3]> {
        (0..n).map(|_| [self.range(lo, hi), self.range(lo, hi), self.range(lo, hi)]).collect()
    }
}

/// A float parameter value.
pub fn f(x: f64) -> ParamValue {
    ParamValue::Float(x)
}

/// An integer parameter value.
pub fn i(x: i64) -> ParamValue {
    ParamValue::Int(x)
}

/// A text (enum) parameter value.
pub fn t(x: &str) -> ParamValue {
    ParamValue::Text(x.into())
}

/// A random value for a parameter, within its declared range (huge ranges narrowed so
/// that the values stay meaningful for a texture).
pub fn random_param(kind: &patina_core::node::ParamKind, rng: &mut Rng) -> ParamValue {
    let narrow = |min: f32, max: f32| (min.max(-20.0), max.min(40.0));
    match *kind {
        patina_core::node::ParamKind::Float { min, max, .. } => {
            let (lo, hi) = narrow(min, max);
            ParamValue::Float(rng.range(lo, hi) as f64)
        }
        patina_core::node::ParamKind::Int { min, max, .. } => {
            let (lo, hi) = (min.max(-20), max.min(12).max(min));
            ParamValue::Int((lo as f32 + rng.next_f32() * (hi - lo + 1) as f32).floor().min(hi as f32) as i64)
        }
        patina_core::node::ParamKind::Bool { .. } => ParamValue::Bool(rng.next_f32() < 0.5),
        patina_core::node::ParamKind::Enum { options, .. } => {
            ParamValue::Text(options[(rng.next_f32() * options.len() as f32) as usize % options.len()].into())
        }
        patina_core::node::ParamKind::Color { .. } => {
            ParamValue::numbers(&[rng.next_f32(), rng.next_f32(), rng.next_f32(), rng.next_f32()])
        }
        patina_core::node::ParamKind::Rotation { .. } => {
            ParamValue::numbers(&[rng.range(-360.0, 360.0), rng.range(-360.0, 360.0), rng.range(-360.0, 360.0)])
        }
        patina_core::node::ParamKind::Vec3 { min, max, .. } => {
            let (lo, hi) = narrow(min, max);
            ParamValue::numbers(&[rng.range(lo, hi), rng.range(lo, hi), rng.range(lo, hi)])
        }
        // A small fixed size or a factor of the output: both kinds of file value.
        patina_core::node::ParamKind::Resolution { .. } => match rng.next_f32() < 0.5 {
            true => ParamValue::Int(16 + (rng.next_f32() * 48.0) as i64),
            false => ParamValue::Text(["x1", "x1/2", "x1/4"][(rng.next_f32() * 3.0) as usize % 3].into()),
        },
        // Empty: the node's built-in default (a file would make the sweeps depend on one).
        patina_core::node::ParamKind::Path { .. } | patina_core::node::ParamKind::Text => {
            ParamValue::Text(String::new())
        }
        patina_core::node::ParamKind::Ramp { .. } => ParamValue::List(
            (0..1 + (rng.next_f32() * 5.0) as usize)
                .map(|_| {
                    let c = [rng.next_f32(), rng.next_f32(), rng.next_f32(), 1.0];
                    ParamValue::List(vec![ParamValue::Float(rng.next_f32() as f64), ParamValue::numbers(&c)])
                })
                .collect(),
        ),
    }
}

/// A random valid graph of up to `max_nodes` nodes: random node types, parameters in
/// range, and wires from earlier nodes of compatible types (field inputs nest at most
/// three deep and fractals keep few octaves, so that evaluation stays cheap; the rare
/// graph that is still over the cost limit is drawn again).
pub fn random_graph(rng: &mut Rng, max_nodes: usize) -> Graph {
    loop {
        let g = random_graph_once(rng, max_nodes);
        let too_costly = |d: &Vec<compile::Diagnostic>| {
            d.iter().any(|d| d.severity == compile::Severity::Error && d.message.contains("kernel evaluations"))
        };
        match compile::compile(&g) {
            Err(d) if too_costly(&d) => continue,
            _ => return g,
        }
    }
}

/// A random graph as [`random_graph`] draws them, grown: 2 to `max_nodes` nodes, about one
/// in ten muted and one in twenty an instance of a library graph (its ports wired like a
/// node's), and at least one wire into the output. Over the cost limit or not: the caller
/// checks that compiling gives a program or diagnostics.
pub fn grown_graph(rng: &mut Rng, max_nodes: usize) -> Graph {
    let mut g = random_graph_with(rng, max_nodes.max(2), true);
    let ids: Vec<String> = g.nodes.keys().filter(|id| *id != "out").cloned().collect();
    for id in ids {
        if rng.next_f32() < 0.1 {
            g.nodes.get_mut(&id).expect("a node").muted = true;
        }
    }
    g
}

/// Library graphs instanced by [`grown_graph`]: name, (input, type) and (output, type).
type Instance =
    (&'static str, Vec<(String, patina_core::value::ValueType)>, Vec<(String, patina_core::value::ValueType)>);

fn instances() -> &'static [Instance] {
    use patina_core::graph::GraphRef;
    use patina_core::subgraph::{interface, Context};
    static INSTANCES: std::sync::OnceLock<Vec<Instance>> = std::sync::OnceLock::new();
    INSTANCES.get_or_init(|| {
        ["brick_wall", "rust_layer", "height_blend", "grunge_spots", "cracks"]
            .into_iter()
            .map(|name| {
                let node =
                    Node { kind: "subgraph".into(), graph: Some(GraphRef::Library(name.into())), ..Node::default() };
                let face = interface(&node, &Graph::default(), &Context::default())
                    .unwrap_or_else(|e| panic!("library graph {name}: {e}"));
                let ports = |ports: &[patina_core::subgraph::Port]| {
                    ports.iter().filter_map(|p| Some((p.name.clone(), p.ty?))).collect::<Vec<_>>()
                };
                (name, ports(&face.inputs), ports(&face.outputs))
            })
            .collect()
    })
}

fn random_graph_once(rng: &mut Rng, max_nodes: usize) -> Graph {
    random_graph_with(rng, max_nodes, false)
}

fn random_graph_with(rng: &mut Rng, max_nodes: usize, grown: bool) -> Graph {
    use patina_core::node::{InputType, OutputType, ParamKind};
    use patina_core::value::ValueType;
    let kinds: Vec<&patina_core::node::NodeDef> =
        patina_core::nodes::REGISTRY.iter().copied().filter(|d| d.id != "output").collect();
    let count = if grown {
        2 + (rng.next_f32() * (max_nodes - 1) as f32) as usize % (max_nodes - 1)
    } else {
        1 + (rng.next_f32() * max_nodes as f32) as usize % max_nodes
    };
    let mut g = Graph::default();
    /// A node made so far: id, (output name, type) list, field-nesting depth.
    type Made = (String, Vec<(String, ValueType)>, usize);
    let mut made: Vec<Made> = Vec::new();
    let pick = |rng: &mut Rng, n: usize| (rng.next_f32() * n as f32) as usize % n.max(1);
    for k in 0..count {
        if grown && rng.next_f32() < 0.05 {
            let (name, inputs, outputs) = &instances()[pick(rng, instances().len())];
            let mut node = Node {
                kind: "subgraph".into(),
                graph: Some(patina_core::graph::GraphRef::Library(name.to_string())),
                ..Node::default()
            };
            node.params.insert("seed".into(), ParamValue::Int(pick(rng, 1000) as i64));
            for (input, want) in inputs {
                let candidates: Vec<(usize, usize)> = made
                    .iter()
                    .enumerate()
                    .flat_map(|(i, (_, outs, _))| outs.iter().enumerate().map(move |(o, (_, t))| (i, o, *t)))
                    .filter(|&(_, _, t)| t.converts_to(*want))
                    .map(|(i, o, _)| (i, o))
                    .collect();
                if !candidates.is_empty() && rng.next_f32() < 0.5 {
                    let (i, o) = candidates[pick(rng, candidates.len())];
                    node.inputs.insert(input.clone(), Source::port(&made[i].0, &made[i].1[o].0));
                }
            }
            let id = format!("{name}{k}").replace('_', "");
            g.nodes.insert(id.clone(), node);
            // An instance's outputs are computed once (they count as deep as they can).
            made.push((id, outputs.clone(), 3));
            continue;
        }
        let def = kinds[pick(rng, kinds.len())];
        let mut node = Node { kind: def.id.into(), ..Node::default() };
        for p in def.params {
            if rng.next_f32() < 0.7 {
                let mut v = random_param(&p.kind, rng);
                if p.name == "octaves" {
                    if let ParamKind::Int { .. } = p.kind {
                        v = ParamValue::Int(1 + pick(rng, 4) as i64);
                    }
                }
                node.params.insert(p.name.into(), v);
            }
        }
        let mut input_types = Vec::new();
        let mut depth = 0;
        for input in def.inputs {
            let mut ty = match input.ty {
                InputType::Fixed(t) => t,
                InputType::Any => ValueType::Scalar,
            };
            let field = input.sampling.is_field();
            let candidates: Vec<(usize, usize)> = made
                .iter()
                .enumerate()
                .flat_map(|(i, (_, outs, d))| outs.iter().enumerate().map(move |(o, (_, t))| (i, o, *t, *d)))
                .filter(|&(_, _, t, d)| {
                    let ok_type = match input.ty {
                        InputType::Fixed(want) => t.converts_to(want),
                        InputType::Any => true,
                    };
                    ok_type && (!field || d < 3)
                })
                .map(|(i, o, _, _)| (i, o))
                .collect();
            if !candidates.is_empty() && rng.next_f32() < 0.75 {
                let (i, o) = candidates[pick(rng, candidates.len())];
                let (id, outs, d) = &made[i];
                node.inputs.insert(input.name.into(), Source::port(id, &outs[o].0));
                if input.ty == InputType::Any {
                    ty = outs[o].1;
                }
                depth = depth.max(d + field as usize);
            }
            input_types.push((input.name, ty));
        }
        let outs = def
            .outputs
            .iter()
            .map(|o| {
                let t = match o.ty {
                    OutputType::Fixed(t) => t,
                    OutputType::Widest(names) => names
                        .iter()
                        .map(|n| input_types.iter().find(|(m, _)| m == n).map(|(_, t)| *t).unwrap_or(ValueType::Scalar))
                        .max()
                        .unwrap_or(ValueType::Scalar),
                };
                (o.name.to_string(), t)
            })
            .collect();
        let id = format!("{}{k}", def.id.replace('_', ""));
        g.nodes.insert(id.clone(), node);
        made.push((id, outs, depth));
    }
    let mut out = Node { kind: "output".into(), ..Node::default() };
    for (channel, want) in
        [("base_color", ValueType::Color), ("height", ValueType::Scalar), ("roughness", ValueType::Scalar)]
    {
        let candidates: Vec<(usize, usize)> = made
            .iter()
            .enumerate()
            .flat_map(|(i, (_, outs, _))| outs.iter().enumerate().map(move |(o, (_, t))| (i, o, *t)))
            .filter(|&(_, _, t)| t.converts_to(want))
            .map(|(i, o, _)| (i, o))
            .collect();
        if !candidates.is_empty() {
            let (i, o) = candidates[pick(rng, candidates.len())];
            out.inputs.insert(channel.into(), Source::port(&made[i].0, &made[i].1[o].0));
        }
    }
    g.nodes.insert("out".into(), out);
    g
}

/// Feeds for each input type: a noise for scalars, a position for vectors, a colour ramp
/// of the noise for colours (all continuous, so that they add no jumps of their own).
pub fn feed_for(ty: patina_core::node::InputType) -> Source {
    match ty {
        patina_core::node::InputType::Fixed(patina_core::value::ValueType::Scalar)
        | patina_core::node::InputType::Any => Source::node("feed_scalar"),
        patina_core::node::InputType::Fixed(patina_core::value::ValueType::Vec3) => Source::port("feed_vec3", "point"),
        patina_core::node::InputType::Fixed(patina_core::value::ValueType::Color) => Source::node("feed_color"),
    }
}

pub fn graph_for(def: &patina_core::node::NodeDef, params: Vec<(String, ParamValue)>, wired: bool) -> Graph {
    let mut g = Graph::default();
    let node = |kind: &str| Node { kind: kind.into(), ..Node::default() };
    g.nodes.insert("feed_scalar".into(), node("gradient_noise_3d"));
    g.nodes.insert("feed_vec3".into(), node("position"));
    let mut ramp = node("color_ramp");
    ramp.inputs.insert("value".into(), Source::port("feed_scalar", "unsigned"));
    ramp.params.insert(
        "stops".into(),
        ParamValue::List(vec![
            ParamValue::List(vec![ParamValue::Float(0.0), ParamValue::numbers(&[0.1, 0.8, 0.3, 0.6])]),
            ParamValue::List(vec![ParamValue::Float(1.0), ParamValue::numbers(&[0.9, 0.2, 0.7, 1.0])]),
        ]),
    );
    g.nodes.insert("feed_color".into(), ramp);
    let inputs = if wired {
        def.inputs.iter().map(|i| (i.name.to_string(), feed_for(i.ty))).collect()
    } else {
        Default::default()
    };
    g.nodes.insert(
        "n".into(),
        Node { kind: def.id.into(), params: params.into_iter().collect(), inputs, ..Default::default() },
    );
    if def.id != "output" {
        g.nodes.insert("out".into(), node("output"));
    }
    g
}
