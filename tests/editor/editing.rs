//! Editing as a user does: adding, wiring, undo and redo, files, the default picture, panning.

use crate::*;

#[test]
fn add_by_search_connect_edit_undo_redo_save_and_reopen() {
    let mut h = wood_editor();

    // Tab over empty canvas opens the add-node menu; type to search, Enter adds.
    search_menu(&mut h, "turbul");
    h.key_press(Key::Enter);
    steps(&mut h, 2);
    assert!(h.state().graph.nodes.contains_key("turbulence"), "nodes: {:?}", h.state().graph.nodes.keys());
    assert_eq!(h.state().canvas.selection, BTreeSet::from(["turbulence".to_string()]));

    // Drag a wire from its output to the output node's height.
    let from = h.state().canvas.port_pos(&h.state().graph, "turbulence", true, "value").unwrap();
    let to = h.state().canvas.port_pos(&h.state().graph, "out", false, "height").unwrap();
    drag(&mut h, from, to);
    assert_eq!(h.state().graph.nodes["out"].inputs["height"], Source::port("turbulence", "value"));

    // A wire that would close a cycle is refused, with the reason on screen.
    let from = h.state().canvas.port_pos(&h.state().graph, "ring_tone", true, "value").unwrap();
    let to = h.state().canvas.port_pos(&h.state().graph, "bent", false, "offset").unwrap();
    drag(&mut h, from, to);
    let toast = h.state().canvas.toast.clone().map(|t| t.0).unwrap_or_default();
    assert!(toast.contains("cycle"), "toast: {toast:?}");
    assert_eq!(h.state().graph.nodes["bent"].inputs["offset"], Source::node("grain"));

    // Change a parameter in the inspector: the smoothing combo box.
    let select_at = h.state().canvas.node_rect(&h.state().graph, "turbulence").unwrap().min + Vec2::new(20.0, 8.0);
    h.hover_at(select_at);
    h.step();
    h.drag_at(select_at);
    h.step();
    h.drop_at(select_at);
    steps(&mut h, 2);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "smoothing").click();
    steps(&mut h, 2);
    h.get_by_label("septic").click();
    steps(&mut h, 3);
    let smoothing = |e: &Editor| e.graph.nodes["turbulence"].params["smoothing"].clone();
    assert_eq!(smoothing(h.state()), patina::graph::ParamValue::Text("septic".into()));

    // Undo, redo.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 2);
    assert_eq!(smoothing(h.state()), patina::graph::ParamValue::Text("quintic".into()));
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    steps(&mut h, 2);
    assert_eq!(smoothing(h.state()), patina::graph::ParamValue::Text("septic".into()));

    // Save with Ctrl+S (to the document's path), then reopen in a fresh editor.
    let dir = std::env::temp_dir().join(format!("patina-editor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("edited.ron");
    h.state_mut().path = Some(path.clone());
    assert!(h.state().is_dirty() && h.state().title().starts_with("● "));
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    steps(&mut h, 2);
    assert!(!h.state().is_dirty(), "{}", h.state().status);
    assert_eq!(h.state().title(), "edited.ron — Patina");
    let mut reopened = Editor::with_default_graph();
    reopened.open_path(&path).unwrap();
    assert_eq!(reopened.graph, h.state().graph);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_file_that_fails_to_load_leaves_the_graph_untouched() {
    isolate();
    let mut e = Editor::with_default_graph();
    let before = e.graph.clone();
    let broken = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken/syntax.ron");
    let err = e.open_path(&broken).unwrap_err();
    assert!(err.contains("syntax.ron:6:"), "{err}");
    assert_eq!(e.graph, before);
    assert!(e.file_error.as_deref().is_some_and(|m| m.contains("syntax.ron:6:")), "no banner");

    // Started on a broken file: an empty untitled graph, never the wood example, and the
    // reason in red over the canvas, naming the file, line and column.
    let mut h = harness(Editor::open_or_empty(&broken), false);
    steps(&mut h, 3);
    assert_eq!(h.state().graph.nodes.len(), 1, "not an empty graph: {:?}", h.state().graph.nodes.keys());
    assert!(h.state().path.is_none());
    assert!(h.query_by_label_contains("syntax.ron:6:").is_some(), "the error is not on screen");
    h.get_by_label("Dismiss").click();
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("syntax.ron:6:").is_none());
}

#[test]
fn status_messages_fade() {
    isolate();
    let mut h = harness(Editor::with_default_graph(), false);
    h.state_mut().show_timings = false;
    h.state_mut().set_status("Saved somewhere".into());
    steps(&mut h, 2);
    assert!(h.query_by_label("Saved somewhere").is_some());
    // Each step is a quarter of a second of the harness's clock.
    steps(&mut h, 30);
    assert!(h.query_by_label("Saved somewhere").is_none(), "the old message stays");
}

#[test]
fn opening_over_unsaved_changes_asks_first() {
    isolate();
    let mut e = Editor::with_default_graph();
    edit::add_node(&mut e.graph, "checker", Position::default());
    let other = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/checker.ron");
    e.guarded(patina::editor::Guarded::Open(other.clone()));
    assert_eq!(e.pending, Some(patina::editor::Guarded::Open(other)), "the open waits for an answer");
    assert!(e.graph.nodes.contains_key("checker"), "nothing was lost");
    assert!(!e.close_allowed());
}

#[test]
fn a_drag_is_one_undo_step() {
    isolate();
    let g0 = Graph::default();
    let mut history = History::new(&g0);
    let mut g = g0.clone();
    for k in 0..50 {
        g.layout.nodes.insert("n".into(), Position { x: k as f32, y: 0.0 });
        history.update(&g, true);
    }
    history.update(&g, false);
    assert_eq!(history.undo_len(), 1);
    assert_eq!(history.undo(&g), Some(g0));
}

#[test]
fn edits_duplicate_copy_paste_delete_and_refuse_bad_wires() {
    isolate();
    let mut g = patina::file::from_str(patina::editor::DEFAULT_GRAPH, "default").unwrap();
    // Type mismatch: a vector into a scalar input.
    edit::add_node(&mut g, "position", Position::default());
    let err = edit::connect(&mut g, Source::port("position", "point"), "ring_tone", "t").unwrap_err();
    assert!(err.contains("takes a scalar"), "{err}");
    // Duplicate keeps internal wires and gives fresh ids.
    let pair: BTreeSet<String> = ["grain".to_string(), "bent".to_string()].into();
    let copies = edit::duplicate(&mut g, &pair);
    assert_eq!(copies.len(), 2);
    let bent2 = copies.iter().find(|id| g.nodes[*id].kind == "warp").unwrap();
    let grain2 = copies.iter().find(|id| g.nodes[*id].kind == "turbulence").unwrap();
    assert_eq!(g.nodes[bent2].inputs["offset"], Source::node(grain2));
    // Copy as text, paste into another graph.
    let text = edit::copy_text(&g, &pair);
    let mut other = Graph::default();
    let pasted = edit::paste_text(&mut other, &text, Position { x: 10.0, y: 10.0 }).unwrap();
    assert_eq!(pasted.len(), 2);
    assert!(edit::paste_text(&mut other, "not a graph", Position::default()).is_err());
    // Deleting removes the wires that read from the deleted nodes.
    edit::delete_nodes(&mut g, &["grain".to_string()].into());
    assert!(!g.nodes["bent"].inputs.contains_key("offset"));
}

#[test]
fn default_graph_snapshot_with_the_wgpu_renderer() {
    isolate();
    if patina::gpu::Gpu::new().is_err() {
        assert!(std::env::var_os("CI").is_none(), "CI must have a GPU adapter (lavapipe)");
        eprintln!("skipping the wgpu snapshot: no adapter");
        return;
    }
    let mut h = harness(Editor::with_default_graph(), true);
    h.state_mut().show_timings = false;
    step_until(&mut h, "the first previews", Editor::previews_ready);
    steps(&mut h, 3);
    h.snapshot("default_graph");
}

#[test]
fn space_alone_opens_the_menu_and_space_drag_pans() {
    isolate();
    let mut h = harness(Editor::with_default_graph(), false);
    steps(&mut h, 3);
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.step();
    h.key_press(Key::Space);
    steps(&mut h, 2);
    assert!(h.state().canvas.menu.is_some(), "Space opens the add-node menu");
    h.key_press(Key::Escape);
    steps(&mut h, 2);
    assert!(h.state().canvas.menu.is_none(), "Escape closes it");

    let pan = h.state().canvas.transform.translation;
    h.key_down(Key::Space);
    h.step();
    drag(&mut h, empty, empty + Vec2::new(120.0, 40.0));
    h.key_up(Key::Space);
    steps(&mut h, 2);
    assert!(h.state().canvas.menu.is_none(), "a Space drag pans without opening the menu");
    assert!(
        (h.state().canvas.transform.translation - pan - Vec2::new(120.0, 40.0)).length() < 1.0,
        "pan moved by {:?}",
        h.state().canvas.transform.translation - pan
    );
}
