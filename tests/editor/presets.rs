//! The library in the editor: an instance's presets in the inspector, the add-node menu's
//! tags and sphere pictures, File > New from library; and the side panel keeping its width
//! and its preview in the window whatever is selected.

use crate::*;
use patina::graph::ParamValue;

#[test]
fn a_preset_sets_its_values_in_one_undo_step_and_lights_up() {
    let (mut h, id) = with_brick_wall();
    let undo = h.state().history.undo_len();
    // Every preset of the graph is offered.
    for name in ["clean red", "old worn", "long thin"] {
        assert!(h.query_by_label(name).is_some(), "preset `{name}` is not in the inspector");
    }
    h.get_by_label("old worn").click();
    steps(&mut h, 3);
    let params = &h.state().graph.nodes[&id].params;
    assert_eq!(params.get("rows"), Some(&ParamValue::Int(10)));
    assert_eq!(params.get("variation").and_then(ParamValue::as_f64), Some(1.0));
    assert_eq!(h.state().history.undo_len(), undo + 1, "one undo step");
    let face = h.state().interfaces[&id].as_ref().unwrap().clone();
    assert_eq!(patina::subgraph::current_preset(&h.state().graph.nodes[&id], &face), Some("old worn"));
    // Another preset replaces it whole; undo gives the first back.
    h.get_by_label("long thin").click();
    steps(&mut h, 3);
    assert_eq!(h.state().graph.nodes[&id].params.get("rows"), Some(&ParamValue::Int(16)));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 3);
    assert_eq!(h.state().graph.nodes[&id].params.get("rows"), Some(&ParamValue::Int(10)));
    // An edit by hand leaves every preset unlit.
    h.state_mut().graph.nodes.get_mut(&id).unwrap().params.insert("rows".into(), ParamValue::Int(9));
    steps(&mut h, 2);
    assert_eq!(patina::subgraph::current_preset(&h.state().graph.nodes[&id], &face), None);
}

#[test]
fn selecting_a_wide_inspector_moves_neither_the_canvas_nor_the_preview_off_the_window() {
    let mut h = wood_editor();
    let canvas = h.state().canvas.rect;
    let node = h.state().canvas.node_rect(&h.state().graph, "plank").unwrap();
    // The colour ramp's editor and the instance's many rows: the panel keeps its width.
    for ids in [&["ramp"][..], &["grain"][..], &[][..]] {
        h.state_mut().canvas.selection = ids.iter().map(|s| s.to_string()).collect();
        steps(&mut h, 3);
        assert_eq!(h.state().canvas.rect, canvas, "the canvas moved with {ids:?} selected");
        assert_eq!(h.state().canvas.node_rect(&h.state().graph, "plank"), Some(node));
        let preview = h.state().view2d.rect;
        assert!(preview.height() > 100.0 && preview.max.y <= 900.0, "the preview is at {preview:?} with {ids:?}");
    }
    // An instance with every exposed parameter in the inspector: the preview stays in view.
    search_menu(&mut h, "brick");
    h.get_by_label("brick_wall").click();
    steps(&mut h, 4);
    let preview = h.state().view2d.rect;
    assert!(preview.height() > 100.0 && preview.max.y <= 900.0, "the preview is at {preview:?}");
}

#[test]
fn no_node_types_inspector_widens_the_side_panel() {
    // Every node of the registry selected in turn: its parameter rows (file paths with their
    // buttons, colours, ramps, choices) fit the panel, so the canvas never moves.
    let mut h = wood_editor();
    let canvas = h.state().canvas.rect;
    for def in patina::nodes::REGISTRY.iter() {
        let id = format!("sweep_{}", def.id);
        let node = patina::graph::Node { kind: def.id.to_string(), ..Default::default() };
        h.state_mut().graph.nodes.insert(id.clone(), node);
        h.state_mut().canvas.selection = [id.clone()].into_iter().collect();
        steps(&mut h, 3);
        assert_eq!(h.state().canvas.rect, canvas, "the canvas moved with a `{}` node selected", def.id);
        h.state_mut().graph.nodes.remove(&id);
    }
}

