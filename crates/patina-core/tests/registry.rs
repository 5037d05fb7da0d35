//! Sweeps over the whole node registry: adding a node adds no test code here.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::{graph_for, random_param, Rng};
use patina_core::compile::{compile, resolve_param};
use patina_core::graph::Graph;
use patina_core::node::{InputDefault, InputType, NodeDef, OutputType, ParamKind};
use patina_core::nodes::REGISTRY;
use std::collections::BTreeSet;

#[test]
fn declarations_are_complete_and_consistent() {
    let mut ids = BTreeSet::new();
    for def in REGISTRY {
        assert!(ids.insert(def.id), "duplicate node id {}", def.id);
        assert!(patina_core::graph::is_valid_id(def.id), "{}: id", def.id);
        assert!(!def.doc.is_empty() && !def.label.is_empty(), "{}: needs a label and a doc", def.id);
        // Docs speak to artists about what the node does, not about where it was taught.
        let docs = std::iter::once(def.doc).chain(def.params.iter().map(|p| p.doc));
        assert!(docs.clone().all(|d| !d.to_lowercase().contains("lecture")), "{}: a doc mentions a lecture", def.id);
        assert!(!def.outputs.is_empty(), "{}: a node needs an output", def.id);
        let mut names = BTreeSet::new();
        for p in def.params {
            assert!(names.insert(p.name), "{}: duplicate parameter {}", def.id, p.name);
            assert!(!p.doc.is_empty(), "{}.{}: needs a doc", def.id, p.name);
            resolve_param(&p.kind, None).unwrap_or_else(|e| panic!("{}.{}: bad default: {e}", def.id, p.name));
            match p.kind {
                ParamKind::Float { default, min, max } => {
                    assert!(min <= default && default <= max, "{}.{}", def.id, p.name);
                    // A bound as a file writes it (the shortest decimal, `0.001`) is in range.
                    for bound in [min, max] {
                        let written: f64 = bound.to_string().parse().unwrap();
                        let value = patina_core::graph::ParamValue::Float(written);
                        resolve_param(&p.kind, Some(&value))
                            .unwrap_or_else(|e| panic!("{}.{}: its bound {bound} refused: {e}", def.id, p.name));
                    }
                    // A slider's soft range lies within the hard one; a logarithmic one is positive.
                    if let Some((lo, hi)) = p.slider.soft {
                        assert!(min <= lo && lo < hi && hi <= max, "{}.{}: soft range [{lo}, {hi}]", def.id, p.name);
                    }
                    let lo = p.slider.soft.map_or(min, |s| s.0);
                    assert!(
                        !p.slider.log || lo > 0.0,
                        "{}.{}: a logarithmic slider needs a positive span",
                        def.id,
                        p.name
                    );
                }
                ParamKind::Int { default, min, max } => {
                    assert!(min <= default && default <= max, "{}.{}", def.id, p.name)
                }
                _ => assert_eq!(
                    p.slider,
                    patina_core::node::Slider::PLAIN,
                    "{}.{}: a slider for a non-number",
                    def.id,
                    p.name
                ),
            }
        }
        let mut ports = BTreeSet::new();
        for i in def.inputs {
            assert!(ports.insert(i.name), "{}: duplicate input {}", def.id, i.name);
            if let InputDefault::Param(name) = i.default {
                assert!(def.param(name).is_some(), "{}.{}: defaults to missing parameter {name}", def.id, i.name);
            }
        }
        let mut outs = BTreeSet::new();
        for o in def.outputs {
            assert!(outs.insert(o.name), "{}: duplicate output {}", def.id, o.name);
            if let OutputType::Widest(names) = o.ty {
                for n in names {
                    let input = def.inputs.iter().find(|i| i.name == *n);
                    assert!(
                        input.is_some_and(|i| i.ty == InputType::Any),
                        "{}.{}: widest of non-generic {n}",
                        def.id,
                        o.name
                    );
                }
            }
        }
    }
    assert!(patina_core::nodes::find("output").is_some());
}

/// Every output of node `n` is finite at a spread of points.
fn check_finite_outputs(def: &NodeDef, graph: &Graph, what: &str) {
    let mut p = compile(graph).unwrap_or_else(|d| panic!("{} ({what}): {d:?}", def.id));
    common::prepare_small(&mut p);
    let points = Rng(99).points(300, -3.0, 3.0);
    let outs = p.eval_node(p.index["n"], &common::batch(&points));
    assert_eq!(outs.len(), def.outputs.len());
    for (o, v) in def.outputs.iter().zip(&outs) {
        for c in 0..v.ty().channels() {
            if let Some(x) = v.channel(c).iter().find(|x| !x.is_finite()) {
                panic!("{}.{} ({what}): non-finite value {x}\n{}", def.id, o.name, patina_core::file::to_string(graph));
            }
        }
    }
}

