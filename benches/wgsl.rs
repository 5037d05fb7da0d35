//! Compile time of the largest example graph: graph -> validated WGSL -> wgpu pipeline,
//! median over runs (`cargo bench --bench wgsl`). The pipeline step needs a GPU adapter
//! (lavapipe works); without one it is reported as skipped.

use patina::compile::compile;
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
    graphs.sort_by_key(|(g, _)| std::cmp::Reverse(g.nodes.len()));
    let (graph, path) = &graphs[0];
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
    println!("largest example graph: {} ({} nodes, {bytes} bytes of WGSL)", path.display(), graph.nodes.len());
    println!("  graph -> WGSL (validate + generate):  median {:?}", median(codegen));
    println!("  naga parse + validate:                median {:?}", median(naga));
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
