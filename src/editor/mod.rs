//! The Patina editor (eframe + egui): node canvas, inspector, previews, files, undo.
//!
//! [`Editor`] holds the document (the model) and all UI state; [`Editor::ui`] draws one
//! frame. It does not need a window: the tests drive it with egui_kittest.

mod bake_dialog;
pub mod canvas;
mod document;
pub mod edit;
pub mod files;
pub mod history;
pub mod inspector;
pub mod library_pictures;
pub mod placement;
mod previews;
pub mod recovery;
pub mod render;
mod side_panel;
pub mod subgraphs;
pub mod thumbnails;
pub mod view2d;
pub mod view3d;

use crate::bake::Channel;
use crate::compile::{Diagnostic, Severity};
use crate::file;
use crate::graph::{Graph, NodeId};
use canvas::CanvasState;
use history::History;
use render::{PreviewTarget, Renderer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// Open the graph a session that died left (its index in [`Editor::orphans`]).
    Recover(usize),
    /// File > New from library: a new graph that is a copy of this library graph.
    CopyOf(String),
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
    /// Why the last file could not be opened (file, line, column) or saved, shown as a red
    /// banner over the canvas until dismissed or a file opens or saves.
    pub file_error: Option<String>,
    /// When `status` was set (in egui's clock): it fades after a few seconds.
    status_since: Option<f64>,
    /// How files and folders are chosen (native dialog or the in-app browser).
    pub picker: files::Picker,
    /// What to do once the in-app browser has saved the graph (the unsaved-changes
    /// question's Save, on an untitled graph).
    after_save: Option<Guarded>,
    /// The window title last sent to the window.
    shown_title: String,
    /// What one pixel of each node costs, in kernel evaluations (see [`crate::cost`]).
    pub costs: BTreeMap<NodeId, f64>,
    /// The bake size they were counted for, and each buffer node's image (side and bytes)
    /// at the previews' size and at that bake size, counted when the graph changes: shown
    /// in the status bar.
    pub buffer_sizes: (u32, BTreeMap<NodeId, [(usize, u64); 2]>),
    /// What the worker is computing for buffer nodes, shown in the status bar.
    buffer_progress: Option<(NodeId, f32)>,
    /// The buffer cache generation the 3D view's program last took its images from.
    buffers_seen: u64,
    /// What the 2D preview shows when no node is selected.
    pub preview_channel: Channel,
    /// The 2D preview: its picture, repeats, zoom, reading and histogram.
    pub view2d: view2d::View2d,
    renderer: Renderer,
    rendered_graph: Option<(Graph, Option<PreviewTarget>)>,
    thumbnails: thumbnails::Thumbnails,
    thumbnail_generation: BTreeMap<NodeId, u64>,
    thumbnail_request: u64,
    preview_generation: u64,
    /// How long the last thumbnail refresh took, from the edit to the last image.
    pub last_refresh: Option<std::time::Duration>,
    /// Whether the status bar shows timings (off for pixel snapshots, which must not vary).
    pub show_timings: bool,
    /// The most memory a bake's buffer nodes may take; `None`: most of the memory free
    /// when the bake starts (what `patina bake` allows too).
    pub bake_memory_limit: Option<u64>,
    /// Whether the window is cleared to the canvas's colour before egui paints (see
    /// [`canvas::CanvasState::cleared_to_background`]).
    pub cleared_to_background: bool,
    /// CPU time of the last frame, as eframe measures it.
    pub frame_time: Option<f32>,
    /// Files opened or saved recently, newest first.
    pub recent: Vec<PathBuf>,
    /// The action waiting on the unsaved-changes question.
    pub pending: Option<Guarded>,
    bake: bake_dialog::BakeDialog,
    close_allowed: bool,
    /// The 3D preview, where the editor runs on eframe's wgpu renderer.
    pub view3d: Option<view3d::View3d>,
    /// Whether the preview panel shows 3D (else 2D).
    pub show_3d: bool,
    /// The graphs above the one shown, while a subgraph instance is open.
    pub levels: Vec<subgraphs::Level>,
    /// Where `Library(..)` references look (the user's folder, then the shipped library).
    pub library: crate::subgraph::Library,
    /// Each instance's interface, as resolved when the graph last changed.
    pub interfaces: canvas::Interfaces,
    menu_was_open: bool,
    /// The library's sphere pictures for the add-node menu, made when it first opens.
    pub library_pictures: library_pictures::LibraryPictures,
    /// Recovery copies of unsaved work, once enabled ([`Editor::enable_recovery`]).
    pub recovery: Option<recovery::Recovery>,
    /// What editors that died left, offered until recovered, discarded or put off.
    orphans: Vec<recovery::Orphan>,
    /// Their sessions' locks, held while the offer stands.
    orphan_locks: Vec<std::fs::File>,
    /// Whether the user put the offer off until the next start.
    recovery_later: bool,
}

