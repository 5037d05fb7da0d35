//! Valid graphs nobody wrote by hand never break the engine: graphs of 2 to 200 nodes drawn
//! from the whole registry (random parameters in range, wires that type-check, muted nodes,
//! instances of library graphs; `common::grown_graph`). For each seed:
//! - saving, loading and saving again gives the same bytes;
//! - compiling gives a program or diagnostics with a message, never a panic;
//! - a program's buffers and every channel of a small bake are the same bits on one thread
//!   and on two;
//! - no bake value is NaN or infinite, so none reaches a file.
//!
//! CI runs [`SEEDS`]; `cargo test -p patina-core --release --test random_graphs --
//! --ignored --nocapture` runs 3000 more. A failure names its seed and writes the graph to
//! `target/test-output/random_graph_<seed>.ron`, for the regression corpus.

mod common;

use common::{cache, grown_graph, Rng};
use patina_core::bake::{bake, Channel};
use patina_core::buffer::{BufferCache, BufferEnv};
use patina_core::compile::{self, Program};
use patina_core::file;
use patina_core::graph::Graph;

/// Seeds run by `cargo test`, in two tests (so on two threads).
const SEEDS: std::ops::Range<u64> = 0..200;

/// Each side of the bakes (buffers computed at most 64 texels a side).
const SIDE: u32 = 12;

/// What became of a graph that broke nothing.
#[derive(Debug, PartialEq)]
enum Outcome {
    /// Compiled and baked.
    Baked,
    /// Refused with diagnostics.
    Refused,
}

/// The graph of `seed`.
fn graph_of(seed: u64) -> Graph {
    grown_graph(&mut Rng(0xA11CE + seed), 200)
}

/// What became of `graph`, or what went wrong with it (a panic caught and said).
fn check(graph: &Graph) -> Result<Outcome, String> {
    std::panic::catch_unwind(|| check_unguarded(graph)).unwrap_or_else(|panic| {
        let message =
            panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
        Err(format!("panicked: {}", message.unwrap_or_default()))
    })
}

/// [`check`], panics let through.
fn check_unguarded(graph: &Graph) -> Result<Outcome, String> {
    let text = file::to_string(graph);
    let back = file::from_str(&text, "random graph").map_err(|e| format!("does not load back: {e}"))?;
    if file::to_string(&back) != text {
        return Err("saving what was loaded gives other bytes".into());
    }
    let program = match compile::compile(graph) {
        Ok(program) => program,
        Err(diagnostics) if diagnostics.iter().all(|d| !d.message.trim().is_empty()) => return Ok(Outcome::Refused),
        Err(diagnostics) => return Err(format!("a diagnostic without a message: {diagnostics:?}")),
    };
    let one = bits_on(&program, 1)?;
    let two = bits_on(&program, 2)?;
    if one != two {
        return Err("one thread and two give other bits".into());
    }
    if let Some(v) = one.iter().flatten().map(|b| f32::from_bits(*b)).find(|v| !v.is_finite()) {
        return Err(format!("a bake value is {v}"));
    }
    Ok(Outcome::Baked)
}

/// Every channel of a `SIDE` bake of `program` on `threads` threads, its buffers computed
/// afresh on them, as bits.
fn bits_on(program: &Program, threads: usize) -> Result<Vec<Vec<u32>>, String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    pool.install(|| {
        let mut program = program.clone();
        let fresh = BufferCache::new();
        let env = BufferEnv::new(&fresh).with_limits(64, 40);
        if let Err(e) = program.prepare_buffers(&env, None) {
            // A buffer that cannot be computed (an example picture missing) is said, not run.
            return Ok(vec![e.to_string().bytes().map(u32::from).collect()]);
        }
        let images = bake(&program, SIDE, SIDE, &Channel::ALL, &|_, _| {}, &|| false).map_err(|e| e.to_string())?;
        Ok(images.iter().map(|i| i.data.iter().map(|v| v.to_bits()).collect()).collect())
    })
}

