//! Crash recovery: while a graph has unsaved changes, the editor keeps a copy of it in a
//! folder of its own beside its settings (`recovery/<session>/`), written atomically at
//! most every [`INTERVAL`] and whenever the window loses focus. A clean quit, a save or
//! undoing back to the file removes the copy. An editor that dies (killed, a driver crash,
//! a power cut) leaves its folder behind, and the next start offers each graph in it.
//!
//! A session holds a lock on its folder's `lock` file while it runs, and the system lets go
//! of it however the process ends: a folder whose lock can be taken is an orphan. Each
//! unsaved document is `<k>.ron` (the graph, a file Patina opens like any other) beside
//! `<k>.path` (the file it belongs to, empty for an untitled graph).

use crate::file;
use crate::graph::Graph;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// The longest an edit waits before it is written to the recovery copy.
pub const INTERVAL: Duration = Duration::from_secs(30);

/// This session's recovery folder and what was last written to it.
pub struct Recovery {
    /// The folder all sessions' folders live in.
    root: PathBuf,
    /// This session's folder.
    dir: PathBuf,
    /// Held while the session runs (see the module doc); `None` until the first write.
    lock: Option<std::fs::File>,
    /// The documents as last written, and when.
    written: Option<(Vec<Document>, Instant)>,
    /// How long an edit may wait before it is written ([`INTERVAL`]; tests shorten it).
    pub interval: Duration,
    /// Why the last write failed, to be shown once.
    pub error: Option<String>,
}

/// A document as the recovery copy holds it: the file it belongs to and its graph.
pub type Document = (Option<PathBuf>, Graph);

/// A graph a session that died left behind.
pub struct Orphan {
    /// Its copy (`<k>.ron`).
    pub copy: PathBuf,
    /// The file it belongs to, `None` for an untitled graph.
    pub original: Option<PathBuf>,
    /// When the copy was written.
    pub written: SystemTime,
    /// The dead session's folder, locked by this session while the offer stands.
    session: PathBuf,
}

impl Orphan {
    /// What the offer calls it: the file's name and folder, or "an untitled graph".
    pub fn name(&self) -> String {
        match &self.original {
            Some(p) => p.display().to_string(),
            None => "an untitled graph".into(),
        }
    }

    /// How long ago it was written, in words ("2 minutes ago").
    pub fn age(&self) -> String {
        let secs = self.written.elapsed().map_or(0, |d| d.as_secs());
        match secs {
            0..=59 => format!("{secs} s ago"),
            60..=3599 => format!("{} min ago", secs / 60),
            3600..=86_399 => format!("{} h ago", secs / 3600),
            _ => format!("{} days ago", secs / 86_400),
        }
    }
}

