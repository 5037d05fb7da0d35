//! Pointer and keyboard input, one function per phase of a frame: the zoom, presses
//! (what a drag starts), drags, releases (what a drag ends in), keys; and the ports'
//! tooltips.

use crate::editor::canvas::add_menu::AddMenu;
use crate::editor::canvas::clipboard::pos2_to_position;
use crate::editor::canvas::shape::{node_label, output_type};
use crate::editor::canvas::wires::{add_reroute, drop_on_wire};
use crate::editor::canvas::{layout, CanvasOutput, CanvasState, View};
use crate::editor::edit;
use crate::graph::{Graph, NodeId, Source};
use crate::value::ValueType;
use egui::emath::TSTransform;
use egui::{Key, Pos2, Rect, Vec2};

/// A drag in progress, from the press that started it to the release that ends it.
#[derive(Debug, Clone)]
pub(super) enum Drag {
    /// The selected nodes, from where the pointer was last.
    MoveNodes { last: Pos2, moved: bool },
    /// A frame by its title, with the nodes inside it.
    MoveFrame { index: usize, last: Pos2, nodes: Vec<NodeId> },
    /// A frame's corner.
    ResizeFrame { index: usize, last: Pos2 },
    /// A comment.
    MoveComment { index: usize, last: Pos2 },
    /// A wire from an output, to an input or onto empty canvas.
    Wire { from: Source, ty: ValueType },
    /// A selection box from `start`.
    Select { start: Pos2 },
    /// The canvas.
    Pan,
}

/// The wheel and pinch zoom around the cursor.
pub(super) fn zoom_at_cursor(state: &mut CanvasState, view: &View) {
    if !view.over_canvas || state.menu.is_some() {
        return;
    }
    let scroll = view.input.smooth_scroll_delta.y;
    let factor = view.input.zoom_delta() * (scroll * 0.0015).exp();
    if (factor - 1.0).abs() > 1e-4 {
        if let Some(p) = view.pointer {
            let c = view.to_canvas(p);
            state.auto_frame = false;
            let zoom = (state.transform.scaling * factor).clamp(0.15, 4.0);
            state.transform = TSTransform::new(p - view.rect.min - c.to_vec2() * zoom, zoom);
        }
    }
}

/// Pointer presses start a drag: a pan, a wire from an output (or off an input), a move
/// of the selection, or a selection box; a right click opens the add-node menu.
pub(super) fn presses(state: &mut CanvasState, graph: &mut Graph, view: &View, out: &mut CanvasOutput) {
    let Some(p) = view.pointer.filter(|_| view.over_canvas && state.menu.is_none()) else { return };
    let input = &view.input;
    if input.pointer.button_pressed(egui::PointerButton::Middle)
        || (input.pointer.primary_pressed() && input.key_down(Key::Space) && !view.typing)
    {
        state.drag = Some(Drag::Pan);
    } else if input.pointer.button_double_clicked(egui::PointerButton::Primary) {
        let order = state.draw_order(&view.geo);
        let hit = order.iter().rev().find(|(_, g)| g.rect.contains(p)).map(|(id, g)| ((*id).clone(), g.shape.instance));
        match hit {
            Some((id, true)) => out.open = Some(id),
            Some(_) => {}
            // A double click on a wire puts a reroute point there.
            None => add_reroute(state, graph, view, p),
        }
    } else if input.pointer.primary_pressed() {
        let started = press_on_node(state, graph, view, p, out);
        if started.is_some() {
            state.item = None;
        }
        let started = started.or_else(|| layout::press(state, graph, view, p));
        state.drag = match started {
            Some(Drag::Pan) => None,
            Some(d) => Some(d),
            None => {
                state.item = None;
                if !input.modifiers.command && !input.modifiers.shift && !state.selection.is_empty() {
                    state.selection.clear();
                    out.selection_changed = true;
                }
                Some(Drag::Select { start: p })
            }
        };
    } else if input.pointer.secondary_clicked() {
        state.menu = Some(AddMenu::new(p, view.to_canvas(p), None));
    }
}

