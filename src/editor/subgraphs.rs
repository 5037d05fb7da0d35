//! Subgraphs in the editor: where the graph's references resolve, each instance's
//! interface, opening an instance to edit its nodes (with a breadcrumb bar back up),
//! grouping and ungrouping, saving an embedded subgraph as its own file, and the user's
//! library folder.

use crate::editor::canvas::{self, CanvasState};
use crate::editor::history::History;
use crate::editor::{document, files, inspector, Editor};
use crate::file;
use crate::graph::GraphRef;
use crate::graph::{Graph, NodeId};
use crate::subgraph::{Library, Resolver};
use std::path::{Path, PathBuf};

/// A graph the editor went down from, kept while one of its instances is open.
pub struct Level {
    /// The graph as it was left (what the open subgraph's edits are written back into).
    pub graph: Graph,
    pub(super) saved: Graph,
    path: Option<PathBuf>,
    history: History,
    canvas: CanvasState,
    /// The instance that was opened.
    pub instance: NodeId,
    /// Where the open subgraph's edits go.
    pub target: Target,
}

impl Level {
    /// The file the level's graph was loaded from, if any.
    pub(super) fn path(&self) -> Option<&PathBuf> {
        self.path.as_ref()
    }
}

/// Where an open subgraph's edits are written when going back up.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// Into the `subgraphs` table of `levels[holder]`'s graph, under `name`.
    Embedded {
        /// The level whose graph holds the table.
        holder: usize,
        /// The name in it.
        name: String,
    },
    /// A graph file of its own (a file reference, or a graph of the user's library).
    File(PathBuf),
    /// A graph shipped with Patina, which is read-only: once edited, a copy is embedded
    /// in the graph above and the instance uses that.
    Shipped(String),
}

