//! CPU = GPU conformance on a real adapter (Mesa's lavapipe in CI): every node of the
//! registry, every example graph, and a sample of random graphs.
//!
//! Without an adapter these tests fail when `CI` is set (CI installs lavapipe, so a
//! missing adapter is a broken set-up) and are skipped with a printed reason otherwise.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

#[path = "../../patina-core/tests/common/mod.rs"]
mod common;
mod support;

use support::gpu;

use common::{example_graphs, graph_for, grown_graph, program, random_param, Rng};
use patina_core::bake::{bake, quantize, Channel};
use patina_core::compile::{compile, Program};
use patina_core::node::{NodeDef, ParamKind};
use patina_core::nodes::REGISTRY;
use patina_gpu::Gpu;

/// |cpu - gpu| relative to the value's size (1 for values below 1): f32 rounding
/// differences grow with magnitude. Equal non-finite values count as equal.
fn difference(c: f32, g: f32) -> f32 {
    if c == g || (c.is_nan() && g.is_nan()) {
        0.0
    } else if !c.is_finite() || !g.is_finite() {
        f32::INFINITY
    } else {
        (c - g).abs() / c.abs().max(1.0)
    }
}

/// The bound for continuous outputs.
const TOLERANCE: f32 = 1e-4;
/// Where a node declares a discontinuity, the fraction of samples allowed past
/// [`TOLERANCE`]: a sample differs only when rounding puts it on the other side of a jump,
/// so the differing samples lie within an ulp-wide band around the jump lines.
const DISCONTINUOUS_FRACTION: f64 = 0.01;

/// Statistics of one comparison.
#[derive(Default, Clone, Copy)]
struct Stats {
    max: f32,
    sum: f64,
    count: usize,
    over: usize,
}

/// CPU and GPU agree on every output of node `n` in `graph` at `points`; the points from
/// index `strict_from` on lie exactly on the node's declared jumps, and must agree within
/// [`TOLERANCE`] one by one (both sides compute the same bits there).
fn check_node_parity(
    gpu: &Gpu,
    def: &NodeDef,
    p: &Program,
    points: &[[f32; 3]],
    strict_from: usize,
    what: &str,
) -> Stats {
    let node = p.index["n"];
    // Unit normals in every direction, so that tri-planar and the mappings see slopes.
    let normals: Vec<[f32; 3]> = Rng(17)
        .points(points.len(), -1.0, 1.0)
        .into_iter()
        .map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-3);
            [v[0] / l, v[1] / l, v[2] / l]
        })
        .collect();
    let mut batch = common::batch(points);
    for c in 0..3 {
        batch.n[c] = normals.iter().map(|n| n[c]).collect();
    }
    if def.buffer.is_some() {
        // The GPU must read a real image, not agree with the CPU on zeros.
        assert!(p.buffers[node].is_some(), "{} ({what}): the buffer was not computed", def.id);
    }
    let cpu = p.eval_node(node, &batch);
    let mut stats = Stats::default();
    for (output, value) in cpu.iter().enumerate() {
        let prepared = gpu.prepare_node(p, node, output).unwrap_or_else(|e| panic!("{} ({what}): {e}", def.id));
        let gpu_values =
            gpu.eval_contexts(&prepared, p, points, &normals).unwrap_or_else(|e| panic!("{} ({what}): {e}", def.id));
        let mut local = Stats::default();
        for (k, g) in gpu_values.iter().enumerate() {
            for (c, gc) in g.iter().enumerate().take(value.ty().channels()) {
                let d = difference(value.channel(c)[k], *gc);
                assert!(
                    k < strict_from || d <= TOLERANCE,
                    "{}.{} ({what}): at {:?}, exactly on a declared jump, cpu {} != gpu {gc}",
                    def.id,
                    def.outputs[output].name,
                    points[k],
                    value.channel(c)[k]
                );
                local.max = local.max.max(d);
                local.sum += d.min(1.0) as f64;
                local.count += 1;
                local.over += (d > TOLERANCE) as usize;
            }
        }
        let name = format!("{}.{} ({what})", def.id, def.outputs[output].name);
        match def.discontinuity {
            None => assert!(local.max <= TOLERANCE, "{name}: max |cpu - gpu| = {} > {TOLERANCE}", local.max),
            Some(patina_core::node::Discontinuity { why, .. }) => {
                let fraction = local.over as f64 / local.count as f64;
                assert!(
                    fraction <= DISCONTINUOUS_FRACTION,
                    "{name}: {:.2}% of samples differ ({why})",
                    fraction * 100.0
                );
            }
        }
        stats.max = stats.max.max(local.max);
        stats.sum += local.sum;
        stats.count += local.count;
        stats.over += local.over;
    }
    stats
}