#[test]
fn the_add_menu_finds_library_graphs_by_tag() {
    let all = patina::subgraph::Library::builtin().entries();
    let names = |search: &str| -> Vec<String> {
        patina::editor::canvas::library_entries(&all, search).into_iter().map(|e| e.name).collect()
    };
    assert!(names("roof").contains(&"slate_roof".to_string()), "{:?}", names("roof"));
    let metals = names("metal");
    for name in ["corrugated_iron", "brushed_aluminium", "painted_metal", "rust_layer"] {
        assert!(metals.contains(&name.to_string()), "`metal` finds {metals:?}");
    }
    assert!(!metals.contains(&"sand_ripples".to_string()));
    // Typed into the menu, a tag lists the graphs it names.
    let mut h = wood_editor();
    search_menu(&mut h, "masonry");
    for name in ["red_brick", "cobblestone", "glazed_tiles"] {
        assert!(h.query_by_label(name).is_some(), "`masonry` does not list {name}");
    }
}

#[test]
fn file_new_from_library_starts_an_unsaved_copy_of_a_material() {
    let mut h = wood_editor();
    h.get_by_label("File").click();
    steps(&mut h, 2);
    h.get_by_label("New from library").click();
    steps(&mut h, 2);
    h.get_by_label("cobblestone").click();
    steps(&mut h, 3);
    let e = h.state();
    assert!(e.path.is_none(), "the copy has no file yet");
    assert!(e.is_dirty(), "the copy is unsaved work ({})", e.status);
    assert!(e.graph.nodes.contains_key("centres") && e.graph.presets.contains_key("grey granite"));
    let shipped = patina::subgraph::Library::builtin().entries().into_iter().find(|x| x.name == "cobblestone").unwrap();
    assert_eq!(e.graph.tags, shipped.tags);
    assert!(e.status.contains("A copy of `cobblestone`"), "{}", e.status);
    // It previews as a material: the copy compiles with its outputs as the channels.
    step_until(&mut h, "the copy's previews", Editor::previews_ready);
    assert!(
        h.state().diagnostics.iter().all(|d| d.severity != patina::compile::Severity::Error),
        "{:?}",
        h.state().diagnostics
    );
}

#[test]
fn the_add_menu_shows_each_library_graph_as_a_lit_sphere() {
    use patina::editor::library_pictures::{sphere, SIDE};
    let library = patina::subgraph::Library::builtin();
    let cx = patina::subgraph::Context::default();
    let brick =
        patina::subgraph::definition(&patina::graph::GraphRef::Library("red_brick".into()), &Graph::default(), &cx)
            .unwrap();
    let picture = sphere(&brick, library).expect("red_brick compiles");
    let at = |x: usize, y: usize| picture.pixels[y * SIDE + x];
    assert_eq!(at(0, 0).a(), 0, "around the sphere is transparent");
    let centre = at(SIDE / 2, SIDE / 2);
    assert!(centre.a() == 255 && centre.r() > centre.b(), "brick is red: {centre:?}");
    // Lit from the upper left: that side is brighter than the lower right.
    let lum = |c: egui::Color32| c.r() as u32 + c.g() as u32 + c.b() as u32;
    let (lit, shadow) = (SIDE * 3 / 10, SIDE * 7 / 10);
    let sum = |x0: usize, y0: usize| {
        (0..6).flat_map(|i| (0..6).map(move |j| (x0 + i, y0 + j))).map(|(x, y)| lum(at(x, y))).sum::<u32>()
    };
    assert!(sum(lit, lit) > sum(shadow, shadow), "the light comes from the upper left");
    // In the menu: the pictures arrive off the UI thread and the entries show them.
    let mut h = wood_editor();
    search_menu(&mut h, "brick");
    step_until(&mut h, "the library's pictures", |e| {
        !e.library_pictures.busy() && e.canvas.pictures.contains_key("red_brick")
    });
    assert!(h.state().canvas.pictures.contains_key("brick_wall"));
    // Kept in the (test's own) settings folder for the next start: the same picture.
    let folder = patina::file::config_dir().unwrap().join("library-pictures");
    let saved = std::fs::read_dir(&folder)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("red_brick-")))
        .expect("red_brick's picture is saved");
    let kept = image::open(&saved).unwrap().to_rgba8();
    assert_eq!(kept.dimensions(), (SIDE as u32, SIDE as u32));
    assert_eq!(kept.get_pixel(SIDE as u32 / 2, SIDE as u32 / 2).0, centre.to_srgba_unmultiplied());
    // A second editor reads them back.
    let mut again = wood_editor();
    search_menu(&mut again, "brick");
    step_until(&mut again, "the saved pictures", |e| {
        !e.library_pictures.busy() && e.canvas.pictures.contains_key("red_brick")
    });
}
