//! Asking the worker for thumbnails and previews when the graph or the preview target
//! changes, and taking what it sends back.

use crate::editor::render::{self, PreviewTarget};
use crate::editor::{Editor, PREVIEW, THUMBNAIL};
use std::path::Path;

impl Editor {
    pub(super) fn request_renders(&mut self) {
        let dir = self.path.as_deref().and_then(Path::parent);
        if self.renderer.base_dir.as_deref() != dir {
            self.renderer.base_dir = dir.map(Path::to_path_buf);
        }
        self.renderer.resolver = self.canvas.resolver.clone();
        let target = Some(match self.preview_target_node() {
            Some(id) => PreviewTarget::Node(id),
            None => PreviewTarget::Channel(self.preview_channel),
        });
        // Compare before cloning: this runs every frame and the graph rarely changes.
        let graph_changed = self.rendered_graph.as_ref().is_none_or(|(g, _)| !g.same_content(&self.graph));
        let target_changed = self.rendered_graph.as_ref().is_none_or(|(_, t)| *t != target);
        if graph_changed || target_changed {
            let thumbs = if graph_changed { THUMBNAIL } else { 0 };
            // Only the thumbnails the edit can change, nearest first.
            let only = match &self.rendered_graph {
                Some((old, _)) if graph_changed => render::affected(old, &self.graph),
                _ => None,
            };
            let previous = self.thumbnail_request;
            let generation =
                self.renderer.request(&self.graph, target.clone().map(|t| (t, PREVIEW)), thumbs, only.clone());
            if thumbs > 0 {
                self.thumbnail_request = generation;
                // The others stay as they are: current for this graph too.
                if let Some(only) = &only {
                    for (id, g) in self.thumbnail_generation.iter_mut() {
                        if *g == previous && !only.contains(id) {
                            *g = generation;
                        }
                    }
                }
            }
            self.rendered_graph = Some((self.graph.clone(), target));
        }
    }

    pub(super) fn receive_renders(&mut self, ctx: &egui::Context) {
        let newest = self.renderer.generation();
        let status = self.renderer.buffer_status();
        if status.generation == newest {
            self.buffer_errors = status.errors;
            self.buffer_progress = status.computing;
        }
        for r in self.renderer.poll() {
            let image = egui::ColorImage::from_rgba_unmultiplied([r.size as usize, r.size as usize], &r.rgba);
            match r.node {
                None => {
                    self.preview_generation = self.preview_generation.max(r.generation);
                    self.view2d.set_picture(ctx, image, r.values);
                }
                Some(id) => {
                    if r.generation == newest {
                        self.last_refresh = Some(r.elapsed);
                    }
                    self.thumbnails.set(ctx, &id, image);
                    self.thumbnail_generation.insert(id, r.generation);
                }
            }
        }
        self.thumbnails.retain(|id| self.graph.nodes.contains_key(id));
        // No polling: the worker wakes the UI when it sends a result or a new status.
    }
}
