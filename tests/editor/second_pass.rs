//! What a new user tripped on, each as they met it: unsaved work kept through a failed open
//! and through a killed process, the add-node menu after a search, Shift+A over a
//! selection, whole-number parameters of an instance, typing as one undo step, a muted
//! generator's warning and preview, File > Quit and the status bar's counts.

use crate::*;
use patina::graph::ParamValue;

#[test]
fn discarding_for_a_file_that_fails_to_open_keeps_the_edits_unsaved() {
    let mut h = wood_editor();
    let dir = std::env::temp_dir().join(format!("patina-discard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    h.state_mut().save_to(&dir.join("wood.ron")).unwrap();
    h.state_mut().graph.nodes.remove("grain");
    steps(&mut h, 2);
    assert!(h.state().is_dirty());
    // Open a broken file, answer Discard: the load fails, the edits stay, still unsaved.
    let broken = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken/syntax.ron");
    h.state_mut().guarded(patina::editor::Guarded::Open(broken));
    steps(&mut h, 2);
    h.get_by_label("Discard").click();
    steps(&mut h, 3);
    assert!(h.state().file_error.is_some(), "the failure is shown");
    assert!(!h.state().graph.nodes.contains_key("grain"), "the edits stay on screen");
    assert!(h.state().is_dirty() && h.state().title().starts_with("● "), "{}", h.state().title());
    // So New asks again rather than replacing the graph.
    h.key_press_modifiers(Modifiers::COMMAND, Key::N);
    steps(&mut h, 2);
    assert_eq!(h.state().pending, Some(patina::editor::Guarded::New));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_add_menu_keeps_its_height_after_a_search_and_shift_a_opens_it_over_a_selection() {
    let mut h = wood_editor();
    search_menu(&mut h, "invert");
    h.key_press(Key::Enter);
    steps(&mut h, 2);
    assert!(h.state().canvas.selection.len() == 1, "the new node is selected");
    // Shift+A with the new node selected opens the menu, and what is typed goes to it.
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.step();
    h.key_press_modifiers(Modifiers::SHIFT, Key::A);
    steps(&mut h, 3);
    let menu = h.state().canvas.menu.clone().expect("Shift+A opens the menu over a selection");
    // The whole list shows again, not the two rows of the last search.
    assert!(menu.list_height >= 300.0, "the list is {} points high", menu.list_height);
    let muted = h.state().graph.nodes.values().filter(|n| n.muted).count();
    h.event(egui::Event::Text("fbm".into()));
    steps(&mut h, 2);
    assert_eq!(h.state().canvas.menu.as_ref().map(|m| m.search.as_str()), Some("fbm"));
    assert_eq!(h.state().graph.nodes.values().filter(|n| n.muted).count(), muted, "`m` muted a node");
}

#[test]
fn an_instances_counts_step_in_whole_numbers_within_their_range() {
    let (mut h, id) = with_brick_wall();
    let face = h.state().interfaces[&id].as_ref().unwrap().clone();
    let rows = face.params.iter().find(|p| p.name == "rows").unwrap();
    assert!(matches!(rows.kind, patina::node::ParamKind::Int { min: 1, max: 64, .. }), "{:?}", rows.kind);
    let (lo, hi) = rows.slider.soft.unwrap();
    assert!(lo >= 1.0 && hi <= 64.0, "the slider spans {lo}..{hi}");
    // A fraction typed in its field gives a whole number.
    let labels: Vec<String> = h.get_all_by_label("rows").map(|n| format!("{:?}", n.rect())).collect();
    h.get_all_by_label("rows").max_by(|a, b| a.rect().min.x.total_cmp(&b.rect().min.x)).unwrap().click();
    steps(&mut h, 2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.event(egui::Event::Text("11.3".into()));
    h.key_press(Key::Enter);
    steps(&mut h, 3);
    let rows = h.state().graph.nodes[&id].params.get("rows").cloned();
    assert_eq!(rows, Some(ParamValue::Int(11)), "{labels:?}");
}

#[test]
fn typing_a_comment_is_one_undo_step() {
    let mut h = wood_editor();
    h.state_mut().canvas.item = None;
    let before = h.state().history.undo_len();
    // Edit > Add comment selects it; its text is typed in the inspector.
    h.get_by_label("Edit").click();
    steps(&mut h, 2);
    h.get_by_label("Add comment").click();
    steps(&mut h, 3);
    let field = h.get_by_role(egui::accesskit::Role::MultilineTextInput);
    field.click();
    steps(&mut h, 2);
    for c in "knots and checks".chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.step();
    }
    // Leave the field.
    h.key_press(Key::Escape);
    steps(&mut h, 3);
    let comment = h.state().graph.layout.comments.last().map(|c| c.text.clone()).unwrap_or_default();
    assert!(comment.contains("knots and checks"), "{comment:?}");
    assert_eq!(h.state().history.undo_len(), before + 2, "adding the comment, then its text: two steps");
}

#[test]
fn a_muted_generator_warns_that_it_passes_nothing_and_previews_as_nothing() {
    let mut h = wood_editor();
    h.state_mut().graph.nodes.get_mut("grain").unwrap().muted = true;
    steps(&mut h, 3);
    let messages: Vec<String> = h.state().diagnostics.iter().map(|d| d.message.clone()).collect();
    assert!(messages.iter().any(|m| m.contains("muted `grain`")), "{messages:?}");
    assert!(!messages.iter().any(|m| m.contains("is not connected")), "{messages:?}");
    // Its 2D preview shows what it passes on: nothing.
    let program = patina::compile::compile(&h.state().graph).unwrap();
    let i = program.index["grain"];
    assert_eq!(patina::editor::render::passed_on(&program, &h.state().graph, i, 0), None);
    let bent = program.index["bent"];
    assert_eq!(patina::editor::render::passed_on(&program, &h.state().graph, bent, 0), Some((bent, 0)));
}

#[test]
fn file_quit_asks_about_unsaved_changes_and_the_status_bar_counts_in_words() {
    isolate();
    let mut graph = Graph::default();
    edit::add_node(&mut graph, "output", Position { x: 0.0, y: 0.0 });
    let mut h = harness(Editor::new(graph, None), false);
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("1 node ·").is_some(), "not `1 nodes`");
    edit::add_node(&mut h.state_mut().graph, "fbm", Position { x: 200.0, y: 0.0 });
    steps(&mut h, 2);
    h.get_by_label("File").click();
    steps(&mut h, 2);
    h.query_by_label_contains("Quit").expect("File > Quit").click();
    steps(&mut h, 2);
    assert_eq!(h.state().pending, Some(patina::editor::Guarded::Close), "Quit asks first");
    h.get_by_label("Discard").click();
    steps(&mut h, 2);
    assert!(h.state().quitting());
}

/// The child's side of the kill test: an editor keeping recovery copies in the folder the
/// parent names, making edits, then waiting to be killed.
fn recovery_child(dir: &std::path::Path) {
    let mut graph = Graph::default();
    edit::add_node(&mut graph, "output", Position { x: 0.0, y: 0.0 });
    let mut editor = Editor::new(graph, None);
    editor.enable_recovery(dir.to_path_buf());
    editor.recovery.as_mut().unwrap().interval = Duration::from_millis(300);
    let mut h = harness(editor, false);
    steps(&mut h, 2);
    // The first edit is copied at once; the second once the interval is over; the third
    // as the window loses focus.
    for (k, kind) in ["fbm", "voronoi", "checker"].iter().enumerate() {
        edit::add_node(&mut h.state_mut().graph, kind, Position { x: 200.0 * k as f32, y: 0.0 });
        if k == 2 {
            h.event(egui::Event::WindowFocused(false));
        }
        for _ in 0..40 {
            h.step();
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    println!("ready");
    std::thread::sleep(Duration::from_secs(600));
}

#[test]
fn after_a_kill_the_next_start_recovers_the_unsaved_graph() {
    isolate();
    if let Some(dir) = std::env::var_os("PATINA_RECOVERY_CHILD") {
        return recovery_child(std::path::Path::new(&dir));
    }
    let dir = std::env::temp_dir().join(format!("patina-recovery-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // A real process, killed (SIGKILL: nothing of it runs after).
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "second_pass::after_a_kill_the_next_start_recovers_the_unsaved_graph", "--nocapture"])
        .env("PATINA_RECOVERY_CHILD", &dir)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    while !line.contains("ready") {
        line.clear();
        assert!(std::io::BufRead::read_line(&mut out, &mut line).unwrap() > 0, "the child ended early");
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The next start offers it, naming it and its age; recovering gives every edit back.
    let mut editor = Editor::with_default_graph();
    editor.enable_recovery(dir.clone());
    assert_eq!(editor.orphans().len(), 1);
    assert!(editor.orphans()[0].name().contains("untitled") && editor.orphans()[0].age().contains("ago"));
    let mut h = harness(editor, false);
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("Recover unsaved work?").is_some(), "no offer on screen");
    h.get_by_label("Recover").click();
    steps(&mut h, 3);
    let g = &h.state().graph;
    for kind in ["fbm", "voronoi", "checker"] {
        assert!(g.nodes.values().any(|n| n.kind == kind), "`{kind}` was lost: {:?}", g.nodes.keys());
    }
    assert!(h.state().is_dirty(), "recovered work is unsaved until saved");
    // This session keeps it now; a clean quit removes every copy.
    assert!(h.state().orphans().is_empty());
    h.state_mut().quit_cleanly();
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    assert!(left.is_empty(), "copies left after a clean quit: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_2d_view_reads_texels_counts_values_repeats_and_reopens_as_left() {
    let mut h = wood_editor();
    steps(&mut h, 2);
    let view = &h.state().view2d;
    let values = view.values.clone().expect("the preview's numbers");
    // The histogram counts every texel, once per channel, between the extremes.
    assert_eq!(view.stats.len(), 3);
    for s in &view.stats {
        assert_eq!(s.bins.iter().sum::<u32>() as usize, values.data.len() / 3);
        assert!(s.min <= s.mean && s.mean <= s.max, "{s:?}");
    }
    // The pointer reads the texel under it: the linear colour and the 8-bit levels shown.
    let rect = view.rect;
    let at = rect.min + Vec2::new(rect.width() * 0.3, rect.height() * 0.6);
    h.hover_at(at);
    steps(&mut h, 2);
    let probe = h.state().view2d.probe.clone().expect("a reading under the pointer");
    let [x, y] = probe.texel;
    assert_eq!((x, y), (((0.3 * 256.0) as usize), ((0.6 * 256.0) as usize)));
    assert_eq!(probe.values, values.pixel(y * 256 + x));
    let encoded: Vec<u8> =
        probe.values.iter().map(|&v| patina::bake::quantize(patina::bake::srgb_encode(v), 255.0) as u8).collect();
    assert_eq!(probe.levels, encoded, "the 8-bit levels are the linear values shown");
    assert!(h.query_by_label_contains("8-bit").is_some(), "the reading is on screen");
    // 3 x 3: the same texel lands at a third of the distance.
    h.get_by_label("3 × 3").click();
    steps(&mut h, 2);
    let rect = h.state().view2d.rect;
    h.hover_at(rect.min + Vec2::new(rect.width() * 0.1, rect.height() * 0.2));
    steps(&mut h, 2);
    assert_eq!(h.state().view2d.probe.as_ref().map(|p| p.texel), Some([x, y]));
    // Zoomed in, texels are squares.
    assert!(!h.state().view2d.nearest());
    for _ in 0..10 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: Vec2::new(0.0, 120.0),
            modifiers: Modifiers::NONE,
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
        });
        h.step();
    }
    steps(&mut h, 3);
    assert!(h.state().view2d.zoom > 2.0 && h.state().view2d.nearest(), "zoom {}", h.state().view2d.zoom);
    // Saved with the file, without the graph becoming unsaved; reopened as left.
    assert!(!h.state().is_dirty(), "changing the view is not an edit");
    let dir = std::env::temp_dir().join(format!("patina-view-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("wood.ron");
    h.state_mut().preview_channel = patina::bake::Channel::Height;
    h.state_mut().save_to(&path).unwrap();
    assert!(!h.state().is_dirty());
    let zoom = h.state().view2d.zoom;
    let reopened = Editor::open_or_empty(&path);
    assert_eq!(reopened.view2d.tiles, 3);
    assert!((reopened.view2d.zoom - zoom).abs() < 1e-4);
    assert_eq!(reopened.preview_channel, patina::bake::Channel::Height);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn clicking_a_node_selects_it_without_an_edit() {
    let mut h = wood_editor();
    let at = h.state().canvas.node_rect(&h.state().graph, "grain").unwrap().min + Vec2::new(20.0, 8.0);
    h.hover_at(at);
    h.step();
    h.drag_at(at);
    h.step();
    h.drop_at(at);
    steps(&mut h, 2);
    assert!(h.state().canvas.selection.contains("grain"));
    assert!(!h.state().is_dirty(), "a click moved nothing: {:?}", h.state().graph.layout.nodes.keys());
    assert_eq!(h.state().history.undo_len(), 0);
}
