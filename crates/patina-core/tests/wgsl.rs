//! The WGSL path without a GPU: naga validates every node's twin, every example graph
//! and thousands of random graphs; parameter edits never change the source.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::{example_graphs, graph_for, program, random_graph, random_param, Rng};
use patina_core::compile::compile;
use patina_core::node::{NodeDef, ParamKind};
use patina_core::nodes::REGISTRY;
use patina_core::wgsl::{generate, pack_params, ParamSource, Root};
use rayon::prelude::*;

/// Every output of node `n` in `graph` generates WGSL that naga accepts.
fn check_node_validates(def: &NodeDef, graph: &patina_core::graph::Graph, what: &str) {
    let p = compile(graph).unwrap_or_else(|d| panic!("{} ({what}): {d:?}", def.id));
    for output in 0..def.outputs.len() {
        let module = generate(&p, Root::Node { node: p.index["n"], output }, ParamSource::Buffer)
            .unwrap_or_else(|d| panic!("{} ({what}): {d:?}", def.id));
        if let Err(d) = module.validate() {
            panic!("{}.{} ({what}) does not validate:\n{}", def.id, def.outputs[output].name, d[0].message);
        }
    }
}

#[test]
fn every_node_wgsl_twin_validates_on_its_own() {
    for def in REGISTRY {
        check_node_validates(def, &graph_for(def, vec![], false), "defaults, unconnected");
        check_node_validates(def, &graph_for(def, vec![], true), "defaults, wired");
        // Every option of every enum parameter (the generated code differs for each).
        for p in def.params {
            if let ParamKind::Enum { options, .. } = p.kind {
                for o in options {
                    let params = vec![(p.name.to_string(), patina_core::graph::ParamValue::Text(o.to_string()))];
                    check_node_validates(def, &graph_for(def, params, true), &format!("{} = {o}", p.name));
                }
            }
        }
    }
}

#[test]
fn every_example_graph_compiles_to_valid_wgsl() {
    for (name, path) in example_graphs() {
        let p = program(&path);
        for source in [ParamSource::Buffer, ParamSource::Inline] {
            let module = generate(&p, Root::Material, source).unwrap();
            module.validate().unwrap_or_else(|d| panic!("{name} ({source:?}): {}", d[0]));
            assert!(module.source.contains("fn patina_material(ctx: PatinaContext) -> PatinaMaterial"));
        }
    }
}

/// Each example's module is committed as text (`tests/snapshots/wgsl/<graph>.wgsl`), so a
/// change to the code generator shows in review as a diff of what it generates.
#[test]
fn every_example_graph_generates_its_snapshot_wgsl() {
    let mut names = Vec::new();
    for (name, path) in example_graphs() {
        let module = generate(&program(&path), Root::Material, ParamSource::Buffer).unwrap();
        common::check_text_snapshot(&format!("wgsl/{name}.wgsl"), &generated_part(&module.source));
        names.push(format!("{name}.wgsl"));
    }
    common::check_no_stale_snapshots("wgsl", &names);
}

/// A module as its snapshot holds it: each shared file it includes whole (the prelude,
/// the kernels) cut down to a line naming it, so that the snapshot shows what the
/// generator wrote for the graph, and a change to a shared file is one diff, not one a
/// graph.
fn generated_part(source: &str) -> String {
    let shaders = common::root().join("shaders");
    let mut shared = vec![shaders.join("prelude.wgsl")];
    let mut kernels: Vec<_> = std::fs::read_dir(shaders.join("kernels")).unwrap().map(|e| e.unwrap().path()).collect();
    kernels.sort();
    shared.extend(kernels);
    let mut text = source.to_string();
    for path in shared {
        let body = std::fs::read_to_string(&path).unwrap();
        let name = path.strip_prefix(common::root()).unwrap().display().to_string();
        text = text.replace(&body, &format!("// ({name}, included whole)\n"));
    }
    text
}

#[test]
fn parameter_edits_keep_the_source_and_structural_edits_change_it() {
    let mut rng = Rng(77);
    for (name, path) in example_graphs() {
        let graph = patina_core::file::load(&path).unwrap();
        let before = generate(&program(&path), Root::Material, ParamSource::Buffer).unwrap().source;
        // Change every non-enum parameter of every node to another valid value.
        let mut edited = graph.clone();
        for node in edited.nodes.values_mut() {
            // Subgraph instances have no node type of their own; their insides are edited
            // through their files.
            let Some(def) = patina_core::nodes::find(&node.kind) else { continue };
            for p in def.params {
                if !matches!(p.kind, ParamKind::Enum { .. } | ParamKind::Ramp { .. }) {
                    node.params.insert(p.name.into(), random_param(&p.kind, &mut rng));
                }
            }
        }
        let edited = compile(&edited).unwrap();
        let after = generate(&edited, Root::Material, ParamSource::Buffer).unwrap().source;
        assert_eq!(before, after, "{name}: a parameter edit changed the WGSL");
        assert_ne!(pack_params(&program(&path)), pack_params(&edited), "{name}: the parameter buffer did not change");
    }
    // An enum choice is structure.
    let path = common::root().join("graphs/fbm.ron");
    let mut graph = patina_core::file::load(&path).unwrap();
    let before = generate(&compile(&graph).unwrap(), Root::Material, ParamSource::Buffer).unwrap().source;
    graph
        .nodes
        .get_mut("fbm")
        .unwrap()
        .params
        .insert("basis".into(), patina_core::graph::ParamValue::Text("value".into()));
    let after = generate(&compile(&graph).unwrap(), Root::Material, ParamSource::Buffer).unwrap().source;
    assert_ne!(before, after);
}

