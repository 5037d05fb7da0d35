//! Choosing files and folders: the desktop's native dialog where it works, and Patina's
//! own browser where it does not (no file-chooser portal, no D-Bus session: many Linux
//! desktops, remote sessions, containers). Never silent: a dialog that cannot open falls
//! back to the in-app browser, and a browser that cannot read a folder says so in red.

use crate::graph::NodeId;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What a chosen path is for; the editor applies it when the choice is made.
#[derive(Clone, Debug, PartialEq)]
pub enum Purpose {
    /// Open a graph file.
    OpenGraph,
    /// Save the graph under a new name.
    SaveGraph,
    /// The bake dialog's output folder.
    BakeFolder,
    /// A path parameter of a node (an example image, a mesh).
    Image {
        /// The node.
        node: NodeId,
        /// Its parameter.
        param: String,
        /// The file name extensions it takes.
        extensions: &'static [&'static str],
    },
    /// A mesh for the 3D preview.
    Mesh,
    /// Where to save the open embedded subgraph as a file of its own.
    SaveSubgraph,
    /// A folder of the user's own library graphs.
    LibraryFolder,
}

impl Purpose {
    fn title(&self) -> &'static str {
        match self {
            Purpose::OpenGraph => "Open a graph",
            Purpose::SaveGraph => "Save the graph as",
            Purpose::BakeFolder => "Choose the bake folder",
            Purpose::Image { extensions, .. } if !extensions.contains(&"png") => "Choose a mesh",
            Purpose::Image { .. } => "Choose a file",
            Purpose::Mesh => "Choose a mesh (OBJ, glTF)",
            Purpose::SaveSubgraph => "Save the subgraph as its own file",
            Purpose::LibraryFolder => "Choose your library folder",
        }
    }

    /// The file name extensions shown, and their description.
    fn filter(&self) -> (&'static str, &'static [&'static str]) {
        match self {
            Purpose::OpenGraph | Purpose::SaveGraph | Purpose::SaveSubgraph => ("Patina graphs", &["ron"]),
            Purpose::BakeFolder | Purpose::LibraryFolder => ("folders", &[]),
            Purpose::Image { extensions, .. } if *extensions == ["png"] => ("PNG images", &["png"]),
            Purpose::Image { extensions, .. } => ("files", extensions),
            Purpose::Mesh => ("meshes", &["obj", "gltf", "glb"]),
        }
    }

    fn wants_folder(&self) -> bool {
        matches!(self, Purpose::BakeFolder | Purpose::LibraryFolder)
    }

    fn saves(&self) -> bool {
        matches!(self, Purpose::SaveGraph | Purpose::SaveSubgraph)
    }
}

/// A native dialog that answers faster than this did not open (no person closes one so
/// quickly): the in-app browser takes over.
const NATIVE_FAILED_WITHIN: Duration = Duration::from_millis(150);

/// The editor's way of asking for paths.
pub struct Picker {
    /// Whether to try the desktop's dialog first: only where a D-Bus session exists (the
    /// portal that rfd talks to lives there), and not when `PATINA_FILE_DIALOG=builtin`.
    pub native: bool,
    /// The in-app browser, while it is open.
    pub browser: Option<Browser>,
}

impl Default for Picker {
    fn default() -> Self {
        let builtin = std::env::var("PATINA_FILE_DIALOG").is_ok_and(|v| v == "builtin");
        Picker { native: !builtin && std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some(), browser: None }
    }
}

impl Picker {
    /// Asks for a path for `purpose`, starting in `dir`, with `name` proposed for a save.
    /// Returns the path at once when the native dialog answered; otherwise the in-app
    /// browser opens (its choice comes back from [`Picker::show`]).
    pub fn request(&mut self, purpose: Purpose, dir: Option<&Path>, name: &str, recent: &[PathBuf]) -> Option<PathBuf> {
        let mut note = None;
        if self.native {
            let started = Instant::now();
            match native(&purpose, dir, name) {
                Some(path) => return Some(path),
                None if started.elapsed() < NATIVE_FAILED_WITHIN => {
                    note = Some("The desktop's file dialog did not open, so Patina shows its own.".to_string());
                }
                // The person cancelled the native dialog.
                None => return None,
            }
        }
        let start = dir.map(Path::to_path_buf).or_else(|| std::env::current_dir().ok()).unwrap_or_default();
        let mut browser = Browser::new(purpose, start, name, recent);
        browser.note = note;
        self.browser = Some(browser);
        None
    }

