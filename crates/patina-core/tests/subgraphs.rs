//! Subgraphs: an instance bakes exactly like its nodes written out by hand, seeds and
//! exposed parameters reach inside, a subgraph file previews alone, and the interface an
//! instance shows has the kinds of the parameters it binds.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use patina_core::bake::{bake, Channel};
use patina_core::compile::{compile, compile_in, ParamVal};
use patina_core::file::from_str;
use patina_core::graph::{GraphRef, Node};
use patina_core::node::ParamKind;
use patina_core::subgraph::{interface, Context};

fn pixels(text: &str) -> Vec<Vec<f32>> {
    let graph = from_str(text, "inline").unwrap_or_else(|e| panic!("{e}"));
    let program = compile(&graph).unwrap_or_else(|d| panic!("{d:?}"));
    let images = bake(&program, 48, 48, &Channel::ALL, &|_, _| {}, &|| false).unwrap();
    images.into_iter().map(|i| i.data).collect()
}

/// Two instances of one embedded graph, with an exposed parameter, a seed, a wired input
/// and two outputs...
const WITH_INSTANCES: &str = r#"(version: 2, nodes: {
    "tint": (type: "color", params: {"color": [0.8, 0.3, 0.2, 1.0]}),
    "big": (type: "subgraph", graph: Embedded("spots"), params: {"size": 5.0, "seed": 3}, inputs: {"tint": "tint"}),
    "small": (type: "subgraph", graph: Embedded("spots"), params: {"size": 11.0}),
    "both": (type: "mix", inputs: {"a": "big", "b": "small.color", "t": "small.mask"}),
    "out": (type: "output", inputs: {"base_color": "both", "height": "big.mask"}),
}, subgraphs: {
    "spots": (
        params: {"size": (bind: ["cells.scale", "noise.frequency"])},
        nodes: {
            "tint": (type: "graph_input_color", params: {"default": [0.2, 0.4, 0.9, 1.0]}),
            "cells": (type: "voronoi", params: {"scale": 8.0, "seed": 2}),
            "noise": (type: "gradient_noise_3d", params: {"frequency": 8.0}),
            "edge": (type: "smoothstep", params: {"edge0": 0.1, "edge1": 0.5}, inputs: {"value": "cells"}),
            "lit": (type: "mix", inputs: {"a": "tint", "b": "noise.unsigned", "t": "edge"}),
            "color": (type: "graph_output", inputs: {"value": "lit"}),
            "mask": (type: "graph_output", inputs: {"value": "edge"}),
            "out": (type: "output", inputs: {"base_color": "lit"}),
        },
    ),
})"#;

/// ...and the same graph written out by hand: parameters set, seeds offset, ports wired.
const BY_HAND: &str = r#"(version: 2, nodes: {
    "tint": (type: "color", params: {"color": [0.8, 0.3, 0.2, 1.0]}),
    "big_cells": (type: "voronoi", params: {"scale": 5.0, "seed": 5}),
    "big_noise": (type: "gradient_noise_3d", params: {"frequency": 5.0, "seed": 3}),
    "big_edge": (type: "smoothstep", params: {"edge0": 0.1, "edge1": 0.5}, inputs: {"value": "big_cells"}),
    "big_lit": (type: "mix", inputs: {"a": "tint", "b": "big_noise.unsigned", "t": "big_edge"}),
    "small_tint": (type: "color", params: {"color": [0.2, 0.4, 0.9, 1.0]}),
    "small_cells": (type: "voronoi", params: {"scale": 11.0, "seed": 2}),
    "small_noise": (type: "gradient_noise_3d", params: {"frequency": 11.0}),
    "small_edge": (type: "smoothstep", params: {"edge0": 0.1, "edge1": 0.5}, inputs: {"value": "small_cells"}),
    "small_lit": (type: "mix", inputs: {"a": "small_tint", "b": "small_noise.unsigned", "t": "small_edge"}),
    "both": (type: "mix", inputs: {"a": "big_lit", "b": "small_lit", "t": "small_edge"}),
    "out": (type: "output", inputs: {"base_color": "both", "height": "big_edge"}),
})"#;

