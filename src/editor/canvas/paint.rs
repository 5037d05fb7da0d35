//! Painting the nodes: in runs of nodes that do not overlap, three passes a run (under
//! the thumbnails, the thumbnails, over them), so that a run is three draw calls whatever
//! its size; and the overlays (the selection box, a refused edit's reason).

use crate::compile::{Diagnostic, Severity};
use crate::editor::canvas::input::Drag;
use crate::editor::canvas::shape::{output_type, title, type_color};
use crate::editor::canvas::{CanvasState, Geo, View, HEADER, NODE_WIDTH, ROW, THUMB};
use crate::editor::thumbnails::Thumbnails;
use crate::graph::{Graph, NodeId};
use crate::node::NodeDef;
use crate::value::ValueType;
use egui::{Align2, Color32, CornerRadius, FontId, Pos2, Rect, Stroke, StrokeKind, Vec2};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Every node: box, header, thumbnail, ports, outline, and its worst diagnostic under it
/// (errors, else warnings: an expensive node, a missing input).
///
/// Nodes are painted in runs of nodes that do not overlap, each in three passes (what is
/// under the thumbnails, the thumbnails, what is over them), so that a run is three draw
/// calls whatever its size, not a few per node: the thumbnails share a texture of
/// their own, and each change of texture between shapes starts a draw call.
pub(super) fn draw_nodes(
    painter: &egui::Painter,
    state: &CanvasState,
    graph: &Graph,
    view: &View,
    diagnostics: &[Diagnostic],
    thumbnails: &Thumbnails,
) {
    let worst = worst_diagnostics(diagnostics);
    let nodes: Vec<Painted> = state
        .draw_order(&view.geo)
        .into_iter()
        .map(|(id, g)| {
            let note = worst.get(id.as_str()).map(|d| diagnostic_galley(painter, d, view.zoom()));
            Painted { id, g, thumbnail: thumbnails.get(id), note }
        })
        // Off the canvas, a node costs nothing: no text laid out, no shape made.
        .filter(|n| n.extent(view.zoom()).intersects(view.rect))
        .collect();
    for run in runs(&nodes, view.zoom()) {
        for n in run {
            draw_node_under(painter, state, graph, n, view);
        }
        let mut images: Vec<&Painted> = run.iter().filter(|n| n.thumbnail.is_some() && !n.g.shape.compact).collect();
        images.sort_by_key(|n| n.thumbnail.map(|(t, _)| t));
        for n in images {
            if let Some((texture, uv)) = n.thumbnail {
                painter.image(texture, thumb_rect(n.g, view.zoom()), uv, Color32::WHITE);
            }
        }
        for n in run {
            draw_node_over(painter, state, graph, n, worst.get(n.id.as_str()), view);
        }
    }
}

/// A node as this frame paints it.
struct Painted<'a> {
    id: &'a NodeId,
    g: &'a Geo,
    /// Its thumbnail's texture and uv, once computed.
    thumbnail: Option<(egui::TextureId, Rect)>,
    /// Its worst diagnostic, laid out.
    note: Option<Arc<egui::Galley>>,
}

impl Painted<'_> {
    /// Everything the node paints: its box with the outline and the stack edge of an
    /// instance, and its diagnostic under it.
    fn extent(&self, zoom: f32) -> Rect {
        let r = self.g.rect.expand(3.0 * zoom + 3.0);
        match &self.note {
            Some(note) => r.union(Rect::from_min_size(self.g.rect.left_bottom(), note.size() + Vec2::new(0.0, 4.0))),
            None => r,
        }
    }
}

/// `nodes` (in draw order) cut into runs in which no two overlap: within a run, the order
/// of painting changes no pixel.
fn runs<'n, 'a>(nodes: &'n [Painted<'a>], zoom: f32) -> Vec<&'n [Painted<'a>]> {
    let mut runs = Vec::new();
    let (mut start, mut taken): (usize, Vec<Rect>) = (0, Vec::new());
    for (k, n) in nodes.iter().enumerate() {
        let extent = n.extent(zoom);
        if taken.iter().any(|r| r.intersects(extent)) {
            runs.push(&nodes[start..k]);
            start = k;
            taken.clear();
        }
        taken.push(extent);
    }
    if start < nodes.len() {
        runs.push(&nodes[start..]);
    }
    runs
}

/// The worst diagnostic of each node. One from inside a subgraph (`wall/mortar`) shows on
/// its instance, naming the inner node.
fn worst_diagnostics(diagnostics: &[Diagnostic]) -> BTreeMap<&str, Diagnostic> {
    let mut worst: BTreeMap<&str, Diagnostic> = BTreeMap::new();
    for d in diagnostics {
        if let Some(path) = d.node.as_deref() {
            let (n, inner) = path.split_once('/').map_or((path, None), |(a, b)| (a, Some(b)));
            if worst.get(n).is_none_or(|e| d.severity > e.severity) {
                let mut shown = d.clone();
                if let Some(inner) = inner {
                    shown.message = format!("{inner}: {}", d.message);
                }
                worst.insert(n, shown);
            }
        }
    }
    worst
}