impl Editor {
    /// An editor on `graph` (from `path`, if it came from a file).
    pub fn new(graph: Graph, path: Option<PathBuf>) -> Editor {
        let library = subgraphs::load_library();
        let resolver = crate::subgraph::Resolver {
            dir: path.as_deref().and_then(Path::parent).map(Path::to_path_buf),
            library: library.clone(),
            outer: Vec::new(),
        };
        let (diagnostics, _, costs) = diagnose(&graph, &resolver);
        Editor {
            library,
            levels: Vec::new(),
            interfaces: canvas::Interfaces::new(),
            menu_was_open: false,
            library_pictures: Default::default(),
            history: History::new(&graph),
            saved: graph.clone(),
            graph,
            path,
            canvas: CanvasState::default(),
            status: String::new(),
            diagnostics,
            shown_title: String::new(),
            file_error: None,
            status_since: None,
            picker: files::Picker::default(),
            after_save: None,
            costs,
            buffer_sizes: Default::default(),
            preview_channel: Channel::BaseColor,
            view2d: view2d::View2d::default(),
            renderer: Renderer::new(),
            rendered_graph: None,
            thumbnails: thumbnails::Thumbnails::new(THUMBNAIL),
            thumbnail_generation: BTreeMap::new(),
            thumbnail_request: 0,
            preview_generation: 0,
            last_refresh: None,
            buffer_errors: Vec::new(),
            buffer_progress: None,
            buffers_seen: 0,
            show_timings: true,
            bake_memory_limit: None,
            cleared_to_background: false,
            frame_time: None,
            recent: document::load_recent(),
            pending: None,
            bake: bake_dialog::BakeDialog::default(),
            close_allowed: false,
            view3d: None,
            show_3d: false,
            recovery: None,
            orphans: Vec::new(),
            orphan_locks: Vec::new(),
            recovery_later: false,
        }
    }

    /// An editor on the default example graph.
    pub fn with_default_graph() -> Editor {
        let graph = file::from_str(DEFAULT_GRAPH, "default graph").expect("the default graph parses");
        Editor::new(graph, None)
    }

    /// An editor on the graph at `path`; if it cannot be read, on an empty untitled graph
    /// (never an unrelated example) with the reason in the red banner.
    pub fn open_or_empty(path: &Path) -> Editor {
        let mut empty = Graph::default();
        edit::add_node(&mut empty, crate::compile::OUTPUT_KIND, crate::graph::Position { x: 400.0, y: 100.0 });
        let mut editor = Editor::new(empty, None);
        let _ = editor.open_path(path);
        editor
    }

    /// The status message, for six seconds after it was set (then it fades out).
    fn status_line(&mut self, ui: &mut egui::Ui) {
        if self.status.is_empty() {
            return;
        }
        let now = ui.input(|i| i.time);
        let since = *self.status_since.get_or_insert(now);
        let left = 6.0 - (now - since);
        if left <= 0.0 {
            self.status.clear();
            return;
        }
        ui.label(&self.status);
        ui.ctx().request_repaint_after(std::time::Duration::from_secs_f64(left));
    }