/// Random parameters kept where f32 coordinates still carry fractional precision
/// (lattice coordinates below about 2^12), so that fused multiply-adds on the GPU cannot
/// move a sample to another lattice cell: the lecture's textures live far inside that.
fn parity_param(kind: &ParamKind, name: &str, rng: &mut Rng) -> patina_core::graph::ParamValue {
    use patina_core::graph::ParamValue;
    match (name, kind) {
        ("octaves", _) => ParamValue::Int(1 + (rng.next_f32() * 6.0) as i64),
        ("lacunarity", _) => ParamValue::Float(rng.range(1.0, 3.0) as f64),
        ("wavelength", _) => ParamValue::Float(rng.range(0.05, 4.0) as f64),
        _ => random_param(kind, rng),
    }
}

/// A parameter setting to compare: a name, parameter values, whether inputs are wired.
type Setting = (String, Vec<(String, patina_core::graph::ParamValue)>, bool);

#[test]
fn every_node_agrees_on_cpu_and_gpu() {
    let Some(gpu) = gpu() else { return };
    let random = Rng(31).points(512, -2.0, 2.0);
    let mut rng = Rng(4096);
    let mut report = Vec::new();
    for def in REGISTRY {
        let mut settings: Vec<Setting> =
            vec![("defaults".into(), vec![], false), ("defaults, wired".into(), vec![], true)];
        for round in 0..4 {
            let params =
                def.params.iter().map(|p| (p.name.to_string(), parity_param(&p.kind, p.name, &mut rng))).collect();
            settings.push((format!("random {round}"), params, round % 2 == 0));
        }
        for p in def.params {
            if let ParamKind::Enum { options, .. } = p.kind {
                for o in options {
                    let params = vec![(p.name.to_string(), patina_core::graph::ParamValue::Text(o.to_string()))];
                    settings.push((format!("{} = {o}", p.name), params, true));
                }
            }
        }
        // The random points, then those exactly on the declared jumps: checked one by one
        // where the parameters are the defaults the declaration is for.
        let on_jumps = def.discontinuity.map_or(&[][..], |d| d.on);
        let points: Vec<[f32; 3]> = random.iter().chain(on_jumps).copied().collect();
        let mut total = Stats::default();
        for (what, params, wired) in settings {
            let strict_from = if what.starts_with("random") { points.len() } else { random.len() };
            let mut program = compile(&graph_for(def, params, wired)).unwrap();
            common::prepare_small(&mut program);
            let s = check_node_parity(gpu, def, &program, &points, strict_from, &what);
            total.max = total.max.max(s.max);
            total.sum += s.sum;
            total.count += s.count;
            total.over += s.over;
        }
        report.push(format!(
            "{:<20} max {:.2e}  mean {:.2e}  differing {}/{}",
            def.id,
            total.max,
            total.sum / total.count as f64,
            total.over,
            total.count
        ));
    }
    println!("CPU vs GPU on {}:\n{}", gpu.adapter, report.join("\n"));
}

#[test]
fn every_example_graph_bakes_the_same_on_cpu_and_gpu_to_one_level() {
    let Some(gpu) = gpu() else { return };
    for (name, path) in example_graphs() {
        let p = program(&path);
        let cpu = bake(&p, 96, 64, &Channel::ALL, &|_, _| {}, &|| false).unwrap();
        let gpu_images = gpu.bake(&p, 96, 64, &Channel::ALL).unwrap();
        for (c, g) in cpu.iter().zip(&gpu_images) {
            assert_eq!(c.data.len(), g.data.len());
            let worst = c
                .data
                .iter()
                .zip(&g.data)
                .map(|(a, b)| (quantize(*a, 255.0) - quantize(*b, 255.0)).abs())
                .fold(0.0, f32::max);
            assert!(worst <= 1.0, "{name}: {} differs by {worst} levels", c.channel.name());
        }
    }
}

/// How far from a sample the CPU looks for a jump or a slope too steep to compare at, on
/// each axis both ways: rounding moves a jump by far less.
const NEAR: f32 = 1e-4;

/// One level of an 8-bit file.
const LEVEL: f32 = 1.0 / 255.0;

/// Grown graphs (2 to 200 nodes, muted nodes and library instances; `common::grown_graph`)
/// give the same values on CPU and GPU within one level of an 8-bit file, at every output
/// of the output node and every sample, away from jumps: a sample counts unless the CPU
/// itself changes by more than a level within [`NEAR`] of it (a node's jump, or a slope so
/// steep that f32 rounding alone moves it a level). No graph may fail.
#[test]
fn grown_graphs_agree_on_cpu_and_gpu_away_from_jumps() {
    grown_graphs_agree(0..40);
}