/// What a primary press at `p` on a node or port starts (`Drag::Pan` for nothing, `None`
/// for empty canvas).
fn press_on_node(
    state: &mut CanvasState,
    graph: &mut Graph,
    view: &View,
    p: Pos2,
    out: &mut CanvasOutput,
) -> Option<Drag> {
    let order = state.draw_order(&view.geo);
    for &(id, g) in order.iter().rev() {
        if let Some(o) = view.hit_port(p, &g.outputs) {
            let ty = output_type(state, graph, id, o);
            return Some(Drag::Wire { from: Source::port(id, &g.shape.outputs[o].name), ty });
        }
        if let Some(k) = view.hit_port(p, &g.inputs) {
            let name = g.shape.inputs[k].name.clone();
            let Some(src) = edit::disconnect(graph, id, &name) else { return Some(Drag::Pan) };
            if view.input.modifiers.alt {
                return Some(Drag::Pan);
            }
            // Re-drag: the wire comes off this input and follows the pointer.
            let idx = view.geo.get(&src.node).and_then(|sg| sg.shape.output_index(src.output.as_deref())).unwrap_or(0);
            let ty = output_type(state, graph, &src.node, idx);
            return Some(Drag::Wire { from: src, ty });
        }
        if g.rect.contains(p) {
            if view.input.modifiers.command || view.input.modifiers.shift {
                if !state.selection.remove(id) {
                    state.selection.insert(id.clone());
                }
            } else if !state.selection.contains(id) {
                state.selection = [id.clone()].into();
            }
            out.selection_changed = true;
            state.raise([id]);
            return Some(Drag::MoveNodes { last: p, moved: false });
        }
    }
    None
}

/// Drags in progress: panning, and moving the selected nodes.
pub(super) fn drags(state: &mut CanvasState, graph: &mut Graph, view: &View) {
    let delta = view.input.pointer.delta();
    match &mut state.drag {
        Some(Drag::Pan) => {
            state.auto_frame = false;
            state.transform.translation += delta;
        }
        Some(d @ (Drag::MoveFrame { .. } | Drag::ResizeFrame { .. } | Drag::MoveComment { .. })) => {
            if let Some(p) = view.pointer {
                let last = match d {
                    Drag::MoveFrame { last, .. } | Drag::ResizeFrame { last, .. } | Drag::MoveComment { last, .. } => {
                        last
                    }
                    _ => unreachable!("matched above"),
                };
                let delta = (p - *last) / view.zoom();
                *last = p;
                let d = d.clone();
                layout::drag(graph, &d, delta, view);
            }
        }
        Some(Drag::MoveNodes { last, moved }) => {
            if let Some(p) = view.pointer {
                let d = (p - *last) / view.zoom();
                *moved |= d != Vec2::ZERO;
                *last = p;
                // A click is not a move: an arranged node keeps no position until dragged.
                if d == Vec2::ZERO {
                    return;
                }
                for id in &state.selection {
                    let cur = view.pos.get(id).copied().unwrap_or_default();
                    let q = graph.layout.nodes.entry(id.clone()).or_insert(pos2_to_position(cur));
                    q.x += d.x;
                    q.y += d.y;
                }
            }
        }
        _ => {}
    }
}

/// Releases finish drags: a wire connects (or opens the menu of nodes that accept it), a
/// box selects.
pub(super) fn releases(state: &mut CanvasState, graph: &mut Graph, view: &View, out: &mut CanvasOutput) {
    if !view.input.pointer.any_released() {
        return;
    }
    match state.drag.take() {
        Some(Drag::Wire { from, ty }) => {
            let target = view.pointer.and_then(|p| {
                view.geo.iter().find_map(|(id, g)| {
                    view.hit_port(p, &g.inputs).map(|k| (id.clone(), g.shape.inputs[k].name.clone()))
                })
            });
            match target {
                Some((id, name)) => {
                    let what = format!(
                        "{} to {}'s `{name}`",
                        node_label(state, graph, &from.node),
                        node_label(state, graph, &id)
                    );
                    if let Err(why) = edit::connect_in(graph, from, &id, &name, &state.resolver.context()) {
                        state.toast = Some((format!("Cannot connect {what}: {why}"), view.input.time));
                    }
                }
                _ => {
                    if let Some(p) = view.pointer.filter(|p| view.rect.contains(*p)) {
                        state.menu = Some(AddMenu::new(p, view.to_canvas(p), Some((from, ty))));
                    }
                }
            }
        }
        Some(Drag::MoveNodes { moved: true, .. }) => drop_on_wire(state, graph, view),
        Some(Drag::Select { start }) => {
            if let Some(p) = view.pointer {
                let sel = Rect::from_two_pos(start, p);
                if sel.area() > 16.0 {
                    for (id, g) in &view.geo {
                        if sel.intersects(g.rect) {
                            state.selection.insert(id.clone());
                        }
                    }
                    out.selection_changed = true;
                }
            }
        }
        _ => {}
    }
}

