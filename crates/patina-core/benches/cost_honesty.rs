//! How honest `patina check`'s predicted time is on graphs nobody wrote by hand: random
//! grown graphs (the generator of the random-graph tests: 2 to 200 nodes from the whole
//! registry, buffer nodes, library instances and muted nodes included), each compiled,
//! its buffers computed at the bake's size and every channel baked on one thread, the time
//! measured against [`cost::time::estimate`]. Prints each graph's ratio (measured over
//! predicted), then their spread, the graphs with buffer nodes and those without apart
//! (each seed's graph is measured as grown and with its buffer nodes muted).
//!
//! `cargo bench -p patina-core --bench cost_honesty` (`PATINA_BENCH_SEEDS=N`, default 80;
//! `PATINA_BENCH_SIZE=S`, default 512). Tests never time anything; this is where the
//! prediction is measured.

#[path = "../tests/common/mod.rs"]
mod common;

use patina_core::bake::{bake, Channel};
use patina_core::buffer::{BufferCache, BufferEnv};
use patina_core::cost;
use std::time::Instant;

/// Graphs predicted to take longer than this are left out (seconds on one thread).
const LONGEST: f64 = 20.0;

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// One graph's prediction and measure.
struct Row {
    seed: u64,
    nodes: usize,
    buffers: bool,
    predicted: f64,
    measured: f64,
}

fn main() {
    let (seeds, size) = (env_or("PATINA_BENCH_SEEDS", 80), env_or("PATINA_BENCH_SIZE", 512) as u32);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a thread pool");
    let mut rows = Vec::new();
    println!("seed  nodes  buffers  predicted   measured   ratio");
    // Each graph as grown, then with its buffer nodes muted (point nodes only, where no
    // library instance holds one).
    let graphs = (0..seeds).flat_map(|seed| {
        let graph = common::grown_graph(&mut common::Rng(0xC057 + seed), 200);
        [(seed, graph.clone()), (seed, mute_buffers(graph))]
    });
    for (seed, graph) in graphs {
        let Ok(mut program) = patina_core::compile::compile(&graph) else { continue };
        let estimate = cost::time::estimate(&program, size, size, true);
        if estimate.seconds > LONGEST {
            println!("{seed:>4}  {:>5}  predicted {:.1} s: left out", graph.nodes.len(), estimate.seconds);
            continue;
        }
        // Buffer nodes the bake computes (a muted one's image is not).
        let buffers = !program.buffer_footprint(size, Some(program.output)).nodes.is_empty();
        let measured = pool.install(|| {
            let start = Instant::now();
            let cache = BufferCache::new();
            let env = BufferEnv::new(&cache).with_output_size(size).reading_wired_outputs_only();
            program.prepare_buffers(&env, Some(program.output)).ok()?;
            bake(&program, size, size, &Channel::ALL, &|_, _| {}, &|| false).ok()?;
            Some(start.elapsed().as_secs_f64())
        });
        let Some(measured) = measured else { continue };
        let row = Row { seed, nodes: graph.nodes.len(), buffers, predicted: estimate.seconds, measured };
        println!(
            "{:>4}  {:>5}  {:>7}  {:>8.4} s  {:>7.4} s  {:>5.2}",
            row.seed,
            row.nodes,
            if row.buffers { "yes" } else { "no" },
            row.predicted,
            row.measured,
            row.measured / row.predicted
        );
        rows.push(row);
    }
    println!("\nat {size} x {size}, every channel, one thread:");
    summary("all graphs", rows.iter());
    summary("with buffer nodes", rows.iter().filter(|r| r.buffers));
    summary("point nodes only", rows.iter().filter(|r| !r.buffers));
}

/// `graph` with every buffer node muted: each passes its first input through.
fn mute_buffers(mut graph: patina_core::graph::Graph) -> patina_core::graph::Graph {
    for node in graph.nodes.values_mut() {
        if patina_core::nodes::REGISTRY.iter().any(|d| d.id == node.kind && d.buffer.is_some()) {
            node.muted = true;
        }
    }
    graph
}

/// The spread of measured over predicted time of `rows`.
fn summary<'a>(what: &str, rows: impl Iterator<Item = &'a Row>) {
    let mut ratios: Vec<f64> = rows.map(|r| r.measured / r.predicted).collect();
    if ratios.is_empty() {
        return;
    }
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q).round() as usize];
    let within = |k: f64| ratios.iter().filter(|&&r| r >= 1.0 / k && r <= k).count();
    println!(
        "{what}: {} graphs, measured / predicted {:.2} to {:.2}, median {:.2} (10 % to 90 %: {:.2} to {:.2}); \
         within 3x: {}, within 10x: {}",
        ratios.len(),
        ratios[0],
        ratios[ratios.len() - 1],
        at(0.5),
        at(0.1),
        at(0.9),
        within(3.0),
        within(10.0)
    );
}
