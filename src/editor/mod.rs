//! The Patina editor (eframe + egui): node canvas, inspector, previews, files, undo.
//!
//! [`Editor`] holds the document (the model) and all UI state; [`Editor::ui`] draws one
//! frame. It does not need a window: the tests drive it with egui_kittest.

pub mod canvas;
pub mod edit;
pub mod history;
pub mod inspector;
pub mod render;
pub mod view3d;

use crate::bake::{self, BitDepth, Channel};
use crate::compile::{compile, Diagnostic, Severity};
use crate::file;
use crate::graph::{Graph, NodeId};
use canvas::CanvasState;
use history::History;
use render::{PreviewTarget, Renderer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// The graph a new editor opens on: it shows off the library.
pub const DEFAULT_GRAPH: &str = include_str!("../../graphs/wood.ron");

/// Side of node thumbnails, in pixels.
const THUMBNAIL: u32 = 64;
/// Side of the 2D preview, in pixels.
const PREVIEW: u32 = 256;

/// An action that would lose unsaved changes, waiting for the user's answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Guarded {
    /// File > New.
    New,
    /// Open this file.
    Open(PathBuf),
    /// Close the window.
    Close,
}

/// A bake running on its own thread.
struct BakeJob {
    done_rows: Arc<AtomicU64>,
    /// The buffer node being computed before the rows, and how far along it is.
    buffer: Arc<std::sync::Mutex<Option<(String, f32)>>>,
    total_rows: u64,
    cancel: Arc<AtomicBool>,
    result: std::sync::mpsc::Receiver<Result<Vec<PathBuf>, String>>,
}

/// The bake dialog's settings.
struct BakeDialog {
    open: bool,
    size: u32,
    channels: BTreeMap<&'static str, bool>,
    sixteen: bool,
    folder: String,
    job: Option<BakeJob>,
    message: String,
}

impl Default for BakeDialog {
    fn default() -> Self {
        BakeDialog {
            open: false,
            size: 1024,
            channels: Channel::ALL.iter().map(|c| (c.name(), *c == Channel::BaseColor)).collect(),
            sixteen: false,
            folder: ".".into(),
            job: None,
            message: String::new(),
        }
    }
}

/// The editor: document, history and UI state.
pub struct Editor {
    /// The graph being edited.
    pub graph: Graph,
    /// Where it was loaded from or last saved to.
    pub path: Option<PathBuf>,
    saved: Graph,
    /// Undo and redo.
    pub history: History,
    /// Pan, zoom, selection, menus.
    pub canvas: CanvasState,
    /// The last load, save or wiring problem, shown in the status bar.
    pub status: String,
    /// Diagnostics of the current graph.
    pub diagnostics: Vec<Diagnostic>,
    /// Buffer nodes the worker could not compute (an unreadable example image...).
    pub buffer_errors: Vec<Diagnostic>,
    /// The window title last sent to the window.
    shown_title: String,
    /// What one pixel of each node costs, in kernel evaluations (see [`crate::cost`]).
    pub costs: BTreeMap<NodeId, f64>,
    /// What the worker is computing for buffer nodes, shown in the status bar.
    buffer_progress: Option<(NodeId, f32)>,
    /// The buffer cache generation the 3D view's program last took its images from.
    buffers_seen: u64,
    /// What the 2D preview shows when no node is selected.
    pub preview_channel: Channel,
    /// Whether the preview repeats the texture 2 x 2 (to see whether it tiles).
    pub preview_tiled: bool,
    preview_zoom: f32,
    preview_pan: egui::Vec2,
    renderer: Renderer,
    rendered_graph: Option<(Graph, Option<PreviewTarget>)>,
    thumbnails: BTreeMap<NodeId, egui::TextureHandle>,
    thumbnail_generation: BTreeMap<NodeId, u64>,
    thumbnail_request: u64,
    preview: Option<egui::TextureHandle>,
    preview_generation: u64,
    /// How long the last thumbnail refresh took, from the edit to the last image.
    pub last_refresh: Option<std::time::Duration>,
    /// Whether the status bar shows timings (off for pixel snapshots, which must not vary).
    pub show_timings: bool,
    /// CPU time of the last frame, as eframe measures it.
    pub frame_time: Option<f32>,
    /// Files opened or saved recently, newest first.
    pub recent: Vec<PathBuf>,
    /// The action waiting on the unsaved-changes question.
    pub pending: Option<Guarded>,
    bake: BakeDialog,
    close_allowed: bool,
    /// The 3D preview, where the editor runs on eframe's wgpu renderer.
    pub view3d: Option<view3d::View3d>,
    /// Whether the preview panel shows 3D (else 2D).
    pub show_3d: bool,
}