impl Recovery {
    /// A session keeping its copies under `root` (a folder of [`Recovery::default_root`]).
    pub fn new(root: PathBuf) -> Recovery {
        let session = format!(
            "{}-{}",
            std::process::id(),
            SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).map_or(0, |d| d.as_millis())
        );
        Recovery { dir: root.join(session), root, lock: None, written: None, interval: INTERVAL, error: None }
    }

    /// The folder beside the editor's settings, if the machine has one.
    pub fn default_root() -> Option<PathBuf> {
        Some(file::config_dir()?.join("recovery"))
    }

    /// Writes `docs` if they differ from the last copy and it is time: at once for the
    /// first change or when `now_please` (focus lost), else once `interval` has passed
    /// since the last write. Returns how long until a change still waiting is due, so the
    /// caller can wake up then (`None`: nothing waits). No documents: the copy is removed.
    pub fn keep(&mut self, docs: Vec<Document>, now_please: bool) -> Option<Duration> {
        if docs.is_empty() {
            self.remove();
            return None;
        }
        if self.written.as_ref().is_some_and(|(w, _)| *w == docs) {
            return None;
        }
        let since = self.written.as_ref().map(|(_, at)| at.elapsed());
        match since {
            Some(since) if since < self.interval && !now_please => Some(self.interval - since),
            _ => {
                match self.write(&docs) {
                    Ok(()) => self.error = None,
                    Err(e) => self.error = Some(format!("Cannot keep a recovery copy in {}: {e}", self.dir.display())),
                }
                self.written = Some((docs, Instant::now()));
                None
            }
        }
    }

    fn write(&mut self, docs: &[Document]) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        if self.lock.is_none() {
            let lock = std::fs::File::create(self.dir.join("lock"))?;
            lock.try_lock().map_err(std::io::Error::other)?;
            self.lock = Some(lock);
        }
        for (k, (path, graph)) in docs.iter().enumerate() {
            let text = path.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
            file::write_atomic(&self.dir.join(format!("{k}.path")), text.as_bytes())?;
            file::save(graph, &self.dir.join(format!("{k}.ron"))).map_err(std::io::Error::other)?;
        }
        // Documents no longer unsaved (a subgraph file saved) go.
        for k in docs.len().. {
            let ron = self.dir.join(format!("{k}.ron"));
            if !ron.exists() {
                break;
            }
            let _ = std::fs::remove_file(ron);
            let _ = std::fs::remove_file(self.dir.join(format!("{k}.path")));
        }
        Ok(())
    }

    /// Removes this session's copies (a save, a clean quit).
    pub fn remove(&mut self) {
        if self.written.take().is_some() {
            self.lock = None;
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }

    /// The graphs sessions that died left, newest first. Each dead session's folder is
    /// locked by this one until its graphs are recovered or discarded (`locks`), so that
    /// two editors starting together do not both offer them.
    pub fn orphans(&self, locks: &mut Vec<std::fs::File>) -> Vec<Orphan> {
        let Ok(sessions) = std::fs::read_dir(&self.root) else { return Vec::new() };
        let mut found = Vec::new();
        for session in sessions.flatten().map(|e| e.path()).filter(|p| p.is_dir() && *p != self.dir) {
            let Ok(lock) =
                std::fs::OpenOptions::new().write(true).create(true).truncate(false).open(session.join("lock"))
            else {
                continue;
            };
            if lock.try_lock().is_err() {
                continue; // A running editor's.
            }
            let before = found.len();
            found.extend(documents(&session));
            if found.len() == before {
                let _ = std::fs::remove_dir_all(&session);
            } else {
                locks.push(lock);
            }
        }
        found.sort_by_key(|o| std::cmp::Reverse(o.written));
        found
    }
}

/// The documents in a dead session's folder.
fn documents(session: &Path) -> Vec<Orphan> {
    let Ok(entries) = std::fs::read_dir(session) else { return Vec::new() };
    let copies = entries.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "ron"));
    copies
        .filter_map(|copy| {
            let written = std::fs::metadata(&copy).and_then(|m| m.modified()).ok()?;
            let text = std::fs::read_to_string(copy.with_extension("path")).unwrap_or_default();
            let original = (!text.trim().is_empty()).then(|| PathBuf::from(text.trim()));
            Some(Orphan { copy, original, written, session: session.to_path_buf() })
        })
        .collect()
}

/// Removes an orphan's copy once recovered or discarded (and its session's folder with
/// the last of them).
pub fn forget(orphan: &Orphan) {
    let _ = std::fs::remove_file(&orphan.copy);
    let _ = std::fs::remove_file(orphan.copy.with_extension("path"));
    let left = std::fs::read_dir(&orphan.session)
        .map(|d| d.flatten().any(|e| e.path().extension().is_some_and(|x| x == "ron")))
        .unwrap_or(false);
    if !left {
        let _ = std::fs::remove_dir_all(&orphan.session);
    }
}

impl crate::editor::Editor {
    /// Keeps recovery copies of unsaved work under `root` from now on, and offers what
    /// editors that died left there (the window's editor does this as it starts).
    pub fn enable_recovery(&mut self, root: PathBuf) {
        let recovery = Recovery::new(root);
        self.orphans = recovery.orphans(&mut self.orphan_locks);
        self.recovery = Some(recovery);
    }

    /// The graphs recovery could bring back now, newest first.
    pub fn orphans(&self) -> &[Orphan] {
        &self.orphans
    }

    /// The unsaved documents as saving them now would write them: the file's graph with
    /// the open subgraphs' edits in its embedded tables, and each subgraph file being
    /// edited.
    pub fn unsaved_documents(&self) -> Vec<Document> {
        if self.levels.is_empty() {
            return if self.is_dirty() { vec![(self.path.clone(), self.graph.clone())] } else { Vec::new() };
        }
        use crate::editor::subgraphs::Target;
        let mut graphs: Vec<Graph> = self.levels.iter().map(|l| l.graph.clone()).collect();
        graphs.push(self.graph.clone());
        let saved = |j: usize| self.levels.get(j).map_or(&self.saved, |l| &l.saved);
        let mut docs = Vec::new();
        for k in (0..self.levels.len()).rev() {
            let child = graphs[k + 1].clone();
            match &self.levels[k].target {
                Target::Embedded { holder, name } => {
                    graphs[*holder].subgraphs.insert(name.clone(), child);
                }
                Target::File(path) if child != *saved(k + 1) => docs.push((Some(path.clone()), child)),
                Target::Shipped(name) if child != *saved(k + 1) => {
                    // As going up would: an embedded copy of the read-only graph.
                    let copy = format!("{name}_edited");
                    graphs[k].subgraphs.insert(copy.clone(), child);
                    if let Some(n) = graphs[k].nodes.get_mut(&self.levels[k].instance) {
                        n.graph = Some(crate::graph::GraphRef::Embedded(copy));
                    }
                }
                _ => {}
            }
        }
        if graphs[0] != self.levels[0].saved {
            docs.insert(0, (self.levels[0].path().cloned(), graphs.swap_remove(0)));
        }
        docs
    }

