//! The document side of the editor: files (open, save, save as, drop, recent files), the
//! unsaved-changes question, undo and redo, the menu bar and keyboard shortcuts.

use crate::editor::canvas::{self, CanvasState};
use crate::editor::files::Purpose;
use crate::editor::{edit, inspector, Editor, Guarded};
use crate::file;
use crate::graph::Graph;
use std::path::{Path, PathBuf};

impl Editor {
    /// Whether the graph differs from the file.
    pub fn is_dirty(&self) -> bool {
        self.graph != self.saved || self.levels.iter().any(|l| l.graph != l.saved)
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
                if let Some(view) = &graph.layout.view {
                    self.apply_view_settings(view);
                }
                // Whatever subgraph was open belongs to the graph being left.
                self.levels.clear();
                self.history.reset(&graph);
                self.saved = graph.clone();
                self.graph = graph;
                self.path = Some(path.to_path_buf());
                self.canvas = CanvasState::default();
                self.remember(path);
                self.file_error = None;
                self.set_status(format!("Opened {}", path.display()));
                Ok(())
            }
            Err(e) => {
                // Said where the user looks: a red banner over the canvas, naming the file,
                // line and column; the graph that was open stays.
                let message = e.to_string();
                self.file_error = Some(message.clone());
                self.set_status(format!("Could not open {}", path.display()));
                Err(message)
            }
        }
    }

    /// Saves atomically to `path` (which becomes the document's path).
    pub fn save_to(&mut self, path: &Path) -> Result<(), String> {
        // The previews' settings go with the file, so it reopens as it was left (not an
        // edit: no undo step, and changing a preview never makes the graph unsaved).
        let committed = self.history_is_current();
        self.graph.layout.view = Some(self.view_settings());
        if committed {
            self.history.amend(&self.graph);
        }
        file::save(&self.graph, path).map_err(|e| {
            self.file_error = Some(format!("Cannot save {}: {e}", path.display()));
            self.status = format!("Cannot save {}", path.display());
            self.status.clone()
        })?;
        self.saved = self.graph.clone();
        self.path = Some(path.to_path_buf());
        self.remember(path);
        self.file_error = None;
        self.set_status(format!("Saved {}", path.display()));
        Ok(())
    }

    /// Whether the history's last state is the graph as it is (no edit waiting to be
    /// recorded).
    fn history_is_current(&self) -> bool {
        self.history.is_current(&self.graph)
    }

    /// A new, empty-but-for-an-output graph.
    pub fn new_document(&mut self) {
        let mut graph = Graph::default();
        edit::add_node(&mut graph, "output", crate::graph::Position { x: 400.0, y: 100.0 });
        self.levels.clear();
        self.history.reset(&graph);
        self.saved = graph.clone();
        self.graph = graph;
        self.path = None;
        self.canvas = CanvasState::default();
    }

    /// A new graph that is a copy of library graph `name`, a material to start from: its
    /// nodes, exposed parameters and presets, never saved (closing asks), its file chosen
    /// at the first save. A graph that cannot be read is said in the banner.
    pub fn new_from_library(&mut self, name: &str) {
        let cx = crate::subgraph::Context { library: &self.library, ..crate::subgraph::Context::default() };
        let r = crate::graph::GraphRef::Library(name.to_string());
        match crate::subgraph::definition(&r, &Graph::default(), &cx) {
            Ok(graph) => {
                self.levels.clear();
                self.history.reset(&graph);
                // New work: unsaved until the user saves it somewhere of their own.
                self.saved = Graph::default();
                self.graph = graph;
                self.path = None;
                self.canvas = CanvasState::default();
                self.file_error = None;
                self.set_status(format!("A copy of `{name}`: edit it, then save it as your own"));
            }
            Err(e) => self.file_error = Some(format!("Cannot copy library graph `{name}`: {e}")),
        }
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

    pub(super) fn perform(&mut self, action: Guarded) {
        match action {
            Guarded::New => self.new_document(),
            Guarded::Open(path) => {
                let _ = self.open_path(&path);
            }
            Guarded::Close => self.close_allowed = true,
            Guarded::Recover(k) => self.recover(k),
            Guarded::CopyOf(name) => self.new_from_library(&name),
        }
    }

    pub(super) fn remember(&mut self, path: &Path) {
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

    /// Whether the user asked to quit and nothing holds it back: the window closes.
    pub fn quitting(&self) -> bool {
        self.close_allowed && self.pending.is_none()
    }

    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let (redo, undo, redo_y, save_as, save, open, new, quit) = ctx.input_mut(|i| {
            // Shift+Z first: egui matches shortcuts ignoring extra Shift, so Ctrl+Z would
            // also take Ctrl+Shift+Z.
            (
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::S)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::S)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::O)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::N)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Q)),
            )
        });
        if quit {
            self.guarded(Guarded::Close);
        }
        if redo || redo_y {
            self.redo();
        } else if undo {
            self.undo();
        }
        if save_as {
            self.save_as_dialog();
        } else if save {
            self.save();
        }
        if open {
            self.open_dialog();
        }
        if new {
            self.guarded(Guarded::New);
        }
        self.subgraph_shortcuts(ctx);
    }

    /// Ctrl+G groups, Ctrl+Shift+G ungroups, Esc goes back up out of a subgraph (when no
    /// menu, dialog or text field has it).
    fn subgraph_shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let typing = ctx.egui_wants_keyboard_input();
        let (ungroup, group, up, frame) = ctx.input_mut(|i| {
            (
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::G)),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::G)),
                !typing && i.key_pressed(Key::Escape),
                i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::J)),
            )
        });
        if frame {
            self.frame_selection();
        }
        if ungroup {
            self.ungroup_selection();
        } else if group {
            self.group_selection();
        }
        let busy = self.canvas.menu.is_some() || self.pending.is_some() || self.picker.browser.is_some();
        if up && !busy && self.in_subgraph() {
            self.go_up();
        }
    }

    pub(super) fn save(&mut self) {
        if self.in_subgraph() {
            self.save_levels();
            return;
        }
        match self.path.clone() {
            Some(p) => {
                let _ = self.save_to(&p);
            }
            None => self.save_as_dialog(),
        }
    }

    /// The folder file dialogs start in: the graph's own, else the latest recent file's.
    pub(super) fn start_folder(&self) -> Option<PathBuf> {
        let file = self.path.as_ref().or(self.recent.first())?;
        file.parent().map(Path::to_path_buf)
    }

    pub(super) fn open_dialog(&mut self) {
        let dir = self.start_folder();
        if let Some(path) = self.picker.request(Purpose::OpenGraph, dir.as_deref(), "", &self.recent) {
            self.guarded(Guarded::Open(path));
        }
    }

    pub(super) fn save_as_dialog(&mut self) {
        let dir = self.start_folder();
        let name = self
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or("graph.ron".into(), |n| n.to_string_lossy().into_owned());
        if let Some(path) = self.picker.request(Purpose::SaveGraph, dir.as_deref(), &name, &self.recent) {
            let _ = self.save_to(&path);
        }
    }

    /// A dropped graph file opens; a dropped picture becomes an image node where it was
    /// dropped.
    pub(super) fn dropped_files(&mut self, ctx: &egui::Context) {
        let (dropped, pointer) = ctx.input(|i| (i.raw.dropped_files.clone(), i.pointer.hover_pos()));
        let paths: Vec<PathBuf> =
            dropped.iter().map(|f| f.path().to_path_buf()).filter(|p| !p.as_os_str().is_empty()).collect();
        let is = |p: &Path, exts: &[&str]| {
            p.extension().and_then(|e| e.to_str()).is_some_and(|e| exts.iter().any(|x| x.eq_ignore_ascii_case(e)))
        };
        if let Some(path) = paths.iter().find(|p| is(p, &["ron"])) {
            self.guarded(Guarded::Open(path.clone()));
            return;
        }
        let mut at = pointer.unwrap_or(self.canvas.rect.center());
        for path in paths.iter().filter(|p| is(p, &["png", "jpg", "jpeg"])) {
            let p = self.canvas.to_canvas(at);
            let Some(id) = edit::add_node(&mut self.graph, "image", crate::graph::Position { x: p.x, y: p.y }) else {
                continue;
            };
            let base_dir = self.path.as_deref().and_then(Path::parent);
            let text = inspector::relative_to(base_dir, path);
            if let Some(n) = self.graph.nodes.get_mut(&id) {
                n.params.insert("file".into(), crate::graph::ParamValue::Text(text));
            }
            self.canvas.raise([&id]);
            self.canvas.selection = [id].into();
            at += egui::vec2(24.0, 24.0);
        }
    }

    pub(super) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.add(egui::Button::new("New").shortcut_text("Ctrl+N")).clicked() {
                    self.guarded(Guarded::New);
                }
                ui.menu_button("New from library", |ui| {
                    ui.weak("A copy of a material or filter to start from");
                    // The library as the add-node menu last read it (read once if it never was).
                    if self.canvas.library.is_empty() {
                        self.canvas.library = std::sync::Arc::new(self.library.entries());
                    }
                    let entries = self.canvas.library.clone();
                    egui::ScrollArea::vertical().max_height(420.0).show(ui, |ui| {
                        for e in entries.iter() {
                            if ui.button(&e.name).on_hover_text(e.description()).clicked() {
                                self.guarded(Guarded::CopyOf(e.name.clone()));
                                ui.close();
                            }
                        }
                    });
                });
                if ui.add(egui::Button::new("Open…").shortcut_text("Ctrl+O")).clicked() {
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
                if ui.add(egui::Button::new("Save").shortcut_text("Ctrl+S")).clicked() {
                    self.save();
                }
                if ui.add(egui::Button::new("Save as…").shortcut_text("Ctrl+Shift+S")).clicked() {
                    self.save_as_dialog();
                }
                ui.separator();
                if ui.button("Bake…").clicked() {
                    self.open_bake_dialog();
                }
                ui.separator();
                let folder = self.library.dirs.first().map_or("none".into(), |d| d.display().to_string());
                let tip = format!("Your own subgraphs (`name.ron` files) for the add-node menu; now: {folder}");
                if ui.button("Library folder…").on_hover_text(tip).clicked() {
                    let dir = self.library.dirs.first().cloned().or_else(|| self.start_folder());
                    if let Some(p) = self.picker.request(Purpose::LibraryFolder, dir.as_deref(), "", &self.recent) {
                        self.set_library_folder(Some(p));
                    }
                }
                ui.separator();
                if ui.add(egui::Button::new("Quit").shortcut_text("Ctrl+Q")).clicked() {
                    self.guarded(Guarded::Close);
                }
            });
            ui.menu_button("Edit", |ui| self.edit_menu(ui));
            ui.menu_button("View", |ui| {
                if ui.add(egui::Button::new("Frame all").shortcut_text("F")).clicked() {
                    self.canvas.frame_all = true;
                }
                ui.horizontal(|ui| {
                    ui.label("Preview repeats");
                    for n in 1..=3 {
                        ui.selectable_value(&mut self.view2d.tiles, n, format!("{n} × {n}"));
                    }
                });
            });
        });
    }

    /// Undo and redo, selection, duplicate, delete and add, each with its shortcut.
    fn edit_menu(&mut self, ui: &mut egui::Ui) {
        let can_undo = self.history.undo_len() > 0 || self.is_dirty();
        if ui.add_enabled(can_undo, egui::Button::new("Undo").shortcut_text("Ctrl+Z")).clicked() {
            self.undo();
        }
        let redo = egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z");
        if ui.add_enabled(self.history.redo_len() > 0, redo).clicked() {
            self.redo();
        }
        ui.separator();
        if ui.add(egui::Button::new("Add node…").shortcut_text("Shift+A / Tab")).clicked() {
            let at = self.canvas.rect.center();
            self.canvas.open_menu(at);
        }
        if ui.add(egui::Button::new("Select all").shortcut_text("Ctrl+A")).clicked() {
            self.canvas.selection = self.graph.nodes.keys().cloned().collect();
        }
        let some = !self.canvas.selection.is_empty();
        if ui.add_enabled(some, egui::Button::new("Duplicate").shortcut_text("Ctrl+D")).clicked() {
            let copies = edit::duplicate(&mut self.graph, &self.canvas.selection);
            self.canvas.raise(&copies);
            self.canvas.selection = copies;
        }
        if ui.add_enabled(some, egui::Button::new("Mute / unmute").shortcut_text("M")).clicked() {
            edit::toggle_mute(&mut self.graph, &self.canvas.selection);
        }
        if ui.add_enabled(some, egui::Button::new("Delete").shortcut_text("Del")).clicked() {
            edit::delete_nodes(&mut self.graph, &self.canvas.selection);
            self.canvas.selection.clear();
        }
        ui.separator();
        if ui.add_enabled(some, egui::Button::new("Frame selection").shortcut_text("Ctrl+J")).clicked() {
            self.frame_selection();
        }
        if ui.button("Add comment").clicked() {
            let at = self.canvas.to_canvas(self.canvas.rect.center());
            let i = canvas::layout::add_comment(&mut self.graph, crate::graph::Position { x: at.x, y: at.y }, "A note");
            self.canvas.selection.clear();
            self.canvas.item = Some(canvas::layout::Item::Comment(i));
        }
        ui.separator();
        if ui.add_enabled(some, egui::Button::new("Group into subgraph").shortcut_text("Ctrl+G")).clicked() {
            self.group_selection();
        }
        let one_instance = match self.canvas.selection.iter().collect::<Vec<_>>()[..] {
            [id] => self.graph.nodes.get(id).is_some_and(|n| n.kind == crate::subgraph::SUBGRAPH_KIND),
            _ => false,
        };
        if ui.add_enabled(one_instance, egui::Button::new("Ungroup").shortcut_text("Ctrl+Shift+G")).clicked() {
            self.ungroup_selection();
        }
        if ui.add_enabled(one_instance, egui::Button::new("Open subgraph").shortcut_text("double-click")).clicked() {
            if let Some(id) = self.canvas.selection.first().cloned() {
                if let Err(e) = self.open_instance(&id) {
                    self.set_status(format!("Cannot open `{id}`: {e}"));
                }
            }
        }
        if ui.add_enabled(self.in_subgraph(), egui::Button::new("Back up").shortcut_text("Esc")).clicked() {
            self.go_up();
        }
    }

    /// Puts a frame around the selected nodes (Ctrl+J); the inspector then edits its title.
    pub fn frame_selection(&mut self) {
        let ids = self.canvas.selection.clone();
        match canvas::layout::frame_around(&mut self.graph, &self.canvas, &ids, "Frame") {
            Some(i) => {
                self.canvas.selection.clear();
                self.canvas.item = Some(canvas::layout::Item::Frame(i));
            }
            None => self.set_status("Select the nodes to frame first".into()),
        }
    }

    pub(super) fn unsaved_modal(&mut self, ctx: &egui::Context) {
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
                } else if self.picker.browser.is_some() {
                    // An untitled graph: the in-app browser asks where; go on once saved.
                    self.after_save = Some(action);
                }
            }
            Some("discard") => {
                // The action itself replaces the graph; if it fails (a file that does not
                // open), the edits stay, still unsaved.
                self.pending = None;
                self.perform(action);
            }
            Some(_) => self.pending = None,
            None => {}
        }
    }
}

/// Where the recent-files list lives: `$PATINA_CONFIG_DIR`, else `$XDG_CONFIG_HOME/patina`,
/// else `~/.config/patina` (tests point the first at a folder of their own, so they never
/// touch the user's list).
fn recent_file() -> Option<PathBuf> {
    Some(config_dir()?.join("recent.txt"))
}

/// The editor's settings folder (see [`recent_file`]).
pub(super) fn config_dir() -> Option<PathBuf> {
    crate::file::config_dir()
}

pub(super) fn load_recent() -> Vec<PathBuf> {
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
