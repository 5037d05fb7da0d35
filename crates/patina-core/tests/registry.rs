//! Sweeps over the whole node registry: adding a node adds no test code here.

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
