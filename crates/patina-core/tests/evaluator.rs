//! The batch evaluator against scalar evaluation, thread counts, and field re-sampling.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::{example_graphs, f, graph_with, i, program, Rng};
use patina_core::bake::{bake, Channel};
use patina_core::compile::compile;
use patina_core::graph::Node;

/// Evaluating 256 points as one batch gives the same bits as 256 one-point batches.
fn check_batch_equals_scalar(name: &str, p: &patina_core::compile::Program, points: &[[f32; 3]]) {
    let whole = p.eval_output(&common::batch(points));
    for (k, pt) in points.iter().enumerate() {
        let one = p.eval_output(&common::batch(&[*pt]));
        for (c, (w, o)) in whole.iter().zip(&one).enumerate() {
            let (a, b) = (w.lane(k), o.lane(0));
            let same = a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "{name}: output {c} at {pt:?}: batch {a:?} vs scalar {b:?}");
        }
    }
}

#[test]
fn batch_results_equal_scalar_evaluation_for_every_example_graph() {
    let points = Rng(5).points(256, -1.0, 2.0);
    for (name, path) in example_graphs() {
        check_batch_equals_scalar(&name, &program(&path), &points);
    }
}

#[test]
fn one_thread_and_many_threads_give_the_same_bytes() {
    for (name, path) in example_graphs() {
        let p = program(&path);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| bake(&p, 77, 45, &Channel::ALL, &|_, _| {}, &|| false).unwrap())
        };
        let (one, many) = (run(1), run(4));
        for (a, b) in one.iter().zip(&many) {
            let same = a.data.iter().zip(&b.data).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "{name}: channel {} differs between 1 and 4 threads", a.channel.name());
        }
    }
}

fn node(kind: &str, params: &[(&str, patina_core::graph::ParamValue)], inputs: &[(&str, &str)]) -> Node {
    Node {
        kind: kind.into(),
        params: params.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        inputs: inputs.iter().map(|(k, s)| (k.to_string(), s.parse().unwrap())).collect(),
        ..Default::default()
    }
}

#[test]
fn warp_with_zero_strength_is_the_identity() {
    let extra =
        [("src", node("gradient_noise_3d", &[("seed", i(3))], &[])), ("off", node("fbm", &[("seed", i(8))], &[]))];
    let g = graph_with("warp", &[("strength", f(0.0))], &[("source", "src"), ("offset", "off")], &extra);
    let p = compile(&g).unwrap();
    let b = common::batch(&Rng(2).points(300, -3.0, 3.0));
    assert_eq!(p.eval_node(p.index["n"], &b)[0], p.eval_node(p.index["src"], &b)[0]);
    // And a non-zero strength moves the sample point: w(p) = p + s t(p).
    let g = graph_with("warp", &[("strength", f(0.5))], &[("source", "src"), ("offset", "off")], &extra);
    let p = compile(&g).unwrap();
    let warped = p.eval_node(p.index["n"], &b)[0].channel(0).to_vec();
    let offset = p.eval_node(p.index["off"], &b)[0].channel(0).to_vec();
    let moved: Vec<[f32; 3]> = (0..b.len()).map(|k| [0, 1, 2].map(|c| b.p[c][k] + 0.5 * offset[k])).collect();
    let expected = p.eval_node(p.index["src"], &common::batch(&moved))[0].channel(0).to_vec();
    assert_eq!(warped, expected);
}