    /// A file that could not be opened or saved, in red where the user is looking.
    fn file_error_banner(&mut self, ui: &mut egui::Ui) {
        let Some(message) = self.file_error.clone() else { return };
        let red = egui::Color32::from_rgb(120, 30, 30);
        egui::Frame::NONE.fill(red).inner_margin(8.0).show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(egui::Color32::WHITE, message);
                if ui.button("Dismiss").clicked() {
                    self.file_error = None;
                }
            });
        });
    }

    /// Shows `message` in the status bar for a few seconds.
    pub fn set_status(&mut self, message: String) {
        self.status = message;
        self.status_since = None;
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

    /// The bake dialog's folder.
    pub fn bake_folder(&self) -> &str {
        &self.bake.folder
    }

    /// The bake dialog's last message ("Wrote ...", or what went wrong).
    pub fn bake_message(&self) -> &str {
        &self.bake.message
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
                self.status_line(ui);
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
                    let n = self.graph.nodes.len();
                    ui.weak(format!(
                        "{n} node{} · undo {} · redo {}",
                        if n == 1 { "" } else { "s" },
                        self.history.undo_len(),
                        self.history.redo_len()
                    ));
                });
            });
        });
        egui::Panel::right("side").default_size(330.0).show(ui, |ui| self.side_panel(ui));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
            self.file_error_banner(ui);
            self.breadcrumb_bar(ui);
            let shown: Vec<Diagnostic> = self.diagnostics.iter().chain(&self.buffer_errors).cloned().collect();
            self.canvas.cleared_to_background = self.cleared_to_background;
            let out = canvas::show(ui, &mut self.canvas, &mut self.graph, &shown, &self.thumbnails, &self.interfaces);
            if out.selection_changed {
                self.view2d.pan = egui::Vec2::ZERO;
            }
            if let Some(id) = out.open {
                if let Err(e) = self.open_instance(&id) {
                    self.set_status(format!("Cannot open `{id}`: {e}"));
                }
            }
        });
        // The add-node menu lists the library as it is when the menu opens.
        let menu_open = self.canvas.menu.is_some();
        if menu_open && !self.menu_was_open {
            self.canvas.library = std::sync::Arc::new(self.library.entries());
            self.library_pictures.request(&ctx, &self.canvas.library, &self.library);
        }
        let opened = menu_open && !self.menu_was_open;
        if self.library_pictures.poll(&ctx) || opened {
            for e in self.canvas.library.iter() {
                if let Some(t) = self.library_pictures.get(&e.name) {
                    self.canvas.pictures.insert(e.name.clone(), t.id());
                }
            }
        }
        self.menu_was_open = menu_open;
        self.bake_window(&ctx);
        self.unsaved_modal(&ctx);
        self.recovery_offer(&ctx);
        if let Some((purpose, path)) = self.picker.show(&ctx) {
            self.apply_choice(purpose, path);
        }

        // After the frame's edits: validation, history, previews, title.
        // Moving things on the canvas changes no diagnostic: only the content is compared.
        if self.rendered_graph.as_ref().is_none_or(|(g, _)| !g.same_content(&self.graph)) {
            let resolver = self.resolver();
            let (diagnostics, program, costs) = diagnose(&self.graph, &resolver);
            self.interfaces = self.resolve_interfaces(&resolver);
            self.canvas.resolver = std::sync::Arc::new(resolver);
            self.diagnostics = diagnostics;
            self.costs = costs;
            let sizes = program.as_ref().map(|p| buffer_sizes(p, self.bake.size)).unwrap_or_default();
            self.buffer_sizes = (self.bake.size, sizes);
            self.follow_mesh_map();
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
        // Typing is one step when the field is left (not a step a character), like a drag.
        let interacting = ctx.input(|i| i.pointer.any_down()) || ctx.egui_wants_keyboard_input();
        self.history.update(&self.graph, interacting);
        self.keep_recovery(&ctx);
        self.request_renders();
        // Only when it changes: every viewport command asks for another frame.
        let title = self.title();
        if self.shown_title != title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.shown_title = title;
        }
    }

    /// The 3D view shows the mesh of the graph's first mesh map node (see
    /// [`view3d::View3d::follow_mesh_map`]).
    fn follow_mesh_map(&mut self) {
        let Some(v) = &mut self.view3d else { return };
        let node = self.graph.nodes.values().find(|n| n.kind == crate::nodes::mesh_map::MESH_MAP.id);
        let text = node.map(|n| match n.params.get("mesh") {
            Some(crate::graph::ParamValue::Text(t)) => t.as_str(),
            _ => "",
        });
        v.follow_mesh_map(text, self.path.as_deref().and_then(Path::parent));
    }

    /// Applies a path chosen in the in-app browser to what it was asked for.
    fn apply_choice(&mut self, purpose: files::Purpose, path: PathBuf) {
        match purpose {
            files::Purpose::OpenGraph => self.guarded(Guarded::Open(path)),
            files::Purpose::SaveGraph => {
                if self.save_to(&path).is_ok() {
                    if let Some(action) = self.after_save.take() {
                        self.perform(action);
                    }
                }
            }
            files::Purpose::BakeFolder => self.bake.folder = path.display().to_string(),
            files::Purpose::Image { node, param, .. } => {
                let base_dir = self.path.as_deref().and_then(Path::parent);
                let text = inspector::relative_to(base_dir, &path);
                if let Some(n) = self.graph.nodes.get_mut(&node) {
                    n.params.insert(param, crate::graph::ParamValue::Text(text));
                }
            }
            files::Purpose::SaveSubgraph => self.save_subgraph_as_file(&path),
            files::Purpose::LibraryFolder => self.set_library_folder(Some(path)),
            files::Purpose::Mesh => {
                if let Some(v) = &mut self.view3d {
                    v.load_mesh(&path);
                }
            }
        }
    }
}