    /// Draws the in-app browser if it is open; the purpose and path once one is chosen.
    pub fn show(&mut self, ctx: &egui::Context) -> Option<(Purpose, PathBuf)> {
        let browser = self.browser.as_mut()?;
        match browser.show(ctx) {
            Some(Answer::Chosen(path)) => {
                let purpose = browser.purpose.clone();
                self.browser = None;
                Some((purpose, path))
            }
            Some(Answer::Cancelled) => {
                self.browser = None;
                None
            }
            None => None,
        }
    }
}

/// The desktop's dialog through rfd; `None` when cancelled or when it could not open.
fn native(purpose: &Purpose, dir: Option<&Path>, name: &str) -> Option<PathBuf> {
    let (what, extensions) = purpose.filter();
    let mut dialog = rfd::FileDialog::new().set_title(purpose.title());
    if !extensions.is_empty() {
        dialog = dialog.add_filter(what, extensions);
    }
    if let Some(dir) = dir {
        dialog = dialog.set_directory(dir);
    }
    match purpose {
        Purpose::BakeFolder => dialog.pick_folder(),
        Purpose::SaveGraph => dialog.set_file_name(name).save_file(),
        _ => dialog.pick_file(),
    }
}

/// How the browser was closed.
enum Answer {
    Chosen(PathBuf),
    Cancelled,
}

/// One row of the listing.
struct Entry {
    name: String,
    folder: bool,
}

/// Patina's own file browser: the folder's subfolders and the files the purpose accepts,
/// a typed path, recent folders, and errors in red.
pub struct Browser {
    purpose: Purpose,
    /// The folder shown.
    pub dir: PathBuf,
    /// The folder field's text (Enter goes there).
    dir_text: String,
    /// The file name or path typed or clicked: relative to `dir`, or absolute.
    pub name: String,
    entries: Vec<Entry>,
    recent: Vec<PathBuf>,
    /// Why the last action failed, shown in red.
    pub error: Option<String>,
    note: Option<String>,
}

impl Browser {
    fn new(purpose: Purpose, dir: PathBuf, name: &str, recent: &[PathBuf]) -> Browser {
        let mut folders: Vec<PathBuf> = recent.iter().filter_map(|p| p.parent().map(Path::to_path_buf)).collect();
        folders.dedup();
        folders.truncate(8);
        let mut b = Browser {
            purpose,
            dir: PathBuf::new(),
            dir_text: String::new(),
            name: name.to_string(),
            entries: Vec::new(),
            recent: folders,
            error: None,
            note: None,
        };
        b.go(dir);
        b
    }

    /// Shows folder `dir`, or says why it cannot.
    fn go(&mut self, dir: PathBuf) {
        match list(&dir, self.purpose.filter().1, self.purpose.wants_folder()) {
            Ok(entries) => {
                self.entries = entries;
                self.dir_text = dir.display().to_string();
                self.dir = dir;
                self.error = None;
            }
            Err(e) => self.error = Some(format!("Cannot open the folder {}: {e}", dir.display())),
        }
    }

    /// The path the typed name stands for.
    fn target(&self) -> PathBuf {
        let typed = PathBuf::from(self.name.trim());
        let mut path = if typed.is_absolute() { typed } else { self.dir.join(typed) };
        if self.purpose.saves() && path.extension().is_none() {
            path.set_extension("ron");
        }
        path
    }

    /// Checks the choice: a file that exists to open, a folder that exists to save in.
    fn confirm(&mut self) -> Option<PathBuf> {
        if self.purpose.wants_folder() {
            let dir = if self.name.trim().is_empty() { self.dir.clone() } else { self.target() };
            return Some(dir);
        }
        if self.name.trim().is_empty() {
            self.error = Some("Type a file name, or click a file.".into());
            return None;
        }
        let path = self.target();
        if self.purpose.saves() {
            match path.parent() {
                Some(parent) if !parent.as_os_str().is_empty() && !parent.is_dir() => {
                    self.error = Some(format!("The folder {} does not exist.", parent.display()));
                    None
                }
                _ => Some(path),
            }
        } else if path.is_file() {
            Some(path)
        } else {
            self.error = Some(format!("There is no file {}.", path.display()));
            None
        }
    }

