//! Wires: drawing them as curves, finding the one under the pointer, and the edits made
//! on them (a reroute point, a node dropped onto one).

use crate::editor::canvas::clipboard::pos2_to_position;
use crate::editor::canvas::input::Drag;
use crate::editor::canvas::shape::{node_label, output_type, type_color};
use crate::editor::canvas::{CanvasState, View, REROUTE};
use crate::editor::edit;
use crate::graph::{Graph, NodeId};
use egui::{Color32, Pos2, Rect, Shape, Stroke, Vec2};
use std::collections::BTreeSet;

/// Every wire, and the one being dragged.
pub(super) fn draw_wires(painter: &egui::Painter, state: &CanvasState, graph: &Graph, view: &View) {
    for (id, node) in &graph.nodes {
        let Some(g) = view.geo.get(id) else { continue };
        for (k, i) in g.shape.inputs.iter().enumerate() {
            let Some(src) = node.inputs.get(&i.name) else { continue };
            let Some(sg) = view.geo.get(&src.node) else { continue };
            let o = sg.shape.output_index(src.output.as_deref()).unwrap_or(0);
            if let (Some(a), Some(b)) = (sg.outputs.get(o), g.inputs.get(k)) {
                // The curve lies within its control points: one off the canvas is skipped.
                let hull = Rect::from_points(&wire_points(*a, *b, view.zoom())).expand(4.0);
                if hull.intersects(view.rect) {
                    wire(painter, *a, *b, type_color(output_type(state, graph, &src.node, o)), view.zoom());
                }
            }
        }
    }
    if let (Some(Drag::Wire { from, ty }), Some(p)) = (&state.drag, view.pointer) {
        if let Some(sg) = view.geo.get(&from.node) {
            let o = sg.shape.output_index(from.output.as_deref()).unwrap_or(0);
            if let Some(a) = sg.outputs.get(o) {
                wire(painter, *a, p, type_color(*ty), view.zoom());
            }
        }
    }
}

/// The control points of the curve of a wire from `a` to `b`.
pub(super) fn wire_points(a: Pos2, b: Pos2, zoom: f32) -> [Pos2; 4] {
    let dx = ((b.x - a.x).abs() * 0.5).max(40.0 * zoom);
    [a, a + Vec2::new(dx, 0.0), b - Vec2::new(dx, 0.0), b]
}

/// The wire passing within `reach` of `p` (its consumer and input), leaving out wires
/// that touch node `except`.
pub(super) fn wire_under(graph: &Graph, view: &View, p: Pos2, reach: f32, except: &str) -> Option<(NodeId, String)> {
    for (id, node) in &graph.nodes {
        let Some(g) = view.geo.get(id).filter(|_| id != except) else { continue };
        for (k, i) in g.shape.inputs.iter().enumerate() {
            let Some(src) = node.inputs.get(&i.name).filter(|s| s.node != except) else { continue };
            let Some(sg) = view.geo.get(&src.node) else { continue };
            let o = sg.shape.output_index(src.output.as_deref()).unwrap_or(0);
            let (Some(a), Some(b)) = (sg.outputs.get(o), g.inputs.get(k)) else { continue };
            let curve = egui::epaint::CubicBezierShape::from_points_stroke(
                wire_points(*a, *b, view.zoom()),
                false,
                Color32::TRANSPARENT,
                Stroke::NONE,
            );
            let samples: Vec<Pos2> = (0..=32).map(|s| curve.sample(s as f32 / 32.0)).collect();
            if samples.windows(2).any(|w| egui::emath::Rect::from_two_pos(w[0], w[1]).expand(reach).contains(p)) {
                return Some((id.clone(), i.name.clone()));
            }
        }
    }
    None
}

/// Splices a reroute point into the wire under `p`, if there is one.
pub(super) fn add_reroute(state: &mut CanvasState, graph: &mut Graph, view: &View, p: Pos2) {
    let Some((to, input)) = wire_under(graph, view, p, 6.0 * view.zoom(), "") else { return };
    let at = view.to_canvas(p) - Vec2::splat(REROUTE / 2.0);
    let id = edit::fresh_id(graph, "reroute", &BTreeSet::new());
    graph.nodes.insert(id.clone(), edit::new_node(&crate::nodes::interface::REROUTE));
    graph.layout.nodes.insert(id.clone(), pos2_to_position(at));
    if let Err(why) = edit::insert_on_wire(graph, &id, &to, &input, &state.resolver.context()) {
        graph.nodes.remove(&id);
        graph.layout.nodes.remove(&id);
        state.toast = Some((format!("Cannot reroute that wire: {why}"), view.input.time));
        return;
    }
    state.selection = [id].into();
}

/// A lone, unwired node dropped onto a wire is spliced into it.
pub(super) fn drop_on_wire(state: &mut CanvasState, graph: &mut Graph, view: &View) {
    let [id] = state.selection.iter().collect::<Vec<_>>()[..] else { return };
    let id = id.clone();
    let wired_in = graph.nodes.get(&id).is_some_and(|n| !n.inputs.is_empty());
    let read = graph.nodes.values().any(|n| n.inputs.values().any(|s| s.node == id));
    let Some(rect) = state.node_rect(graph, &id) else { return };
    if wired_in || read {
        return;
    }
    if let Some((to, input)) = wire_under(graph, view, rect.center(), 10.0 * view.zoom(), &id) {
        if let Err(why) = edit::insert_on_wire(graph, &id, &to, &input, &state.resolver.context()) {
            let what = format!(
                "{} into the wire to {}'s `{input}`",
                node_label(state, graph, &id),
                node_label(state, graph, &to)
            );
            state.toast = Some((format!("Cannot insert {what}: {why}"), view.input.time));
        }
    }
}

pub(super) fn wire(painter: &egui::Painter, a: Pos2, b: Pos2, color: Color32, zoom: f32) {
    let points = wire_points(a, b, zoom);
    let curve = egui::epaint::CubicBezierShape::from_points_stroke(
        points,
        false,
        Color32::TRANSPARENT,
        Stroke::new(2.0 * zoom.clamp(0.6, 1.5), color),
    );
    // Flattened to within a quarter of a pixel (egui's default is a tenth): the same curve
    // to the eye in half the triangles, which a software adapter draws one by one.
    painter.extend(curve.to_path_shapes(Some(WIRE_TOLERANCE), None).into_iter().map(Shape::Path));
}

/// How far a drawn wire may stray from its curve, in pixels.
const WIRE_TOLERANCE: f32 = 0.25;
