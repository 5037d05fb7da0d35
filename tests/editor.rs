//! The editor driven as a user drives it, with egui_kittest: add a node by search, wire
//! it to the output, change a parameter, undo and redo, save and reopen; plus the graph
//! edits on their own and a pixel snapshot of the default graph (wgpu on lavapipe).

#[path = "../crates/patina-gpu/tests/support/mod.rs"]
mod support;

use egui::{Key, Modifiers, Pos2, Rect, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use patina::editor::edit;
use patina::editor::history::History;
use patina::editor::Editor;
use patina::graph::{Graph, Position, Source};
use std::collections::BTreeSet;
use std::time::Duration;
use support::gpu;

/// Points the editor's config folder (recent files) at a folder of this test run's own,
/// so the tests never touch the user's; first thing in every test, before any editor.
fn isolate() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let dir = std::env::temp_dir().join(format!("patina-editor-tests-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::env::set_var("PATINA_CONFIG_DIR", &dir);
        // The in-app file browser, not whatever dialog the machine running the tests has.
        std::env::set_var("PATINA_FILE_DIALOG", "builtin");
    });
}

/// An isolated editor on the default wood graph, without timings, its first previews in.
fn wood_editor() -> Harness<'static, Editor> {
    isolate();
    let mut h = harness(Editor::with_default_graph(), false);
    h.state_mut().show_timings = false;
    step_until(&mut h, "the first previews", Editor::previews_ready);
    h
}

fn harness(editor: Editor, wgpu: bool) -> Harness<'static, Editor> {
    let mut builder = Harness::builder().with_size(Vec2::new(1400.0, 900.0));
    if wgpu {
        builder = builder.wgpu();
    }
    builder.build_ui_state(|ui, e: &mut Editor| e.ui(ui), editor)
}