impl Editor {
    /// An editor on `graph` (from `path`, if it came from a file).
    pub fn new(graph: Graph, path: Option<PathBuf>) -> Editor {
        let (diagnostics, _, costs) = diagnose(&graph);
        Editor {
            history: History::new(&graph),
            saved: graph.clone(),
            graph,
            path,
            canvas: CanvasState::default(),
            status: String::new(),
            diagnostics,
            shown_title: String::new(),
            costs,
            preview_channel: Channel::BaseColor,
            preview_tiled: false,
            preview_zoom: 1.0,
            preview_pan: egui::Vec2::ZERO,
            renderer: Renderer::new(),
            rendered_graph: None,
            thumbnails: BTreeMap::new(),
            thumbnail_generation: BTreeMap::new(),
            thumbnail_request: 0,
            preview: None,
            preview_generation: 0,
            last_refresh: None,
            buffer_errors: Vec::new(),
            buffer_progress: None,
            buffers_seen: 0,
            show_timings: true,
            frame_time: None,
            recent: load_recent(),
            pending: None,
            bake: BakeDialog::default(),
            close_allowed: false,
            view3d: None,
            show_3d: false,
        }
    }

    /// An editor on the default example graph.
    pub fn with_default_graph() -> Editor {
        let graph = file::from_str(DEFAULT_GRAPH, "default graph").expect("the default graph parses");
        Editor::new(graph, None)
    }

    /// Whether every node has a thumbnail and the preview is drawn, for the current graph.
    pub fn previews_ready(&self) -> bool {
        self.preview_generation == self.renderer.generation()
            && self.graph.nodes.keys().all(|id| self.thumbnail_generation.get(id) == Some(&self.thumbnail_request))
    }

    /// The buffer node the worker is computing and how far along it is (shown in the
    /// status bar), or `None`.
    pub fn buffer_progress(&self) -> Option<&(NodeId, f32)> {
        self.buffer_progress.as_ref()
    }

    /// The buffer images computed for this editor (the worker's cache).
    pub fn buffer_cache(&self) -> &crate::buffer::BufferCache {
        &self.renderer.cache
    }

    /// The bake dialog's last message ("Wrote ...", or what went wrong).
    pub fn bake_message(&self) -> &str {
        &self.bake.message
    }

    /// Whether the graph differs from the file.
    pub fn is_dirty(&self) -> bool {
        self.graph != self.saved
    }

    /// The window title: file name and a dirty marker.
    pub fn title(&self) -> String {
        let name = self
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or("untitled".into(), |n| n.to_string_lossy().into_owned());
        format!("{}{name} — Patina", if self.is_dirty() { "● " } else { "" })
    }

    /// Opens a graph file. On failure the current graph is untouched and the error shown.
    pub fn open_path(&mut self, path: &Path) -> Result<(), String> {
        match file::load(path) {
            Ok(graph) => {
                self.history.reset(&graph);
                self.saved = graph.clone();
                self.graph = graph;
                self.path = Some(path.to_path_buf());
                self.canvas = CanvasState::default();
                self.remember(path);
                self.status = format!("Opened {}", path.display());
                Ok(())
            }
            Err(e) => {
                self.status = e.to_string();
                Err(self.status.clone())
            }
        }
    }

