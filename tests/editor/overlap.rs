//! Where new things land, and what is shown over what: an instance dropped on a comment,
//! a node at a frame's edge, a frame drawn over a neighbour, a comment over a node, the
//! cycle refusal beside the port tooltip, and wired inputs in the inspector.

use crate::*;
use patina::editor::placement::{comment_box, frame_box};

/// A canvas box (canvas units) on screen, where the canvas was drawn last.
fn on_screen(h: &Harness<'static, Editor>, b: Rect) -> Rect {
    let t = h.state().canvas.to_screen();
    Rect::from_min_max(t * b.min, t * b.max)
}

/// Opens the add-node menu with Tab over screen point `at`, searches `text` and clicks
/// `entry` (or takes the first match with Enter); the new node's id.
fn add_at(h: &mut Harness<'static, Editor>, at: Pos2, text: &str, entry: Option<&str>) -> String {
    h.hover_at(at);
    h.step();
    h.key_press(Key::Tab);
    steps(h, 2);
    assert!(h.state().canvas.menu.is_some(), "Tab opens the add-node menu");
    h.event(egui::Event::Text(text.into()));
    steps(h, 2);
    match entry {
        Some(entry) => h.get_by_label(entry).click(),
        None => h.key_press(Key::Enter),
    }
    steps(h, 3);
    h.state().canvas.selection.first().cloned().expect("the new node is selected")
}

#[test]
fn an_instance_added_over_a_comment_lands_clear_of_it() {
    let mut h = wood_editor();
    let at = h.state().canvas.rect.min + Vec2::new(60.0, 60.0);
    let p = h.state().canvas.to_canvas(at);
    let note = "the planks are cut across the rings";
    let i = patina::editor::canvas::layout::add_comment(
        &mut h.state_mut().graph,
        Position { x: p.x - 40.0, y: p.y - 10.0 },
        note,
    );
    steps(&mut h, 2);
    let comment = on_screen(&h, comment_box(&h.state().graph.layout.comments[i]));
    assert!(comment.contains(at), "the comment is under the pointer: {comment:?} {at:?}");
    let id = add_at(&mut h, at, "brick", Some("brick_wall"));
    step_until(&mut h, "the interface", |e| e.interfaces.contains_key(&id));
    steps(&mut h, 2);
    let node = h.state().canvas.node_rect(&h.state().graph, &id).unwrap();
    assert!(!node.intersects(comment), "the instance {node:?} covers the comment {comment:?}");
}

#[test]
fn a_node_added_at_a_frames_edge_lies_wholly_inside_or_outside_it() {
    let mut h = wood_editor();
    h.state_mut().canvas.selection = ["grain".to_string(), "rings".to_string()].into();
    h.state_mut().frame_selection();
    steps(&mut h, 2);
    let frame = on_screen(&h, frame_box(&h.state().graph.layout.frames[0]));
    let edge = Pos2::new(frame.max.x - 20.0, frame.center().y);
    let id = add_at(&mut h, edge, "invert", None);
    steps(&mut h, 2);
    let node = h.state().canvas.node_rect(&h.state().graph, &id).unwrap();
    assert!(
        frame.contains_rect(node) || !frame.intersects(node),
        "the new node {node:?} straddles the frame's edge {frame:?}"
    );
}

#[test]
fn a_frame_drawn_around_two_nodes_moves_the_one_between_them_out() {
    let mut h = wood_editor();
    let empty = h.state().canvas.rect.min + Vec2::new(30.0, 30.0);
    h.hover_at(empty);
    h.state_mut().canvas.selection = ["grain".to_string(), "fibres".to_string()].into();
    steps(&mut h, 2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::J);
    steps(&mut h, 3);
    assert_eq!(h.state().graph.layout.frames.len(), 1, "Ctrl+J frames the selection");
    let frame = on_screen(&h, frame_box(&h.state().graph.layout.frames[0]));
    let rect = |h: &Harness<'static, Editor>, id: &str| h.state().canvas.node_rect(&h.state().graph, id).unwrap();
    for framed in ["grain", "fibres"] {
        assert!(frame.contains_rect(rect(&h, framed)), "`{framed}` is not in its frame");
    }
    let rings = rect(&h, "rings");
    assert!(!frame.intersects(rings), "`rings` {rings:?} was left under the frame {frame:?}");
    // And one undo takes the frame and the move back together.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    steps(&mut h, 2);
    let g = &h.state().graph;
    assert!(g.layout.frames.is_empty());
    assert_eq!(g.layout.nodes["rings"], Position { x: 0.0, y: 200.0 });
}

#[test]
fn a_comment_added_over_a_node_is_moved_clear_of_it() {
    let mut h = wood_editor();
    let grain = h.state().graph.layout.nodes["grain"];
    let i = patina::editor::canvas::layout::add_comment(
        &mut h.state_mut().graph,
        Position { x: grain.x + 10.0, y: grain.y + 30.0 },
        "grain",
    );
    steps(&mut h, 2);
    let comment = on_screen(&h, comment_box(&h.state().graph.layout.comments[i]));
    let node = h.state().canvas.node_rect(&h.state().graph, "grain").unwrap();
    assert!(!node.intersects(comment), "the comment {comment:?} covers `grain` {node:?}");
}

#[test]
fn a_refused_wire_is_not_hidden_under_the_port_tooltip() {
    let mut h = wood_editor();
    let c = &h.state().canvas;
    let from = c.port_pos(&h.state().graph, "ramp", true, "color").unwrap();
    let to = c.port_pos(&h.state().graph, "bent", false, "source").unwrap();
    drag(&mut h, from, to);
    let toast = h.state().canvas.toast.clone().map(|t| t.0).expect("the wire is refused");
    assert!(toast.contains("cycle") || toast.contains("loop"), "{toast}");
    assert_eq!(h.state().graph.nodes["bent"].inputs["source"], Source::node("rings"));
    // The pointer rests on the port: no tooltip while the reason shows, and after it the
    // port's tooltip again.
    h.hover_at(to);
    steps(&mut h, 3);
    let tip = "input `source`";
    assert!(h.query_all_by_label_contains(tip).next().is_none(), "the port's tooltip covers the refusal");
    steps(&mut h, 16);
    assert!(h.state().canvas.toast.is_none(), "the refusal is taken down");
    h.hover_at(to + Vec2::new(1.0, 0.0));
    steps(&mut h, 3);
    assert!(h.query_all_by_label_contains(tip).next().is_some(), "the port's tooltip does not come back");
}

#[test]
fn a_wired_input_shows_its_wire_in_the_inspector_not_a_slider() {
    let mut h = wood_editor();
    h.state_mut().canvas.selection = ["ring_tone".to_string()].into();
    steps(&mut h, 3);
    assert!(h.query_by_label("from plank").is_some(), "`a` does not name its wire");
    assert!(h.query_by_label("from streaked").is_some(), "`b` does not name its wire");
    // Only a label for `a`; `t`, not wired, keeps its field beside its label.
    assert_eq!(h.get_all_by_label("a").count(), 1, "a wired input kept its field");
    assert!(h.get_all_by_label("t").count() >= 2, "`t` lost its field");
    // Unplugged, `a` gets its field back.
    patina::editor::edit::disconnect(&mut h.state_mut().graph, "ring_tone", "a");
    steps(&mut h, 3);
    assert!(h.query_by_label("from plank").is_none());
    assert!(h.get_all_by_label("a").count() >= 2, "`a` has no field once unplugged");
}