/// [`grown_graphs_agree_on_cpu_and_gpu_away_from_jumps`] for 400 more seeds:
/// `cargo test -p patina-gpu --release --test gpu -- --ignored`.
#[test]
#[ignore = "400 graphs on the GPU: minutes"]
fn many_more_grown_graphs_agree_on_cpu_and_gpu() {
    grown_graphs_agree(40..440);
}

/// Every grown graph of `seeds` that compiles agrees (see
/// [`grown_graphs_agree_on_cpu_and_gpu_away_from_jumps`]); a failure names its seed and
/// writes its graph, whole and shrunk to what still disagrees ([`common::shrink::shrink`]), to
/// `target/test-output/gpu_graph_<seed>.ron` and `..._small.ron`.
fn grown_graphs_agree(seeds: std::ops::Range<u64>) {
    let Some(gpu) = gpu() else { return };
    let points = Rng(81).points(192, -1.0, 2.0);
    let (mut failures, mut compared) = (Vec::new(), 0);
    for seed in seeds.clone() {
        let graph = grown_graph(&mut Rng(0x6E0 + seed), 200);
        let Ok(mut p) = compile(&graph) else { continue };
        common::prepare_small(&mut p);
        compared += 1;
        if let Err(e) = agree_away_from_jumps(gpu, &p, &points) {
            let file = common::output_path(&format!("gpu_graph_{seed}.ron"));
            std::fs::write(&file, patina_core::file::to_string(&graph)).unwrap();
            let disagrees = |g: &patina_core::graph::Graph| {
                compile(g).is_ok_and(|mut p| {
                    common::prepare_small(&mut p);
                    agree_away_from_jumps(gpu, &p, &points).is_err()
                })
            };
            let small = common::shrink::shrink(&graph, disagrees);
            let small_file = common::output_path(&format!("gpu_graph_{seed}_small.ron"));
            std::fs::write(&small_file, patina_core::file::to_string(&small)).unwrap();
            failures.push(format!(
                "seed {seed} ({} nodes, {}): {e}\n  shrunk to {} nodes: {}",
                graph.nodes.len(),
                file.display(),
                small.nodes.len(),
                small_file.display()
            ));
        }
    }
    assert!(compared >= seeds.count() * 3 / 4, "only {compared} graphs compiled");
    assert!(failures.is_empty(), "{} of {compared} grown graphs disagree:\n{}", failures.len(), failures.join("\n"));
}