fn diagnostic_galley(painter: &egui::Painter, d: &Diagnostic, zoom: f32) -> Arc<egui::Galley> {
    let color = match d.severity {
        Severity::Error => Color32::from_rgb(255, 140, 130),
        Severity::Warning => Color32::from_rgb(240, 190, 90),
    };
    let width = NODE_WIDTH * zoom.max(1.0) * 1.6;
    painter.layout(d.message.clone(), FontId::proportional(11.0), color, width)
}

/// What lies under a node's thumbnail: its box, header and title, the thumbnail's place
/// while it has none, and the ports (a reroute is all of it: a dot).
fn draw_node_under(painter: &egui::Painter, state: &CanvasState, graph: &Graph, n: &Painted, view: &View) {
    let g = n.g;
    if g.shape.compact {
        let selected = state.selection.contains(n.id);
        let ring = if selected { Color32::from_rgb(255, 210, 90) } else { Color32::from_gray(20) };
        painter.circle(g.rect.center(), g.rect.width() / 2.0, Color32::from_gray(150), Stroke::new(1.5, ring));
        return;
    }
    draw_node_box(painter, n.id, g, view.zoom());
    if n.thumbnail.is_none() {
        painter.rect_filled(thumb_rect(g, view.zoom()), 0.0, Color32::from_gray(36));
    }
    draw_ports(painter, state, graph, n.id, g, view);
}

/// What lies over a node's thumbnail: the image size of a buffer node, the veil of a
/// muted one, the outline (selected, or in error) and the diagnostic under the box.
fn draw_node_over(
    painter: &egui::Painter,
    state: &CanvasState,
    graph: &Graph,
    n: &Painted,
    diagnostic: Option<&Diagnostic>,
    view: &View,
) {
    let (id, g) = (n.id, n.g);
    if g.shape.compact {
        return;
    }
    if let (Some(def), Some(node)) = (g.shape.def, graph.nodes.get(id)) {
        draw_resolution(painter, def, node, thumb_rect(g, view.zoom()), view.zoom());
    }
    let outline = if diagnostic.is_some_and(|d| d.severity == Severity::Error) {
        Stroke::new(2.5, Color32::from_rgb(230, 70, 60))
    } else if state.selection.contains(id) {
        Stroke::new(2.0, Color32::from_rgb(255, 210, 90))
    } else {
        Stroke::new(1.0, Color32::from_gray(20))
    };
    if graph.nodes.get(id).is_some_and(|n| n.muted) {
        // Muted: dimmed, and saying so, since the node now only passes its input through.
        painter.rect_filled(g.rect, corner(view.zoom()), Color32::from_black_alpha(150));
        let font = FontId::proportional(11.0 * view.zoom().clamp(0.5, 1.5));
        let at = Pos2::new(g.rect.max.x - 6.0 * view.zoom(), g.rect.min.y + HEADER * view.zoom() / 2.0);
        painter.text(at, Align2::RIGHT_CENTER, "muted", font, Color32::from_gray(230));
    }
    painter.rect_stroke(g.rect, corner(view.zoom()), outline, StrokeKind::Outside);
    if let Some(note) = &n.note {
        painter.galley(Pos2::new(g.rect.min.x, g.rect.max.y + 4.0), note.clone(), Color32::WHITE);
    }
}

/// Where a node's thumbnail goes, under its header.
fn thumb_rect(g: &Geo, zoom: f32) -> Rect {
    let r = g.rect;
    Rect::from_min_size(
        Pos2::new(r.center().x - THUMB * zoom / 2.0, r.min.y + (HEADER + 4.0) * zoom),
        Vec2::splat(THUMB * zoom),
    )
}

/// A node's box and coloured header with its title (a long one cut short with an ellipsis:
/// the full title is in the inspector).
fn draw_node_box(painter: &egui::Painter, id: &str, g: &Geo, zoom: f32) {
    let r = g.rect;
    painter.rect_filled(r, corner(zoom), Color32::from_rgb(48, 51, 58));
    let header = Rect::from_min_max(r.min, Pos2::new(r.max.x, r.min.y + HEADER * zoom));
    let top = corner(zoom).nw;
    painter.rect_filled(header, CornerRadius { nw: top, ne: top, sw: 0, se: 0 }, g.shape.color);
    if g.shape.instance {
        // A subgraph: a second edge under the box, like a stack of cards.
        let under = r.translate(Vec2::splat(3.0 * zoom));
        painter.rect_stroke(under, corner(zoom), Stroke::new(1.0, g.shape.color), StrokeKind::Outside);
    }
    let font = FontId::proportional(12.0 * zoom.clamp(0.5, 1.5));
    if fits(&font, header.height()) {
        let mut job = egui::text::LayoutJob::simple_singleline(title(&g.shape, id), font, Color32::WHITE);
        job.wrap = egui::text::TextWrapping::truncate_at_width((header.width() - 10.0 * zoom).max(0.0));
        let galley = painter.layout_job(job);
        let at = header.left_center() + Vec2::new(6.0 * zoom, -galley.size().y / 2.0);
        painter.galley(at, galley, Color32::WHITE);
    }
}

