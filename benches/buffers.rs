//! Buffer nodes (`cargo bench --bench buffers`): Gray-Scott reaction-diffusion at 512^2
//! for 5000 steps, image quilting and pixel synthesis from a 64^2 example to a 512^2
//! output, the whole buffer preparation of the weathering example, and the second shelf's
//! filters (flood fill, distance, bevel, ambient occlusion, curvature, slope blur) at 2048^2, each on
//! one thread and on all cores; then the buffers of `cobblestones.ron` at 1024 to 8192.
//! First of all, the kernels alone on mask images against the `imageproc` crate
//! (`benches/kernels.rs`; `PATINA_BENCH_KERNELS_ONLY=1` stops there, and
//! `PATINA_BENCH_FILTERS_ONLY=1` runs the filters at 2048^2 alone).

use patina::buffer::{BufferCache, BufferEnv};
use patina::nodes::quilt::{quilt, Example, Quilting};
use patina::nodes::reaction_diffusion::{initial_b, simulate, simulate_gpu, GrayScott, PRESETS};
use std::time::{Duration, Instant};

#[path = "buffers/kernels.rs"]
mod kernels;

fn on_threads<T>(threads: usize, f: impl FnOnce() -> T + Send) -> (T, Duration)
where
    T: Send,
{
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    pool.install(|| {
        let t = Instant::now();
        let out = f();
        (out, t.elapsed())
    })
}

/// The coral preset's rates and the seeded start, `n x n`.
fn coral(n: usize) -> (GrayScott, Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
    let (_, f, k) = PRESETS.iter().find(|p| p.0 == "coral").copied().expect("coral preset");
    (GrayScott { da: 1.0, db: 0.5, dt: 1.0 }, vec![f; n * n], vec![k; n * n], vec![1.0f32; n * n], initial_b(n, 1))
}

fn main() {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads: Vec<usize> = if all > 1 { vec![1, all] } else { vec![1] };
    if std::env::var_os("PATINA_BENCH_FILTERS_ONLY").is_some() {
        filters_2048(&threads);
        return;
    }
    kernels::alone(&threads);
    if std::env::var_os("PATINA_BENCH_KERNELS_ONLY").is_some() {
        return;
    }
    let (n, steps) = (512, 5000);
    for &t in &threads {
        let (model, feed, kill, a, b) = coral(n);
        let (out, time) = on_threads(t, || simulate(n, &model, &feed, &kill, a, b, steps as u32, &|_| {}, &|| false));
        std::hint::black_box(out);
        let rate = (n * n * steps) as f64 / time.as_secs_f64() / 1e6;
        println!("reaction-diffusion {n}^2 x {steps} steps, {t} thread(s): {time:.2?} ({rate:.0} Mcell-steps/s)");
    }
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    match patina::gpu::Gpu::new() {
        Ok(gpu) => {
            let (model, feed, kill, a, b) = coral(n);
            let t = Instant::now();
            let out = simulate_gpu(&gpu, n, &model, &feed, &kill, &a, &b, steps as u32, &|_| {}, &|| false);
            let time = t.elapsed();
            match out {
                Ok(_) => {
                    let rate = (n * n * steps) as f64 / time.as_secs_f64() / 1e6;
                    println!(
                        "reaction-diffusion {n}^2 x {steps} steps, compute shader on {}: {time:.2?} ({rate:.0} Mcell-steps/s)",
                        gpu.adapter
                    );
                }
                Err(e) => println!("reaction-diffusion on the GPU failed: {e}"),
            }
        }
        Err(e) => println!("reaction-diffusion on the GPU: skipped ({e})"),
    }

    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let examples = [
        ("built-in bricks", Example::builtin()),
        ("images/cells.png", Example::load(&dir.join("images/cells.png")).expect("example image")),
    ];
    for (name, example) in &examples {
        for &t in &threads {
            let q = Quilting { size: 512, patch: 24, overlap: 6, seed: 1, tileable: true, tolerance: 0.1 };
            let (_, time) = on_threads(t, || quilt(example, &q, &|_| {}, &|| false));
            println!(
                "quilting {}x{} ({name}) -> 512^2, patch 24, overlap 6, tileable, {t} thread(s): {time:.2?}",
                example.width, example.height
            );
        }
    }

    for (name, example) in &examples {
        let s = patina::nodes::pixel_synthesis::PixelSynthesis {
            size: 512,
            radius: 2,
            random_candidates: 2,
            passes: 2,
            seed: 1,
            tileable: true,
        };
        let t = Instant::now();
        std::hint::black_box(patina::nodes::pixel_synthesis::synthesize(example, &s, &|_| {}, &|| false));
        println!(
            "pixel synthesis {}x{} ({name}) -> 512^2, 5x5, 2 passes, tileable (sequential): {:.2?}",
            example.width,
            example.height,
            t.elapsed()
        );
    }

    let path = dir.join("aged_metal.ron");
    let graph = patina::file::load(&path).expect("example graph");
    for &t in &threads {
        let ((), time) = on_threads(t, || {
            let mut program = patina::compile::compile(&graph).expect("valid");
            let cache = BufferCache::new();
            program.prepare_buffers(&BufferEnv::new(&cache).with_base_dir(Some(&dir)), None).expect("buffers");
        });
        println!("aged_metal.ron buffers (rust, dirt, edge wear, streaks at 512^2), {t} thread(s): {time:.2?}");
    }
    filters_2048(&threads);
    production_sizes(all);
}

