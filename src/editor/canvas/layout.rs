//! Frames and comments: the canvas's arrangement, kept in the file's `layout` section,
//! that never changes the texture. A frame is a titled, coloured box; dragging its title
//! moves it with the nodes inside, its corner resizes it. A comment is free text.

use crate::editor::canvas::clipboard::pos2_to_position;
use crate::editor::canvas::input::Drag;
use crate::editor::canvas::shape::last_shape;
use crate::editor::canvas::{positions, CanvasState, View, NODE_WIDTH};
use crate::graph::{Comment, Frame, Graph, NodeId, Position};
use egui::{Align2, Color32, CornerRadius, FontId, Pos2, Rect, Shape, Stroke, StrokeKind, Vec2};
use std::collections::BTreeSet;

/// A frame or a comment, by its index in the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    /// `layout.frames[i]`.
    Frame(usize),
    /// `layout.comments[i]`.
    Comment(usize),
}

const TITLE: f32 = 24.0;
const HANDLE: f32 = 16.0;
const MARGIN: f32 = 30.0;

/// Where frame `b` is on screen.
fn frame_rect(b: &Frame, view: &View) -> Rect {
    Rect::from_min_size(view.to_screen * Pos2::new(b.x, b.y), Vec2::new(b.width, b.height) * view.zoom())
}

fn comment_rect(c: &Comment, view: &View) -> Rect {
    let b = crate::editor::placement::comment_box(c);
    Rect::from_min_size(view.to_screen * b.min, b.size() * view.zoom())
}

/// Frames and comments, behind the wires and nodes.
pub(super) fn draw(painter: &egui::Painter, state: &CanvasState, graph: &Graph, view: &View) {
    let font = FontId::proportional(13.0 * view.zoom().clamp(0.5, 2.0));
    for (i, b) in graph.layout.frames.iter().enumerate() {
        let r = frame_rect(b, view);
        let [red, green, blue] = b.color;
        painter.rect_filled(r, 6.0, Color32::from_rgba_unmultiplied(red, green, blue, 50));
        let bar = Rect::from_min_max(r.min, Pos2::new(r.max.x, r.min.y + TITLE * view.zoom()));
        painter.rect_filled(bar, CornerRadius { nw: 6, ne: 6, sw: 0, se: 0 }, Color32::from_rgb(red, green, blue));
        let clipped = painter.with_clip_rect(bar.intersect(painter.clip_rect()));
        clipped.text(
            bar.left_center() + Vec2::new(8.0 * view.zoom(), 0.0),
            Align2::LEFT_CENTER,
            &b.title,
            font.clone(),
            Color32::WHITE,
        );
        let corner = r.max;
        let grip =
            vec![corner, corner - Vec2::new(HANDLE * view.zoom(), 0.0), corner - Vec2::new(0.0, HANDLE * view.zoom())];
        painter.add(Shape::convex_polygon(grip, Color32::from_rgb(red, green, blue), Stroke::NONE));
        let selected = state.item == Some(Item::Frame(i));
        let stroke = if selected { Stroke::new(2.0, Color32::from_rgb(255, 210, 90)) } else { Stroke::NONE };
        painter.rect_stroke(r, 6.0, stroke, StrokeKind::Outside);
    }
    for (i, c) in graph.layout.comments.iter().enumerate() {
        let r = comment_rect(c, view);
        painter.rect_filled(r, 3.0, Color32::from_rgba_unmultiplied(70, 66, 40, 160));
        painter.text(
            r.min + Vec2::splat(6.0 * view.zoom()),
            Align2::LEFT_TOP,
            &c.text,
            font.clone(),
            Color32::from_rgb(240, 226, 160),
        );
        if state.item == Some(Item::Comment(i)) {
            painter.rect_stroke(r, 3.0, Stroke::new(2.0, Color32::from_rgb(255, 210, 90)), StrokeKind::Outside);
        }
    }
}

