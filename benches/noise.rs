//! Patina's CPU evaluator against the noise crates users would otherwise pick, on the same
//! work, side by side in one run: `cargo bench` (set `PATINA_BENCH_SIZE` for a smaller image).
//!
//! Each case fills a SIZE x SIZE image with the noise at 4 cells across (8 octaves for
//! fBm), on one thread and on all threads (runs of the two alternating), and reports the
//! best of at least 5 runs and 1 s each in Msamples/s, plus Patina's speed as a ratio of
//! each competitor's, and how busy the threads were on all threads (CPU time over threads
//! x wall time: on a shared machine, what keeps the speed-up below the thread count).
//! Patina runs through its real path: a compiled graph baked by `patina::bake`.
//! `PATINA_BENCH_CASES=voronoi,whole` runs only the cases whose names start with those words
//! (`fbm`, `perlin`, `voronoi`, `whole`), `PATINA_BENCH_ONLY=simdnoise` only Patina and that
//! contender. On a CPU with AVX-512 the noise cases run again with the AVX2 copies
//! (`PATINA_SIMD=avx2`), in a second process, unless `PATINA_SIMD` is set.

use fastnoise_lite::{CellularDistanceFunction, CellularReturnType, FastNoiseLite, FractalType, NoiseType};
use noise::{Fbm, MultiFractal, NoiseFn, Perlin, Worley};
use patina::bake::{bake, Channel};
use patina::compile::{compile, Program};
use rayon::prelude::*;
use std::time::Instant;

const CELLS: f32 = 4.0;