/// `cobblestones.ron`'s buffers (flood fill, bevel, ambient occlusion, all following the
/// output) at production sizes, on all cores: each doubling of the side should cost about
/// four times, whatever the radii.
fn production_sizes(threads: usize) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let graph = patina::file::load(&dir.join("cobblestones.ron")).expect("example graph");
    for side in [1024, 2048, 4096, 8192] {
        let (footprint, time) = on_threads(threads, || {
            let mut program = patina::compile::compile(&graph).expect("valid");
            let cache = BufferCache::new();
            let env = BufferEnv::new(&cache).with_output_size(side);
            let footprint = program.buffer_footprint(side, None);
            program.prepare_buffers(&env, None).expect("buffers");
            footprint
        });
        println!(
            "cobblestones.ron buffers at {side}^2 ({} kept, {} counted at the peak), {threads} thread(s): {time:.2?}",
            patina::buffer::bytes(footprint.kept()),
            patina::buffer::bytes(footprint.peak())
        );
    }
}

/// Each filter at 2048^2 on a brick mask, after a `cache` of the same mask (what
/// rasterising the input alone costs, to subtract).
fn filters_2048(threads: &[usize]) {
    let filters = [
        ("cache", r#""source": "b""#, ""),
        ("flood_fill", r#""mask": "b""#, ""),
        ("distance", r#""mask": "b""#, r#""max_distance": 0.05,"#),
        ("bevel", r#""mask": "b""#, r#""width": 0.02,"#),
        ("ambient_occlusion", r#""height": "b""#, r#""radius": 0.03, "samples": 12,"#),
        ("curvature", r#""height": "b""#, r#""radius": 0.01,"#),
        ("slope_blur", r#""slope": "b", "source": "b.value""#, r#""intensity": 0.02, "samples": 16,"#),
    ];
    for (node, inputs, params) in filters {
        let text = format!(
            r#"(version: 2, nodes: {{
                "b": (type: "bricks", params: {{"rows": 16.0, "columns": 8.0, "bevel": 0.01}}),
                "f": (type: "{node}", params: {{{params} "resolution": 2048}}, inputs: {{{inputs}}}),
                "out": (type: "output", inputs: {{"height": "f"}}),
            }})"#
        );
        let graph = patina::file::from_str(&text, node).expect("bench graph");
        for &t in threads {
            let ((), time) = on_threads(t, || {
                let mut program = patina::compile::compile(&graph).expect("valid");
                let cache = BufferCache::new();
                program.prepare_buffers(&BufferEnv::new(&cache), None).expect("buffers");
            });
            println!("{node} 2048^2 (bricks input rasterised too), {t} thread(s): {time:.2?}");
        }
    }
}