#[test]
fn transform_resamples_its_input_at_the_transformed_point() {
    let extra = [("src", node("gradient_noise_3d", &[("frequency", f(1.0))], &[]))];
    let scale = patina_core::graph::ParamValue::numbers(&[2.0, 3.0, 0.5]);
    let translate = patina_core::graph::ParamValue::numbers(&[0.25, -1.0, 4.0]);
    let g = graph_with("transform", &[("scale", scale), ("translate", translate)], &[("source", "src")], &extra);
    let p = compile(&g).unwrap();
    let pts = Rng(4).points(200, -2.0, 2.0);
    let got = p.eval_node(p.index["n"], &common::batch(&pts))[0].channel(0).to_vec();
    let moved: Vec<[f32; 3]> = pts.iter().map(|q| [q[0] * 2.0 + 0.25, q[1] * 3.0 - 1.0, q[2] * 0.5 + 4.0]).collect();
    let expected = p.eval_node(p.index["src"], &common::batch(&moved))[0].channel(0).to_vec();
    for (a, b) in got.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
}

#[test]
fn fbm_with_a_source_resamples_it_per_octave() {
    // fBm over a wired gradient noise equals the built-in gradient basis when the seeds line
    // up: with one octave, seed offsets do not matter.
    let one = [("octaves", i(1)), ("wavelength", f(0.5)), ("amplitude", f(1.0))];
    let extra = [("src", node("gradient_noise_3d", &[("frequency", f(1.0)), ("seed", i(0))], &[]))];
    let g = graph_with("fbm", &one, &[("source", "src")], &extra);
    let p = compile(&g).unwrap();
    let pts = Rng(6).points(200, -2.0, 2.0);
    let wired = p.eval_node(p.index["n"], &common::batch(&pts))[0].channel(0).to_vec();
    let g = graph_with("fbm", &[one[0].clone(), one[1].clone(), one[2].clone(), ("seed", i(0))], &[], &[]);
    let p = compile(&g).unwrap();
    let builtin = p.eval_node(p.index["n"], &common::batch(&pts))[0].channel(0).to_vec();
    assert_eq!(wired, builtin);
}

#[test]
fn long_chains_evaluate_and_over_deep_field_nesting_is_refused() {
    // A chain of 600 value nodes: no recursion in the evaluator, so no stack overflow.
    let chain = |n: usize| {
        let mut g = patina_core::graph::Graph::default();
        g.nodes.insert("m0".into(), node("value", &[("value", f(0.0))], &[]));
        for k in 1..n {
            let prev = format!("m{}", k - 1);
            g.nodes.insert(format!("m{k}"), node("math", &[("b", f(1.0))], &[("a", prev.as_str())]));
        }
        g.nodes.insert("out".into(), node("output", &[], &[("height", format!("m{}", n - 1).as_str())]));
        g
    };
    let p = compile(&chain(600)).unwrap();
    let h = p.eval_output(&common::batch(&[[0.0; 3]]))[1].lane(0);
    assert_eq!(h, vec![599.0]);
    // 20 000 of them: compiling does not recurse either, and the chain is refused for its
    // cost (each pixel would run 20 000 kernels) on the node that passes the limit.
    let diags = compile(&chain(20_000)).unwrap_err();
    let d = diags.iter().find(|d| d.message.contains("kernel evaluations")).expect("a cost diagnostic");
    assert_eq!(d.node.as_deref(), Some(format!("m{}", patina_core::cost::MAX_COST as usize).as_str()));

    // Warps nested deeper than the limit are an error on the node where the limit is passed.
    let mut g = patina_core::graph::Graph::default();
    g.nodes.insert("w0".into(), node("gradient_noise_3d", &[], &[]));
    for k in 1..=70 {
        let prev = format!("w{}", k - 1);
        g.nodes.insert(format!("w{k}"), node("warp", &[], &[("source", prev.as_str()), ("offset", "w0")]));
    }
    g.nodes.insert("out".into(), node("output", &[], &[("height", "w70")]));
    let diags = compile(&g).unwrap_err();
    let d = diags.iter().find(|d| d.message.contains("nest")).expect("a nesting diagnostic");
    assert_eq!(d.node.as_deref(), Some(format!("w{}", patina_core::compile::MAX_FIELD_DEPTH + 1).as_str()));
}

