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

/// What became of graph `seed`, or what went wrong with it.
fn check(seed: u64) -> Result<Outcome, String> {
    let graph = grown_graph(&mut Rng(0xA11CE + seed), 200);
    let text = file::to_string(&graph);
    let back = file::from_str(&text, "random graph").map_err(|e| format!("does not load back: {e}"))?;
    if file::to_string(&back) != text {
        return Err("saving what was loaded gives other bytes".into());
    }
    let program = match compile::compile(&graph) {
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

/// Runs `seeds`, each caught if it panics, and fails naming every bad seed.
fn run(seeds: impl Iterator<Item = u64>) {
    let _ = cache();
    let (mut failures, mut baked, mut refused) = (Vec::new(), 0, 0);
    for seed in seeds {
        let outcome = std::panic::catch_unwind(|| check(seed)).unwrap_or_else(|panic| {
            let message =
                panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
            Err(format!("panicked: {}", message.unwrap_or_default()))
        });
        match outcome {
            Ok(Outcome::Baked) => baked += 1,
            Ok(Outcome::Refused) => refused += 1,
            Err(_) => {}
        }
        if let Err(why) = outcome {
            let graph = grown_graph(&mut Rng(0xA11CE + seed), 200);
            let path = common::output_path(&format!("random_graph_{seed}.ron"));
            let _ = std::fs::write(&path, file::to_string(&graph));
            failures.push(format!("seed {seed}: {why} ({})", path.display()));
        }
    }
    eprintln!("{baked} graphs baked, {refused} refused with diagnostics, {} broke", failures.len());
    // Most graphs must get as far as a bake, or the checks check little.
    assert!(baked >= 2 * refused, "{baked} baked, {refused} refused");
    assert!(failures.is_empty(), "{} graphs broke:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn random_graphs_compile_save_and_bake_the_same_on_any_thread_count() {
    run(SEEDS.start..SEEDS.end / 2);
}

#[test]
fn more_random_graphs_compile_save_and_bake_the_same_on_any_thread_count() {
    run(SEEDS.end / 2..SEEDS.end);
}

#[test]
#[ignore = "thousands of graphs: run with --release"]
fn thousands_of_random_graphs() {
    run(SEEDS.end..SEEDS.end + 3000);
}