/// What a press at `p` on a comment, a frame's corner or a frame's title starts.
pub(super) fn press(state: &mut CanvasState, graph: &Graph, view: &View, p: Pos2) -> Option<Drag> {
    let hit = graph.layout.comments.iter().rposition(|c| comment_rect(c, view).contains(p));
    if let Some(i) = hit {
        state.item = Some(Item::Comment(i));
        return Some(Drag::MoveComment { index: i, last: p });
    }
    for (i, b) in graph.layout.frames.iter().enumerate().rev() {
        let r = frame_rect(b, view);
        let grip = Rect::from_min_max(r.max - Vec2::splat(HANDLE * view.zoom()), r.max);
        if grip.contains(p) {
            state.item = Some(Item::Frame(i));
            return Some(Drag::ResizeFrame { index: i, last: p });
        }
        let bar = Rect::from_min_max(r.min, Pos2::new(r.max.x, r.min.y + TITLE * view.zoom()));
        if bar.contains(p) {
            state.item = Some(Item::Frame(i));
            // The nodes that lie inside the frame move with it.
            let nodes = view.geo.iter().filter(|(_, g)| r.contains_rect(g.rect)).map(|(id, _)| id.clone()).collect();
            return Some(Drag::MoveFrame { index: i, last: p, nodes });
        }
    }
    None
}

/// A drag of a frame (with its nodes), a frame's corner or a comment, by `d` canvas units.
pub(super) fn drag(graph: &mut Graph, drag: &Drag, d: Vec2, view: &View) {
    match drag {
        Drag::MoveFrame { index, nodes, .. } => {
            if let Some(b) = graph.layout.frames.get_mut(*index) {
                b.x += d.x;
                b.y += d.y;
            }
            for id in nodes {
                let cur = view.pos.get(id).copied().unwrap_or_default();
                let q = graph.layout.nodes.entry(id.clone()).or_insert(pos2_to_position(cur));
                q.x += d.x;
                q.y += d.y;
            }
        }
        Drag::ResizeFrame { index, .. } => {
            if let Some(b) = graph.layout.frames.get_mut(*index) {
                b.width = (b.width + d.x).max(120.0);
                b.height = (b.height + d.y).max(TITLE + 40.0);
            }
        }
        Drag::MoveComment { index, .. } => {
            if let Some(c) = graph.layout.comments.get_mut(*index) {
                c.x += d.x;
                c.y += d.y;
            }
        }
        _ => {}
    }
}

/// A new frame around nodes `ids` (as drawn last frame), titled `title`, the other nodes
/// and comments it would cover moved out of it; its index.
pub fn frame_around(graph: &mut Graph, state: &CanvasState, ids: &BTreeSet<NodeId>, title: &str) -> Option<usize> {
    let pos = positions(graph);
    let mut bounds = Rect::NOTHING;
    for id in ids {
        let (Some(p), Some(shape)) = (pos.get(id), last_shape(state, graph, id)) else { continue };
        bounds = bounds.union(Rect::from_min_size(*p, Vec2::new(NODE_WIDTH, shape.height())));
    }
    if !bounds.is_positive() {
        return None;
    }
    let r = bounds.expand(MARGIN);
    graph.layout.frames.push(Frame {
        title: title.to_string(),
        x: r.min.x,
        y: r.min.y - TITLE,
        width: r.width(),
        height: r.height() + TITLE,
        color: Frame::default_color(),
    });
    let i = graph.layout.frames.len() - 1;
    crate::editor::placement::clear_frame(graph, i, ids);
    Some(i)
}

/// A new comment at canvas point `at`, or the nearest place clear of nodes, comments and
/// frames' edges; its index.
pub fn add_comment(graph: &mut Graph, at: Position, text: &str) -> usize {
    graph.layout.comments.push(Comment { text: text.to_string(), x: at.x, y: at.y });
    let i = graph.layout.comments.len() - 1;
    crate::editor::placement::place_comment_clear(graph, i);
    i
}

/// Removes a frame or comment (the nodes in a frame stay).
pub fn remove(graph: &mut Graph, item: Item) {
    match item {
        Item::Frame(i) if i < graph.layout.frames.len() => {
            graph.layout.frames.remove(i);
        }
        Item::Comment(i) if i < graph.layout.comments.len() => {
            graph.layout.comments.remove(i);
        }
        _ => {}
    }
}