/// `n` fBm nodes of `octaves` octaves, each summing the one before it (the first sums its
/// built-in noise), with a `cache` node after number `cache_after`, into the output.
fn fbm_chain(n: usize, octaves: i64, cache_after: Option<usize>) -> patina_core::graph::Graph {
    let mut g = patina_core::graph::Graph::default();
    let mut prev: Option<String> = None;
    for k in 1..=n {
        let inputs: Vec<(&str, &str)> = prev.iter().map(|p| ("source", p.as_str())).collect();
        g.nodes.insert(format!("f{k}"), node("fbm", &[("octaves", i(octaves))], &inputs));
        prev = Some(format!("f{k}"));
        if cache_after == Some(k) {
            let src = format!("f{k}");
            g.nodes.insert("frozen".into(), node("cache", &[("resolution", i(64))], &[("source", src.as_str())]));
            prev = Some("frozen".into());
        }
    }
    g.nodes.insert("out".into(), node("output", &[], &[("height", prev.unwrap().as_str())]));
    g
}

#[test]
fn the_cost_counts_shared_values_once_and_multiplies_resampled_fields() {
    let cost = |kind: &str, params: &[(&str, patina_core::graph::ParamValue)], inputs: &[(&str, &str)]| {
        let extra = [("src", node("gradient_noise_3d", &[], &[]))];
        let p = compile(&graph_with(kind, params, inputs, &extra)).unwrap();
        p.cost(p.index["n"])
    };
    // The noise at the point (shared by value), the warp, the noise again at the warped point.
    assert_eq!(cost("warp", &[], &[("source", "src"), ("offset", "src")]), 3.0);
    // Two value inputs from one node: it is computed once.
    assert_eq!(cost("mix", &[], &[("a", "src"), ("b", "src")]), 2.0);
    // Four taps of a 4-octave fBm whose built-in noise is evaluated once per octave.
    let fbm = [("h", node("fbm", &[("octaves", i(4))], &[]))];
    let p = compile(&graph_with("normal_from_height", &[], &[("height", "h")], &fbm)).unwrap();
    assert_eq!(p.cost(p.index["h"]), 5.0);
    assert_eq!(p.cost(p.index["n"]), 1.0 + 4.0 * 5.0);
    // Tri-planar samples its source in three planes; octaves multiply a wired source.
    assert_eq!(cost("triplanar", &[], &[("source", "src")]), 4.0);
    assert_eq!(cost("turbulence", &[("octaves", i(7))], &[("source", "src")]), 8.0);
    // A buffer node resets the count: reading its image is one lookup, and computing it
    // costs its upstream per texel.
    let p = compile(&fbm_chain(2, 8, Some(2))).unwrap();
    let frozen = p.index["frozen"];
    assert_eq!((p.costs.point[frozen], p.costs.raster[frozen]), (1.0, 73.0));
    assert_eq!(p.cost(p.index["out"]), 2.0);
}

#[test]
fn graphs_whose_cost_explodes_are_refused_with_the_cost_and_the_remedy() {
    // Six 8-octave fBm, each summing the previous one: 8^6 evaluations of the first noise
    // per pixel. Refused on the node that passes the limit, naming the cost and the remedy.
    let diags = compile(&fbm_chain(6, 8, None)).unwrap_err();
    let errors: Vec<_> = diags.iter().filter(|d| d.severity == patina_core::compile::Severity::Error).collect();
    assert_eq!(errors.len(), 1, "{diags:?}");
    assert_eq!(errors[0].node.as_deref(), Some("f4"));
    for needle in ["4,681 kernel evaluations", "`source` re-samples `f3`", "8 times", "`cache`", "lower `octaves`"] {
        assert!(errors[0].message.contains(needle), "lacks `{needle}`: {}", errors[0].message);
    }
    // Forty warps, each taking its source and offset from the previous one: 2^40.
    let mut g = patina_core::graph::Graph::default();
    g.nodes.insert("w0".into(), node("gradient_noise_3d", &[], &[]));
    for k in 1..=40 {
        let prev = format!("w{}", k - 1);
        g.nodes.insert(format!("w{k}"), node("warp", &[], &[("source", prev.as_str()), ("offset", prev.as_str())]));
    }
    g.nodes.insert("out".into(), node("output", &[], &[("height", "w40")]));
    let diags = compile(&g).unwrap_err();
    let error = diags.iter().find(|d| d.severity == patina_core::compile::Severity::Error).unwrap();
    assert_eq!(error.node.as_deref(), Some("w9"), "{error:?}");
    assert!(error.message.contains("1,023 kernel evaluations"), "{}", error.message);
    // A cache in the middle of the fBm chain freezes its first half: it compiles.
    let p = compile(&fbm_chain(6, 8, Some(3))).unwrap();
    assert!(p.cost(p.output) <= patina_core::cost::MAX_COST);
    // Three nested fBm are under the limit, with a warning on the one that passes 64.
    let p = compile(&fbm_chain(3, 8, None)).unwrap();
    let warned: Vec<_> = p.warnings.iter().filter_map(|d| d.node.as_deref()).collect();
    assert_eq!(warned, ["f2"]);
}