    /// Saves atomically to `path` (which becomes the document's path).
    pub fn save_to(&mut self, path: &Path) -> Result<(), String> {
        file::save(&self.graph, path).map_err(|e| {
            self.status = format!("Cannot save {}: {e}", path.display());
            self.status.clone()
        })?;
        self.saved = self.graph.clone();
        self.path = Some(path.to_path_buf());
        self.remember(path);
        self.status = format!("Saved {}", path.display());
        Ok(())
    }

    /// A new, empty-but-for-an-output graph.
    pub fn new_document(&mut self) {
        let mut graph = Graph::default();
        edit::add_node(&mut graph, "output", crate::graph::Position { x: 400.0, y: 100.0 });
        self.history.reset(&graph);
        self.saved = graph.clone();
        self.graph = graph;
        self.path = None;
        self.canvas = CanvasState::default();
    }

    /// Undoes the last step.
    pub fn undo(&mut self) {
        if let Some(g) = self.history.undo(&self.graph) {
            self.graph = g;
        }
    }

    /// Redoes the last undone step.
    pub fn redo(&mut self) {
        if let Some(g) = self.history.redo() {
            self.graph = g;
        }
    }

    /// Runs `action` now, or asks first when it would lose unsaved changes.
    pub fn guarded(&mut self, action: Guarded) {
        if self.is_dirty() {
            self.pending = Some(action);
        } else {
            self.perform(action);
        }
    }

    fn perform(&mut self, action: Guarded) {
        match action {
            Guarded::New => self.new_document(),
            Guarded::Open(path) => {
                let _ = self.open_path(&path);
            }
            Guarded::Close => self.close_allowed = true,
        }
    }

    fn remember(&mut self, path: &Path) {
        let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(10);
        save_recent(&self.recent);
    }

    /// Whether the window may close now (no unsaved changes, or the user agreed).
    pub fn close_allowed(&self) -> bool {
        self.close_allowed || !self.is_dirty()
    }

