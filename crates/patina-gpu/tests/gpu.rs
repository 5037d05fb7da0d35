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

use common::{example_graphs, graph_for, program, random_graph, random_param, Rng};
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

#[test]
fn random_graphs_agree_on_cpu_and_gpu() {
    let Some(gpu) = gpu() else { return };
    let points = Rng(8).points(256, -1.0, 2.0);
    let mut failures = Vec::new();
    for seed in 0..60u64 {
        let graph = random_graph(&mut Rng(10_000 + seed), 20);
        let mut p = compile(&graph).unwrap();
        common::prepare_small(&mut p);
        let cpu = p.eval_output(&common::batch(&points));
        // Compare the base colour through the output node's first output.
        let g = gpu.eval_node(&p, p.output, 0, &points).unwrap();
        let over = (0..points.len())
            .filter(|&k| (0..4).any(|c| difference(cpu[0].channel(c)[k], g[k][c]) > TOLERANCE))
            .count();
        // Random graphs mix discontinuous nodes and chains that amplify rounding, so the
        // bound is on the fraction of differing samples.
        if over as f64 > 0.02 * points.len() as f64 {
            failures.push(format!(
                "seed {seed}: {over}/{} samples differ\n{}",
                points.len(),
                patina_core::file::to_string(&graph)
            ));
        }
    }
    assert!(failures.len() <= 1, "{} of 60 random graphs disagree; first:\n{}", failures.len(), failures[0]);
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
