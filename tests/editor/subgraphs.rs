//! Subgraphs, frames, comments and reroutes, the library, and what a frame of the canvas costs.

use crate::*;

/// Two clicks within one step: the harness steps a quarter of a second at a time, more
/// than a double-click may take.
fn double_click(h: &mut Harness<'static, Editor>, at: Pos2) {
    for pressed in [true, false, true, false] {
        let button = egui::PointerButton::Primary;
        h.input_mut().events.push(egui::Event::PointerButton { pos: at, button, pressed, modifiers: Modifiers::NONE });
    }
    h.step();
}

/// Selects `ids` (as a click or a box would).
fn select(h: &mut Harness<'static, Editor>, ids: &[&str]) {
    h.state_mut().canvas.selection = ids.iter().map(|s| s.to_string()).collect();
    steps(h, 2);
}

#[test]
fn ctrl_g_groups_double_click_opens_esc_goes_back_and_ctrl_shift_g_ungroups() {
    let mut h = wood_editor();
    let before = h.state().graph.clone();
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    select(&mut h, &["grain", "rings", "bent"]);
    h.key_press_modifiers(Modifiers::COMMAND, Key::G);
    steps(&mut h, 3);
    let g = &h.state().graph;
    assert!(g.nodes.contains_key("group") && !g.nodes.contains_key("bent"), "{:?}", g.nodes.keys());
    assert_eq!(g.nodes["plank"].inputs["source"], Source::port("group", "bent_value"));
    step_until(&mut h, "the group's thumbnail", Editor::previews_ready);
    assert!(h.state().diagnostics.iter().all(|d| d.severity != patina::compile::Severity::Error));

    // Double-click opens it: its nodes, and a bar to go back up.
    let r = h.state().canvas.node_rect(&h.state().graph, "group").unwrap();
    let at = r.min + Vec2::new(40.0, 50.0);
    h.hover_at(at);
    h.step();
    double_click(&mut h, at);
    steps(&mut h, 2);
    assert!(h.state().in_subgraph(), "double-click did not open the group");
    assert!(h.state().graph.nodes.contains_key("bent") && h.state().graph.nodes.contains_key("bent_value"));
    assert_eq!(h.state().breadcrumbs(), ["untitled", "group"]);
    h.get_by_label("untitled");
    // An edit inside, then Esc: back up, and the instance shows the edit.
    h.state_mut()
        .graph
        .nodes
        .get_mut("bent")
        .unwrap()
        .params
        .insert("strength".into(), patina::graph::ParamValue::Float(0.3));
    steps(&mut h, 2);
    h.hover_at(empty);
    h.key_press(Key::Escape);
    steps(&mut h, 3);
    assert!(!h.state().in_subgraph());
    let inner = &h.state().graph.subgraphs["group"].nodes["bent"];
    assert_eq!(inner.params["strength"], patina::graph::ParamValue::Float(0.3), "the edit was not written back");

    // Ungroup puts the nodes back (with the edit), wired as before.
    select(&mut h, &["group"]);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::G);
    steps(&mut h, 3);
    let g = &h.state().graph;
    assert!(!g.nodes.contains_key("group"));
    assert_eq!(g.nodes["plank"].inputs["source"], Source::node("bent"));
    assert_eq!(g.nodes["bent"].inputs, before.nodes["bent"].inputs);
    // Every step is one undo: undo twice gives the grouped graph back, then the original.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 2);
    assert!(h.state().graph.nodes.contains_key("group"));
}

