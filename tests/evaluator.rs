//! The batch evaluator against scalar evaluation, thread counts, and field re-sampling.

mod common;

use common::{example_graphs, f, graph_with, i, program, Rng};
use patina::bake::{bake, Channel};
use patina::compile::compile;
use patina::graph::Node;

/// Evaluating 256 points as one batch gives the same bits as 256 one-point batches.
fn check_batch_equals_scalar(name: &str, p: &patina::compile::Program, points: &[[f32; 3]]) {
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

fn node(kind: &str, params: &[(&str, patina::graph::ParamValue)], inputs: &[(&str, &str)]) -> Node {
    Node {
        kind: kind.into(),
        params: params.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        inputs: inputs.iter().map(|(k, s)| (k.to_string(), s.parse().unwrap())).collect(),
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
    let scale = patina::graph::ParamValue::numbers(&[2.0, 3.0, 0.5]);
    let translate = patina::graph::ParamValue::numbers(&[0.25, -1.0, 4.0]);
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
    // 20 000 value nodes in a chain: no recursion in the evaluator, so no stack overflow.
    let mut g = patina::graph::Graph::default();
    g.nodes.insert("m0".into(), node("value", &[("value", f(0.0))], &[]));
    for k in 1..20_000 {
        let prev = format!("m{}", k - 1);
        g.nodes.insert(format!("m{k}"), node("math", &[("b", f(1.0))], &[("a", prev.as_str())]));
    }
    g.nodes.insert("out".into(), node("output", &[], &[("height", "m19999")]));
    let p = compile(&g).unwrap();
    let h = p.eval_output(&common::batch(&[[0.0; 3]]))[1].lane(0);
    assert_eq!(h, vec![19_999.0]);

    // Warps nested deeper than the limit are an error on the node where the limit is passed.
    let mut g = patina::graph::Graph::default();
    g.nodes.insert("w0".into(), node("gradient_noise_3d", &[], &[]));
    for k in 1..=70 {
        let prev = format!("w{}", k - 1);
        g.nodes.insert(format!("w{k}"), node("warp", &[], &[("source", prev.as_str()), ("offset", "w0")]));
    }
    g.nodes.insert("out".into(), node("output", &[], &[("height", "w70")]));
    let diags = compile(&g).unwrap_err();
    let d = diags.iter().find(|d| d.message.contains("nest")).expect("a nesting diagnostic");
    assert_eq!(d.node.as_deref(), Some(format!("w{}", patina::compile::MAX_FIELD_DEPTH + 1).as_str()));
}