fn patina_program(node: &str) -> Program {
    let text = format!(r#"(version: 1, nodes: {{ "n": {node}, "out": (type: "output", inputs: {{"height": "n"}}) }})"#);
    compile(&patina::file::from_str(&text, "bench").expect("bench graph parses")).expect("bench graph is valid")
}

/// Fills a size x size image row by row with `f(x, y)` in pixel units, on the current pool.
fn fill(size: usize, f: impl Fn(usize, usize) -> f32 + Sync) -> Vec<f32> {
    let mut out = vec![0.0f32; size * size];
    out.par_chunks_mut(size).enumerate().for_each(|(y, row)| {
        for (x, o) in row.iter_mut().enumerate() {
            *o = f(x, y);
        }
    });
    out
}

/// simdnoise fills whole blocks: bands of 64 rows, `band(y, rows)` each, on the current pool.
fn simd_bands(size: usize, band: impl Fn(usize, usize) -> Vec<f32> + Sync) -> f32 {
    let rows: Vec<Vec<f32>> = (0..size).into_par_iter().step_by(64).map(|y| band(y, 64.min(size - y))).collect();
    rows[0][0]
}

/// How fast one contender ran: the best seconds on one thread and on all threads, and how
/// busy the threads were on all of them.
struct Timing {
    one: f64,
    all: f64,
    /// CPU time over threads x wall time, over the runs on all threads (Linux only): below
    /// 1 when a thread waited, for work or for the machine (a shared host's other tenants).
    busy: Option<f64>,
}

/// Times `work` on one thread and on `all` threads, runs of the two alternating until each
/// has had at least [`MIN_RUNS`] runs and [`MIN_SECONDS`] in all: on a shared machine a
/// short run is often slowed by a neighbour, the best of many is the speed the code has,
/// and alternating puts both sides through the same slow spells.
fn time(all: usize, work: &(dyn Fn() -> f32 + Sync)) -> Timing {
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("thread pool");
    let pools = [pool(1), pool(all)];
    let (mut best, mut spent, mut runs, mut cpu) = ([f64::MAX; 2], [0.0; 2], 0, Some(0.0));
    while runs < MIN_RUNS || spent.iter().any(|&s| s < MIN_SECONDS) {
        for (k, pool) in pools.iter().enumerate() {
            let (t, c) = (Instant::now(), cpu_seconds());
            std::hint::black_box(pool.install(work));
            let s = t.elapsed().as_secs_f64();
            best[k] = best[k].min(s);
            spent[k] += s;
            if k == 1 {
                cpu = cpu.zip(c).zip(cpu_seconds()).map(|((sum, a), b)| sum + b - a);
            }
        }
        runs += 1;
    }
    Timing { one: best[0], all: best[1], busy: cpu.map(|c| c / (spent[1] * all as f64)) }
}

/// The CPU time this process has used, all threads together (user and system), from
/// `/proc/self/stat` in clock ticks of 1/100 s; `None` where there is no such file.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces), from the third: utime and
    // stime are the 14th and 15th.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// See [`time`].
const MIN_RUNS: usize = 5;
/// See [`time`].
const MIN_SECONDS: f64 = 1.0;

/// One contender's work: fill the image, return a sample so the work is not optimised away.
type Run = Box<dyn Fn() -> f32 + Sync>;

struct Case {
    name: &'static str,
    runs: Vec<(&'static str, Run)>,
}

/// A bake of the height channel of `p` at `size`, as a run.
fn bake_height(p: Program, size: usize) -> Run {
    Box::new(move || {
        let images = bake(&p, size as u32, size as u32, &[Channel::Height], &|_, _| {}, &|| false)
            .expect("the bench graph bakes");
        images[0].data[size * size / 2]
    })
}

/// FastNoise Lite set up like the others: seed 1, the same frequency, 8 octaves.
fn fnl(noise: NoiseType, fractal: Option<FractalType>, scale: f32) -> FastNoiseLite {
    let mut n = FastNoiseLite::with_seed(1);
    n.set_noise_type(Some(noise));
    n.set_frequency(Some(scale));
    n.set_fractal_type(fractal);
    n.set_fractal_octaves(Some(8));
    n.set_cellular_return_type(Some(CellularReturnType::Distance));
    n.set_cellular_distance_function(Some(CellularDistanceFunction::Euclidean));
    n
}

fn fbm_case(s: usize, scale: f32) -> Case {
    let fbm_noise = Fbm::<Perlin>::new(1).set_octaves(8);
    let fnl_fbm = fnl(NoiseType::Perlin, Some(FractalType::FBm), scale);
    Case {
        name: "fBm-8 Perlin 3D",
        runs: vec![
            (
                "patina",
                bake_height(
                    patina_program(
                        r#"(type: "fbm", params: {"octaves": 8, "wavelength": 0.25, "amplitude": 0.5, "basis": "gradient_3d"})"#,
                    ),
                    s,
                ),
            ),
            (
                "noise",
                Box::new(move || {
                    fill(s, |x, y| fbm_noise.get([(x as f32 * scale) as f64, (y as f32 * scale) as f64, 0.5]) as f32)[s]
                }),
            ),
            ("fastnoise-lite", Box::new(move || fill(s, |x, y| fnl_fbm.get_noise_3d(x as f32, y as f32, 0.5))[s])),
            (
                "simdnoise",
                Box::new(move || {
                    simd_bands(s, |y, rows| {
                        simdnoise::NoiseBuilder::fbm_3d_offset(0.0, s, y as f32, rows, 0.5, 1)
                            .with_freq(scale)
                            .with_octaves(8)
                            .generate()
                            .0
                    })
                }),
            ),
        ],
    }
}

fn perlin_case(s: usize, scale: f32) -> Case {
    let perlin_noise = Perlin::new(1);
    let fnl_perlin = fnl(NoiseType::Perlin, None, scale);
    Case {
        name: "Perlin 3D",
        runs: vec![
            ("patina", bake_height(patina_program(r#"(type: "gradient_noise_3d", params: {"frequency": 4.0})"#), s)),
            (
                "noise",
                Box::new(move || {
                    fill(s, |x, y| perlin_noise.get([(x as f32 * scale) as f64, (y as f32 * scale) as f64, 0.5]) as f32)
                        [s]
                }),
            ),
            ("fastnoise-lite", Box::new(move || fill(s, |x, y| fnl_perlin.get_noise_3d(x as f32, y as f32, 0.5))[s])),
            (
                "simdnoise",
                Box::new(move || {
                    simd_bands(s, |y, rows| {
                        simdnoise::NoiseBuilder::gradient_3d_offset(0.0, s, y as f32, rows, 0.5, 1)
                            .with_freq(scale)
                            .generate()
                            .0
                    })
                }),
            ),
        ],
    }
}

fn voronoi_case(s: usize, scale: f32) -> Case {
    let fnl_cell = fnl(NoiseType::Cellular, None, scale);
    Case {
        name: "Voronoi F1 2D",
        runs: vec![
            (
                "patina",
                bake_height(
                    patina_program(r#"(type: "voronoi", params: {"scale": 4.0, "feature": "f1", "dimensions": "2d"})"#),
                    s,
                ),
            ),
            (
                "noise",
                Box::new(move || {
                    // `Worley` holds an `Rc`, so each row gets its own (cheap to build).
                    let mut out = vec![0.0f32; s * s];
                    out.par_chunks_mut(s).enumerate().for_each(|(y, row)| {
                        let w = Worley::new(1);
                        for (x, o) in row.iter_mut().enumerate() {
                            *o = w.get([(x as f32 * scale) as f64, (y as f32 * scale) as f64]) as f32;
                        }
                    });
                    out[s]
                }),
            ),
            ("fastnoise-lite", Box::new(move || fill(s, |x, y| fnl_cell.get_noise_2d(x as f32, y as f32))[s])),
            (
                "simdnoise",
                Box::new(move || {
                    simd_bands(s, |y, rows| {
                        simdnoise::NoiseBuilder::cellular_2d_offset(0.0, s, y as f32, rows)
                            .with_freq(scale)
                            .with_return_type(simdnoise::CellReturnType::Distance)
                            .generate()
                            .0
                    })
                }),
            ),
        ],
    }
}

/// F2 in 3D (the image's plane through the cells), against the contenders' own F2.
fn voronoi3_case(s: usize, scale: f32) -> Case {
    let mut fnl_cell = fnl(NoiseType::Cellular, None, scale);
    fnl_cell.set_cellular_return_type(Some(CellularReturnType::Distance2));
    Case {
        name: "Voronoi F2 3D",
        runs: vec![
            (
                "patina",
                bake_height(
                    patina_program(r#"(type: "voronoi", params: {"scale": 4.0, "feature": "f2", "dimensions": "3d"})"#),
                    s,
                ),
            ),
            ("fastnoise-lite", Box::new(move || fill(s, |x, y| fnl_cell.get_noise_3d(x as f32, y as f32, 0.5))[s])),
            (
                "simdnoise",
                Box::new(move || {
                    simd_bands(s, |y, rows| {
                        simdnoise::NoiseBuilder::cellular2_3d_offset(0.0, s, y as f32, rows, 0.5, 1)
                            .with_freq(scale)
                            .with_return_type(simdnoise::Cell2ReturnType::Distance2)
                            .generate()
                            .0
                    })
                }),
            ),
        ],
    }
}

/// The whole bake users compare with Blender's: `patina bake` of fBm-8 -> colour ramp
/// at SIZE x SIZE to a PNG (process start to file written, best of 3), and beside it
/// Blender's Cycles bake of the same material (`benches/blender_bake.py`) when `blender`
/// is on the PATH.
fn whole_bake(size: usize) {
    let dir = std::env::temp_dir().join(format!("patina-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let graph = dir.join("fbm_ramp.ron");
    std::fs::write(
        &graph,
        r#"(version: 2, nodes: {
            "n": (type: "fbm", params: {"octaves": 8, "wavelength": 0.25, "amplitude": 0.5, "basis": "gradient_3d"}),
            "ramp": (type: "color_ramp", inputs: {"value": "n"}),
            "out": (type: "output", inputs: {"base_color": "ramp"}),
        })"#,
    )
    .expect("bench graph written");
    let run = |program: &str, args: &[&str]| -> Option<f64> {
        let mut best = f64::MAX;
        for _ in 0..3 {
            let t = Instant::now();
            let ok = std::process::Command::new(program).args(args).output().ok()?.status.success();
            if !ok {
                return None;
            }
            best = best.min(t.elapsed().as_secs_f64());
        }
        Some(best)
    };
    let png = dir.join("patina.png");
    let s = size.to_string();
    let patina = env!("CARGO_BIN_EXE_patina");
    let ours = run(
        patina,
        &["bake", graph.to_str().expect("a UTF-8 path"), "-o", png.to_str().expect("a UTF-8 path"), "--size", &s],
    );
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/blender_bake.py");
    let out = dir.join("blender.png");
    let blender_args =
        ["-b", "--factory-startup", "-noaudio", "--python", script, "--", out.to_str().expect("a UTF-8 path"), &s];
    let theirs = run("blender", &blender_args);
    println!("Whole bake, fBm-8 -> colour ramp -> {size} x {size} PNG (process wall time, best of 3)");
    match ours {
        Some(t) => println!("  patina bake      {t:>8.3} s"),
        None => println!("  patina bake      failed"),
    }
    match (theirs, ours) {
        (Some(b), Some(p)) => println!("  blender (Cycles) {b:>8.3} s   patina / blender = 1/{:.1}", b / p),
        _ => println!("  blender          not found (apt-get install blender) or failed"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    let size: usize = std::env::var("PATINA_BENCH_SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(2048);
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let scale = CELLS / size as f32;
    // A case is named by the first word of its title (`fbm`, `perlin`, `voronoi`, `whole`).
    let filter = |var: &str, name: &str| {
        let name = name.to_lowercase();
        std::env::var(var).map_or(true, |v| v.split(',').any(|w| name.starts_with(&w.to_lowercase())))
    };
    let mut cases =
        vec![fbm_case(size, scale), perlin_case(size, scale), voronoi_case(size, scale), voronoi3_case(size, scale)];
    cases.retain(|c| filter("PATINA_BENCH_CASES", c.name));
    for case in &mut cases {
        case.runs.retain(|(who, _)| *who == "patina" || filter("PATINA_BENCH_ONLY", who));
    }
    let level = patina::kernels::simd_level();
    println!(
        "{size} x {size} samples, best of >= {MIN_RUNS} runs and {MIN_SECONDS} s; Msamples/s (ratio = patina / that crate); {all} threads available; \
         Patina's kernels at {level:?} (PATINA_SIMD)\n"
    );
    for case in &cases {
        println!("{}", case.name);
        println!(
            "  {:<16} {:>12} {:>12} {:>11} {:>11} {:>9}",
            "crate",
            "1 thread",
            format!("{all} threads"),
            "ratio 1t",
            format!("ratio {all}t"),
            format!("busy {all}t")
        );
        let mut patina = (0.0, 0.0);
        for (k, (who, run)) in case.runs.iter().enumerate() {
            let t = time(all, run.as_ref());
            let (one, many) = ((size * size) as f64 / t.one / 1e6, (size * size) as f64 / t.all / 1e6);
            if k == 0 {
                patina = (one, many);
            }
            let busy = t.busy.map_or("-".to_string(), |b| format!("{:.0} %", b * 100.0));
            println!(
                "  {who:<16} {one:>12.1} {many:>12.1} {:>10.2}x {:>10.2}x {busy:>9}",
                patina.0 / one,
                patina.1 / many
            );
        }
        println!();
    }
    if filter("PATINA_BENCH_CASES", "whole bake") {
        whole_bake(size);
    }
    if level == patina::kernels::SimdLevel::Avx512 && std::env::var_os("PATINA_SIMD").is_none() {
        avx2_too();
    }
}

/// On a CPU with AVX-512, the noise cases again with the AVX2 copies (what most users'
/// machines run), in a second process: the level is chosen once per process.
fn avx2_too() {
    // The noise cases asked for, without the whole bake (a process's start and a PNG).
    let asked = std::env::var("PATINA_BENCH_CASES").unwrap_or_else(|_| "fbm,perlin,voronoi".to_string());
    let cases: Vec<&str> = asked.split(',').filter(|w| !w.trim().eq_ignore_ascii_case("whole")).collect();
    if cases.is_empty() {
        return;
    }
    let cases = cases.join(",");
    println!("\nThe same with the AVX2 copies (PATINA_SIMD=avx2), in a second process:\n");
    let ran = std::env::current_exe().and_then(|exe| {
        std::process::Command::new(exe).env("PATINA_SIMD", "avx2").env("PATINA_BENCH_CASES", cases).status()
    });
    if let Err(e) = ran {
        println!("  could not run it: {e}");
    }
}