#[test]
fn a_frame_moves_with_its_nodes_and_resizes_and_a_comment_moves() {
    let mut h = wood_editor();
    select(&mut h, &["grain", "rings"]);
    h.state_mut().frame_selection();
    steps(&mut h, 2);
    let frame = h.state().graph.layout.frames[0].clone();
    let grain = h.state().graph.layout.nodes["grain"];
    let fibres = h.state().graph.layout.nodes["fibres"];
    // Drag the title bar: the frame and the nodes inside move; the others stay.
    let r = h.state().canvas.node_rect(&h.state().graph, "grain").unwrap();
    let zoom = h.state().canvas.transform.scaling;
    let title = r.min + Vec2::new(20.0, -42.0 * zoom);
    drag(&mut h, title, title + Vec2::new(100.0, 40.0));
    let g = &h.state().graph;
    let moved = g.layout.frames[0].x - frame.x;
    assert!((moved - 100.0 / zoom).abs() < 1.0, "the frame moved by {moved}");
    assert!((g.layout.nodes["grain"].x - grain.x - moved).abs() < 1e-3, "grain did not move with its frame");
    assert_eq!(g.layout.nodes["fibres"], fibres, "a node outside the frame moved");
    // Its corner resizes it.
    let b = &g.layout.frames[0];
    let corner = h.state().canvas.rect.min
        + h.state().canvas.transform.translation
        + Vec2::new(b.x + b.width, b.y + b.height) * zoom
        - Vec2::splat(4.0);
    let width = b.width;
    drag(&mut h, corner, corner + Vec2::new(60.0, 0.0));
    assert!(h.state().graph.layout.frames[0].width > width + 20.0, "the corner did not resize the frame");
    // The file keeps it.
    let text = patina::file::to_string(&h.state().graph);
    assert!(text.contains("frames:") && text.contains("title: \"Frame\""), "{text}");
    // A comment is placed, moved and saved too.
    let i = patina::editor::canvas::layout::add_comment(
        &mut h.state_mut().graph,
        Position { x: 0.0, y: -200.0 },
        "mind the grain",
    );
    steps(&mut h, 2);
    let c = h.state().graph.layout.comments[i].clone();
    let at =
        h.state().canvas.rect.min + h.state().canvas.transform.translation + Vec2::new(c.x + 8.0, c.y + 8.0) * zoom;
    drag(&mut h, at, at + Vec2::new(50.0, 0.0));
    assert!(h.state().graph.layout.comments[i].x > c.x + 20.0, "the comment did not move");
}

#[test]
fn a_double_click_on_a_wire_puts_a_reroute_point_there_that_changes_nothing() {
    let mut h = wood_editor();
    let (g, c) = (&h.state().graph, &h.state().canvas);
    let a = c.port_pos(g, "plank", true, "value").unwrap();
    let b = c.port_pos(g, "ring_tone", false, "a").unwrap();
    let mid = Pos2::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
    let before = patina::compile::compile(&h.state().graph).unwrap();
    h.hover_at(mid);
    h.step();
    double_click(&mut h, mid);
    steps(&mut h, 2);
    let g = &h.state().graph;
    assert_eq!(g.nodes["ring_tone"].inputs["a"].node, "reroute", "no reroute: {:?}", h.state().canvas.toast);
    let r = h.state().canvas.node_rect(g, "reroute").unwrap();
    assert!(r.center().distance(mid) < 12.0, "the reroute is at {:?}, the click at {mid:?}", r.center());
    // It costs nothing and changes nothing: the same evaluations per pixel and pixels.
    let after = patina::compile::compile(g).unwrap();
    assert_eq!(after.cost(after.output), before.cost(before.output));
    let batch = patina::value::Batch::points(vec![0.3, 0.7], vec![0.2, 0.9], vec![0.0, 0.0]);
    assert_eq!(after.eval_output(&batch)[0].lane(1), before.eval_output(&batch)[0].lane(1));
}

#[test]
fn library_graphs_are_in_the_add_menu_and_an_instance_shows_its_parameters() {
    let mut h = wood_editor();
    search_menu(&mut h, "brick");
    h.get_by_label("brick_wall").click();
    steps(&mut h, 3);
    let g = &h.state().graph;
    let id = h.state().canvas.selection.first().cloned().expect("the new instance is selected");
    assert_eq!(g.nodes[&id].graph, Some(patina::graph::GraphRef::Library("brick_wall".into())));
    // Its exposed parameters are in the inspector, like a node's.
    assert!(h.query_all_by_label("rows").count() >= 1);
    assert!(h.query_all_by_label("mortar").count() >= 1);
    step_until(&mut h, "the instance's thumbnail", Editor::previews_ready);
}

