//! Compile time of the largest example graph (by node count once its subgraphs are
//! flattened): graph -> validated WGSL -> wgpu pipeline, median over runs (`cargo bench
//! --bench wgsl`); and flattening plus compiling the 300-node stress graph of library
//! instances (`graphs/stress/library_300.ron`). The pipeline step needs a GPU adapter
//! (lavapipe works); without one it is reported as skipped.

use patina::compile::compile_in;
use patina::subgraph::Context;
use patina::wgsl::{generate, ParamSource, Root};
use std::time::{Duration, Instant};

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let mut graphs: Vec<_> = std::fs::read_dir(&dir)
        .expect("graphs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| (patina::file::load(&p).expect("example graph loads"), p))
        .collect();
    let flat_size = |(g, p): &(patina::graph::Graph, std::path::PathBuf)| {
        compile_in(g, &Context { dir: p.parent(), ..Default::default() }).map_or(0, |p| p.nodes.len())
    };
    graphs.sort_by_key(|g| std::cmp::Reverse(flat_size(g)));
    let (graph, path) = &graphs[0];
    let cx = Context { dir: path.parent(), ..Default::default() };
    let compile = |g: &patina::graph::Graph| compile_in(g, &cx);
    let runs = 21;
    let mut codegen = Vec::new();
    let mut naga = Vec::new();
    let mut bytes = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let program = compile(graph).expect("valid");
        let module = generate(&program, Root::Material, ParamSource::Buffer).expect("generates");
        codegen.push(t.elapsed());
        let t = Instant::now();
        module.validate().expect("validates");
        naga.push(t.elapsed());
        bytes = module.source.len();
    }
    let flat = compile(graph).expect("valid").nodes.len();
    println!(
        "largest example graph: {} ({} nodes, {flat} flattened, {bytes} bytes of WGSL)",
        path.display(),
        graph.nodes.len()
    );
    println!("  graph -> WGSL (validate + generate):  median {:?}", median(codegen));
    println!("  naga parse + validate:                median {:?}", median(naga));
    stress(runs);
    match patina::gpu::Gpu::new() {
        Ok(gpu) => {
            let program = compile(graph).expect("valid");
            let mut total = Vec::new();
            for _ in 0..runs {
                let t = Instant::now();
                gpu.prepare_bake(&program).expect("pipeline");
                total.push(t.elapsed());
            }
            println!("  graph -> validated WGSL -> pipeline:  median {:?} on {}", median(total), gpu.adapter);
        }
        Err(e) => println!("  pipeline: skipped ({e})"),
    }
}

/// Flattening and compiling 300 nodes on the canvas, 150 of them library instances.
fn stress(runs: usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/stress/library_300.ron");
    let graph = patina::file::load(&path).expect("the stress graph loads");
    let cx = Context { dir: path.parent(), ..Default::default() };
    let mut times = Vec::new();
    let mut flat = 0;
    for _ in 0..runs {
        let t = Instant::now();
        flat = compile_in(&graph, &cx).expect("valid").nodes.len();
        times.push(t.elapsed());
    }
    println!(
        "  {} ({} nodes, {flat} flattened): flatten + compile median {:?}",
        path.display(),
        graph.nodes.len(),
        median(times)
    );
}