    /// Draws one frame of the whole editor.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.renderer.set_waker(&ctx);
        self.shortcuts(&ctx);
        self.receive_renders(&ctx);
        self.dropped_files(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                let errors = self.diagnostics.iter().chain(&self.buffer_errors);
                let errors = errors.filter(|d| d.severity == Severity::Error).count();
                if errors > 0 {
                    ui.colored_label(egui::Color32::from_rgb(240, 110, 100), format!("{errors} error(s)"));
                }
                ui.label(&self.status);
                self.selected_cost(ui);
                if let Some((node, fraction)) = &self.buffer_progress {
                    ui.add(egui::ProgressBar::new(*fraction).desired_width(120.0).text(format!("computing `{node}`")));
                    ui.ctx().request_repaint_after(std::time::Duration::from_millis(100));
                }
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    if let Some(t) = self.last_refresh.filter(|_| self.show_timings) {
                        ui.weak(format!("previews {:.0} ms", t.as_secs_f64() * 1000.0));
                    }
                    if let Some(t) = self.frame_time.filter(|_| self.show_timings) {
                        ui.weak(format!("frame {:.1} ms", t * 1000.0));
                    }
                    ui.weak(format!(
                        "{} nodes · undo {} · redo {}",
                        self.graph.nodes.len(),
                        self.history.undo_len(),
                        self.history.redo_len()
                    ));
                });
            });
        });
        egui::Panel::right("side").default_size(330.0).show(ui, |ui| self.side_panel(ui));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
            let shown: Vec<Diagnostic> = self.diagnostics.iter().chain(&self.buffer_errors).cloned().collect();
            let out = canvas::show(ui, &mut self.canvas, &mut self.graph, &shown, &self.thumbnails);
            if out.selection_changed {
                self.preview_pan = egui::Vec2::ZERO;
            }
        });
        self.bake_window(&ctx);
        self.unsaved_modal(&ctx);

        // After the frame's edits: validation, history, previews, title.
        if self.rendered_graph.as_ref().is_none_or(|(g, _)| *g != self.graph) {
            let (diagnostics, program, costs) = diagnose(&self.graph);
            self.diagnostics = diagnostics;
            self.costs = costs;
            if let (Some(v), Some(mut p)) = (&mut self.view3d, program) {
                self.buffers_seen = self.renderer.cache.generation();
                p.attach_cached_buffers(&buffer_env(&self.renderer.cache, self.path.as_deref()));
                v.program = Some(std::sync::Arc::new(p));
            }
        } else if self.renderer.cache.generation() != self.buffers_seen {
            // The worker computed buffer images: the 3D view's program takes them.
            self.buffers_seen = self.renderer.cache.generation();
            let env = buffer_env(&self.renderer.cache, self.path.as_deref());
            if let Some(program) = self.view3d.as_mut().and_then(|v| v.program.as_mut()) {
                if program.has_buffers() {
                    // A new Arc, so that the 3D view (which keys its picture on the program's
                    // identity) redraws with the images.
                    let mut with_images = (**program).clone();
                    with_images.attach_cached_buffers(&env);
                    *program = std::sync::Arc::new(with_images);
                }
            }
        }
        let interacting = ctx.input(|i| i.pointer.any_down());
        self.history.update(&self.graph, interacting);
        self.request_renders();
        // Only when it changes: every viewport command asks for another frame.
        let title = self.title();
        if self.shown_title != title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.shown_title = title;
        }
    }

    /// The status bar's word on the selected node: what one pixel of it costs.
    fn selected_cost(&self, ui: &mut egui::Ui) {
        let [id] = self.canvas.selection.iter().collect::<Vec<_>>()[..] else { return };
        let Some(&cost) = self.costs.get(id) else { return };
        let text = format!("`{id}`: {} evaluations per pixel", crate::cost::format_cost(cost));
        if cost > crate::cost::MAX_COST {
            ui.colored_label(egui::Color32::from_rgb(240, 110, 100), text);
        } else if cost > crate::cost::WARN_COST {
            ui.colored_label(egui::Color32::from_rgb(240, 180, 80), text);
        } else {
            ui.weak(text);
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let (redo, undo, redo_y, save, open, new) = ctx.input_mut(|i| {
            // Shift+Z first: egui matches shortcuts ignoring extra Shift, so Ctrl+Z would
            // also take Ctrl+Shift+Z.
            (
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::S)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::O)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::N)),
            )
        });
        if redo || redo_y {
            self.redo();
        } else if undo {
            self.undo();
        }
        if save {
            self.save();
        }
        if open {
            self.open_dialog();
        }
        if new {
            self.guarded(Guarded::New);
        }
    }

    fn save(&mut self) {
        match self.path.clone() {
            Some(p) => {
                let _ = self.save_to(&p);
            }
            None => self.save_as_dialog(),
        }
    }

    fn open_dialog(&mut self) {
        if let Some(path) = rfd::FileDialog::new().add_filter("Patina graph", &["ron"]).pick_file() {
            self.guarded(Guarded::Open(path));
        }
    }

    fn save_as_dialog(&mut self) {
        if let Some(path) =
            rfd::FileDialog::new().add_filter("Patina graph", &["ron"]).set_file_name("graph.ron").save_file()
        {
            let _ = self.save_to(&path);
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        if let Some(path) =
            dropped.iter().map(|f| f.path().to_path_buf()).find(|p| p.extension().is_some_and(|e| e == "ron"))
        {
            self.guarded(Guarded::Open(path));
        }
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.guarded(Guarded::New);
                }
                if ui.button("Open…").clicked() {
                    self.open_dialog();
                }
                ui.menu_button("Open recent", |ui| {
                    if self.recent.is_empty() {
                        ui.weak("none yet");
                    }
                    for p in self.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            self.guarded(Guarded::Open(p));
                        }
                    }
                });
                if ui.button("Save").clicked() {
                    self.save();
                }
                if ui.button("Save as…").clicked() {
                    self.save_as_dialog();
                }
                ui.separator();
                if ui.button("Bake…").clicked() {
                    self.bake.open = true;
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui.add_enabled(self.history.undo_len() > 0 || self.is_dirty(), egui::Button::new("Undo")).clicked() {
                    self.undo();
                }
                if ui.add_enabled(self.history.redo_len() > 0, egui::Button::new("Redo")).clicked() {
                    self.redo();
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Frame all (F)").clicked() {
                    self.canvas.frame_all = true;
                }
                ui.checkbox(&mut self.preview_tiled, "Tiled preview (2 × 2)");
            });
        });
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        let selected: Vec<NodeId> = self.canvas.selection.iter().cloned().collect();
        egui::ScrollArea::vertical().max_height(ui.available_height() * 0.55).show(ui, |ui| {
            match selected.as_slice() {
                [id] => {
                    let base_dir = self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
                    if let Some(node) = self.graph.nodes.get_mut(id) {
                        match crate::nodes::find(&node.kind) {
                            Some(def) => inspector::show(ui, id, node, def, base_dir.as_deref()),
                            None => {
                                ui.colored_label(
                                    egui::Color32::LIGHT_RED,
                                    format!("Unknown node type `{}`", node.kind),
                                );
                            }
                        }
                    }
                    let about = |d: &&Diagnostic| d.node.as_deref() == Some(id.as_str());
                    for d in self.diagnostics.iter().chain(&self.buffer_errors).filter(about) {
                        ui.colored_label(
                            if d.severity == Severity::Error {
                                egui::Color32::LIGHT_RED
                            } else {
                                egui::Color32::YELLOW
                            },
                            &d.message,
                        );
                    }
                }
                [] => {
                    ui.weak("Select a node to edit its parameters. Right click, Tab or Space on the canvas adds one.");
                    for d in self.diagnostics.iter().filter(|d| d.node.is_none()) {
                        ui.colored_label(egui::Color32::LIGHT_RED, &d.message);
                    }
                }
                many => {
                    ui.label(format!("{} nodes selected", many.len()));
                }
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
            if let Some(v) = &mut self.view3d {
                if v.program.is_none() {
                    let env = buffer_env(&self.renderer.cache, self.path.as_deref());
                    v.program = compile(&self.graph).ok().map(|mut p| {
                        p.attach_cached_buffers(&env);
                        std::sync::Arc::new(p)
                    });
                }
                v.ui(ui);
                return;
            }
        }
        ui.horizontal(|ui| {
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
            ui.checkbox(&mut self.preview_tiled, "2 × 2");
            if ui.small_button("reset view").clicked() {
                self.preview_zoom = 1.0;
                self.preview_pan = egui::Vec2::ZERO;
            }
        });
        let size = ui.available_width().min(ui.available_height()).max(64.0);
        let (rect, response) = ui.allocate_exact_size(egui::Vec2::splat(size), egui::Sense::drag());
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            self.preview_zoom = (self.preview_zoom * (scroll * 0.002).exp()).clamp(0.25, 16.0);
        }
        self.preview_pan += response.drag_delta();
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(20));
        if let Some(t) = &self.preview {
            let tiles = if self.preview_tiled { 2 } else { 1 };
            let side = size * self.preview_zoom / tiles as f32;
            let start = rect.center() + self.preview_pan - egui::Vec2::splat(side * tiles as f32 / 2.0);
            for ty in 0..tiles {
                for tx in 0..tiles {
                    let r = egui::Rect::from_min_size(
                        start + egui::Vec2::new(tx as f32, ty as f32) * side,
                        egui::Vec2::splat(side),
                    );
                    painter.image(
                        t.id(),
                        r,
                        egui::Rect::from_min_max(egui::Pos2::ZERO, egui::Pos2::new(1.0, 1.0)),
                        egui::Color32::WHITE,
                    );
                }
            }
        }
    }

    fn preview_target_node(&self) -> Option<NodeId> {
        match self.canvas.selection.iter().collect::<Vec<_>>().as_slice() {
            [id] if self.graph.nodes.get(*id).is_some_and(|n| n.kind != "output") => Some((*id).clone()),
            _ => None,
        }
    }

    fn request_renders(&mut self) {
        let dir = self.path.as_deref().and_then(Path::parent);
        if self.renderer.base_dir.as_deref() != dir {
            self.renderer.base_dir = dir.map(Path::to_path_buf);
        }
        let target = Some(match self.preview_target_node() {
            Some(id) => PreviewTarget::Node(id),
            None => PreviewTarget::Channel(self.preview_channel),
        });
        // Compare before cloning: this runs every frame and the graph rarely changes.
        let graph_changed = self.rendered_graph.as_ref().is_none_or(|(g, _)| *g != self.graph);
        let target_changed = self.rendered_graph.as_ref().is_none_or(|(_, t)| *t != target);
        if graph_changed || target_changed {
            let thumbs = if graph_changed { THUMBNAIL } else { 0 };
            let generation = self.renderer.request(&self.graph, target.clone().map(|t| (t, PREVIEW)), thumbs);
            if thumbs > 0 {
                self.thumbnail_request = generation;
            }
            self.rendered_graph = Some((self.graph.clone(), target));
        }
    }

    fn receive_renders(&mut self, ctx: &egui::Context) {
        let newest = self.renderer.generation();
        let status = self.renderer.buffer_status();
        if status.generation == newest {
            self.buffer_errors = status.errors;
            self.buffer_progress = status.computing;
        }
        let mut any = false;
        for r in self.renderer.poll() {
            any = true;
            let image = egui::ColorImage::from_rgba_unmultiplied([r.size as usize, r.size as usize], &r.rgba);
            match r.node {
                None => {
                    self.preview_generation = self.preview_generation.max(r.generation);
                    match &mut self.preview {
                        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
                        None => self.preview = Some(ctx.load_texture("preview", image, egui::TextureOptions::LINEAR)),
                    }
                }
                Some(id) => {
                    if r.generation == newest {
                        self.last_refresh = Some(r.elapsed);
                    }
                    self.thumbnail_generation.insert(id.clone(), r.generation);
                    match self.thumbnails.get_mut(&id) {
                        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
                        None => {
                            let t = ctx.load_texture(format!("thumb-{id}"), image, egui::TextureOptions::LINEAR);
                            self.thumbnails.insert(id, t);
                        }
                    }
                }
            }
        }
        self.thumbnails.retain(|id, _| self.graph.nodes.contains_key(id));
        // No polling: the worker wakes the UI when it sends a result or a new status.
        let _ = any;
    }

    fn bake_window(&mut self, ctx: &egui::Context) {
        if !self.bake.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Bake").open(&mut open).resizable(false).show(ctx, |ui| {
            egui::Grid::new("bake-grid").num_columns(2).show(ui, |ui| {
                ui.label("Size");
                ui.add(egui::DragValue::new(&mut self.bake.size).range(1..=16384).suffix(" px"));
                ui.end_row();
                ui.label("Bit depth");
                ui.horizontal(|ui| {
                    ui.radio_value(&mut self.bake.sixteen, false, "8");
                    ui.radio_value(&mut self.bake.sixteen, true, "16");
                });
                ui.end_row();
                ui.label("Channels");
                ui.vertical(|ui| {
                    for (name, on) in self.bake.channels.iter_mut() {
                        ui.checkbox(on, *name);
                    }
                });
                ui.end_row();
                ui.label("Folder");
                ui.horizontal(|ui| {
                    ui.text_edit_singleline(&mut self.bake.folder);
                    if ui.button("Choose…").clicked() {
                        if let Some(dir) = rfd::FileDialog::new().pick_folder() {
                            self.bake.folder = dir.display().to_string();
                        }
                    }
                });
                ui.end_row();
            });
            match &self.bake.job {
                Some(job) => {
                    let done = job.done_rows.load(Ordering::Relaxed) as f32 / job.total_rows.max(1) as f32;
                    let buffer = job.buffer.lock().ok().and_then(|b| b.clone());
                    match buffer {
                        Some((node, f)) if done == 0.0 => {
                            ui.add(egui::ProgressBar::new(f).text(format!("computing `{node}`")));
                        }
                        _ => {
                            ui.add(egui::ProgressBar::new(done).show_percentage());
                        }
                    }
                    if ui.button("Cancel").clicked() {
                        job.cancel.store(true, Ordering::Relaxed);
                    }
                    match job.result.try_recv() {
                        Ok(Ok(paths)) => {
                            self.bake.message = format!(
                                "Wrote {}",
                                paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
                            );
                            self.bake.job = None;
                        }
                        Ok(Err(e)) => {
                            self.bake.message = e;
                            self.bake.job = None;
                        }
                        Err(_) => ctx.request_repaint_after(std::time::Duration::from_millis(100)),
                    }
                }
                None => {
                    if ui.button("Bake").clicked() {
                        self.start_bake();
                    }
                }
            }
            if !self.bake.message.is_empty() {
                ui.label(&self.bake.message);
            }
        });
        self.bake.open = open;
    }

    /// Starts the bake dialog's bake on a worker thread (the same code as `patina bake`).
    fn start_bake(&mut self) {
        let channels: Vec<Channel> =
            Channel::ALL.into_iter().filter(|c| self.bake.channels.get(c.name()).copied().unwrap_or(false)).collect();
        let bits = if self.bake.sixteen { BitDepth::Sixteen } else { BitDepth::Eight };
        let size = self.bake.size;
        if let Err(e) = bake::check_size(size as u64, size as u64, &channels, bits) {
            self.bake.message = e.to_string();
            return;
        }
        let mut program = match compile(&self.graph) {
            Ok(p) => p,
            Err(d) => {
                self.bake.message = format!("The graph is not valid: {}", d[0]);
                return;
            }
        };
        // The previews' images, unless the worker computed some on its GPU: a bake
        // computes the CPU reference.
        let cache = if self.renderer.buffers_on_gpu.load(Ordering::Relaxed) {
            Arc::new(crate::buffer::BufferCache::new())
        } else {
            self.renderer.cache.clone()
        };
        let base_dir = self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
        let stem =
            self.path.as_ref().and_then(|p| p.file_stem()).map_or("bake".into(), |s| s.to_string_lossy().into_owned());
        let out = PathBuf::from(&self.bake.folder).join(format!("{stem}.png"));
        let (done_rows, cancel) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicBool::new(false)));
        let (tx, rx) = std::sync::mpsc::channel();
        let (d, c) = (done_rows.clone(), cancel.clone());
        let buffer = Arc::new(std::sync::Mutex::new(None));
        let stage = buffer.clone();
        std::thread::spawn(move || {
            let cancelled = || c.load(Ordering::Relaxed);
            let progress = |node: &str, f: f32| {
                if let Ok(mut s) = stage.lock() {
                    *s = Some((node.to_string(), f));
                }
            };
            let env = crate::buffer::BufferEnv {
                cancel: &cancelled,
                progress: &progress,
                ..crate::buffer::BufferEnv::new(&cache)
            }
            .with_base_dir(base_dir.as_deref());
            let root = Some(program.output);
            let result = program
                .prepare_buffers(&env, root)
                .map_err(|e| e.to_string())
                .and_then(|()| {
                    bake::bake(&program, size, size, &channels, &|done, _| d.store(done, Ordering::Relaxed), &cancelled)
                        .map_err(|e| e.to_string())
                })
                .and_then(|images| {
                    let mut paths = Vec::new();
                    for image in &images {
                        let path = if images.len() > 1 { bake::channel_path(&out, image.channel) } else { out.clone() };
                        bake::write_png(image, bits, &path).map_err(|e| e.to_string())?;
                        paths.push(path);
                    }
                    Ok(paths)
                });
            let _ = tx.send(result);
        });
        self.bake.job = Some(BakeJob { done_rows, buffer, total_rows: size as u64, cancel, result: rx });
        self.bake.message.clear();
    }

    fn unsaved_modal(&mut self, ctx: &egui::Context) {
        let Some(action) = self.pending.clone() else { return };
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label("The graph has changes that are not saved.");
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    answer = Some("save");
                }
                if ui.button("Discard").clicked() {
                    answer = Some("discard");
                }
                if ui.button("Cancel").clicked() {
                    answer = Some("cancel");
                }
            });
        });
        match answer {
            Some("save") => {
                self.save();
                self.pending = None;
                if !self.is_dirty() {
                    self.perform(action);
                }
            }
            Some("discard") => {
                self.pending = None;
                self.saved = self.graph.clone();
                self.perform(action);
            }
            Some(_) => self.pending = None,
            None => {}
        }
    }
}

