//! The canvas and its menus: the in-app file browser, placement, readable menus, conventions from other tools, sliders, drops, muting, splicing.

use crate::*;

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
    assert!(h.state().canvas.transform.scaling <= 1.0, "zoom {}", h.state().canvas.transform.scaling);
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