impl Editor {
    /// Where the current graph's subgraph references resolve: its file's folder, the
    /// library, and (inside an embedded subgraph) the graphs above whose tables it sees.
    pub fn resolver(&self) -> Resolver {
        let mut outer = Vec::new();
        for level in self.levels.iter().rev() {
            outer.push(level.graph.clone());
            if !matches!(level.target, Target::Embedded { .. }) {
                break;
            }
        }
        outer.reverse();
        // Only the graphs whose tables an embedded graph may name: a file starts afresh.
        if !matches!(self.levels.last().map(|l| &l.target), Some(Target::Embedded { .. })) {
            outer.clear();
        }
        Resolver {
            dir: self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf),
            library: self.library.clone(),
            outer,
        }
    }

    /// Every instance's interface, or why it cannot be read.
    pub(super) fn resolve_interfaces(&self, resolver: &Resolver) -> canvas::Interfaces {
        let cx = resolver.context();
        self.graph
            .nodes
            .iter()
            .filter(|(_, n)| n.kind == crate::subgraph::SUBGRAPH_KIND)
            .map(|(id, n)| (id.clone(), crate::subgraph::interface(n, &self.graph, &cx)))
            .collect()
    }

    /// Sets the user's library folder (`None`: the shipped library only), remembered in
    /// the editor's settings.
    pub fn set_library_folder(&mut self, dir: Option<PathBuf>) {
        self.library = Library { dirs: dir.into_iter().collect() };
        self.canvas.library = std::sync::Arc::new(self.library.entries());
        self.rendered_graph = None;
        save_setting("library.txt", &self.library.dirs.iter().map(|d| d.display().to_string()).collect::<String>());
    }

    /// How deep the editor is: the graphs above the one shown, outermost first, with the
    /// instance opened in each.
    pub fn breadcrumbs(&self) -> Vec<String> {
        let mut names = vec![self.levels.first().map_or_else(|| self.title_name(), |l| name_of(l.path.as_deref()))];
        names.extend(self.levels.iter().map(|l| l.instance.clone()));
        names
    }

    fn title_name(&self) -> String {
        name_of(self.path.as_deref())
    }

    /// Opens instance `id` to edit its graph. Returns why not (a graph that cannot be read).
    pub fn open_instance(&mut self, id: &str) -> Result<(), String> {
        let node = self.graph.nodes.get(id).cloned().ok_or_else(|| format!("there is no node `{id}`"))?;
        let r = node.graph.clone().ok_or_else(|| format!("`{id}` is not a subgraph instance"))?;
        let (child, target, path) = self.find_graph(&r)?;
        let level = Level {
            graph: std::mem::replace(&mut self.graph, child.clone()),
            saved: std::mem::replace(&mut self.saved, child.clone()),
            path: self.path.clone(),
            history: std::mem::replace(&mut self.history, History::new(&child)),
            canvas: std::mem::take(&mut self.canvas),
            instance: id.to_string(),
            target,
        };
        self.levels.push(level);
        if let Some(p) = path {
            self.path = Some(p);
        }
        self.entered();
        Ok(())
    }

    /// The graph `r` names, where its edits go, and its file (for a file).
    fn find_graph(&self, r: &GraphRef) -> Result<(Graph, Target, Option<PathBuf>), String> {
        let dir = self.path.as_deref().and_then(Path::parent);
        match r {
            GraphRef::Embedded(name) => {
                if let Some(g) = self.graph.subgraphs.get(name) {
                    let holder = self.levels.len();
                    return Ok((g.clone(), Target::Embedded { holder, name: name.clone() }, None));
                }
                let found =
                    self.levels.iter().enumerate().rev().find_map(|(k, l)| Some((k, l.graph.subgraphs.get(name)?)));
                let (holder, g) = found.ok_or_else(|| format!("there is no embedded graph `{name}`"))?;
                Ok((g.clone(), Target::Embedded { holder, name: name.clone() }, None))
            }
            GraphRef::File(p) => {
                let path = dir.map_or_else(|| PathBuf::from(p), |d| d.join(p));
                let g = file::load(&path).map_err(|e| e.to_string())?;
                Ok((g, Target::File(path.clone()), Some(path)))
            }
            GraphRef::Library(name) => {
                let entry = self.library.entries().into_iter().find(|e| e.name == *name);
                match entry.and_then(|e| e.file) {
                    Some(path) => {
                        let g = file::load(&path).map_err(|e| e.to_string())?;
                        Ok((g, Target::File(path.clone()), Some(path)))
                    }
                    None => {
                        let g = crate::subgraph::definition(r, &Graph::default(), &crate::subgraph::Context::default())
                            .map_err(|e| e.to_string())?;
                        Ok((g, Target::Shipped(name.clone()), None))
                    }
                }
            }
        }
    }

    /// After going down or up: a fresh view, everything recomputed.
    fn entered(&mut self) {
        self.rendered_graph = None;
        self.thumbnails.clear();
        self.thumbnail_generation.clear();
        self.canvas.frame_all = true;
    }

    /// Writes the open subgraph back where it belongs (without leaving it).
    fn commit_top(&mut self) -> Result<(), String> {
        let Some(top) = self.levels.len().checked_sub(1) else { return Ok(()) };
        let child = self.graph.clone();
        match self.levels[top].target.clone() {
            Target::Embedded { holder, name } => {
                let table = &mut self.levels[holder].graph.subgraphs;
                if table.get(&name) != Some(&child) {
                    table.insert(name, child);
                }
            }
            Target::File(path) => {
                if child != self.saved {
                    file::save(&child, &path).map_err(|e| format!("Cannot save {}: {e}", path.display()))?;
                    self.saved = child;
                }
            }
            Target::Shipped(name) => {
                if child != self.saved {
                    let parent = &mut self.levels[top].graph;
                    let copy = (1..)
                        .map(|n| if n == 1 { name.clone() } else { format!("{name}_{n}") })
                        .find(|n| !parent.subgraphs.contains_key(n))
                        .expect("unbounded");
                    parent.subgraphs.insert(copy.clone(), child);
                    let instance = self.levels[top].instance.clone();
                    if let Some(n) = self.levels[top].graph.nodes.get_mut(&instance) {
                        n.graph = Some(GraphRef::Embedded(copy.clone()));
                    }
                    self.levels[top].target = Target::Embedded { holder: top, name: copy.clone() };
                    self.set_status(format!(
                        "The shipped `{name}` is read-only: your edits are in `{copy}`, embedded in this graph"
                    ));
                }
            }
        }
        Ok(())
    }

    /// Goes back up one level, writing the subgraph's edits where they belong; on a
    /// failure (a file that cannot be written) stays, with the reason in the banner.
    pub fn go_up(&mut self) -> bool {
        if let Err(e) = self.commit_top() {
            self.file_error = Some(e);
            return false;
        }
        let Some(level) = self.levels.pop() else { return false };
        let opened = level.instance.clone();
        self.graph = level.graph;
        self.saved = level.saved;
        self.path = level.path;
        self.history = level.history;
        self.canvas = level.canvas;
        self.canvas.selection = [opened].into();
        self.entered();
        self.canvas.frame_all = false;
        true
    }

    /// Goes up until `depth` levels remain (0: the file's own graph).
    pub fn go_up_to(&mut self, depth: usize) {
        while self.levels.len() > depth {
            if !self.go_up() {
                return;
            }
        }
    }

    /// Whether a subgraph is open.
    pub fn in_subgraph(&self) -> bool {
        !self.levels.is_empty()
    }

    /// Groups the selected nodes into an embedded subgraph (Ctrl+G).
    pub fn group_selection(&mut self) {
        let resolver = self.resolver();
        match crate::grouping::group(&mut self.graph, &self.canvas.selection, &resolver.context()) {
            Ok(id) => {
                self.canvas.raise([&id]);
                self.canvas.selection = [id.clone()].into();
                self.set_status(format!("Grouped into `{id}`: double-click it to edit its nodes"));
            }
            Err(e) => self.set_status(format!("Cannot group: {e}")),
        }
    }

    /// Ungroups the selected instance (Ctrl+Shift+G).
    pub fn ungroup_selection(&mut self) {
        let [id] = &self.canvas.selection.iter().cloned().collect::<Vec<_>>()[..] else {
            self.set_status("Select one subgraph instance to ungroup".into());
            return;
        };
        let resolver = self.resolver();
        let id = id.clone();
        match crate::grouping::ungroup(&mut self.graph, &id, &resolver.context()) {
            Ok(ids) => {
                self.canvas.raise(&ids);
                self.canvas.selection = ids;
            }
            Err(e) => self.set_status(format!("Cannot ungroup `{id}`: {e}")),
        }
    }

    /// Saves: the open subgraph's file, or (inside an embedded subgraph) every level's
    /// edits written back up and the file at the top saved.
    pub(super) fn save_levels(&mut self) {
        if let Some(Target::File(path)) = self.levels.last().map(|l| l.target.clone()) {
            let _ = self.save_to(&path);
            return;
        }
        if let Err(e) = self.commit_top() {
            self.file_error = Some(e);
            return;
        }
        for k in (0..self.levels.len().saturating_sub(1)).rev() {
            let child = self.levels[k + 1].graph.clone();
            if let Target::Embedded { holder, name } = self.levels[k].target.clone() {
                self.levels[holder].graph.subgraphs.insert(name, child);
            }
        }
        let Some(root) = self.levels.first_mut() else { return };
        let Some(path) = root.path.clone() else {
            self.set_status("Go back up to the main graph (the bar above the canvas) and save it there".into());
            return;
        };
        match file::save(&root.graph, &path) {
            Ok(()) => {
                root.saved = root.graph.clone();
                self.saved = self.graph.clone();
                self.set_status(format!("Saved {}", path.display()));
            }
            Err(e) => self.file_error = Some(format!("Cannot save {}: {e}", path.display())),
        }
    }

    /// Saves the open embedded subgraph as a file of its own; the instance then refers to
    /// that file.
    pub fn save_subgraph_as_file(&mut self, path: &Path) {
        if let Err(e) = file::save(&self.graph, path) {
            self.file_error = Some(format!("Cannot save {}: {e}", path.display()));
            return;
        }
        let Some(top) = self.levels.len().checked_sub(1) else { return };
        let parent_dir = self.levels[top].path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
        let text = inspector::relative_to(parent_dir.as_deref(), path);
        let instance = self.levels[top].instance.clone();
        if let Some(n) = self.levels[top].graph.nodes.get_mut(&instance) {
            n.graph = Some(GraphRef::File(text.clone()));
        }
        self.levels[top].target = Target::File(path.to_path_buf());
        self.saved = self.graph.clone();
        self.path = Some(path.to_path_buf());
        self.set_status(format!("Saved the subgraph as {}; `{instance}` now uses that file", path.display()));
    }

    /// The bar above the canvas inside a subgraph: the way back up, and what the edits
    /// change.
    pub(super) fn breadcrumb_bar(&mut self, ui: &mut egui::Ui) {
        if self.levels.is_empty() {
            return;
        }
        let crumbs = self.breadcrumbs();
        let target = self.levels.last().map(|l| l.target.clone());
        egui::Frame::NONE.fill(egui::Color32::from_rgb(40, 56, 72)).inner_margin(6.0).show(ui, |ui| {
            ui.horizontal(|ui| {
                let mut up_to = None;
                for (k, name) in crumbs.iter().enumerate() {
                    if k + 1 < crumbs.len() {
                        if ui.link(name).on_hover_text("Go back up to this graph (Esc: one level)").clicked() {
                            up_to = Some(k);
                        }
                        ui.label("›");
                    } else {
                        ui.strong(name);
                    }
                }
                ui.separator();
                match &target {
                    Some(Target::Embedded { .. }) => {
                        ui.weak("embedded in the file: every instance of it changes");
                        if ui.button("Save as file…").on_hover_text("Make it a graph file of its own").clicked() {
                            let dir = self.start_folder();
                            let name = format!("{}.ron", crumbs.last().cloned().unwrap_or_default());
                            if let Some(p) =
                                self.picker.request(files::Purpose::SaveSubgraph, dir.as_deref(), &name, &self.recent)
                            {
                                self.save_subgraph_as_file(&p);
                            }
                        }
                    }
                    Some(Target::File(p)) => {
                        ui.weak(format!("file {}: saved when you go back up", p.display()));
                    }
                    Some(Target::Shipped(_)) => {
                        ui.weak("shipped with Patina (read-only): edits make a copy embedded in the graph above");
                    }
                    None => {}
                }
                if let Some(k) = up_to {
                    self.go_up_to(k);
                }
            });
        });
    }
}

fn name_of(path: Option<&Path>) -> String {
    path.and_then(|p| p.file_name()).map_or("untitled".into(), |n| n.to_string_lossy().into_owned())
}

/// Where the editor keeps a setting: beside the recent-files list.
fn setting_file(name: &str) -> Option<PathBuf> {
    document::config_dir().map(|d| d.join(name))
}

/// The saved library folder, if any.
pub(super) fn load_library() -> Library {
    let text = setting_file("library.txt").and_then(|f| std::fs::read_to_string(f).ok()).unwrap_or_default();
    Library { dirs: text.lines().filter(|l| !l.trim().is_empty()).map(PathBuf::from).collect() }
}

fn save_setting(name: &str, text: &str) {
    if let Some(f) = setting_file(name) {
        if let Some(dir) = f.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = file::write_atomic(&f, text.as_bytes());
    }
}