/// Validation diagnostics, and for a valid graph naga's verdict on its generated WGSL
/// (on the node whose code it is in): what the GPU path would refuse shows on the canvas.
/// Also returns the compiled program, so that the caller does not compile twice.
/// A graph's diagnostics, its program when it compiles, and each node's cost per pixel.
type Diagnosis = (Vec<Diagnostic>, Option<crate::compile::Program>, BTreeMap<NodeId, f64>);

fn diagnose(graph: &Graph) -> Diagnosis {
    let (result, costs) = crate::compile::compile_costed(graph);
    match result {
        Err(d) => (d, None, costs),
        Ok(program) => {
            let mut d = program.warnings.clone();
            match crate::wgsl::generate(&program, crate::wgsl::Root::Material, crate::wgsl::ParamSource::Buffer) {
                Ok(module) => d.extend(module.validate().err().unwrap_or_default()),
                Err(errors) => d.extend(errors),
            }
            (d, Some(program), costs)
        }
    }
}

/// How the UI thread looks up buffer images the worker computed (it computes none).
fn buffer_env<'a>(cache: &'a crate::buffer::BufferCache, graph_path: Option<&Path>) -> crate::buffer::BufferEnv<'a> {
    crate::buffer::BufferEnv::new(cache).with_base_dir(graph_path.and_then(Path::parent))
}