/// Keys over the canvas: Tab or a lone Space opens the add-node menu, F or Home frames
/// everything, Delete deletes, Ctrl+D duplicates.
pub(super) fn keys(ui: &egui::Ui, state: &mut CanvasState, graph: &mut Graph, view: &View, out: &mut CanvasOutput) {
    if !view.over_canvas || view.typing || state.menu.is_some() {
        return;
    }
    let input = &view.input;
    // Space opens the menu when it is released without having been used to pan.
    if input.key_pressed(Key::Space) {
        state.space_menu = true;
    }
    if input.key_down(Key::Space) && input.pointer.any_down() {
        state.space_menu = false;
    }
    let space_menu = input.key_released(Key::Space) && std::mem::take(&mut state.space_menu);
    // Shift+A as in Blender; Ctrl+A selects all, as everywhere.
    let shift_a = input.modifiers.shift && !input.modifiers.command && input.key_pressed(Key::A);
    if input.key_pressed(Key::Tab) || space_menu || shift_a {
        // Take the keyboard back from whatever Tab focused.
        ui.ctx().memory_mut(|m| {
            if let Some(id) = m.focused() {
                m.surrender_focus(id);
            }
        });
        if let Some(p) = view.pointer {
            state.menu = Some(AddMenu::new(p, view.to_canvas(p), None));
        }
    }
    if input.key_pressed(Key::F) || input.key_pressed(Key::Home) {
        state.frame_all = true;
    }
    if input.key_pressed(Key::M) && !input.modifiers.command {
        edit::toggle_mute(graph, &state.selection);
    }
    if input.key_pressed(Key::Delete) || input.key_pressed(Key::Backspace) {
        if let Some(item) = state.item.take() {
            layout::remove(graph, item);
        }
        edit::delete_nodes(graph, &state.selection);
        state.selection.clear();
        out.selection_changed = true;
    }
    if pressed_with_command(input, Key::A) {
        state.selection = graph.nodes.keys().cloned().collect();
        out.selection_changed = true;
    }
    // Read from the key event itself, so that a quick tap (Ctrl released within the same
    // frame) still counts.
    if pressed_with_command(input, Key::D) && !state.selection.is_empty() {
        state.selection = edit::duplicate(graph, &state.selection);
        state.raise(&state.selection.clone());
        out.selection_changed = true;
    }
}

/// Whether `key` went down with Ctrl (Cmd on macOS) held, judged by the key event's own
/// modifiers.
fn pressed_with_command(input: &egui::InputState, key: Key) -> bool {
    input.events.iter().any(
        |e| matches!(e, egui::Event::Key { key: k, pressed: true, modifiers, .. } if *k == key && modifiers.command),
    )
}

/// The port under the pointer, for its tooltip: the port's name, type and doc.
pub(super) fn port_tooltip(state: &CanvasState, graph: &Graph, view: &View) -> Option<String> {
    let p = view.pointer?;
    for (id, g) in &view.geo {
        if let Some(k) = view.hit_port(p, &g.inputs) {
            let i = &g.shape.inputs[k];
            let kind = if i.field { ", re-sampled" } else { "" };
            let ty = i.ty.map_or("any", |t| t.name());
            return Some(format!("input `{}` ({ty}{kind})\n{}", i.name, i.doc));
        }
        if let Some(k) = view.hit_port(p, &g.outputs) {
            let o = &g.shape.outputs[k];
            return Some(format!("output `{}` ({})\n{}", o.name, output_type(state, graph, id, k).name(), o.doc));
        }
    }
    None
}
