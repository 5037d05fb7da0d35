//! Where new things land on the canvas: a node, a pasted group, a comment or a frame's
//! neighbours are moved by the smallest step that keeps them clear of what is there, so
//! nothing lands on a node and hides its ports, covers a comment, or straddles a frame's
//! edge (half in, half out: a drag of the frame would tear it).

use super::canvas::{positions, shape_of, Interfaces};
use crate::graph::{Comment, Frame, Graph, NodeId, Position};
use egui::{Pos2, Rect, Vec2};
use std::collections::BTreeSet;

/// The space kept around a node or comment, in canvas units.
const MARGIN: f32 = 12.0;
/// The grid the search steps on, in canvas units.
const STEP: f32 = 24.0;
/// Rings searched (up to 60 steps away) before leaving things where they were put.
const RINGS: i32 = 60;

/// The box of node `id` at `pos` on the canvas, with a margin around it.
fn footprint(graph: &Graph, id: &str, pos: Pos2) -> Rect {
    let shape = shape_of(graph, id, &Interfaces::new());
    Rect::from_min_size(pos, Vec2::new(shape.width(), shape.height())).expand(MARGIN)
}

/// A comment's box on the canvas (13-point text, as drawn).
pub fn comment_box(c: &Comment) -> Rect {
    let lines = c.text.lines().count().max(1) as f32;
    let widest = c.text.lines().map(|l| l.chars().count()).max().unwrap_or(1).max(4) as f32;
    Rect::from_min_size(Pos2::new(c.x, c.y), Vec2::new(widest * 7.2 + 12.0, lines * 17.0 + 8.0))
}

/// A frame's box on the canvas, its title bar included.
pub fn frame_box(f: &Frame) -> Rect {
    Rect::from_min_size(Pos2::new(f.x, f.y), Vec2::new(f.width, f.height))
}

/// What is already on the canvas: the footprints of the nodes not in `moving`, and the
/// comments but `comment`.
fn obstacles(graph: &Graph, moving: &BTreeSet<NodeId>, comment: Option<usize>) -> Vec<Rect> {
    let pos = positions(graph);
    let nodes = pos.iter().filter(|(id, _)| !moving.contains(*id)).map(|(id, p)| footprint(graph, id, *p));
    let comments = graph.layout.comments.iter().enumerate().filter(|(i, _)| Some(*i) != comment);
    nodes.chain(comments.map(|(_, c)| comment_box(c).expand(MARGIN))).collect()
}

/// The shortest step, on rings of growing size, after which every box of `group` misses
/// every box of `others` and lies wholly inside or wholly outside each of `frames`; `None`
/// when none is found near.
fn clear_step(group: &[Rect], others: &[Rect], frames: &[Rect]) -> Option<Vec2> {
    let clear = |d: Vec2| {
        group.iter().map(|g| g.translate(d)).all(|g| {
            others.iter().all(|o| !o.intersects(g)) && frames.iter().all(|f| f.contains_rect(g) || !f.intersects(g))
        })
    };
    let ring = |k: i32| {
        let mut found: Option<Vec2> = None;
        for i in -k..=k {
            for (x, y) in [(i, -k), (i, k), (-k, i), (k, i)] {
                let d = Vec2::new(x as f32 * STEP, y as f32 * STEP);
                if clear(d) && found.is_none_or(|f| d.length() < f.length()) {
                    found = Some(d);
                }
            }
        }
        found
    };
    (0..RINGS).find_map(ring)
}

fn frames(graph: &Graph) -> Vec<Rect> {
    graph.layout.frames.iter().map(frame_box).collect()
}

/// Moves the nodes `ids` (just added or pasted) together by the smallest step that keeps
/// them clear of every other node and comment, and of the frames' edges.
pub fn place_clear(graph: &mut Graph, ids: &BTreeSet<NodeId>) {
    let pos = positions(graph);
    let group: Vec<Rect> = ids.iter().filter_map(|id| Some(footprint(graph, id, *pos.get(id)?))).collect();
    let step = clear_step(&group, &obstacles(graph, ids, None), &frames(graph));
    if let Some(d) = step.filter(|d| *d != Vec2::ZERO) {
        for id in ids {
            if let Some(p) = pos.get(id) {
                graph.layout.nodes.insert(id.clone(), Position { x: p.x + d.x, y: p.y + d.y });
            }
        }
    }
}

/// Moves comment `i` (just added) clear of the nodes and other comments, and of the
/// frames' edges.
pub fn place_comment_clear(graph: &mut Graph, i: usize) {
    let Some(c) = graph.layout.comments.get(i) else { return };
    let group = [comment_box(c).expand(MARGIN)];
    let step = clear_step(&group, &obstacles(graph, &BTreeSet::new(), Some(i)), &frames(graph));
    if let (Some(d), Some(c)) = (step, graph.layout.comments.get_mut(i)) {
        c.x += d.x;
        c.y += d.y;
    }
}

/// Moves out of frame `i` (just drawn around `framed`) every other node and every comment
/// it covers, each by its shortest step clear of the frame and of what is already there,
/// so the frame holds what was framed and nothing else.
pub fn clear_frame(graph: &mut Graph, i: usize, framed: &BTreeSet<NodeId>) {
    let Some(frame) = graph.layout.frames.get(i).map(frame_box) else { return };
    let others_frames: Vec<Rect> =
        graph.layout.frames.iter().enumerate().filter(|(k, _)| *k != i).map(|(_, f)| frame_box(f)).collect();
    let covered: Vec<NodeId> = positions(graph)
        .into_iter()
        .filter(|(id, p)| !framed.contains(id) && footprint(graph, id, *p).shrink(MARGIN).intersects(frame))
        .map(|(id, _)| id)
        .collect();
    for id in covered {
        let Some(p) = positions(graph).get(&id).copied() else { continue };
        let mut blocking = obstacles(graph, &BTreeSet::from([id.clone()]), None);
        blocking.push(frame);
        if let Some(d) = clear_step(&[footprint(graph, &id, p)], &blocking, &others_frames) {
            graph.layout.nodes.insert(id, Position { x: p.x + d.x, y: p.y + d.y });
        }
    }
    for k in 0..graph.layout.comments.len() {
        let b = comment_box(&graph.layout.comments[k]);
        if frame.contains_rect(b) || !frame.intersects(b) {
            continue;
        }
        let mut blocking = obstacles(graph, &BTreeSet::new(), Some(k));
        blocking.push(frame);
        if let Some(d) = clear_step(&[b.expand(MARGIN)], &blocking, &others_frames) {
            let c = &mut graph.layout.comments[k];
            c.x += d.x;
            c.y += d.y;
        }
    }
}
