//! The bake dialog: size, then either channels and bit depth or an export preset (the
//! same presets as `patina export`), and a folder; the bake runs on its own thread with
//! progress and Cancel, through the same `bake::bake_to_files` / `export::export` as the
//! command line.

use crate::bake::{self, BitDepth, Channel};
use crate::editor::Editor;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// A bake running on its own thread.
pub(super) struct BakeJob {
    pub(super) done_rows: Arc<AtomicU64>,
    /// The buffer node being computed before the rows, and how far along it is.
    pub(super) buffer: Arc<std::sync::Mutex<Option<(String, f32)>>>,
    pub(super) total_rows: u64,
    pub(super) cancel: Arc<AtomicBool>,
    pub(super) result: std::sync::mpsc::Receiver<Result<Vec<PathBuf>, String>>,
}

/// The bake dialog's settings.
pub(super) struct BakeDialog {
    pub(super) open: bool,
    pub(super) size: u32,
    pub(super) channels: BTreeMap<&'static str, bool>,
    pub(super) sixteen: bool,
    pub(super) folder: String,
    pub(super) job: Option<BakeJob>,
    pub(super) message: String,
    /// Whether `message` says what went wrong (drawn in red).
    pub(super) failed: bool,
    /// A folder the bake needs that does not exist, offered to be created.
    pub(super) missing: Option<PathBuf>,
    /// The export presets, read when the dialog opens (a broken user preset is said).
    pub(super) presets: crate::export::Presets,
    /// The chosen preset's name; `None` bakes the ticked channels.
    pub(super) preset: Option<String>,
    /// The surface shader of a MaterialX preset's material.
    pub(super) shader: crate::materialx::Shader,
    /// How that material holds the graph (translated nodes, baked maps or both).
    pub(super) materialx: crate::materialx::Mode,
    /// What the buffer nodes will cost at the size shown: the size it was counted at and
    /// the words said (counted again when the size changes or the dialog opens).
    pub(super) buffers: Option<(u32, String, bool)>,
    /// The predicted time at the size shown: the size and whether the normal map is
    /// baked, the words said, and whether it is over the command line's default limit.
    pub(super) time: Option<((u32, bool), String, bool)>,
}

impl Default for BakeDialog {
    fn default() -> Self {
        BakeDialog {
            open: false,
            size: 1024,
            channels: Channel::ALL.iter().map(|c| (c.name(), *c == Channel::BaseColor)).collect(),
            sixteen: false,
            // Filled in with the graph's folder when the dialog opens.
            folder: String::new(),
            job: None,
            message: String::new(),
            failed: false,
            missing: None,
            presets: crate::export::Presets::default(),
            preset: None,
            shader: crate::materialx::Shader::default(),
            materialx: crate::materialx::Mode::default(),
            buffers: None,
            time: None,
        }
    }
}

/// What the dialog's bake writes.
enum BakeWork {
    /// The ticked channels, one file each.
    Channels(bake::BakeRequest),
    /// An export preset's files.
    Preset(Box<crate::export::Preset>, crate::export::ExportRequest),
}

impl Editor {
    /// The name the baked files are made from: the graph file's, `bake` for an untitled one.
    fn bake_stem(&self) -> String {
        self.path.as_ref().and_then(|p| p.file_stem()).map_or("bake".into(), |s| s.to_string_lossy().into_owned())
    }

    /// What the dialog asks for, checked; `None` once the problem is shown.
    fn bake_work(&mut self, size: u32, folder: &Path, stem: String) -> Option<BakeWork> {
        if let Some(name) = self.bake.preset.clone() {
            let preset = match self.bake.presets.get(&name) {
                Ok(p) => p.clone(),
                Err(e) => {
                    self.bake_failed(e.to_string());
                    return None;
                }
            };
            if let Err(e) = bake::check_size(size as u64, size as u64, &preset.channels(), BitDepth::Sixteen) {
                self.bake_failed(e.to_string());
                return None;
            }
            let mesh = crate::gltf::GltfMesh::Plane;
            let request = crate::export::ExportRequest {
                width: size,
                height: size,
                graph: stem,
                seed: 0,
                dir: folder.into(),
                mesh,
                shader: self.bake.shader,
                materialx: self.bake.materialx,
                exposed: self.graph.params.clone(),
            };
            return Some(BakeWork::Preset(Box::new(preset), request));
        }
        let channels: Vec<Channel> =
            Channel::ALL.into_iter().filter(|c| self.bake.channels.get(c.name()).copied().unwrap_or(false)).collect();
        let bits = if self.bake.sixteen { BitDepth::Sixteen } else { BitDepth::Eight };
        if channels.is_empty() {
            self.bake_failed("Choose at least one channel.".into());
            return None;
        }
        if let Err(e) = bake::check_size(size as u64, size as u64, &channels, bits) {
            self.bake_failed(e.to_string());
            return None;
        }
        let out = folder.join(format!("{stem}.png"));
        Some(BakeWork::Channels(bake::BakeRequest { width: size, height: size, channels, bits, out }))
    }

