//! The shipped library, every graph of it: it is built in, compiles without a warning,
//! costs less than the warning threshold at its defaults, has tags, a doc for every
//! exposed parameter and at least two presets that compile (and, for a graph without
//! inputs, bake differently), bakes to finite values, and tiles (its left and right, top and bottom edges meet). A graph added to
//! `graphs/library/` is checked with no new test code.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use patina_core::bake::{bake, Channel, Image};
use patina_core::buffer::BufferEnv;
use patina_core::compile::{check_presets_in, compile_costed, compile_in, Program, OUTPUT_KIND};
use patina_core::graph::Graph;
use patina_core::subgraph::{Context, Library};
use patina_core::value::Batch;

/// Side of the test bakes.
const SIDE: u32 = 64;

fn shipped() -> Vec<(String, Graph)> {
    let dir = common::root().join("graphs/library");
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    files.sort();
    files
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, patina_core::file::load(&p).unwrap_or_else(|e| panic!("{e}")))
        })
        .collect()
}

/// The graph (with a preset) compiled, its buffers computed at the test's size.
fn prepared(graph: &Graph, values: Option<&str>) -> Program {
    let cx = Context { values, ..Context::default() };
    let mut program = compile_in(graph, &cx).unwrap_or_else(|d| panic!("{values:?}: {d:?}"));
    let env = BufferEnv::new(common::cache()).with_limits(SIDE, SIDE);
    program.prepare_buffers(&env, None).unwrap();
    program
}

fn bake_all(program: &Program) -> Vec<Image> {
    bake(program, SIDE, SIDE, &Channel::ALL, &|_, _| {}, &|| false).unwrap()
}

#[test]
fn every_file_of_the_library_folder_is_built_in() {
    let builtin: Vec<String> = Library::builtin().entries().into_iter().map(|e| e.name).collect();
    for (name, _) in shipped() {
        assert!(builtin.contains(&name), "graphs/library/{name}.ron is not in library.rs's BUILTIN");
    }
}

#[test]
fn every_library_graph_compiles_cheaply_with_docs_tags_and_presets() {
    for (name, graph) in shipped() {
        let (result, costs) = compile_costed(&graph, &Context::default());
        let program = result.unwrap_or_else(|d| panic!("{name}: {d:?}"));
        assert!(program.warnings.is_empty(), "{name}: {:?}", program.warnings);
        let cost = costs.get(OUTPUT_KIND).copied().unwrap_or(0.0);
        assert!(cost < patina_core::cost::WARN_COST, "{name} costs {cost} evaluations per pixel");
        assert!(!graph.doc.is_empty() && !graph.tags.is_empty(), "{name}: a doc and tags for the browser");
        assert!(graph.params.len() >= 2, "{name} exposes parameters");
        for (param, exposed) in &graph.params {
            assert!(!exposed.doc.is_empty(), "{name}: parameter `{param}` has no doc");
        }
        assert!(graph.presets.len() >= 2, "{name} has {} preset(s)", graph.presets.len());
        let problems = check_presets_in(&graph, &Context::default());
        assert!(problems.is_empty(), "{name}: {problems:?}");
    }
}

#[test]
fn every_library_graph_and_preset_bakes_and_tiles() {
    for (name, graph) in shipped() {
        let plain = prepared(&graph, None);
        check_finite(&name, &bake_all(&plain));
        check_tiles(&name, &plain);
        let mut baked: Vec<(&String, Vec<Image>)> = Vec::new();
        for preset in graph.presets.keys() {
            let what = format!("{name} `{preset}`");
            let program = prepared(&graph, Some(preset));
            let images = bake_all(&program);
            check_finite(&what, &images);
            check_tiles(&what, &program);
            // A filter's presets change what it does to its inputs, which alone are constants.
            let filter = graph.nodes.values().any(|n| n.kind.starts_with("graph_input"));
            if let Some((other, _)) = baked.iter().find(|(_, i)| *i == images).filter(|_| !filter) {
                panic!("{what} bakes like `{other}`");
            }
            baked.push((preset, images));
        }
    }
}

/// Every channel's values are finite.
fn check_finite(what: &str, images: &[Image]) {
    for (image, channel) in images.iter().zip(Channel::ALL) {
        assert!(image.data.iter().all(|v| v.is_finite()), "{what}: {} has non-finite values", channel.name());
    }
}

/// The material repeats over the unit square: every output is the same at `(x, y)`,
/// `(x + 1, y)` and `(x, y + 1)`, at points spread over the square (its left and right,
/// top and bottom edges meet, and the tile's inside repeats whole).
fn check_tiles(what: &str, program: &Program) {
    let n = 97;
    let x: Vec<f32> = (0..n).map(|i| (i as f32 + 0.37) / n as f32).collect();
    let y: Vec<f32> = (0..n).map(|i| ((i * 31 % n) as f32 + 0.61) / n as f32).collect();
    let shifted = |v: &[f32]| v.iter().map(|a| a + 1.0).collect::<Vec<f32>>();
    let at = |x: Vec<f32>, y: Vec<f32>| program.eval_node(program.output, &Batch::points(x, y, vec![0.0; n]));
    let here = at(x.clone(), y.clone());
    let repeats = [("left and right", at(shifted(&x), y.clone())), ("top and bottom", at(x.clone(), shifted(&y)))];
    let outputs = program.nodes[program.output].def.outputs;
    for (edges, there) in repeats {
        for ((va, vb), def) in here.iter().zip(&there).zip(outputs) {
            for lane in 0..n {
                let (a, b) = (va.lane(lane), vb.lane(lane));
                let worst = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
                assert!(
                    worst < 2e-3,
                    "{what}: {}'s {edges} edges do not meet (at {}, {}: {a:?} against {b:?})",
                    def.name,
                    x[lane],
                    y[lane]
                );
            }
        }
    }
}