#[test]
fn every_example_graph_is_under_the_cost_warning_threshold() {
    for (name, path) in example_graphs() {
        let p = program(&path);
        for (node, i) in p.nodes.iter().zip(0..) {
            assert!(p.cost(i) <= patina_core::cost::WARN_COST, "{name}: `{}` costs {}", node.id, p.cost(i));
        }
        assert!(p.warnings.iter().all(|w| !w.message.contains("kernel evaluations")), "{name}: {:?}", p.warnings);
    }
}

#[test]
fn a_muted_node_passes_its_first_fitting_input_through() {
    let text = |muted: bool| {
        format!(
            r#"(version: 1, nodes: {{
                "src": (type: "gradient_noise_3d"),
                "off": (type: "fbm", params: {{"octaves": 2}}),
                "bent": (type: "warp", params: {{"strength": 0.5}}, inputs: {{"source": "src", "offset": "off"}}, muted: {muted}),
                "lone": (type: "checker", muted: true),
                "out": (type: "output", inputs: {{"height": "bent", "base_color": "lone"}}),
            }})"#
        )
    };
    let pts = Rng(12).points(64, -2.0, 2.0);
    let muted = compile(&patina_core::file::from_str(&text(true), "muted").unwrap()).unwrap();
    let plain = compile(&patina_core::file::from_str(&text(false), "plain").unwrap()).unwrap();
    // Muted, the warp is as if absent: the output's height is the noise itself.
    let h = muted.eval_output(&common::batch(&pts))[1].channel(0).to_vec();
    let noise = muted.eval_node(muted.index["src"], &common::batch(&pts))[0].channel(0).to_vec();
    assert_eq!(h, noise);
    assert_ne!(plain.eval_output(&common::batch(&pts))[1].channel(0), noise.as_slice());
    // A muted node with no input leaves its consumer on its default (the output's grey).
    let c = muted.eval_output(&common::batch(&pts))[0].lane(0);
    assert_eq!(c, vec![0.5, 0.5, 0.5, 1.0]);
    // Mute is part of the graph: it survives a save, and only muted nodes write it.
    let graph = patina_core::file::from_str(&text(true), "muted").unwrap();
    let saved = patina_core::file::to_string(&graph);
    assert_eq!(saved.matches("muted: true").count(), 2, "{saved}");
    assert_eq!(patina_core::file::from_str(&saved, "again").unwrap(), graph);
}

