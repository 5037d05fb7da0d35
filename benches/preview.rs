//! The 3D preview's frame and edit times on this machine's adapter (lavapipe without a
//! GPU), for the wood graph on the sphere at 1280 x 800: per-fragment evaluation against
//! baked maps, side by side in one run. `XDG_RUNTIME_DIR=/tmp/xdg cargo bench --bench preview`.
//!
//! A frame is an update (camera uniform) and the draw, waited for; an edit is a parameter
//! change: compile, bake the maps (baked mode) or upload parameters (per fragment), draw
//! and read the picture back. `PATINA_BENCH_BAKED_ONLY=1` skips the per-fragment evaluation;
//! `PATINA_BENCH_BEST=1` prints each orbit's best frame too (this VM is noisy).

use patina::bake::material_maps;
use patina::compile::{compile, Program};
use patina::gpu::Gpu;
use patina::preview3d::{bake_domain, read_back, Evaluation, Preview3d, Settings};
use std::time::Instant;

const SIZE: (u32, u32) = (1280, 800);
const FRAMES: usize = 16;

/// Orbit frames to time: `PATINA_BENCH_FRAMES` (for a profiler), else `FRAMES`.
fn frames() -> usize {
    std::env::var("PATINA_BENCH_FRAMES").ok().and_then(|n| n.parse().ok()).unwrap_or(FRAMES)
}

fn wood(strength: f64) -> Program {
    let mut graph = patina::file::load(std::path::Path::new("graphs/wood.ron")).expect("wood graph");
    let bent = graph.nodes.get_mut("bent").expect("the wood graph warps its rings");
    bent.params.insert("strength".into(), patina::graph::ParamValue::Float(strength));
    compile(&graph).expect("valid")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median milliseconds of `FRAMES` orbit frames, the camera turning a little each time.
fn orbit(gpu: &Gpu, preview: &mut Preview3d, settings: &Settings, update: &dyn Fn(&mut Preview3d, &Settings)) -> f64 {
    let mut times = Vec::new();
    for k in 0..frames() {
        let s = Settings { yaw: settings.yaw + 0.05 * k as f32, ..settings.clone() };
        let t = Instant::now();
        update(preview, &s);
        draw_and_wait(gpu, preview);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    if std::env::var_os("PATINA_BENCH_BEST").is_some() {
        println!(
            "  orbit: best {:.1} ms, median {:.1} ms",
            times.iter().copied().fold(f64::INFINITY, f64::min),
            median(times.clone())
        );
    }
    median(times)
}

/// Draws `preview` and waits until the adapter is done (what a frame of the editor does,
/// before egui's own pass copies the picture).
fn draw_and_wait(gpu: &Gpu, preview: &Preview3d) {
    let mut encoder = gpu.device().create_command_encoder(&Default::default());
    preview.draw(&mut encoder);
    gpu.queue().submit([encoder.finish()]);
    gpu.device().poll(wgpu::PollType::Wait { submission_index: None, timeout: None }).expect("the frame finishes");
}

/// First picture, orbit frame and edit to picture, evaluating the graph per fragment.
fn per_fragment(gpu: &Gpu, program: &Program) -> (f64, f64, f64) {
    let (device, queue) = (gpu.device(), gpu.queue());
    let exact = Settings::default();
    let mut preview = Preview3d::new();
    let t = Instant::now();
    preview.update(device, queue, program, &exact, SIZE).expect("pipeline");
    read_back(gpu, &preview, SIZE).expect("frame");
    let first = t.elapsed().as_secs_f64() * 1e3;
    let per_frame = orbit(gpu, &mut preview, &exact, &|p, s| {
        p.update(device, queue, program, s, SIZE).expect("the preview updates")
    });
    let t = Instant::now();
    let edited = wood(0.09);
    preview.update(device, queue, &edited, &exact, SIZE).expect("the preview updates");
    read_back(gpu, &preview, SIZE).expect("the picture reads back");
    (first, per_frame, t.elapsed().as_secs_f64() * 1e3)
}

fn main() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let gpu = Gpu::new().expect("a Vulkan adapter (lavapipe: apt-get install mesa-vulkan-drivers)");
    println!("wood on the sphere, {} x {}, {}; median of {FRAMES}", SIZE.0, SIZE.1, gpu.adapter);
    let (device, queue) = (gpu.device(), gpu.queue());
    let program = wood(0.06);

    let skip_exact = std::env::var_os("PATINA_BENCH_BAKED_ONLY").is_some();
    let (first, per_frame, per_edit) =
        if skip_exact { (f64::NAN, f64::NAN, f64::NAN) } else { per_fragment(&gpu, &program) };
    let baked = Settings { evaluation: Evaluation::Baked, ..Settings::default() };
    let domain = bake_domain(baked.mapping);
    let maps = material_maps(&program, 512, 512, domain, &|| false).expect("the maps bake");
    let mut preview = Preview3d::new();
    let t = Instant::now();
    preview.update_baked(device, queue, &maps, 1, &baked, SIZE, true).expect("pipeline");
    read_back(&gpu, &preview, SIZE).expect("frame");
    let baked_first = t.elapsed().as_secs_f64() * 1e3;
    let baked_frame = orbit(&gpu, &mut preview, &baked, &|p, s| {
        p.update_baked(device, queue, &maps, 1, s, SIZE, true).map(|_| ()).expect("the baked preview updates")
    });
    let mut edits = Vec::new();
    for k in 0..FRAMES {
        let t = Instant::now();
        let edited = wood(0.06 + 0.005 * k as f64);
        let maps = material_maps(&edited, 512, 512, domain, &|| false).expect("the maps bake");
        preview.update_baked(device, queue, &maps, 2 + k, &baked, SIZE, true).expect("the baked preview updates");
        read_back(&gpu, &preview, SIZE).expect("the picture reads back");
        edits.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let baked_edit = median(edits);

    println!("  {:<28} {:>14} {:>14}", "", "per fragment", "baked maps");
    println!("  {:<28} {:>11.0} ms {:>11.0} ms", "first picture (pipeline)", first, baked_first);
    println!("  {:<28} {:>11.1} ms {:>11.1} ms", "orbit frame", per_frame, baked_frame);
    println!("  {:<28} {:>11.1} ms {:>11.1} ms", "parameter edit to picture", per_edit, baked_edit);
    println!("  ratio per fragment / baked: orbit {:.1}x, edit {:.1}x", per_frame / baked_frame, per_edit / baked_edit);
}