/// Whether every output of `p`'s output node agrees at `points` (see
/// [`grown_graphs_agree_on_cpu_and_gpu_away_from_jumps`]), or the first sample that does not.
fn agree_away_from_jumps(gpu: &Gpu, p: &Program, points: &[[f32; 3]]) -> Result<(), String> {
    let cpu = p.eval_output(&common::batch(points));
    let moved: Vec<Vec<patina_core::value::Value>> = (0..6)
        .map(|m| {
            let shifted: Vec<[f32; 3]> = points
                .iter()
                .map(|q| {
                    let mut q = *q;
                    q[m / 2] += if m % 2 == 0 { NEAR } else { -NEAR };
                    q
                })
                .collect();
            p.eval_output(&common::batch(&shifted))
        })
        .collect();
    for (o, c) in cpu.iter().enumerate() {
        let g = gpu.eval_node(p, p.output, o, points).map_err(|e| format!("output {o}: {e}"))?;
        for ch in 0..c.ty().channels() {
            for (k, (&here, gpu)) in c.channel(ch).iter().zip(&g).enumerate() {
                if moved.iter().any(|m| difference(here, m[o].channel(ch)[k]) > LEVEL) {
                    continue;
                }
                let d = difference(here, gpu[ch]);
                if d > LEVEL {
                    return Err(format!(
                        "output {o} channel {ch} at {:?}: CPU {here}, GPU {} ({d} apart)",
                        points[k], gpu[ch]
                    ));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn reaction_diffusion_on_the_gpu_follows_the_cpu() {
    use patina_core::nodes::reaction_diffusion::{initial_b, simulate, simulate_gpu, GrayScott, PRESETS};
    let Some(gpu) = gpu() else { return };
    let n = 64;
    let model = GrayScott { da: 1.0, db: 0.5, dt: 1.0 };
    for &(name, f, k) in PRESETS {
        // Feed varies over the grid, so that the fixed planes are really read per texel.
        let feed: Vec<f32> = (0..n * n).map(|i| f * (0.9 + 0.2 * (i % n) as f32 / n as f32)).collect();
        let kill = vec![k; n * n];
        let (a, b) = (vec![1.0; n * n], initial_b(n, 7));
        for steps in [0, 1, 301] {
            let cpu = simulate(n, &model, &feed, &kill, a.clone(), b.clone(), steps, &|_| {}, &|| false).unwrap();
            let on_gpu =
                simulate_gpu(gpu, n, &model, &feed, &kill, &a, &b, steps, &|_| {}, &|| false).unwrap().unwrap();
            let worst = cpu
                .0
                .iter()
                .zip(&on_gpu.0)
                .chain(cpu.1.iter().zip(&on_gpu.1))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            assert!(worst <= 1e-4, "{name}, {steps} steps: max |cpu - gpu| = {worst}");
            if steps == 301 {
                println!("reaction-diffusion {name}: {steps} steps, max |cpu - gpu| = {worst:e}");
            }
        }
    }
    // The node takes the GPU when offered one, and gives the CPU's image.
    let graph = patina_core::file::from_str(
        r#"(version: 1, nodes: {
            "rd": (type: "reaction_diffusion", params: {"resolution": 48, "iterations": 200}),
            "out": (type: "output", inputs: {"height": "rd"}),
        })"#,
        "rd",
    )
    .unwrap();
    let image = |with_gpu: bool| {
        let mut p = compile(&graph).unwrap();
        let cache = patina_core::buffer::BufferCache::new();
        let env = patina_core::buffer::BufferEnv::new(&cache)
            .with_gpu(with_gpu.then_some(gpu as &dyn patina_core::buffer::BufferAccelerator));
        p.prepare_buffers(&env, None).unwrap();
        p.buffers[p.index["rd"]].clone().unwrap()
    };
    let (cpu, on_gpu) = (image(false), image(true));
    let worst = cpu.data.iter().zip(&on_gpu.data).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst <= 1e-4, "node on the GPU: {worst}");
}

#[test]
fn the_mapping_node_is_bit_identical_on_cpu_and_gpu_along_its_seam() {
    let Some(gpu) = gpu() else { return };
    // Random points, the declared jump points, and points on and beside the cut along the
    // negative x axis (y = 0, y = +-1 ulp, y = +-1e-6), where atan2 wraps from pi to -pi.
    let mut points = Rng(3).points(2000, -2.0, 2.0);
    points.extend(patina_core::nodes::mapping::MAPPING.discontinuity.unwrap().on);
    for k in 0..200 {
        let x = -0.01 - k as f32 * 0.01;
        let z = k as f32 * 0.013 - 1.0;
        for y in [0.0, -0.0, f32::from_bits(1), -f32::from_bits(1), 1e-6, -1e-6] {
            points.push([x, y, z]);
        }
    }
    for mode in ["cylindrical", "spherical"] {
        // With the position as the source, the node outputs its mapped coordinates themselves.
        let text = format!(
            r#"(version: 1, nodes: {{
                "pos": (type: "position"),
                "n": (type: "mapping", params: {{"mode": "{mode}", "height": 0.5}}, inputs: {{"source": "pos"}}),
                "out": (type: "output"),
            }})"#
        );
        let p = compile(&patina_core::file::from_str(&text, mode).unwrap()).unwrap();
        let node = p.index["n"];
        let cpu = p.eval_node(node, &common::batch(&points)).swap_remove(0);
        let prepared = gpu.prepare_node(&p, node, 0).unwrap();
        let on_gpu = gpu.eval_prepared(&prepared, &p, &points).unwrap();
        let differing: Vec<String> = (0..points.len())
            .filter(|&k| (0..2).any(|c| cpu.channel(c)[k].to_bits() != on_gpu[k][c].to_bits()))
            .map(|k| format!("{:?}: cpu {:?} gpu {:?}", points[k], cpu.lane(k), &on_gpu[k][..2]))
            .collect();
        assert!(
            differing.is_empty(),
            "{mode}: {} of {} differ:\n{}",
            differing.len(),
            points.len(),
            differing.join("\n")
        );
    }
}

#[test]
fn the_mapping_examples_bake_byte_for_byte_the_same_on_cpu_and_gpu() {
    let Some(gpu) = gpu() else { return };
    for name in ["cylindrical_checker", "spherical_grid"] {
        let path = common::root().join(format!("graphs/{name}.ron"));
        let p = program(&path);
        let cpu = bake(&p, 128, 128, &[Channel::BaseColor], &|_, _| {}, &|| false).unwrap();
        let on_gpu = gpu.bake(&p, 128, 128, &[Channel::BaseColor]).unwrap();
        let levels = |d: &[f32]| d.iter().map(|v| quantize(*v, 255.0) as u8).collect::<Vec<u8>>();
        let (a, b) = (levels(&cpu[0].data), levels(&on_gpu[0].data));
        let worst = a.iter().zip(&b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        let count = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert_eq!(count, 0, "{name}: {count} components differ, by up to {worst} levels");
    }
}