    /// Writes the recovery copy when it is due (see [`Recovery::keep`]), and asks for a
    /// frame when a change is still waiting.
    pub(super) fn keep_recovery(&mut self, ctx: &egui::Context) {
        if self.recovery.is_none() {
            return;
        }
        let focus_lost = ctx.input(|i| i.events.iter().any(|e| matches!(e, egui::Event::WindowFocused(false))));
        let docs = self.unsaved_documents_now();
        let Some(recovery) = self.recovery.as_mut() else { return };
        if let Some(wait) = recovery.keep(docs, focus_lost) {
            ctx.request_repaint_after(wait);
        }
        if let Some(e) = recovery.error.take() {
            self.set_status(e);
        }
    }

    /// Removes the recovery copy (a clean quit).
    pub fn quit_cleanly(&mut self) {
        if let Some(r) = self.recovery.as_mut() {
            r.remove();
        }
    }

    /// Opens orphan `k` as the document: its file's path, its edits unsaved.
    pub(super) fn recover(&mut self, k: usize) {
        if k >= self.orphans.len() {
            return;
        }
        let orphan = self.orphans.remove(k);
        let graph = match file::load(&orphan.copy) {
            Ok(g) => g,
            Err(e) => {
                self.file_error = Some(format!("Cannot recover {}: {e}", orphan.name()));
                return;
            }
        };
        // Against the file as it is on disk, so the edits show as unsaved.
        let on_disk = orphan.original.as_deref().and_then(|p| file::load(p).ok()).unwrap_or_default();
        self.levels.clear();
        self.history.reset(&on_disk);
        self.history.update(&graph, false);
        self.saved = on_disk;
        self.graph = graph;
        self.path = orphan.original.clone();
        self.canvas = crate::editor::canvas::CanvasState::default();
        // This session's copy first, then the dead one's goes.
        let docs = self.unsaved_documents_now();
        if let Some(r) = self.recovery.as_mut() {
            r.keep(docs, true);
        }
        forget(&orphan);
        self.set_status(format!("Recovered {} as it was {}: save to keep it", orphan.name(), orphan.age()));
    }

    fn unsaved_documents_now(&self) -> Vec<Document> {
        if self.is_dirty() {
            self.unsaved_documents()
        } else {
            Vec::new()
        }
    }

    /// The offer, at start, of what editors that died left: each graph with its file and
    /// age, to recover or discard; "Later" keeps them for the next start.
    pub(super) fn recovery_offer(&mut self, ctx: &egui::Context) {
        if self.orphans.is_empty() || self.recovery_later || self.pending.is_some() {
            return;
        }
        let mut action = None;
        egui::Modal::new(egui::Id::unique("patina-recovery")).show(ctx, |ui| {
            ui.heading("Recover unsaved work?");
            ui.label("Patina stopped without saving these graphs. Their last copies:");
            egui::Grid::new("patina-recovery-list").num_columns(3).show(ui, |ui| {
                for (k, o) in self.orphans.iter().enumerate() {
                    ui.label(format!("{} (edited {})", o.name(), o.age()));
                    if ui.button("Recover").clicked() {
                        action = Some((k, true));
                    }
                    if ui.button("Discard").clicked() {
                        action = Some((k, false));
                    }
                    ui.end_row();
                }
            });
            if ui.button("Later").on_hover_text("Keep the copies and ask at the next start").clicked() {
                self.recovery_later = true;
            }
        });
        match action {
            Some((k, true)) => self.guarded(crate::editor::Guarded::Recover(k)),
            Some((k, false)) => {
                let orphan = self.orphans.remove(k);
                forget(&orphan);
            }
            None => {}
        }
        if self.orphans.is_empty() {
            self.orphan_locks.clear();
        }
    }
}
