//! The side panel: the selected node's inspector, the 2D or 3D preview, and the status
//! bar's word on the selected node's cost.

use crate::bake::Channel;
use crate::compile::{Diagnostic, Severity};
use crate::editor::{buffer_env, canvas, inspector, Editor};
use crate::graph::NodeId;
use std::path::Path;

/// The height the previews and their controls keep below the inspector, in points.
const PREVIEW_BLOCK: f32 = 380.0;

impl Editor {
    /// The status bar's word on the selected node: what one pixel of it costs.
    pub(super) fn selected_cost(&self, ui: &mut egui::Ui) {
        let [id] = self.canvas.selection.iter().collect::<Vec<_>>()[..] else { return };
        let Some(&cost) = self.costs.get(id) else { return };
        let mut text = format!("`{id}`: {} evaluations per pixel", crate::cost::format_cost(cost));
        let (bake, sizes) = &self.buffer_sizes;
        if let Some([(side, bytes), (bake_side, bake_bytes)]) = sizes.get(id) {
            let mb = |b: u64| crate::buffer::bytes(b);
            text += &format!(
                "; image {side} px ({}) in the previews, {bake_side} px ({}) in a {} px bake",
                mb(*bytes),
                mb(*bake_bytes),
                bake
            );
        }
        if cost > crate::cost::MAX_COST {
            ui.colored_label(egui::Color32::from_rgb(240, 110, 100), text);
        } else if cost > crate::cost::WARN_COST {
            ui.colored_label(egui::Color32::from_rgb(240, 180, 80), text);
        } else {
            ui.weak(text);
        }
    }

    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        let selected: Vec<NodeId> = self.canvas.selection.iter().cloned().collect();
        // The inspector scrolls rather than pushing the preview off the window (the preview
        // and its controls keep at least `PREVIEW_BLOCK` points) or widening the panel over
        // the canvas (a row wider than the panel scrolls sideways).
        let inspector = (ui.available_height() - PREVIEW_BLOCK).max(ui.available_height() * 0.3);
        egui::ScrollArea::both().max_height(inspector).show(ui, |ui| match selected.as_slice() {
            [id] => {
                let base_dir = self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
                let mut files = inspector::FileAsk {
                    picker: &mut self.picker,
                    base_dir: base_dir.as_deref(),
                    recent: &self.recent,
                };
                if let Some(node) = self.graph.nodes.get_mut(id) {
                    match crate::nodes::find(&node.kind) {
                        Some(def) => inspector::show(ui, id, node, def, &mut files),
                        None if node.kind == crate::subgraph::SUBGRAPH_KIND => match self.interfaces.get(id) {
                            Some(Ok(face)) => inspector::show_instance(ui, id, node, face, &mut files),
                            Some(Err(e)) => {
                                ui.colored_label(egui::Color32::LIGHT_RED, format!("Cannot read its graph: {e}"));
                            }
                            None => {
                                ui.weak("…");
                            }
                        },
                        None => {
                            ui.colored_label(egui::Color32::LIGHT_RED, format!("Unknown node type `{}`", node.kind));
                        }
                    }
                }
                let inside = format!("{id}/");
                let about =
                    |d: &&Diagnostic| d.node.as_deref().is_some_and(|n| n == id.as_str() || n.starts_with(&inside));
                for d in self.diagnostics.iter().chain(&self.buffer_errors).filter(about) {
                    ui.colored_label(
                        if d.severity == Severity::Error { egui::Color32::LIGHT_RED } else { egui::Color32::YELLOW },
                        &d.message,
                    );
                }
            }
            [] if self.canvas.item.is_some() => self.layout_item_panel(ui),
            [] => {
                ui.weak("Select a node to edit its parameters. Right click, Tab or Space on the canvas adds one.");
                for d in self.diagnostics.iter().filter(|d| d.node.is_none()) {
                    ui.colored_label(egui::Color32::LIGHT_RED, &d.message);
                }
            }
            many => {
                ui.label(format!("{} nodes selected", many.len()));
            }
        });
        ui.separator();
        if self.view3d.is_some() {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.show_3d, false, "2D");
                ui.selectable_value(&mut self.show_3d, true, "3D");
            });
        }
        if self.show_3d {
            // Resolved when the graph last changed, not every frame.
            let resolver = self.canvas.resolver.clone();
            if let Some(v) = &mut self.view3d {
                if v.program.is_none() {
                    let env = buffer_env(&self.renderer.cache, self.path.as_deref());
                    v.program = crate::compile::compile_in(&self.graph, &resolver.context()).ok().map(|mut p| {
                        p.attach_cached_buffers(&env);
                        std::sync::Arc::new(p)
                    });
                }
                v.ui(ui, &mut self.picker, &self.recent);
                return;
            }
        }
        ui.horizontal_wrapped(|ui| {
            ui.label("Preview");
            if self.preview_target_node().is_none() {
                egui::ComboBox::from_label("channel").selected_text(self.preview_channel.name()).show_ui(ui, |ui| {
                    for c in Channel::ALL {
                        ui.selectable_value(&mut self.preview_channel, c, c.name());
                    }
                });
            } else {
                ui.weak("selected node");
            }
            self.view2d.controls(ui);
        });
        self.view2d.ui(ui);
    }

    /// The selected frame's title and colour, or the selected comment's text.
    fn layout_item_panel(&mut self, ui: &mut egui::Ui) {
        use canvas::layout::Item;
        let Some(item) = self.canvas.item else { return };
        let remove = match item {
            Item::Frame(i) => {
                let Some(b) = self.graph.layout.frames.get_mut(i) else { return };
                ui.heading("Frame");
                ui.weak("Drag its title to move it with the nodes inside; drag its corner to resize it.");
                ui.horizontal(|ui| {
                    ui.label("title");
                    ui.text_edit_singleline(&mut b.title);
                });
                ui.horizontal(|ui| {
                    ui.label("colour");
                    ui.color_edit_button_srgb(&mut b.color);
                });
                ui.button("Delete frame").on_hover_text("The nodes inside stay").clicked()
            }
            Item::Comment(i) => {
                let Some(c) = self.graph.layout.comments.get_mut(i) else { return };
                ui.heading("Comment");
                ui.add(egui::TextEdit::multiline(&mut c.text).desired_rows(4));
                ui.button("Delete comment").clicked()
            }
        };
        if remove {
            canvas::layout::remove(&mut self.graph, item);
            self.canvas.item = None;
        }
    }

    pub(super) fn preview_target_node(&self) -> Option<NodeId> {
        match self.canvas.selection.iter().collect::<Vec<_>>().as_slice() {
            [id] if self.graph.nodes.get(*id).is_some_and(|n| n.kind != "output") => Some((*id).clone()),
            _ => None,
        }
    }
}