/// A node computes only the outputs a wire reads, and every output when it is looked at
/// itself (a thumbnail): the values are the same either way.
#[test]
fn unread_outputs_are_skipped_and_the_read_ones_unchanged() {
    let text = r#"(version: 2, nodes: {
        "n": (type: "voronoi", params: {"scale": 3.0}),
        "out": (type: "output", inputs: {"height": "n"}),
    })"#;
    let p = compile(&patina_core::file::from_str(text, "t").unwrap()).unwrap();
    let n = p.index["n"];
    // Only `value` (output 0) is wired.
    assert_eq!(p.read_outputs[n], 1);
    let b = common::batch(&Rng(3).points(300, -2.0, 2.0));
    let whole = p.eval_node(n, &b);
    assert_eq!(whole[1].len(), 300, "looked at itself, the node computes its colour too");
    let height = p.eval_output_inputs(&b, &[1]).swap_remove(0);
    assert_eq!(height, whole[0]);
    // Wiring the colour as well makes both outputs read.
    let text = text.replace(r#"{"height": "n"}"#, r#"{"height": "n", "base_color": "n.color"}"#);
    let p = compile(&patina_core::file::from_str(&text, "t").unwrap()).unwrap();
    assert_eq!(p.read_outputs[p.index["n"]], 3);
    assert_eq!(p.eval_output_inputs(&b, &[0]).swap_remove(0), whole[1]);
}

/// An evaluation reused batch after batch (as a bake's band does, recycling its buffers)
/// gives what a fresh one gives, whatever came before, for every example graph.
#[test]
fn reused_output_evaluation_equals_a_fresh_one() {
    let (a, b) = (common::batch(&Rng(8).points(256, -1.0, 2.0)), common::batch(&Rng(9).points(100, -1.0, 2.0)));
    for (name, path) in example_graphs() {
        let p = program(&path);
        let which = [0, 1, 2, 3, 4];
        let mut eval = patina_core::eval::OutputEval::new(&p, &which);
        for batch in [&a, &b, &a] {
            eval.run(batch);
            let fresh = p.eval_output_inputs(batch, &which);
            for (k, f) in fresh.iter().enumerate() {
                assert_eq!(eval.input(k), f, "{name}: input {k}");
            }
        }
    }
}

/// PNGs written band by band as they are baked are the files of a bake written whole, byte
/// for byte: every channel, 8 and 16 bits, DirectX normals, several bands and a short last
/// one.
#[test]
fn streamed_png_bakes_equal_whole_ones() {
    use patina_core::bake::{file_paths, to_directx, write_files, BitDepth};
    use patina_core::bake_stream::{bake_pngs, PngBake};
    let dir = std::env::temp_dir().join(format!("patina-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = program(&common::root().join("graphs/brick_wall.ron"));
    let (w, h) = (70, 77);
    for (bits, directx) in [(BitDepth::Eight, false), (BitDepth::Sixteen, true)] {
        let mut images = bake(&p, w, h, &Channel::ALL, &|_, _| {}, &|| false).unwrap();
        if directx {
            to_directx(&mut images);
        }
        let whole = write_files(&images, bits, &dir.join("whole.png")).unwrap();
        let files = Channel::ALL.iter().copied().zip(file_paths(&Channel::ALL, &dir.join("streamed.png"))).collect();
        bake_pngs(&p, &PngBake { width: w, height: h, files, bits, directx }, &|_, _| {}, &|| false).unwrap();
        let streamed = file_paths(&Channel::ALL, &dir.join("streamed.png"));
        for ((a, b), c) in whole.iter().zip(&streamed).zip(Channel::ALL) {
            let (x, y) = (image::open(a).unwrap(), image::open(b).unwrap());
            assert_eq!((x.width(), x.height(), x.color()), (y.width(), y.height(), y.color()));
            assert!(std::fs::read(a).unwrap() == std::fs::read(b).unwrap(), "{bits:?}: {} differs", c.name());
        }
    }
    // A cancelled bake writes nothing.
    let files = vec![(Channel::Height, dir.join("cancelled.png"))];
    let request = PngBake { width: w, height: h, files, bits: BitDepth::Eight, directx: false };
    assert!(bake_pngs(&p, &request, &|_, _| {}, &|| true).is_err());
    assert!(!dir.join("cancelled.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