#[test]
fn instances_bake_bit_identical_to_the_graph_written_out_by_hand() {
    let flat = pixels(WITH_INSTANCES);
    let hand = pixels(BY_HAND);
    assert_eq!(flat.len(), hand.len());
    for (a, b) in flat.iter().zip(&hand) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "a channel differs");
    }
    // The flattened program names inner nodes by path, and the interface nodes cost nothing.
    let program = compile(&from_str(WITH_INSTANCES, "inline").unwrap()).unwrap();
    assert!(program.index.contains_key("big/cells") && program.index.contains_key("small/noise"));
    let (node, _) = program.node_of("big", Some("mask")).unwrap();
    assert_eq!(program.nodes[node].id, "big/mask");
}

#[test]
fn the_seed_of_an_instance_changes_it_and_two_instances_differ() {
    let wall = |seed: u32| {
        pixels(&format!(
            r#"(version: 2, nodes: {{
                "w": (type: "subgraph", graph: Library("brick_wall"), params: {{"seed": {seed}}}),
                "out": (type: "output", inputs: {{"base_color": "w"}}),
            }})"#
        ))
    };
    assert_eq!(wall(4), wall(4));
    assert_ne!(wall(4)[0], wall(5)[0]);
}

#[test]
fn integer_and_choice_parameters_can_be_exposed() {
    let text = r#"(version: 2, nodes: {
        "f": (type: "subgraph", graph: Embedded("clouds"), params: {"detail": 3, "noise": "value"}),
        "out": (type: "output", inputs: {"height": "f"}),
    }, subgraphs: {"clouds": (
        doc: "Soft clouds.",
        params: {
            "detail": (doc: "Octaves.", bind: ["sum.octaves"], max: 8.0),
            "noise": (bind: ["sum.basis"], default: "gradient_2d"),
        },
        nodes: {"sum": (type: "fbm"), "v": (type: "graph_output", inputs: {"value": "sum"})},
    )})"#;
    let graph = from_str(text, "inline").unwrap();
    let program = compile(&graph).unwrap();
    let sum = &program.nodes[program.index["f/sum"]];
    assert_eq!(sum.param("octaves"), Some(&ParamVal::Int(3)));
    let basis = patina_core::nodes::fractal::FBM.param("basis").unwrap();
    let ParamKind::Enum { options, .. } = basis.kind else { panic!() };
    let value = options.iter().position(|o| *o == "value").unwrap();
    assert_eq!(sum.param("basis"), Some(&ParamVal::Enum(value)));

    let face = interface(&graph.nodes["f"], &graph, &Context::default()).unwrap();
    assert_eq!(face.doc, "Soft clouds.");
    let names: Vec<&str> = face.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["seed", "detail", "noise"]);
    assert!(matches!(face.params[1].kind, ParamKind::Int { default: 6, min: 1, max: 8 }));
    assert!(matches!(face.params[2].kind, ParamKind::Enum { default: "gradient_2d", .. }));
    assert_eq!(face.outputs.len(), 1);
}

#[test]
fn a_muted_instance_passes_its_first_input_through() {
    let text = |muted: bool| {
        format!(
            r#"(version: 2, nodes: {{
                "c": (type: "color", params: {{"color": [0.1, 0.7, 0.2, 1.0]}}),
                "w": (type: "subgraph", graph: Library("brick_wall"), inputs: {{"brick_color": "c"}}, muted: {muted}),
                "out": (type: "output", inputs: {{"base_color": "w"}}),
            }})"#
        )
    };
    let muted = pixels(&text(true));
    let plain = r#"(version: 2, nodes: {
        "c": (type: "color", params: {"color": [0.1, 0.7, 0.2, 1.0]}),
        "out": (type: "output", inputs: {"base_color": "c"}),
    })"#;
    assert_eq!(muted, pixels(plain), "the colour passes through");
    assert_ne!(pixels(&text(false))[0], muted[0]);
}

#[test]
fn a_subgraph_file_bakes_on_its_own_through_its_outputs() {
    for name in ["brick_wall", "rust_layer", "wood_planks", "tiled_floor"] {
        let path = common::root().join(format!("graphs/library/{name}.ron"));
        let graph = patina_core::file::load(&path).unwrap();
        let cx = Context { dir: path.parent(), ..Default::default() };
        let program = compile_in(&graph, &cx).unwrap_or_else(|d| panic!("{name}: {d:?}"));
        assert!(program.warnings.is_empty(), "{name}: {:?}", program.warnings);
        assert!(!graph.doc.is_empty(), "{name} has a doc for the add menu");
        let node = Node { kind: "subgraph".into(), graph: Some(GraphRef::Library(name.into())), ..Node::default() };
        let face = interface(&node, &graph, &cx).unwrap();
        assert!(face.params.len() >= 4, "{name} exposes parameters");
    }
}