    fn show(&mut self, ctx: &egui::Context) -> Option<Answer> {
        let mut answer = None;
        let mut open = true;
        egui::Window::new(self.purpose.title())
            .id(egui::Id::unique("patina-file-browser"))
            .open(&mut open)
            .collapsible(false)
            .default_size([520.0, 420.0])
            .show(ctx, |ui| answer = self.contents(ui));
        if !open {
            answer = Some(Answer::Cancelled);
        }
        answer
    }

    fn contents(&mut self, ui: &mut egui::Ui) -> Option<Answer> {
        if let Some(note) = &self.note {
            ui.label(note);
        }
        self.folder_row(ui);
        let double_clicked = self.listing(ui);
        let (what, extensions) = self.purpose.filter();
        // Enter in the file name field chooses, as the button does.
        let mut entered = false;
        if !self.purpose.wants_folder() {
            ui.horizontal(|ui| {
                let label = ui.label("File name");
                let field = ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(300.0));
                entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                field.labelled_by(label.id);
                let names: Vec<String> = extensions.iter().map(|e| format!("*.{e}")).collect();
                ui.weak(format!("{what} ({})", names.join(", ")));
            });
        }
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(240, 110, 100), e);
        }
        let mut answer = None;
        ui.horizontal(|ui| {
            let verb = match &self.purpose {
                Purpose::SaveGraph => "Save here",
                Purpose::BakeFolder => "Use this folder",
                _ => "Open this file",
            };
            if ui.button(verb).clicked() || double_clicked || entered {
                answer = self.confirm().map(Answer::Chosen);
            }
            if ui.button("Cancel").clicked() {
                answer = Some(Answer::Cancelled);
            }
        });
        answer
    }

    /// The folder field, Up, and the recent folders.
    fn folder_row(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let label = ui.label("Folder");
            let field = ui.add(egui::TextEdit::singleline(&mut self.dir_text).desired_width(300.0));
            field.clone().labelled_by(label.id);
            if field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                self.go(PathBuf::from(self.dir_text.trim()));
            }
            if ui.button("Up").on_hover_text("The parent folder").clicked() {
                if let Some(parent) = self.dir.parent() {
                    self.go(parent.to_path_buf());
                }
            }
            if !self.recent.is_empty() {
                let mut chosen = None;
                egui::ComboBox::from_id_salt("recent-folders").selected_text("Recent").show_ui(ui, |ui| {
                    for f in &self.recent {
                        if ui.selectable_label(false, f.display().to_string()).clicked() {
                            chosen = Some(f.clone());
                        }
                    }
                });
                if let Some(f) = chosen {
                    self.go(f);
                }
            }
        });
    }

    /// Subfolders (click to enter) and accepted files (click to pick); whether a file was
    /// double-clicked (to choose it).
    fn listing(&mut self, ui: &mut egui::Ui) -> bool {
        let mut enter = None;
        let mut chosen = false;
        egui::ScrollArea::vertical().max_height(260.0).auto_shrink([false, false]).show(ui, |ui| {
            for e in &self.entries {
                if e.folder {
                    if ui.selectable_label(false, format!("{}/", e.name)).clicked() {
                        enter = Some(self.dir.join(&e.name));
                    }
                } else {
                    let picked = self.name == e.name;
                    let row = ui.selectable_label(picked, &e.name);
                    if row.clicked() {
                        self.name = e.name.clone();
                    }
                    if row.double_clicked() {
                        self.name = e.name.clone();
                        chosen = true;
                    }
                }
            }
            if self.entries.is_empty() {
                ui.weak("(nothing here)");
            }
        });
        if let Some(dir) = enter {
            self.go(dir);
        }
        chosen
    }
}

/// The subfolders of `dir` and its files with one of `extensions` (none when only folders
/// are wanted), each sorted by name; hidden entries left out.
fn list(dir: &Path, extensions: &[&str], folders_only: bool) -> std::io::Result<Vec<Entry>> {
    let mut folders = Vec::new();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            continue;
        }
        let path = entry.path();
        if path.is_dir() {
            folders.push(name);
        } else if !folders_only
            && path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)))
        {
            files.push(name);
        }
    }
    folders.sort();
    files.sort();
    let folders = folders.into_iter().map(|name| Entry { name, folder: true });
    Ok(folders.chain(files.into_iter().map(|name| Entry { name, folder: false })).collect())
}
