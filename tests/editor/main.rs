//! The editor driven as a user drives it, with egui_kittest: add a node by search, wire
//! it to the output, change a parameter, undo and redo, save and reopen; plus the graph
//! edits on their own and a pixel snapshot of the default graph (wgpu on lavapipe).
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

#[path = "../../crates/patina-gpu/tests/support/mod.rs"]
mod support;

mod bakes;
mod canvas;
mod editing;
mod overlap;
mod presets;
mod second_pass;
mod subgraphs;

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
        std::fs::create_dir_all(&dir).expect("a temporary folder");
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

/// An editor on the wood graph with a `brick_wall` instance added from the menu, selected,
/// its interface read; and the instance's id.
fn with_brick_wall() -> (Harness<'static, Editor>, String) {
    let mut h = wood_editor();
    search_menu(&mut h, "brick");
    h.get_by_label("brick_wall").click();
    steps(&mut h, 3);
    let id = h.state().canvas.selection.first().cloned().expect("the new instance is selected");
    step_until(&mut h, "the interface", |e| e.interfaces.contains_key(&id));
    steps(&mut h, 2);
    (h, id)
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