/// Validation diagnostics, and for a valid graph naga's verdict on its generated WGSL
/// (on the node whose code it is in): what the GPU path would refuse shows on the canvas.
/// Also returns the compiled program, so that the caller does not compile twice.
/// A graph's diagnostics, its program when it compiles, and each node's cost per pixel.
type Diagnosis = (Vec<Diagnostic>, Option<crate::compile::Program>, BTreeMap<NodeId, f64>);

fn diagnose(graph: &Graph, resolver: &crate::subgraph::Resolver) -> Diagnosis {
    let (result, costs) = crate::compile::compile_costed(graph, &resolver.context());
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

/// The side and bytes of each buffer node's image at the previews' size and at a bake of
/// `bake` pixels.
fn buffer_sizes(program: &crate::compile::Program, bake: u32) -> BTreeMap<NodeId, [(usize, u64); 2]> {
    let (preview, baked) = (program.buffer_footprint(PREVIEW_BUFFERS, None), program.buffer_footprint(bake, None));
    let (preview, baked) = (preview.nodes, baked.nodes);
    preview.iter().zip(baked).map(|(p, b)| (p.id.clone(), [(p.side, p.kept), (b.side, b.kept)])).collect()
}

/// The output size the editor computes buffer images for: its previews, thumbnails and
/// 3D view share them (a bake computes its own, at its size).
pub const PREVIEW_BUFFERS: u32 = 512;

/// How buffer images are sized for the previews, and how the UI thread looks up those the
/// worker computed (it computes none): for [`PREVIEW_BUFFERS`].
fn buffer_env<'a>(cache: &'a crate::buffer::BufferCache, graph_path: Option<&Path>) -> crate::buffer::BufferEnv<'a> {
    crate::buffer::BufferEnv::new(cache)
        .with_base_dir(graph_path.and_then(Path::parent))
        .with_output_size(PREVIEW_BUFFERS)
}

/// The eframe application around an [`Editor`].
pub struct App {
    /// The editor.
    pub editor: Editor,
}

impl eframe::App for App {
    /// The canvas's colour: the canvas is most of the window, and leaves its background to
    /// this clear ([`canvas::CanvasState::cleared_to_background`]).
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        canvas::BACKGROUND.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.editor.frame_time = frame.info().cpu_usage;
        if ui.ctx().input(|i| i.viewport().close_requested()) && !self.editor.close_allowed() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.editor.guarded(Guarded::Close);
        }
        self.editor.ui(ui);
        if self.editor.quitting() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// A clean quit: the unsaved changes were saved or discarded, so no copy is kept.
    fn on_exit(&mut self) {
        self.editor.quit_cleanly();
    }
}

/// Opens the editor window on `path` (or the default graph).
pub fn run(path: Option<PathBuf>) -> Result<(), eframe::Error> {
    let mut editor = match &path {
        Some(p) => Editor::open_or_empty(p),
        None => Editor::with_default_graph(),
    };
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
                let software = view3d::is_software(rs);
                let mut view = view3d::View3d { software, ..Default::default() };
                if software {
                    // Per-fragment evaluation on the CPU is about a frame a second: bake.
                    view.settings.evaluation = crate::preview3d::Evaluation::Baked;
                }
                editor.view3d = Some(view);
                editor.show_3d = true;
                // The file's own previews, now that the 3D one exists.
                if let Some(v) = editor.graph.layout.view.clone() {
                    editor.apply_view_settings(&v);
                }
            }
            editor.cleared_to_background = true;
            if let Some(root) = recovery::Recovery::default_root() {
                editor.enable_recovery(root);
            }
            Ok(Box::new(App { editor }))
        }),
    )
}