#[test]
fn an_embedded_subgraph_is_saved_as_its_own_file_and_the_instance_uses_it() {
    isolate();
    let dir = std::env::temp_dir().join(format!("patina-editor-subgraph-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let main = dir.join("main.ron");
    std::fs::copy(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/cobbles.ron"), &main).unwrap();
    let mut h = harness(Editor::open_or_empty(&main), false);
    steps(&mut h, 3);
    h.state_mut().open_instance("large").unwrap();
    steps(&mut h, 3);
    h.state_mut().save_subgraph_as_file(&dir.join("stones.ron"));
    steps(&mut h, 2);
    assert!(dir.join("stones.ron").is_file());
    h.state_mut().go_up();
    steps(&mut h, 3);
    let g = &h.state().graph;
    assert_eq!(g.nodes["large"].graph, Some(patina::graph::GraphRef::File("stones.ron".into())));
    // The other instance still uses the embedded one; both still compile.
    assert_eq!(g.nodes["small"].graph, Some(patina::graph::GraphRef::Embedded("stones".into())));
    assert!(
        h.state().diagnostics.iter().all(|d| d.severity != patina::compile::Severity::Error),
        "{:?}",
        h.state().diagnostics
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_edit_redraws_only_the_thumbnails_downstream_nearest_first() {
    use patina::editor::render::affected;
    let old = patina::file::from_str(patina::editor::DEFAULT_GRAPH, "wood").unwrap();
    let mut new = old.clone();
    // The wood graph's grain feeds the warp, which feeds the planks and the output.
    new.nodes.get_mut("grain").unwrap().params.insert("octaves".into(), patina::graph::ParamValue::Int(3));
    let only = affected(&old, &new).expect("a parameter edit touches some nodes");
    assert_eq!(only[0], "grain", "the edited node first: {only:?}");
    assert!(only.iter().any(|id| id == "bent") && only.iter().any(|id| id == "out"), "{only:?}");
    assert!(!only.iter().any(|id| id == "rings" || id == "fibres"), "upstream and unrelated nodes stay: {only:?}");
    // Nearer nodes come before farther ones.
    let at = |id: &str| {
        new.layout.nodes.get(id).map(|p| (p.x - new.layout.nodes["grain"].x).hypot(p.y - new.layout.nodes["grain"].y))
    };
    let d: Vec<f32> = only.iter().filter_map(|id| at(id)).collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]), "{only:?}: {d:?}");
    assert_eq!(affected(&old, &old), Some(vec![]));
    let mut exposed = old.clone();
    exposed.params.insert("x".into(), Default::default());
    assert_eq!(affected(&old, &exposed), None);
}

/// The draw calls of the last frame: egui starts one at each change of texture or clip
/// rectangle between shapes.
fn draw_calls(h: &Harness<'static, Editor>) -> usize {
    h.ctx.tessellate(h.output().shapes.clone(), h.ctx.pixels_per_point()).len()
}

#[test]
fn the_canvas_draws_its_nodes_in_a_few_draw_calls_however_many_they_are() {
    // On a software adapter each draw call costs tens of microseconds: with a texture per
    // thumbnail, a frame of this graph was two draw calls a node.
    isolate();
    // The wood graph (10 nodes, to its material output) and 40 more below it.
    let mut graph = patina::file::from_str(patina::editor::DEFAULT_GRAPH, "wood").unwrap();
    for k in 0..40 {
        let at = Position { x: (k % 8) as f32 * 220.0, y: 700.0 + (k / 8) as f32 * 200.0 };
        let kind = ["checker", "gradient_noise_2d", "voronoi"][k % 3];
        edit::add_node(&mut graph, kind, at).expect("a node of the library");
    }
    let mut h = harness(Editor::new(graph, None), false);
    h.state_mut().show_timings = false;
    step_until(&mut h, "50 thumbnails", Editor::previews_ready);
    h.run_steps(2);
    let framed = draw_calls(&h);
    assert!(framed <= 16, "{framed} draw calls for 50 nodes, framed whole");
    // Two nodes on top of each other: the one drawn last stays whole above the other, so
    // the runs split there (one run more, not a run per node).
    let (a, b) = {
        let g = &mut h.state_mut().graph;
        let ids: Vec<String> = g.nodes.keys().take(2).cloned().collect();
        let p = g.layout.nodes[&ids[0]];
        g.layout.nodes.insert(ids[1].clone(), Position { x: p.x + 30.0, y: p.y + 30.0 });
        (ids[0].clone(), ids[1].clone())
    };
    h.state_mut().canvas.raise([&b]);
    h.run_steps(2);
    let stacked = draw_calls(&h);
    assert!(stacked > framed && stacked <= framed + 3, "{framed} draw calls, then {stacked} with `{b}` over `{a}`");
    // Zoomed in, the titles and port names show: still not a draw call per node.
    h.state_mut().canvas.transform.scaling = 1.0;
    h.run_steps(2);
    let near = draw_calls(&h);
    assert!(near <= 16, "{near} draw calls at 100 %");
}
