//! Helpers shared by the integration tests.
#![allow(dead_code)]

use patina::compile::{self, Program};
use patina::graph::{Graph, Node, ParamValue, Source};
use patina::value::{Batch, Value};
use std::path::PathBuf;

/// The example graphs shipped in `graphs/`, as (name, path), sorted.
pub fn example_graphs() -> Vec<(String, PathBuf)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let mut out: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .expect("graphs/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), p))
        .collect();
    out.sort();
    assert!(out.len() >= 9, "expected the example graphs in {}", dir.display());
    out
}

/// Loads and compiles a graph file, panicking with its diagnostics.
pub fn program(path: &std::path::Path) -> Program {
    let graph = patina::file::load(path).unwrap_or_else(|e| panic!("{e}"));
    compile::compile(&graph).unwrap_or_else(|d| panic!("{}: {d:?}", path.display()))
}

/// A graph holding one node `n` of type `kind` with `params`, wired inputs `inputs`
/// (input -> source), plus any `extra` nodes, and an unconnected output node.
pub fn graph_with(kind: &str, params: &[(&str, ParamValue)], inputs: &[(&str, &str)], extra: &[(&str, Node)]) -> Graph {
    let mut g = Graph::default();
    let node = Node {
        kind: kind.into(),
        params: params.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        inputs: inputs.iter().map(|(k, s)| (k.to_string(), s.parse::<Source>().unwrap())).collect(),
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