#[test]
fn files_referenced_by_path_resolve_beside_the_graph_file() {
    let dir = std::env::temp_dir().join(format!("patina-subgraph-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    std::fs::write(
        dir.join("parts/ring.ron"),
        r#"(version: 2, nodes: {
            "r": (type: "rings", params: {"frequency": 3.0}),
            "pic": (type: "image", params: {"file": "photo.png"}),
            "v": (type: "graph_output", inputs: {"value": "r"}),
        })"#,
    )
    .unwrap();
    let graph = from_str(
        r#"(version: 2, nodes: {"a": (type: "subgraph", graph: File("parts/ring.ron")), "out": (type: "output", inputs: {"height": "a"})})"#,
        "main.ron",
    )
    .unwrap();
    let cx = Context { dir: Some(&dir), ..Default::default() };
    let program = compile_in(&graph, &cx).unwrap();
    assert!(program.index.contains_key("a/r"));
    // Its own files are read from its own folder.
    let flat = patina_core::subgraph::flatten(&graph, &cx).unwrap();
    let file = &flat.graph.nodes["a/pic"].params["file"];
    assert_eq!(file, &patina_core::graph::ParamValue::Text(dir.join("parts/photo.png").display().to_string()));
    // Saved again, the file keeps the reference, not the flattened nodes.
    let text = patina_core::file::to_string(&graph);
    assert!(text.contains(r#"graph: File("parts/ring.ron")"#), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn bake_graph(graph: &patina_core::graph::Graph, cx: &Context) -> Vec<Vec<f32>> {
    let mut program = compile_in(graph, cx).unwrap_or_else(|d| panic!("{d:?}"));
    let env = patina_core::buffer::BufferEnv::new(common::cache()).with_limits(64, 40);
    program.prepare_buffers(&env, None).unwrap();
    bake(&program, 40, 40, &Channel::ALL, &|_, _| {}, &|| false).unwrap().into_iter().map(|i| i.data).collect()
}

#[test]
fn grouping_and_ungrouping_keep_the_texture() {
    let path = common::root().join("graphs/wood.ron");
    let mut graph = patina_core::file::load(&path).unwrap();
    let cx = Context { dir: path.parent(), ..Default::default() };
    let before = bake_graph(&graph, &cx);
    let picked = ["grain", "rings", "bent", "plank", "fibres"].map(String::from).into();
    let inst = patina_core::grouping::group(&mut graph, &picked, &cx).unwrap();
    assert_eq!(inst, "group");
    assert!(!graph.nodes.contains_key("bent") && graph.subgraphs.contains_key("group"));
    // `fibres` fed `streaked`, outside: it became an output; the two consumers of `plank`
    // read one output.
    let face = interface(&graph.nodes[&inst], &graph, &cx).unwrap();
    let outs: Vec<&str> = face.outputs.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(outs, ["fibres_unsigned", "plank_value"]);
    assert_eq!(bake_graph(&graph, &cx), before, "grouping changed the texture");
    // The file keeps it: saved and loaded, it is the same graph.
    let text = patina_core::file::to_string(&graph);
    assert_eq!(from_str(&text, "grouped").unwrap(), graph);

    let back = patina_core::grouping::ungroup(&mut graph, &inst, &cx).unwrap();
    assert_eq!(back.len(), 5);
    assert_eq!(bake_graph(&graph, &cx), before, "ungrouping changed the texture");
}

#[test]
fn ungrouping_a_library_instance_keeps_its_parameters_seed_and_wires() {
    let path = common::root().join("graphs/brick_facade.ron");
    let mut graph = patina_core::file::load(&path).unwrap();
    let cx = Context { dir: path.parent(), ..Default::default() };
    let before = bake_graph(&graph, &cx);
    let added = patina_core::grouping::ungroup(&mut graph, "wall", &cx).unwrap();
    assert!(added.len() > 20);
    assert!(!graph.nodes.values().any(|n| n.kind == "subgraph"));
    assert_eq!(bake_graph(&graph, &cx), before);
}
