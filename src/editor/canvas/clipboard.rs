//! Copy, cut and paste of nodes as RON text (between windows, or into a text editor).

use crate::editor::canvas::{CanvasOutput, CanvasState, View};
use crate::editor::edit;
use crate::graph::{Graph, NodeId, Position};
use egui::Pos2;
use std::collections::BTreeSet;

/// Copy, cut and paste of nodes as RON text.
pub(super) fn clipboard(
    ui: &egui::Ui,
    state: &mut CanvasState,
    graph: &mut Graph,
    view: &View,
    out: &mut CanvasOutput,
) {
    if !view.over_canvas || view.typing {
        return;
    }
    for event in &view.input.events {
        match event {
            egui::Event::Copy if !state.selection.is_empty() => {
                ui.ctx().copy_text(edit::copy_text(graph, &state.selection))
            }
            egui::Event::Cut if !state.selection.is_empty() => {
                ui.ctx().copy_text(edit::copy_text(graph, &state.selection));
                edit::delete_nodes(graph, &state.selection);
                state.selection.clear();
            }
            egui::Event::Paste(text) => {
                let offset = view.pointer.map(|p| pos2_to_position(view.to_canvas(p))).unwrap_or_default();
                match paste_at(graph, text, offset) {
                    Ok(ids) => {
                        state.raise(&ids);
                        state.selection = ids;
                        out.selection_changed = true;
                    }
                    Err(e) => state.toast = Some((format!("Cannot paste: {e}"), view.input.time)),
                }
            }
            _ => {}
        }
    }
}

pub(super) fn paste_at(graph: &mut Graph, text: &str, at: Position) -> Result<BTreeSet<NodeId>, String> {
    // Shift the pasted group so that its top-left node lands at the pointer.
    let part = crate::file::from_str(text, "clipboard").map_err(|e| e.to_string())?;
    let min = part
        .layout
        .nodes
        .values()
        .fold(Position { x: f32::MAX, y: f32::MAX }, |m, p| Position { x: m.x.min(p.x), y: m.y.min(p.y) });
    let offset = if min.x.is_finite() { Position { x: at.x - min.x, y: at.y - min.y } } else { at };
    edit::paste_text(graph, text, offset)
}

pub(super) fn pos2_to_position(p: Pos2) -> Position {
    Position { x: p.x, y: p.y }
}