/// Runs `seeds`, each caught if it panics, and fails naming every bad seed: its graph,
/// and that graph shrunk to as few nodes as still fail ([`common::shrink::shrink`]), are written to
/// `target/test-output/random_graph_<seed>.ron` and `..._small.ron`. The small one goes
/// into `tests/regressions/` once the bug is fixed.
fn run(seeds: impl Iterator<Item = u64>) {
    let _ = cache();
    let (mut failures, mut baked, mut refused) = (Vec::new(), 0, 0);
    for seed in seeds {
        let graph = graph_of(seed);
        match check(&graph) {
            Ok(Outcome::Baked) => baked += 1,
            Ok(Outcome::Refused) => refused += 1,
            Err(why) => {
                let path = common::output_path(&format!("random_graph_{seed}.ron"));
                let _ = std::fs::write(&path, file::to_string(&graph));
                let small = common::shrink::shrink(&graph, |g| check(g).is_err());
                let small_path = common::output_path(&format!("random_graph_{seed}_small.ron"));
                let _ = std::fs::write(&small_path, file::to_string(&small));
                let why_small = check(&small).err().unwrap_or_default();
                failures.push(format!(
                    "seed {seed}: {why} ({})\n  shrunk to {} nodes: {why_small} ({})",
                    path.display(),
                    small.nodes.len(),
                    small_path.display()
                ));
            }
        }
    }
    eprintln!("{baked} graphs baked, {refused} refused with diagnostics, {} broke", failures.len());
    // Most graphs must get as far as a bake, or the checks check little.
    assert!(baked >= 2 * refused, "{baked} baked, {refused} refused");
    assert!(failures.is_empty(), "{} graphs broke:\n{}", failures.len(), failures.join("\n"));
}

/// The regression corpus: graphs that once broke a check, shrunk (see [`run`]), pass every
/// check now.
#[test]
fn the_regression_corpus_passes_every_check() {
    let dir = common::root().join("crates/patina-core/tests/regressions");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a folder entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: no graphs", dir.display());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let graph = file::from_str(&text, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(check(&graph), Ok(Outcome::Baked), "{}", path.display());
    }
}

/// Shrinking keeps what makes a graph fail and drops the rest: a 200-node graph "fails"
/// while a node of one kind reaches the output, and shrinks to that node and the output.
#[test]
fn a_failing_graph_shrinks_to_what_fails() {
    let graph = (0..).map(graph_of).find(|g| g.nodes.len() > 60 && reaches_a_blend(g)).expect("a large graph");
    let small = common::shrink::shrink(&graph, reaches_a_blend);
    assert!(reaches_a_blend(&small), "the shrunk graph still fails");
    assert!(small.nodes.len() <= 3, "shrunk to {} nodes:\n{}", small.nodes.len(), file::to_string(&small));
}

/// Whether a `blend` node is wired, through any path, into the output node.
fn reaches_a_blend(graph: &Graph) -> bool {
    let mut seen = std::collections::BTreeSet::new();
    let mut todo = vec!["out".to_string()];
    while let Some(id) = todo.pop() {
        let Some(node) = graph.nodes.get(&id) else { continue };
        if node.kind == "blend" {
            return true;
        }
        todo.extend(node.inputs.values().map(|s| s.node.clone()).filter(|n| seen.insert(n.clone())));
    }
    false
}

#[test]
fn random_graphs_compile_save_and_bake_the_same_on_any_thread_count() {
    run(SEEDS.start..SEEDS.end / 2);
}

#[test]
fn more_random_graphs_compile_save_and_bake_the_same_on_any_thread_count() {
    run(SEEDS.end / 2..SEEDS.end);
}

/// Seeds run by `--ignored`, after [`SEEDS`], in two tests.
const MORE_SEEDS: u64 = 3000;

#[test]
#[ignore = "thousands of graphs: run with --release"]
fn thousands_of_random_graphs() {
    run(SEEDS.end..SEEDS.end + MORE_SEEDS / 2);
}

#[test]
#[ignore = "thousands of graphs: run with --release"]
fn thousands_more_random_graphs() {
    run(SEEDS.end + MORE_SEEDS / 2..SEEDS.end + MORE_SEEDS);
}