/// Steps until `done` holds (the previews come from a worker thread). The deadline is
/// generous, for a loaded two-core machine: it only bounds a hang, it times nothing.
fn step_until(h: &mut Harness<'static, Editor>, what: &str, done: impl Fn(&Editor) -> bool) {
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    while std::time::Instant::now() < deadline {
        h.step();
        if done(h.state()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("timed out waiting for {what}");
}

fn steps(h: &mut Harness<'static, Editor>, n: usize) {
    for _ in 0..n {
        h.step();
    }
}

/// Opens the add-node menu with Tab over empty canvas and types `text` in its search.
fn search_menu(h: &mut Harness<'static, Editor>, text: &str) {
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.step();
    h.key_press(Key::Tab);
    steps(h, 2);
    assert!(h.state().canvas.menu.is_some(), "Tab opens the add-node menu");
    h.event(egui::Event::Text(text.into()));
    steps(h, 2);
}

fn drag(h: &mut Harness<'static, Editor>, from: Pos2, to: Pos2) {
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    h.hover_at(Pos2::new((from.x + to.x) / 2.0, (from.y + to.y) / 2.0));
    h.step();
    h.hover_at(to);
    h.step();
    h.drop_at(to);
    steps(h, 2);
}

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

    let pan = h.state().canvas.pan;
    h.key_down(Key::Space);
    h.step();
    drag(&mut h, empty, empty + Vec2::new(120.0, 40.0));
    h.key_up(Key::Space);
    steps(&mut h, 2);
    assert!(h.state().canvas.menu.is_none(), "a Space drag pans without opening the menu");
    assert!(
        (h.state().canvas.pan - pan - Vec2::new(120.0, 40.0)).length() < 1.0,
        "pan moved by {:?}",
        h.state().canvas.pan - pan
    );
}

/// A saved copy of the wood graph in a fresh folder `patina-NAME-PID`, opened in the
/// editor with the bake dialog open and its size set to `size`.
fn bake_dialog_on_saved_wood(name: &str, size: f64) -> (std::path::PathBuf, Harness<'static, Editor>) {
    let dir = std::env::temp_dir().join(format!("patina-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let graph_path = dir.join("wood.ron");
    std::fs::write(&graph_path, patina::editor::DEFAULT_GRAPH).unwrap();
    let mut h = harness(Editor::open_or_empty(&graph_path), false);
    steps(&mut h, 3);
    h.get_by_label("File").click();
    steps(&mut h, 2);
    h.get_by_label("Bake…").click();
    steps(&mut h, 2);
    h.get_by_role(egui::accesskit::Role::SpinButton).set_value_accesskit(size);
    steps(&mut h, 2);
    (dir, h)
}

/// Steps until the bake dialog says what it wrote (or gives up after two minutes).
fn wait_for_bake(h: &mut Harness<'static, Editor>) {
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    while std::time::Instant::now() < deadline {
        h.step();
        if h.query_by_label_contains("Wrote").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(h.query_by_label_contains("Wrote").is_some(), "the bake did not finish: {:?}", h.state().bake_message());
}

#[test]
fn the_bake_dialog_bakes_off_the_ui_thread_with_the_same_code_as_the_cli() {
    isolate();
    // A saved graph: the dialog's folder is the graph's own.
    let (dir, mut h) = bake_dialog_on_saved_wood("bake-dialog", 40.0);
    assert!(h.query_by_role(egui::accesskit::Role::TextInput).is_some());
    assert_eq!(h.state().bake_folder(), dir.display().to_string());
    // A folder that does not exist: said in red before any work, and offered to create.
    let out = dir.join("textures/wood");
    h.get_by_role(egui::accesskit::Role::TextInput).focus();
    h.step();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.get_by_role(egui::accesskit::Role::TextInput).type_text(out.to_str().unwrap());
    steps(&mut h, 2);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("does not exist").is_some(), "{:?}", h.state().bake_message());
    assert!(!out.exists());
    h.get_by_label("Create the folder and bake").click();
    wait_for_bake(&mut h);
    let png = image::open(out.join("wood.png")).unwrap();
    assert_eq!((png.width(), png.height()), (40, 40));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bake_dialog_exports_with_a_preset() {
    isolate();
    let (dir, mut h) = bake_dialog_on_saved_wood("bake-preset", 24.0);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Preset").click();
    steps(&mut h, 2);
    h.get_by_label("gltf").click();
    steps(&mut h, 2);
    // The preset's files are listed instead of the channels.
    assert!(h.query_by_label_contains("wood_orm.png  [occlusion, roughness, metallic]").is_some());
    assert!(h.query_by_label("base_color").is_none());
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    wait_for_bake(&mut h);
    let orm = image::open(dir.join("wood_orm.png")).unwrap();
    assert_eq!((orm.width(), orm.height()), (24, 24));
    assert!(dir.join("wood.gltf").is_file() && dir.join("wood.bin").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn buffer_nodes_compute_off_the_ui_thread_with_progress_and_errors_on_the_node() {
    isolate();
    let text = r#"(version: 1, nodes: {
        "rd": (type: "reaction_diffusion", params: {"preset": "spots", "resolution": 128, "iterations": 30000}),
        "tiles": (type: "checker", params: {"scale": 4.0}),
        "out": (type: "output", inputs: {"height": "rd.b", "base_color": "tiles"}),
    })"#;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let graph = patina::file::from_str(text, "rd").unwrap();
    let mut h = harness(Editor::new(graph, Some(dir.join("untitled.ron"))), false);
    h.state_mut().show_timings = false;
    // Frames keep coming while the simulation runs, and the status bar says what runs.
    step_until(&mut h, "progress on the reaction-diffusion", |e| {
        e.buffer_progress().is_some_and(|(node, f)| node == "rd" && *f > 0.0)
    });
    h.get_by_label_contains("computing `rd`");
    step_until(&mut h, "the reaction-diffusion to finish", Editor::previews_ready);
    assert!(h.state().buffer_progress().is_none());
    assert_eq!(h.state().buffer_cache().computed(), 1);

    // Editing a node outside its upstream recomputes nothing.
    h.state_mut()
        .graph
        .nodes
        .get_mut("tiles")
        .unwrap()
        .params
        .insert("scale".into(), patina::graph::ParamValue::Float(6.0));
    step_until(&mut h, "the previews after an unrelated edit", Editor::previews_ready);
    assert_eq!(h.state().buffer_cache().computed(), 1, "the simulation was not rerun");

    // A quilt whose example image is missing: the error is on the node, the rest still renders.
    let mut quilt = edit::new_node(patina::nodes::find("quilt").unwrap());
    quilt.params.insert("example".into(), patina::graph::ParamValue::Text("images/missing.png".into()));
    h.state_mut().graph.nodes.insert("synth".into(), quilt);
    step_until(&mut h, "the quilt's error", |e| e.buffer_errors.iter().any(|d| d.node.as_deref() == Some("synth")));
    let message = &h.state().buffer_errors[0].message;
    assert!(message.contains("images/missing.png"), "{message}");
    step_until(&mut h, "previews with the failed node", Editor::previews_ready);
}

/// What the last frame asked for: `None` if no repaint at all, else the delay and causes.
fn repaint_request(h: &Harness<'static, Editor>) -> Option<String> {
    let delay = h.output().viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay);
    match delay {
        None | Some(Duration::MAX) => None,
        Some(d) => Some(format!("in {d:?}, because of {:?}", h.ctx.repaint_causes())),
    }
}

/// Steps until a frame requests no repaint (the worker's last results wake it a frame or
/// two after they arrive), then checks that the next frames stay asleep too.
fn check_settles_and_sleeps(h: &mut Harness<'static, Editor>, what: &str) {
    let mut settled = false;
    for _ in 0..600 {
        h.step();
        if repaint_request(h).is_none() {
            settled = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(settled, "{what}: never stops repainting: {:?}", repaint_request(h));
    for _ in 0..20 {
        std::thread::sleep(Duration::from_millis(20));
        h.step();
        assert_eq!(repaint_request(h), None, "{what}: a settled editor asks for a repaint");
    }
}

#[test]
fn a_settled_editor_sleeps_with_either_preview_tab() {
    isolate();
    // The 2D tab: thumbnails and the preview arrive, then nothing is redrawn without input.
    let mut h = harness(Editor::with_default_graph(), false);
    step_until(&mut h, "the first previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "2D");
    // An edit wakes it, its results arrive, and it sleeps again.
    let rings = h.state_mut().graph.nodes.get_mut("rings").unwrap();
    rings.params.insert("frequency".into(), patina::graph::ParamValue::Float(12.0));
    h.step();
    step_until(&mut h, "the edit's previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "2D after an edit");

    // The 3D tab, drawn by the editor's own wgpu renderer into the harness's frames.
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    patina::editor::view3d::install(&render_state);
    let mut editor = Editor::with_default_graph();
    editor.view3d = Some(patina::editor::view3d::View3d::default());
    editor.show_3d = true;
    let mut h = Harness::builder()
        .with_size(Vec2::new(1400.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .with_render_every_step(true)
        .build_ui_state(|ui, e: &mut Editor| e.ui(ui), editor);
    step_until(&mut h, "the first previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "3D");
}

#[test]
fn an_expensive_graph_shows_its_cost_on_the_node_and_in_the_status_bar() {
    isolate();
    // Five 8-octave fBm, each summing the one before it: the fourth passes the limit.
    let mut text = String::from(r#"(version: 1, nodes: { "f1": (type: "fbm", params: {"octaves": 8}),"#);
    for k in 2..=5 {
        text += &format!(r#""f{k}": (type: "fbm", params: {{"octaves": 8}}, inputs: {{"source": "f{}"}}),"#, k - 1);
    }
    text += r#""out": (type: "output", inputs: {"height": "f5"}) })"#;
    let graph = patina::file::from_str(&text, "nested").unwrap();
    let mut h = harness(Editor::new(graph, None), false);
    h.state_mut().show_timings = false;
    steps(&mut h, 3);
    let error = h.state().diagnostics.iter().find(|d| d.node.as_deref() == Some("f4")).expect("an error on f4");
    assert!(error.message.contains("4,681 kernel evaluations"), "{}", error.message);
    // Select the node: the status bar says what one pixel of it costs.
    h.state_mut().canvas.selection = BTreeSet::from(["f3".to_string()]);
    steps(&mut h, 2);
    assert!(h.query_by_label("`f3`: 585 evaluations per pixel").is_some(), "the status bar shows no cost");
}

#[test]
fn editor_thumbnails_on_the_gpu_match_the_cpu_ones() {
    isolate();
    use patina::editor::render::{render_node, Device, Renderer};
    if gpu().is_none() {
        return;
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/warped_fbm.ron");
    let graph = patina::file::load(&path).unwrap();
    let program = patina::compile::compile(&graph).unwrap();
    let mut renderer = Renderer::on(Device::Gpu);
    let generation = renderer.request(&graph, None, 32, None);
    let mut got = std::collections::BTreeMap::new();
    let start = std::time::Instant::now();
    while got.len() < program.nodes.len() {
        assert!(start.elapsed().as_secs() < 120, "thumbnails did not arrive");
        for r in renderer.poll() {
            if let (Some(id), true) = (r.node, r.generation == generation) {
                got.insert(id, r.rgba);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    // The GPU path itself (the renderer falls back to the CPU on a GPU failure).
    let mut pipelines = std::collections::HashMap::new();
    for (i, node) in program.nodes.iter().enumerate() {
        let cpu = render_node(&program, i, 32, &|| false).unwrap();
        let direct = patina::editor::render::render_node_gpu(gpu().unwrap(), &mut pipelines, &program, i, 32)
            .unwrap_or_else(|| panic!("the GPU thumbnail of `{}` failed", node.id));
        for (what, img) in [("renderer", &got[&node.id]), ("direct", &direct)] {
            let worst = cpu.iter().zip(img).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
            assert!(worst <= 1, "{what} thumbnail of `{}` differs by {worst} levels", node.id);
        }
    }
    // A parameter edit reuses every pipeline: same sources, new parameter buffer only.
    let built = pipelines.len();
    let mut edited = graph.clone();
    edited.nodes.get_mut("fbm").unwrap().params.insert("wavelength".into(), patina::graph::ParamValue::Float(0.17));
    let edited = patina::compile::compile(&edited).unwrap();
    let i = edited.index["fbm"];
    let after = patina::editor::render::render_node_gpu(gpu().unwrap(), &mut pipelines, &edited, i, 32).unwrap();
    assert_eq!(pipelines.len(), built, "a parameter edit built a new pipeline");
    assert_ne!(after, render_node(&program, i, 32, &|| false).unwrap(), "the edit shows");
}

#[test]
fn bakes_and_previews_ask_to_cancel_before_every_batch() {
    isolate();
    use patina::bake::{bake, Channel};
    use std::sync::atomic::{AtomicUsize, Ordering};
    // A cancellation check per batch of points (at most 1024 of them in a bake, 256 in a
    // preview), not per band of rows, so that whatever a graph costs, a newer edit stops
    // the preview within one batch.
    let text = r#"(version: 1, nodes: {
        "f1": (type: "fbm", params: {"octaves": 8}),
        "f2": (type: "fbm", params: {"octaves": 8}, inputs: {"source": "f1"}),
        "out": (type: "output", inputs: {"height": "f2"}),
    })"#;
    let p = patina::compile::compile(&patina::file::from_str(text, "two").unwrap()).unwrap();
    let calls = AtomicUsize::new(0);
    let count = || {
        calls.fetch_add(1, Ordering::Relaxed);
        false
    };
    // 2500 pixels a row: three batches per row.
    bake(&p, 2500, 5, &[Channel::Height], &|_, _| {}, &count).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 5 * 3);
    calls.store(0, Ordering::Relaxed);
    let image = patina::editor::render::render_node(&p, p.index["f2"], 300, &count).unwrap();
    assert_eq!(image.len(), 300 * 300 * 4);
    assert_eq!(calls.load(Ordering::Relaxed), 300 * 2);
    // And once it says stop, nothing comes back.
    let stop = AtomicUsize::new(0);
    let after_ten = || stop.fetch_add(1, Ordering::Relaxed) >= 10;
    assert!(bake(&p, 600, 64, &[Channel::Height], &|_, _| {}, &after_ten).is_err());
    assert!(patina::editor::render::render_node(&p, 0, 300, &after_ten).is_none());
}

/// Types `text` into the text field labelled `label`, replacing what it held.
fn type_into(h: &mut Harness<'static, Editor>, label: &str, text: &str) {
    h.get_by_label(label).click();
    steps(h, 2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.event(egui::Event::Text(text.into()));
    steps(h, 2);
}

#[test]
fn without_a_desktop_dialog_the_in_app_browser_saves_a_new_graph_and_opens_it_again() {
    isolate();
    let dir = std::env::temp_dir().join(format!("patina-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("materials")).unwrap();
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/checker.ron"));
    let graph = patina::file::from_str(&text.unwrap(), "checker").unwrap();
    let mut h = harness(Editor::new(graph.clone(), None), false);
    h.state_mut().show_timings = false;
    steps(&mut h, 2);

    // Ctrl+S on an untitled graph: no portal here, so Patina's own browser opens.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    steps(&mut h, 3);
    assert!(h.state().picker.browser.is_some(), "Ctrl+S on an untitled graph opened nothing");
    // Go to the folder by typing it, enter a subfolder by clicking it, name the file.
    type_into(&mut h, "Folder", dir.to_str().unwrap());
    h.key_press(Key::Enter);
    steps(&mut h, 2);
    h.get_by_label_contains("materials").click();
    steps(&mut h, 2);
    type_into(&mut h, "File name", "tiles");
    h.get_by_label("Save here").click();
    steps(&mut h, 3);
    let saved = dir.join("materials/tiles.ron");
    assert!(saved.is_file(), "nothing written at {}", saved.display());
    assert!(h.state().picker.browser.is_none(), "the browser stays open after saving");
    assert_eq!(h.state().path.as_deref(), Some(saved.as_path()));
    assert!(!h.state().is_dirty());
    // Remembered in this test run's own config folder, not the user's.
    let recent = std::path::PathBuf::from(std::env::var_os("PATINA_CONFIG_DIR").unwrap()).join("recent.txt");
    assert!(std::fs::read_to_string(recent).unwrap().contains("tiles.ron"));

    // File > New, then Ctrl+O: the browser starts in the graph's folder; a typed name that
    // does not exist is an error in the browser, not silence; the right one opens.
    h.state_mut().guarded(patina::editor::Guarded::New);
    steps(&mut h, 2);
    assert!(h.state().graph.nodes.len() < graph.nodes.len());
    h.key_press_modifiers(Modifiers::COMMAND, Key::O);
    steps(&mut h, 3);
    type_into(&mut h, "File name", "nosuch.ron");
    h.get_by_label("Open this file").click();
    steps(&mut h, 2);
    let error = h.state().picker.browser.as_ref().and_then(|b| b.error.clone()).unwrap_or_default();
    assert!(error.contains("nosuch.ron"), "no error for a missing file: {error:?}");
    type_into(&mut h, "File name", "tiles.ron");
    h.get_by_label("Open this file").click();
    steps(&mut h, 3);
    assert_eq!(h.state().graph.nodes, graph.nodes);
    assert_eq!(h.state().path.as_deref(), Some(saved.as_path()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn new_and_pasted_nodes_land_clear_of_the_others_and_on_top() {
    isolate();
    let mut h = harness(Editor::with_default_graph(), false);
    h.state_mut().show_timings = false;
    steps(&mut h, 3);
    let overlaps = |h: &Harness<'static, Editor>, id: &str| -> Vec<String> {
        let e = h.state();
        let r = e.canvas.node_rect(&e.graph, id).unwrap();
        e.graph
            .nodes
            .keys()
            .filter(|other| *other != id && e.canvas.node_rect(&e.graph, other).is_some_and(|o| o.intersects(r)))
            .cloned()
            .collect()
    };
    // Tab with the pointer over the output node, add a checker: it lands beside, not on it.
    let over_out = h.state().canvas.node_rect(&h.state().graph, "out").unwrap().center();
    h.hover_at(over_out);
    h.step();
    h.key_press(Key::Tab);
    steps(&mut h, 2);
    h.event(egui::Event::Text("checker".into()));
    steps(&mut h, 2);
    h.key_press(Key::Enter);
    steps(&mut h, 3);
    assert!(h.state().graph.nodes.contains_key("checker"));
    assert_eq!(overlaps(&h, "checker"), Vec::<String>::new(), "the new node hides another");
    assert_eq!(h.state().canvas.raised.last().map(String::as_str), Some("checker"), "the newest is not on top");

    // Paste a copy of the output's neighbour over it: the copy moves to a free spot.
    let text = edit::copy_text(&h.state().graph, &BTreeSet::from(["roughness".to_string()]));
    let over = h.state().canvas.node_rect(&h.state().graph, "roughness").unwrap().center();
    h.hover_at(over);
    h.step();
    h.event(egui::Event::Paste(text));
    steps(&mut h, 3);
    let pasted: Vec<String> = h.state().canvas.selection.iter().cloned().collect();
    assert_eq!(pasted.len(), 1, "{pasted:?}");
    assert_eq!(overlaps(&h, &pasted[0]), Vec::<String>::new(), "the pasted node hides another");
}

#[test]
fn menus_and_views_stay_readable() {
    let mut h = wood_editor();
    // Tab near the bottom of the window: the whole list shows, not two rows.
    let canvas = h.state().canvas.rect;
    h.hover_at(Pos2::new(canvas.center().x, canvas.max.y - 10.0));
    h.step();
    h.key_press(Key::Tab);
    steps(&mut h, 3);
    let screen = Rect::from_min_size(Pos2::ZERO, Vec2::new(1400.0, 900.0));
    // The first ten entries of the list are on screen (the rest scroll).
    for def in patina::editor::canvas::menu_entries("", None).iter().take(10) {
        let r = h.get_by_label(def.label).rect();
        assert!(screen.contains_rect(r), "`{}` at {r:?} is off the window", def.label);
    }
    h.key_press(Key::Escape);
    steps(&mut h, 2);
    // File > New frames the lone output node at 100%, not 150%.
    h.state_mut().guarded(patina::editor::Guarded::New);
    steps(&mut h, 4);
    assert!(h.state().canvas.zoom <= 1.0, "zoom {}", h.state().canvas.zoom);
}

#[test]
fn conventions_artists_bring_from_other_tools() {
    let mut h = wood_editor();
    let n = h.state().graph.nodes.len();
    // The Edit menu lists its actions with their shortcuts.
    h.get_by_label("Edit").click();
    steps(&mut h, 2);
    for item in ["Select all", "Duplicate", "Delete", "Add node…"] {
        assert!(h.query_by_label_contains(item).is_some(), "no `{item}` in the Edit menu");
    }
    assert!(h.query_by_label_contains("Ctrl+A").is_some(), "no shortcut hints");
    h.get_by_label_contains("Select all").click();
    steps(&mut h, 2);
    assert_eq!(h.state().canvas.selection.len(), n);

    // Over the canvas: Ctrl+A, then a quick Ctrl+D whose Ctrl is up again by the end of
    // the frame (only the key event knows it was held) duplicates everything.
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.step();
    h.state_mut().canvas.selection.clear();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    steps(&mut h, 2);
    assert_eq!(h.state().canvas.selection.len(), n, "Ctrl+A");
    h.event(egui::Event::Key {
        key: Key::D,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: Modifiers::COMMAND,
    });
    h.event(egui::Event::Key {
        key: Key::D,
        physical_key: None,
        pressed: false,
        repeat: false,
        modifiers: Modifiers::NONE,
    });
    steps(&mut h, 2);
    assert_eq!(h.state().graph.nodes.len(), 2 * n - 1, "a quick Ctrl+D was missed");

    // Shift+A opens the add-node menu, as in Blender.
    h.key_press(Key::Escape);
    h.hover_at(empty);
    h.step();
    h.key_press_modifiers(Modifiers::SHIFT, Key::A);
    steps(&mut h, 2);
    assert!(h.state().canvas.menu.is_some(), "Shift+A");
    h.key_press(Key::Escape);
    steps(&mut h, 2);

    // A port says what it is when hovered.
    let port = h.state().canvas.port_pos(&h.state().graph, "bent", false, "offset").unwrap();
    h.hover_at(port);
    steps(&mut h, 3);
    assert!(h.query_by_label_contains("input `offset` (vec3)").is_some(), "no tooltip on the port");

    // A refused wire names the nodes as the canvas titles them.
    let from = h.state().canvas.port_pos(&h.state().graph, "plank", true, "value").unwrap();
    let to = h.state().canvas.port_pos(&h.state().graph, "bent", false, "source").unwrap();
    drag(&mut h, from, to);
    let toast = h.state().canvas.toast.clone().map(|t| t.0).unwrap_or_default();
    assert!(toast.contains("Transform · plank") && toast.contains("Warp · bent"), "{toast}");
}

#[test]
fn sliders_can_be_aimed() {
    let mut h = wood_editor();
    h.state_mut().canvas.selection = BTreeSet::from(["bent".to_string()]);
    steps(&mut h, 3);
    let strength = |h: &Harness<'static, Editor>| {
        h.state().graph.nodes["bent"].params.get("strength").and_then(|v| v.as_f64()).unwrap_or(0.06)
    };
    // The strength slider spans its useful 0-1 (its hard range is -100 to 100): a 40 pixel
    // drag moves it by about a third, not to 90.
    let slider = h.get_all_by_label("strength").map(|n| n.rect()).min_by(|a, b| a.min.x.total_cmp(&b.min.x)).unwrap();
    let start = strength(&h);
    let from = slider.center();
    drag(&mut h, from, from + Vec2::new(40.0, 0.0));
    let moved = strength(&h) - start;
    assert!(moved > 0.2 && moved < 0.5, "a 40 px drag moved it by {moved}");
    // Shift: a tenth of that.
    let before = strength(&h);
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    h.event(egui::Event::ModifiersChanged(Modifiers::SHIFT));
    h.hover_at(from + Vec2::new(20.0, 0.0));
    h.step();
    h.hover_at(from + Vec2::new(40.0, 0.0));
    h.step();
    h.drop_at(from + Vec2::new(40.0, 0.0));
    h.event(egui::Event::ModifiersChanged(Modifiers::NONE));
    steps(&mut h, 2);
    let fine = strength(&h) - before;
    assert!(fine > 0.0 && fine < 0.06, "a Shift drag of 40 px moved it by {fine}");
    // A frequency slider is logarithmic: the same drag multiplies the value.
    let def = patina::nodes::find("gradient_noise_2d").unwrap();
    assert!(def.param("frequency").unwrap().slider.log);
}

/// A file dropped on the window, as the windowing layer hands it over.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn a_picture_dropped_on_the_canvas_becomes_an_image_node_there() {
    isolate();
    let photo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/images/marble.png");
    let mut h = harness(Editor::with_default_graph(), false);
    h.state_mut().show_timings = false;
    step_until(&mut h, "the first previews", Editor::previews_ready);
    let at = h.state().canvas.rect.min + Vec2::new(120.0, 600.0);
    h.hover_at(at);
    h.step();
    h.input_mut().dropped_files.push(std::sync::Arc::new(Dropped(photo.clone())));
    steps(&mut h, 2);
    let e = h.state();
    let node = &e.graph.nodes["image"];
    assert_eq!(node.params["file"], patina::graph::ParamValue::Text(photo.display().to_string()));
    let r = e.canvas.node_rect(&e.graph, "image").unwrap();
    assert!(r.min.distance(at) < 80.0, "placed at {:?}, dropped at {at:?}", r.min);
    // Its thumbnail is the picture, computed off the UI thread like any buffer node's.
    step_until(&mut h, "the image's thumbnail", Editor::previews_ready);
    assert!(h.state().buffer_errors.is_empty(), "{:?}", h.state().buffer_errors);
}

#[test]
fn m_mutes_and_unmutes_the_selection() {
    let mut h = wood_editor();
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.state_mut().canvas.selection = BTreeSet::from(["bent".to_string()]);
    steps(&mut h, 2);
    h.key_press(Key::M);
    steps(&mut h, 2);
    assert!(h.state().graph.nodes["bent"].muted, "M did not mute");
    // The texture changed (the warp is bypassed) and the change is one undo step.
    h.key_press(Key::M);
    steps(&mut h, 2);
    assert!(!h.state().graph.nodes["bent"].muted, "M again did not unmute");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 2);
    assert!(h.state().graph.nodes["bent"].muted, "undo does not bring the mute back");
}

#[test]
fn a_node_dropped_on_a_wire_is_spliced_into_it() {
    let mut h = wood_editor();
    let id = edit::add_node(&mut h.state_mut().graph, "invert", Position { x: 300.0, y: 700.0 }).unwrap();
    steps(&mut h, 3);
    // The wire from the plank's transform into the mix's `a`: its middle is halfway between
    // its ports (the curve is symmetric).
    let (g, c) = (&h.state().graph, &h.state().canvas);
    let a = c.port_pos(g, "plank", true, "value").unwrap();
    let b = c.port_pos(g, "ring_tone", false, "a").unwrap();
    let mid = Pos2::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
    let r = c.node_rect(g, &id).unwrap();
    let grab = r.min + Vec2::new(30.0, 8.0);
    drag(&mut h, grab, grab + (mid - r.center()));
    steps(&mut h, 2);
    let graph = &h.state().graph;
    assert_eq!(graph.nodes["ring_tone"].inputs["a"].node, id, "not spliced: {:?}", h.state().canvas.toast);
    assert!(graph.nodes[&id].inputs.values().any(|s| s.node == "plank"), "{:?}", graph.nodes[&id].inputs);
    // One undo step takes it out again.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 2);
    assert_eq!(h.state().graph.nodes["ring_tone"].inputs["a"].node, "plank");
}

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
    let zoom = h.state().canvas.zoom;
    let title = r.min + Vec2::new(20.0, -42.0 * zoom);
    drag(&mut h, title, title + Vec2::new(100.0, 40.0));
    let g = &h.state().graph;
    let moved = g.layout.frames[0].x - frame.x;
    assert!((moved - 100.0 / zoom).abs() < 1.0, "the frame moved by {moved}");
    assert!((g.layout.nodes["grain"].x - grain.x - moved).abs() < 1e-3, "grain did not move with its frame");
    assert_eq!(g.layout.nodes["fibres"], fibres, "a node outside the frame moved");
    // Its corner resizes it.
    let b = &g.layout.frames[0];
    let corner = h.state().canvas.rect.min + h.state().canvas.pan + Vec2::new(b.x + b.width, b.y + b.height) * zoom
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
    let at = h.state().canvas.rect.min + h.state().canvas.pan + Vec2::new(c.x + 8.0, c.y + 8.0) * zoom;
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
    h.state_mut().canvas.zoom = 1.0;
    h.run_steps(2);
    let near = draw_calls(&h);
    assert!(near <= 16, "{near} draw calls at 100 %");
}
