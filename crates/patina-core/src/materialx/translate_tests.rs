//! Tests of the MaterialX translation: modes, refusals, images, a registry sweep, the docs' table.

use super::*;
use crate::graph::{Graph, Node, Source};

/// A node of a test graph: its id, type and wires (input, source node).
type TestNode<'a> = (&'a str, &'a str, &'a [(&'a str, &'a str)]);

fn graph(nodes: &[TestNode<'_>]) -> Program {
    let mut g = Graph::default();
    for (id, kind, inputs) in nodes {
        let mut node = Node { kind: kind.to_string(), ..Node::default() };
        for (input, from) in *inputs {
            node.inputs.insert(input.to_string(), Source::node(from));
        }
        g.nodes.insert(id.to_string(), node);
    }
    crate::compile::compile(&g).expect("a valid graph")
}

#[test]
fn hybrid_bakes_noise_and_translates_the_ramp_procedural_translates_both() {
    let p = graph(&[
        ("noise", "fbm", &[]),
        ("ramp", "color_ramp", &[("value", "noise")]),
        ("half", "math", &[("a", "noise")]),
        ("out", "output", &[("base_color", "ramp"), ("roughness", "half")]),
    ]);
    let (hybrid, names) = translate(&p, Mode::Hybrid, "g", &[0, 2], &BTreeMap::new()).unwrap();
    assert_eq!(hybrid.images.len(), 1, "the fBm, baked once though read twice");
    assert_eq!(hybrid.images[0].file, "g_node_noise_value.png");
    assert!(hybrid.xml.contains("<tiledimage") && hybrid.xml.contains("<mix") && !hybrid.xml.contains("fractal3d"));
    assert!(names.iter().all(|n| hybrid.xml.contains(&format!(r#"name="{n}""#))), "{names:?}");
    let (procedural, _) = translate(&p, Mode::Procedural, "g", &[0, 2], &BTreeMap::new()).unwrap();
    assert!(procedural.images.is_empty() && procedural.xml.contains("<fractal3d"));
}

#[test]
fn procedural_refuses_a_node_without_counterpart_and_names_it() {
    let p = graph(&[("wall", "bricks", &[]), ("out", "output", &[("roughness", "wall")])]);
    let e = translate(&p, Mode::Procedural, "g", &[2], &BTreeMap::new()).unwrap_err();
    assert_eq!(e, NoCounterpart { node: "wall".into(), kind: "bricks" });
    assert!(e.to_string().contains("--materialx hybrid"), "{e}");
}

#[test]
fn every_translated_node_kind_translates_on_every_output() {
    // A registry sweep: each node with a counterpart, alone, on each of its outputs.
    let mut translated = 0;
    for def in crate::nodes::REGISTRY.iter().filter(|d| !matches!(fidelity(d.id), Fidelity::Baked)) {
        for (k, output) in def.outputs.iter().enumerate() {
            let mut g = Graph::default();
            g.nodes.insert("n".into(), Node { kind: def.id.into(), ..Node::default() });
            let mut out = Node { kind: "output".into(), ..Node::default() };
            let from = if k == 0 { Source::node("n") } else { Source::port("n", output.name) };
            out.inputs.insert("base_color".into(), from);
            g.nodes.insert("out".into(), out);
            let Ok(p) = crate::compile::compile(&g) else { continue };
            if !counterpart(&p.nodes[p.index["n"]]) {
                continue;
            }
            let (t, names) = translate(&p, Mode::Procedural, "g", &[0], &BTreeMap::new()).unwrap();
            assert!(t.images.is_empty(), "{}: nothing baked", def.id);
            assert!(t.xml.contains(&format!(r#"name="{}""#, names[0])), "{} output {}: {}", def.id, output.name, t.xml);
            translated += 1;
        }
    }
    assert!(translated >= 20, "only {translated} outputs compiled alone");
}

#[test]
fn the_docs_list_every_node() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/materialx.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (start, end) = ("<!-- nodes: made by materialx::translate::node_table -->\n", "<!-- /nodes -->");
    let (a, b) = (text.find(start).expect("the start marker") + start.len(), text.find(end).expect("the end marker"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, format!("{}{}{}", &text[..a], node_table(), &text[b..])).expect("docs written");
        return;
    }
    assert_eq!(text[a..b], node_table(), "docs/materialx.md: rerun with UPDATE_SNAPSHOTS=1");
}

#[test]
fn an_image_is_scaled_into_the_unit_range_and_back() {
    let p = graph(&[("cells", "voronoi", &[]), ("out", "output", &[("roughness", "cells")])]);
    let (mut t, _) = translate(&p, Mode::Hybrid, "g", &[2], &BTreeMap::new()).unwrap();
    let mut data = vec![-2.0, 0.0, 2.0];
    finish(&mut t, 0, &mut data);
    assert_eq!(data, [0.0, 0.5, 1.0]);
    assert!(t.xml.contains(r#"value="4.0""#) && t.xml.contains(r#"value="-2.0""#) && !t.xml.contains('@'), "{}", t.xml);
}

#[test]
fn exposed_parameters_of_translated_nodes_become_interface_inputs() {
    let mut g = Graph::default();
    let mut edge = Node { kind: "smoothstep".into(), ..Node::default() };
    edge.params.insert("edge1".into(), crate::graph::ParamValue::Float(0.25));
    edge.inputs.insert("value".into(), Source::port("uv", "u"));
    g.nodes.insert("uv".into(), Node { kind: "uv".into(), ..Node::default() });
    g.nodes.insert("edge".into(), edge);
    g.nodes.insert("grain".into(), Node { kind: "value_noise".into(), ..Node::default() });
    let mut out = Node { kind: "output".into(), ..Node::default() };
    out.inputs.insert("roughness".into(), Source::node("edge"));
    out.inputs.insert("metallic".into(), Source::node("grain"));
    g.nodes.insert("out".into(), out);
    let bind = |b: &str| crate::graph::Exposed { doc: "How wide.".into(), bind: vec![b.into()], ..Default::default() };
    let exposed: BTreeMap<String, Exposed> =
        [("width".to_string(), bind("edge.edge1")), ("grain size".to_string(), bind("grain.frequency"))].into();
    let p = crate::compile::compile(&g).expect("a valid graph");
    let (t, _) = translate(&p, Mode::Hybrid, "g", &[2, 3], &exposed).unwrap();
    // The smoothstep's edge reads the interface; the baked noise's frequency is in its image.
    assert_eq!(
        t.interface,
        [Interface { name: "width".into(), ty: "float", value: "0.25".into(), doc: "How wide.".into() }]
    );
    assert!(t.xml.contains(r#"interfacename="width""#), "{}", t.xml);
    assert!(!t.xml.contains("grain_size"), "{}", t.xml);
}

#[test]
fn a_transform_of_a_baked_node_is_baked_whole_and_of_a_translated_one_translated() {
    // Of bricks (baked): the transform's own image, nothing of the attempt left behind.
    let p = graph(&[
        ("wall", "bricks", &[]),
        ("turned", "transform", &[("source", "wall")]),
        ("out", "output", &[("roughness", "turned")]),
    ]);
    let (t, _) = translate(&p, Mode::Hybrid, "g", &[2], &BTreeMap::new()).unwrap();
    assert_eq!(t.images.iter().map(|i| i.file.as_str()).collect::<Vec<_>>(), ["g_node_turned_value.png"]);
    assert!(!t.xml.contains("dotproduct"), "{}", t.xml);
    let e = translate(&p, Mode::Procedural, "g", &[2], &BTreeMap::new()).unwrap_err();
    assert_eq!(e.node, "wall", "procedural mode names the node that blocks it");
    // Of a checker: the moved point, read by the checker.
    let p = graph(&[
        ("board", "checker", &[]),
        ("turned", "transform", &[("source", "board")]),
        ("out", "output", &[("base_color", "turned")]),
    ]);
    let (t, _) = translate(&p, Mode::Procedural, "g", &[0], &BTreeMap::new()).unwrap();
    assert!(t.images.is_empty() && t.xml.matches("<dotproduct").count() == 3, "{}", t.xml);
}

/// The nodes `xml` reads (`nodename`) that it does not define.
fn dangling(xml: &str) -> Vec<String> {
    let names: Vec<&str> = xml.split(r#" name=""#).skip(1).filter_map(|s| s.split('"').next()).collect();
    let read = xml.split(r#"nodename=""#).skip(1).filter_map(|s| s.split('"').next());
    read.filter(|r| !names.contains(r)).map(str::to_string).collect()
}

#[test]
fn a_warp_baked_whole_forgets_what_its_attempt_wrote_and_read() {
    // The warp's offset is translated inside the attempt, which fails at the bricks (baked);
    // the mix reads the same offset afterwards, and must not read the nodes taken back.
    let p = graph(&[
        ("t", "checker", &[]),
        ("k", "math", &[("a", "t")]),
        ("b", "bricks", &[]),
        ("w", "warp", &[("source", "b"), ("offset", "k")]),
        ("m", "mix", &[("a", "w"), ("t", "k")]),
        ("out", "output", &[("base_color", "m")]),
    ]);
    let (t, _) = translate(&p, Mode::Hybrid, "g", &[0], &BTreeMap::new()).unwrap();
    assert_eq!(t.images.len(), 1, "the warp, baked whole");
    assert_eq!(dangling(&t.xml), Vec::<String>::new(), "{}", t.xml);
}