/// A buffer node computes an image of its own: say how large on its thumbnail, since
/// that sets its cost and its detail.
fn draw_resolution(painter: &egui::Painter, def: &NodeDef, node: &crate::graph::Node, thumb: Rect, zoom: f32) {
    if def.buffer.is_none() {
        return;
    }
    use crate::buffer::Resolution;
    use crate::compile::ParamVal;
    let Some(p) = def.param("resolution") else { return };
    // A factor says so (`x1/2`); a fixed size is its texels (`512²`).
    let text = match crate::compile::resolve_param(&p.kind, node.params.get("resolution")) {
        Ok(ParamVal::Resolution(Resolution::Absolute(n))) => format!("{n}\u{b2}"),
        Ok(ParamVal::Resolution(r)) => r.to_string(),
        Ok(ParamVal::Int(n)) if n > 0 => format!("{n}\u{b2}"),
        _ => return,
    };
    let font = FontId::proportional(10.0 * zoom.clamp(0.5, 1.5));
    if fits(&font, thumb.height() / 3.0) {
        let galley = painter.layout_no_wrap(text, font, Color32::WHITE);
        let at = thumb.right_bottom() - galley.size() - Vec2::splat(2.0 * zoom);
        let back = Rect::from_min_size(at, galley.size()).expand(1.5 * zoom);
        painter.rect_filled(back, 2.0, Color32::from_black_alpha(170));
        painter.galley(at, galley, Color32::WHITE);
    }
}

/// A node's input and output ports with their names, coloured by type.
fn draw_ports(painter: &egui::Painter, state: &CanvasState, graph: &Graph, id: &str, g: &Geo, view: &View) {
    let font = FontId::proportional(12.0 * view.zoom().clamp(0.5, 1.5));
    // Names only where they fit their row: zoomed further out they would overlap.
    let named = fits(&font, ROW * view.zoom());
    let label = Color32::from_gray(210);
    for (k, i) in g.shape.inputs.iter().enumerate() {
        let p = g.inputs[k];
        painter.circle_filled(p, view.port_radius, type_color(i.ty.unwrap_or(ValueType::Scalar)));
        if named {
            painter.text(p + Vec2::new(10.0 * view.zoom(), 0.0), Align2::LEFT_CENTER, &i.name, font.clone(), label);
        }
    }
    for (k, o) in g.shape.outputs.iter().enumerate() {
        let p = g.outputs[k];
        painter.circle_filled(p, view.port_radius, type_color(output_type(state, graph, id, k)));
        if named {
            painter.text(p - Vec2::new(10.0 * view.zoom(), 0.0), Align2::RIGHT_CENTER, &o.name, font.clone(), label);
        }
    }
}

/// The selection box being dragged, and a refused edit's reason for three seconds.
pub(super) fn draw_overlays(ui: &egui::Ui, painter: &egui::Painter, state: &mut CanvasState, view: &View) {
    if let (Some(Drag::Select { start }), Some(p)) = (&state.drag, view.pointer) {
        let b = Rect::from_two_pos(*start, p);
        painter.rect_filled(b, 0.0, Color32::from_rgba_unmultiplied(255, 210, 90, 20));
        painter.rect_stroke(b, 0.0, Stroke::new(1.0, Color32::from_rgb(255, 210, 90)), StrokeKind::Inside);
    }
    if let Some((message, since)) = &state.toast {
        let left = 3.0 - (view.input.time - since);
        if left > 0.0 {
            // Wrapped to fit, and kept inside the canvas (never under the side panel).
            let width = 360.0f32.min(view.rect.width() - 24.0).max(80.0);
            let galley = painter.layout(message.clone(), FontId::proportional(13.0), Color32::WHITE, width);
            let want = view.pointer.unwrap_or(view.rect.center()) + Vec2::new(14.0, 14.0);
            let size = galley.size() + Vec2::splat(12.0);
            let at = Pos2::new(
                want.x.min(view.rect.max.x - size.x).max(view.rect.min.x + 6.0),
                want.y.min(view.rect.max.y - size.y).max(view.rect.min.y + 6.0),
            );
            let bg = Rect::from_min_size(at, galley.size()).expand(6.0);
            painter.rect_filled(bg, 4.0, Color32::from_rgb(120, 30, 30));
            painter.galley(at, galley, Color32::WHITE);
            // Wake once more to take it down, rather than redrawing every frame meanwhile.
            ui.ctx().request_repaint_after(std::time::Duration::from_secs_f64(left));
        } else {
            state.toast = None;
        }
    }
}

/// The corners of a node's box at `zoom`: rounded in proportion, and square once the
/// rounding would be under 3 pixels (too small to see, and a polygon of 12 sides to draw).
pub(super) fn corner(zoom: f32) -> CornerRadius {
    let radius = (6.0 * zoom).round().min(9.0);
    CornerRadius::same(if radius < 3.0 { 0 } else { radius as u8 })
}

/// Whether text in `font` fits a row `height` pixels tall (else it is left out, as it
/// would overlap its neighbours).
pub(super) fn fits(font: &FontId, height: f32) -> bool {
    font.size <= height
}