    pub(super) fn bake_window(&mut self, ctx: &egui::Context) {
        if !self.bake.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Bake").open(&mut open).resizable(false).show(ctx, |ui| {
            egui::Grid::new("bake-grid").num_columns(2).show(ui, |ui| {
                ui.label("Size");
                ui.add(egui::DragValue::new(&mut self.bake.size).range(1..=16384).suffix(" px"));
                ui.end_row();
                if let Some((text, over)) = self.buffers_said() {
                    ui.label("Buffers");
                    let color = if over { ui.visuals().error_fg_color } else { ui.visuals().weak_text_color() };
                    ui.label(egui::RichText::new(text).color(color));
                    ui.end_row();
                }
                if let Some((text, long)) = self.time_said() {
                    ui.label("Time");
                    let color = if long { ui.visuals().warn_fg_color } else { ui.visuals().weak_text_color() };
                    ui.label(egui::RichText::new(text).color(color));
                    ui.end_row();
                }
                self.bake_contents(ui);
                ui.label("Folder");
                ui.horizontal(|ui| {
                    ui.text_edit_singleline(&mut self.bake.folder);
                    if ui.button("Choose…").clicked() {
                        let start = PathBuf::from(&self.bake.folder);
                        let purpose = super::files::Purpose::BakeFolder;
                        if let Some(dir) = self.picker.request(purpose, Some(&start), "", &self.recent) {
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
                            // This frame drew the progress bar: draw the dialog without it.
                            ctx.request_repaint();
                        }
                        Ok(Err(e)) => {
                            self.bake_failed(e);
                            self.bake.job = None;
                            ctx.request_repaint();
                        }
                        Err(_) => ctx.request_repaint_after(std::time::Duration::from_millis(100)),
                    }
                }
                None => {
                    ui.horizontal(|ui| {
                        if ui.button("Bake").clicked() {
                            self.start_bake();
                        }
                        if let Some(dir) = self.bake.missing.clone() {
                            if ui.button("Create the folder and bake").clicked() {
                                match std::fs::create_dir_all(&dir) {
                                    Ok(()) => self.start_bake(),
                                    Err(e) => self.bake_failed(format!("Cannot create {}: {e}", dir.display())),
                                }
                            }
                        }
                    });
                }
            }
            if !self.bake.message.is_empty() {
                if self.bake.failed {
                    ui.colored_label(egui::Color32::from_rgb(240, 110, 100), &self.bake.message);
                } else {
                    ui.label(&self.bake.message);
                }
            }
        });
        self.bake.open = open;
    }