static BROKEN: NodeDef =
    NodeDef { wgsl: "let x: f32 = vec3<f32>(1.0);\nreturn $out(x);", ..patina_core::nodes::constant::VALUE };

#[test]
fn a_shader_error_is_a_diagnostic_on_the_node_that_caused_it() {
    let text = r#"(version: 1, nodes: {
        "fine": (type: "checker"),
        "culprit": (type: "value"),
        "mix": (type: "mix", inputs: {"a": "fine", "t": "culprit"}),
        "out": (type: "output", inputs: {"base_color": "mix"}),
    })"#;
    let mut p = compile(&patina_core::file::from_str(text, "inline").unwrap()).unwrap();
    let culprit = p.index["culprit"];
    p.nodes[culprit].def = &BROKEN;
    let diags = generate(&p, Root::Material, ParamSource::Buffer).unwrap().validate().unwrap_err();
    assert_eq!(diags[0].node.as_deref(), Some("culprit"), "{}", diags[0]);
    assert!(diags[0].message.contains("WGSL does not validate"), "{}", diags[0]);
    // A bad template token is reported on its node too, before naga.
    static BAD_TOKEN: NodeDef = NodeDef { wgsl: "return $out($p.nope);", ..patina_core::nodes::constant::VALUE };
    p.nodes[culprit].def = &BAD_TOKEN;
    let diags = generate(&p, Root::Material, ParamSource::Buffer).unwrap_err();
    assert_eq!(diags[0].node.as_deref(), Some("culprit"));
    assert!(diags[0].message.contains("no parameter `nope`"), "{}", diags[0]);
}

#[test]
fn thousands_of_random_graphs_compile_to_wgsl_that_naga_accepts() {
    let failures: Vec<String> = (0..2000u64)
        .into_par_iter()
        .filter_map(|seed| {
            let graph = random_graph(&mut Rng(seed), 30);
            let p = match compile(&graph) {
                Ok(p) => p,
                Err(d) => return Some(format!("seed {seed}: the generator made an invalid graph: {d:?}")),
            };
            let module = generate(&p, Root::Material, ParamSource::Buffer).ok()?;
            module.validate().err().map(|d| format!("seed {seed}: {}\n{}", d[0], patina_core::file::to_string(&graph)))
        })
        .collect();
    assert!(failures.is_empty(), "{} of 2000 graphs failed; first:\n{}", failures.len(), failures[0]);
}

#[test]
fn no_shader_is_generated_for_a_program_over_the_cost_limit() {
    // Three nested 4-octave fBm compile (1 + 4 (1 + 4 (1 + 4)) = 85 evaluations a pixel);
    // the same program edited in place to 16 octaves each (as a parameter edit might be
    // applied to a live program) would cost 4,369: the generator refuses it, naming the
    // node, so no pipeline is ever built for it.
    let text = r#"(version: 1, nodes: {
        "a": (type: "fbm", params: {"octaves": 4}),
        "b": (type: "fbm", params: {"octaves": 4}, inputs: {"source": "a"}),
        "c": (type: "fbm", params: {"octaves": 4}, inputs: {"source": "b"}),
        "out": (type: "output", inputs: {"height": "c"}),
    })"#;
    let mut p = compile(&patina_core::file::from_str(text, "inline").unwrap()).unwrap();
    assert!(generate(&p, Root::Material, ParamSource::Buffer).is_ok());
    for node in &mut p.nodes {
        if node.def.id == "fbm" {
            let k = node.def.params.iter().position(|d| d.name == "octaves").unwrap();
            node.params[k] = patina_core::compile::ParamVal::Int(16);
        }
    }
    let errors = generate(&p, Root::Material, ParamSource::Buffer).unwrap_err();
    assert_eq!(errors[0].node.as_deref(), Some("c"), "{errors:?}");
    assert!(errors[0].message.contains("4,369 kernel evaluations"), "{}", errors[0].message);
    let node = p.index["c"];
    assert!(generate(&p, Root::Node { node, output: 0 }, ParamSource::Buffer).is_err());
}