/// Where the recent-files list lives.
fn recent_file() -> Option<PathBuf> {
    std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config/patina/recent.txt"))
}

fn load_recent() -> Vec<PathBuf> {
    recent_file()
        .and_then(|f| std::fs::read_to_string(f).ok())
        .map(|t| t.lines().filter(|l| !l.is_empty()).map(PathBuf::from).collect())
        .unwrap_or_default()
}

fn save_recent(list: &[PathBuf]) {
    if let Some(f) = recent_file() {
        if let Some(dir) = f.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let text: String = list.iter().map(|p| format!("{}\n", p.display())).collect();
        let _ = file::write_atomic(&f, text.as_bytes());
    }
}

/// The eframe application around an [`Editor`].
pub struct App {
    /// The editor.
    pub editor: Editor,
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.editor.frame_time = frame.info().cpu_usage;
        if ui.ctx().input(|i| i.viewport().close_requested()) && !self.editor.close_allowed() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.editor.guarded(Guarded::Close);
        }
        self.editor.ui(ui);
        if self.editor.close_allowed && self.editor.pending.is_none() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

/// Opens the editor window on `path` (or the default graph).
pub fn run(path: Option<PathBuf>) -> Result<(), eframe::Error> {
    let mut editor = Editor::with_default_graph();
    if let Some(p) = &path {
        let _ = editor.open_path(p);
    }
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1440.0, 900.0])
            .with_drag_and_drop(true)
            .with_title("Patina"),
        ..Default::default()
    };
    eframe::run_native(
        "Patina",
        options,
        Box::new(|cc| {
            if let Some(rs) = &cc.wgpu_render_state {
                view3d::install(rs);
                editor.view3d = Some(view3d::View3d { software: view3d::is_software(rs), ..Default::default() });
                editor.show_3d = true;
            }
            Ok(Box::new(App { editor }))
        }),
    )
}