    /// The dialog's middle rows: the preset, then its files or the channels and bits.
    fn bake_contents(&mut self, ui: &mut egui::Ui) {
        let label = ui.label("Preset");
        let shown = self.bake.preset.clone().unwrap_or_else(|| "Channels…".into());
        egui::ComboBox::from_id_salt("bake-preset")
            .selected_text(shown)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.bake.preset, None, "Channels…")
                    .on_hover_text("The channels ticked below, one file each");
                for p in &self.bake.presets.all {
                    ui.selectable_value(&mut self.bake.preset, Some(p.name.clone()), &p.name).on_hover_text(&p.doc);
                }
            })
            .response
            .labelled_by(label.id);
        ui.end_row();
        let chosen = self.bake.preset.as_deref().and_then(|n| self.bake.presets.get(n).ok());
        let stem = self.bake_stem();
        if let Some(preset) = chosen {
            ui.label("Files");
            ui.vertical(|ui| {
                ui.label(egui::RichText::new(&preset.doc).weak());
                for f in &preset.files {
                    let request =
                        crate::export::ExportRequest { graph: stem.clone(), ..crate::export::ExportRequest::default() };
                    let name = crate::export::file_name(&f.name, f, &request);
                    ui.monospace(format!("{name}  [{}]", f.sources_text.join(", ")));
                }
                if preset.gltf.is_some() {
                    ui.monospace(format!("{stem}.gltf + {stem}.bin  (a plane using them)"));
                }
                if preset.materialx.is_some() {
                    ui.monospace(format!("{stem}.mtlx  (a MaterialX material using them)"));
                }
            });
            ui.end_row();
            if preset.materialx.is_some() {
                ui.label("Shader");
                ui.horizontal(|ui| {
                    for shader in crate::materialx::Shader::ALL {
                        ui.radio_value(&mut self.bake.shader, shader, shader.name());
                    }
                });
                ui.end_row();
                ui.label("Graph");
                ui.horizontal(|ui| {
                    for mode in crate::materialx::Mode::ALL {
                        ui.radio_value(&mut self.bake.materialx, mode, mode.name()).on_hover_text(match mode {
                            crate::materialx::Mode::Hybrid => {
                                "The nodes MaterialX has a faithful counterpart for, translated and editable; the rest baked beside it"
                            }
                            crate::materialx::Mode::Baked => "Every channel a baked map",
                            crate::materialx::Mode::Procedural => {
                                "MaterialX nodes only, noise approximated; refused if a node has no counterpart"
                            }
                        });
                    }
                });
                ui.end_row();
            }
            return;
        }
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
    }

    /// The buffer nodes' size and memory at the dialog's size, and whether that is over
    /// the limit (`None` for a graph without buffer nodes).
    fn buffers_said(&mut self) -> Option<(String, bool)> {
        let size = self.bake.size;
        if self.bake.buffers.as_ref().is_none_or(|(s, ..)| *s != size) {
            let program = crate::compile::compile_in(&self.graph, &self.resolver().context()).ok();
            let said = program.filter(|p| p.has_buffers()).map(|p| {
                let footprint = p.buffer_footprint(size, Some(p.output));
                let sides: std::collections::BTreeSet<usize> = footprint.nodes.iter().map(|n| n.side).collect();
                let sides: Vec<String> = sides.iter().map(|s| format!("{s} px")).collect();
                let peak = crate::buffer::bytes(footprint.peak());
                match footprint.check(memory_limit(self.bake_memory_limit)) {
                    Ok(()) => (format!("computed at {}, {peak} of memory", sides.join(", ")), false),
                    Err(e) => (format!("too large: {e}"), true),
                }
            });
            self.bake.buffers =
                Some((size, said.as_ref().map(|s| s.0.clone()).unwrap_or_default(), said.is_some_and(|s| s.1)));
        }
        let (_, text, over) = self.bake.buffers.as_ref()?;
        (!text.is_empty()).then(|| (text.clone(), *over))
    }

    /// What the bake is predicted to take at the dialog's size on this machine's threads
    /// (`patina check`'s prediction), and whether that is longer than `patina bake` runs
    /// without `--max-time`: said, not refused, since a bake here runs beside the editor
    /// and Cancel stops it.
    fn time_said(&mut self) -> Option<(String, bool)> {
        let normal = self.bake.preset.is_some() || self.bake.channels.get("normal").copied().unwrap_or(false);
        let key = (self.bake.size, normal);
        if self.bake.time.as_ref().is_none_or(|(k, ..)| *k != key) {
            let Ok(program) = crate::compile::compile_in(&self.graph, &self.resolver().context()) else {
                // An invalid graph says so when baked; nothing to predict.
                self.bake.time = Some((key, String::new(), false));
                return None;
            };
            let estimate = crate::cost::time::estimate(&program, key.0, key.0, normal);
            let threads = rayon::current_num_threads();
            let seconds = estimate.on(threads);
            let long = seconds > crate::cost::time::DEFAULT_MAX_SECONDS;
            let c = &estimate.costliest;
            let what = c.what();
            let mut text = format!(
                "about {} on {threads} thread(s) (predicted); most of it {what} `{}`",
                crate::cost::time::duration(seconds),
                c.node
            );
            if long {
                text += if c.buffer {
                    ": a smaller resolution there bakes faster"
                } else {
                    ": bake smaller to bake faster"
                };
            }
            self.bake.time = Some((key, text, long));
        }
        let (_, text, long) = self.bake.time.as_ref()?;
        (!text.is_empty()).then(|| (text.clone(), *long))
    }

    /// Opens the bake dialog, its folder the graph's own (the working folder for an
    /// untitled graph) unless one was chosen.
    pub(super) fn open_bake_dialog(&mut self) {
        if self.bake.folder.trim().is_empty() {
            let dir = self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
            let dir = dir.or_else(|| std::env::current_dir().ok()).unwrap_or_default();
            self.bake.folder = dir.display().to_string();
        }
        let dirs: Vec<PathBuf> = crate::export::user_dir().into_iter().collect();
        match crate::export::Presets::load(&dirs) {
            Ok(presets) => self.bake.presets = presets,
            Err(e) => {
                // The shipped presets still work; the broken file is named.
                self.bake.presets = crate::export::Presets::load(&[]).unwrap_or_default();
                self.bake_failed(format!("A preset was left out: {e}"));
            }
        }
        self.bake.open = true;
        self.bake.buffers = None;
        self.bake.time = None;
    }

    fn bake_failed(&mut self, message: String) {
        self.bake.message = message;
        self.bake.failed = true;
    }

    /// Starts the bake dialog's bake on a worker thread (the same code as `patina bake`),
    /// once the folder is known to exist.
    pub(super) fn start_bake(&mut self) {
        let folder = PathBuf::from(self.bake.folder.trim());
        if !folder.is_dir() {
            self.bake_failed(format!("The folder {} does not exist.", folder.display()));
            self.bake.missing = Some(folder);
            return;
        }
        self.bake.missing = None;
        self.bake.failed = false;
        let size = self.bake.size;
        let Some(work) = self.bake_work(size, &folder, self.bake_stem()) else { return };
        let resolver = self.resolver();
        let mut program = match crate::compile::compile_in(&self.graph, &resolver.context()) {
            Ok(p) => p,
            Err(d) => {
                self.bake_failed(format!("The graph is not valid: {}", d[0]));
                return;
            }
        };
        // Refused at once, before any work, if the buffers would not fit in memory.
        let allowed = memory_limit(self.bake_memory_limit);
        if let Err(e) = program.buffer_footprint(size, Some(program.output)).check(allowed) {
            self.bake_failed(format!("Not baked: {e}."));
            return;
        }
        // The previews' images, unless the worker computed some on its GPU: a bake
        // computes the CPU reference.
        let cache = if self.renderer.buffers_on_gpu.load(Ordering::Relaxed) {
            Arc::new(crate::buffer::BufferCache::new())
        } else {
            self.renderer.cache.clone()
        };
        let base_dir = self.path.as_deref().and_then(Path::parent).map(Path::to_path_buf);
        let limit = self.bake_memory_limit;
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
            let env =
                crate::buffer::BufferEnv { cancel: &cancelled, progress: &progress, ..bake_env(&cache, size, limit) }
                    .with_base_dir(base_dir.as_deref());
            let root = Some(program.output);
            let result = program.prepare_buffers(&env, root).map_err(|e| e.to_string()).and_then(|()| {
                let progress = |done, _| d.store(done, Ordering::Relaxed);
                let written = match &work {
                    BakeWork::Channels(request) => bake::bake_to_files(&program, request, &progress, &cancelled),
                    BakeWork::Preset(preset, request) => {
                        crate::export::export(&program, preset, request, &progress, &cancelled)
                            .map(|w| w.into_iter().map(|w| w.path).collect())
                    }
                };
                written.map_err(|e| dialog_words(&e))
            });
            let _ = tx.send(result);
        });
        self.bake.job = Some(BakeJob { done_rows, buffer, total_rows: size as u64, cancel, result: rx });
        self.bake.message.clear();
    }
}

/// What the dialog says of a failed bake: the error, with the dialog's own words where the
/// library's name a command-line option.
fn dialog_words(e: &bake::BakeError) -> String {
    match e {
        bake::BakeError::NoCounterpart { node, kind } => {
            format!("node `{node}` ({kind}) has no MaterialX counterpart: choose Graph: hybrid, which bakes it")
        }
        e => e.to_string(),
    }
}

/// How a bake of `size` pixels computes its buffers: relative sizes follow it, within
/// `limit` (by default most of the free memory).
fn bake_env(cache: &crate::buffer::BufferCache, size: u32, limit: Option<u64>) -> crate::buffer::BufferEnv<'_> {
    crate::buffer::BufferEnv::new(cache)
        .with_output_size(size)
        .with_max_memory(memory_limit(limit))
        .reading_wired_outputs_only()
}

/// `limit`, or by default most of the memory free now.
fn memory_limit(limit: Option<u64>) -> u64 {
    limit.or_else(crate::buffer::default_memory_limit).unwrap_or(u64::MAX)
}