#[test]
fn every_node_evaluates_with_defaults_and_unconnected_inputs() {
    for def in REGISTRY {
        check_finite_outputs(def, &graph_for(def, vec![], false), "defaults");
    }
}

#[test]
fn every_node_evaluates_with_random_parameters_and_wired_inputs() {
    let mut rng = Rng(2024);
    for def in REGISTRY {
        for round in 0..12 {
            let params = def.params.iter().map(|p| (p.name.to_string(), random_param(&p.kind, &mut rng))).collect();
            check_finite_outputs(def, &graph_for(def, params, round % 2 == 0), &format!("random round {round}"));
        }
    }
}

#[test]
fn every_node_round_trips_through_a_file_with_all_parameters_written() {
    for def in REGISTRY {
        let mut rng = Rng(def.id.len() as u64);
        let params = def.params.iter().map(|p| (p.name.to_string(), random_param(&p.kind, &mut rng))).collect();
        let g = graph_for(def, params, true);
        let again = patina_core::file::from_str(&patina_core::file::to_string(&g), def.id).unwrap();
        assert_eq!(g, again, "{}", def.id);
        compile(&again).unwrap_or_else(|d| panic!("{}: {d:?}", def.id));
    }
}

/// Every node gives the same values when its buffers are reused from an earlier batch of
/// the same size (as a bake's band reuses them row after row) as when evaluated afresh:
/// a kernel that skips zeroing an output ([`patina_core::eval::Eval::out_to_fill`]) must
/// write every lane of it. Each output of the node feeds an Output input of its type, as
/// far as there are such inputs, so that they are all wanted.
#[test]
fn every_node_gives_the_same_values_on_reused_buffers() {
    let points = |seed| common::batch(&Rng(seed).points(300, -3.0, 3.0));
    let (first, second) = (points(5), points(6));
    let mut rng = Rng(77);
    for def in REGISTRY.iter().filter(|d| d.id != "output") {
        for round in 0..3 {
            let params = def.params.iter().map(|p| (p.name.to_string(), random_param(&p.kind, &mut rng))).collect();
            let mut g = graph_for(def, if round == 0 { vec![] } else { params }, round != 1);
            let checked = wire_every_output(&mut g, def);
            let mut p = compile(&g).unwrap_or_else(|d| panic!("{} (round {round}): {d:?}", def.id));
            common::prepare_small(&mut p);
            let which: Vec<usize> = checked.iter().map(|&(input, _)| input).collect();
            let mut reused = patina_core::eval::OutputEval::new(&p, &which);
            reused.run(&first);
            reused.run(&second);
            let fresh = p.eval_output_inputs(&second, &which);
            for (k, (f, &(_, o))) in fresh.iter().zip(&checked).enumerate() {
                let r = reused.input(k);
                assert_eq!((r.ty(), r.len()), (f.ty(), f.len()), "{}.{}", def.id, def.outputs[o].name);
                let lane = (0..f.ty().channels())
                    .flat_map(|c| r.channel(c).iter().zip(f.channel(c)).enumerate().map(move |(i, v)| (c, i, v)))
                    .find(|(_, _, (a, b))| a.to_bits() != b.to_bits());
                assert!(
                    lane.is_none(),
                    "{}.{} (round {round}): (channel, lane, (reused, fresh)) {lane:?}",
                    def.id,
                    def.outputs[o].name
                );
            }
        }
    }
}

/// Wires each output of node `n` in `g` to the first free input of the Output node `out`
/// of the same type, and returns the pairs (Output input, output of `n`) it wired.
fn wire_every_output(g: &mut Graph, def: &NodeDef) -> Vec<(usize, usize)> {
    let p = compile(g).unwrap_or_else(|d| panic!("{}: {d:?}", def.id));
    let (types, wanted) = (&p.nodes[p.index["n"]].output_types, &p.nodes[p.output].input_types);
    let mut pairs = Vec::new();
    for (o, ty) in types.iter().enumerate() {
        let free = (0..wanted.len()).find(|&i| wanted[i] == *ty && pairs.iter().all(|&(j, _)| j != i));
        if let Some(i) = free {
            pairs.push((i, o));
        }
    }
    let output = &p.nodes[p.output].def;
    let out = g.nodes.get_mut("out").expect("graph_for adds an output node");
    for &(i, o) in &pairs {
        out.inputs.insert(output.inputs[i].name.into(), patina_core::graph::Source::port("n", def.outputs[o].name));
    }
    pairs
}
