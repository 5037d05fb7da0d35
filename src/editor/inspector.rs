//! The inspector: the selected node's parameters as widgets, with their ranges, a
//! re-roll for seeds, colour pickers, a colour-ramp editor and reset to default.

use crate::buffer::{Resolution, MAX_RESOLUTION, MIN_RESOLUTION};
use crate::compile::{resolve_param, ParamVal};
use crate::editor::edit::{default_value, ramp_value, resolution_value};
use crate::graph::{Node, ParamValue};
use crate::node::{NodeDef, ParamDef, ParamKind, Slider};
use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Vec2};

/// Shows the parameters of `node` (of type `def`) and applies edits to it. Paths are
/// written relative to `base_dir` (the graph file's folder) when they lie under it.
/// Files are chosen through `files` (the native dialog, or the in-app browser, whose choice
/// the editor applies when it is made).
pub fn show(ui: &mut egui::Ui, id: &str, node: &mut Node, def: &NodeDef, files: &mut FileAsk<'_>) {
    ui.heading(def.label);
    ui.label(egui::RichText::new(format!("{id} · {}", def.id)).weak());
    ui.label(def.doc);
    ui.separator();
    if def.params.is_empty() {
        ui.weak("No parameters.");
    }
    egui::Grid::new(("inspector", id)).num_columns(3).striped(true).show(ui, |ui| {
        for p in def.params {
            // The input this parameter stands in for, when it is wired.
            let input = def.inputs.iter().find(|i| i.default == crate::node::InputDefault::Param(p.name));
            let wire = input.and_then(|i| node.inputs.get(i.name)).cloned();
            param_row(ui, id, node, &ParamView::from(p), wire.as_ref(), files);
            ui.end_row();
        }
    });
}

/// Shows a subgraph instance: what its graph makes, and its parameters (the `seed`, then
/// what the graph exposes) like any node's.
pub fn show_instance(
    ui: &mut egui::Ui,
    id: &str,
    node: &mut Node,
    face: &crate::subgraph::Interface,
    files: &mut FileAsk<'_>,
) {
    ui.heading(&face.label);
    ui.label(egui::RichText::new(format!("{id} · subgraph")).weak());
    if !face.doc.is_empty() {
        ui.label(&face.doc);
    }
    ui.weak("Double-click it on the canvas (or Edit > Open subgraph) to edit its nodes.");
    presets_row(ui, node, face);
    ui.separator();
    egui::Grid::new(("inspector", id)).num_columns(3).striped(true).show(ui, |ui| {
        for p in &face.params {
            let view = ParamView { name: &p.name, doc: &p.doc, kind: p.kind, slider: p.slider };
            let wire = node.inputs.get(&p.name).cloned();
            param_row(ui, id, node, &view, wire.as_ref(), files);
            ui.end_row();
        }
    });
}

/// The instance's presets as buttons, the one its values match lit: a click sets every
/// value the preset holds (one undo step); the exposed parameters it leaves out go back to
/// their defaults. Presets the graph cannot apply are said in red.
fn presets_row(ui: &mut egui::Ui, node: &mut Node, face: &crate::subgraph::Interface) {
    if !face.presets.is_empty() {
        let current = crate::subgraph::current_preset(node, face).map(str::to_owned);
        ui.horizontal_wrapped(|ui| {
            ui.label("Presets");
            for (name, values) in &face.presets {
                let on = current.as_deref() == Some(name.as_str());
                let summary: Vec<String> = values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                let hint = format!("Sets {}", summary.join(", "));
                if ui.selectable_label(on, name).on_hover_text(hint).clicked() && !on {
                    crate::subgraph::set_instance_preset(node, face, name);
                }
            }
        });
    }
    for e in &face.preset_errors {
        ui.colored_label(Color32::LIGHT_RED, e.to_string());
    }
}

/// A parameter as the inspector shows it: a node type's declaration, or a subgraph's
/// exposed parameter.
pub struct ParamView<'a> {
    /// Its name.
    pub name: &'a str,
    /// What it does.
    pub doc: &'a str,
    /// Kind, default and range.
    pub kind: ParamKind,
    /// Slider span.
    pub slider: Slider,
}

impl<'a> From<&'a ParamDef> for ParamView<'a> {
    fn from(p: &'a ParamDef) -> ParamView<'a> {
        ParamView { name: p.name, doc: p.doc, kind: p.kind, slider: p.slider }
    }
}

/// What the inspector needs to ask for a file: the picker, the graph's folder (paths are
/// written relative to it when they lie under it), and the recent files.
pub struct FileAsk<'a> {
    /// The editor's picker.
    pub picker: &'a mut super::files::Picker,
    /// The graph file's folder.
    pub base_dir: Option<&'a std::path::Path>,
    /// Recent files, whose folders the browser offers.
    pub recent: &'a [std::path::PathBuf],
}

/// A number: a slider over its soft range (logarithmic where declared) that moves by
/// drags, Shift for a tenth of the speed and Ctrl to round, and beside it a field that takes
/// any value of the hard range (click to type; Shift-drag for fine steps).
fn float_field(ui: &mut egui::Ui, f: &mut f32, hard: (f32, f32), hint: Slider, label: egui::Id) -> bool {
    let soft = hint.soft.unwrap_or(hard);
    let mut changed = false;
    ui.horizontal(|ui| {
        if soft.1 - soft.0 <= 1.0e4 {
            changed |= aim_slider(ui, f, soft, hard, hint.log && soft.0 > 0.0, label);
        }
        let speed = ((soft.1 - soft.0) / 300.0).max(1e-4);
        let field = egui::DragValue::new(f).range(hard.0..=hard.1).speed(speed).max_decimals(4);
        changed |= ui.add(field).labelled_by(label).changed();
    });
    changed
}

/// Where `v` sits on a slider over `soft` (0 to 1; beyond for values outside it).
fn slider_t(v: f32, soft: (f32, f32), log: bool) -> f32 {
    if log {
        (v.max(soft.0 * 1e-3) / soft.0).ln() / (soft.1 / soft.0).ln()
    } else {
        (v - soft.0) / (soft.1 - soft.0)
    }
}

/// The value at slider position `t`.
fn slider_value(t: f32, soft: (f32, f32), log: bool) -> f32 {
    if log {
        soft.0 * (soft.1 / soft.0).powf(t)
    } else {
        soft.0 + t * (soft.1 - soft.0)
    }
}

/// `v` rounded: to two significant digits on a logarithmic slider, else to a tenth of the
/// slider's decade.
fn snap(v: f32, soft: (f32, f32), log: bool) -> f32 {
    let step = if log {
        10f32.powf(v.abs().max(1e-6).log10().floor() - 1.0)
    } else {
        10f32.powf((soft.1 - soft.0).log10().floor() - 1.0)
    };
    (v / step).round() * step
}

/// A slider that moves by the drag's distance (not to the pointer), so a drag can start
/// anywhere; a click jumps to the clicked place.
fn aim_slider(ui: &mut egui::Ui, v: &mut f32, soft: (f32, f32), hard: (f32, f32), log: bool, label: egui::Id) -> bool {
    let size = egui::vec2(110.0, ui.spacing().interact_size.y);
    let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
    let response = response
        .labelled_by(label)
        .on_hover_text("Drag to change (the field beside takes any value). Shift: finer. Ctrl: round numbers.");
    let before = *v;
    let (shift, ctrl) = ui.input(|i| (i.modifiers.shift, i.modifiers.command));
    let mut t = slider_t(*v, soft, log);
    if response.dragged() {
        let k = if shift { 0.1 } else { 1.0 };
        t += response.drag_delta().x / rect.width() * k;
        // A drag stays within the soft range unless the value was already beyond it.
        if (0.0..=1.0).contains(&slider_t(before, soft, log)) {
            t = t.clamp(0.0, 1.0);
        }
    } else if response.clicked() {
        if let Some(p) = response.interact_pointer_pos() {
            t = ((p.x - rect.min.x) / rect.width()).clamp(0.0, 1.0);
        }
    }
    if response.dragged() || response.clicked() {
        let mut nv = slider_value(t, soft, log);
        if ctrl {
            nv = snap(nv, soft, log);
        }
        *v = nv.clamp(hard.0, hard.1);
    }
    let painter = ui.painter_at(rect);
    let track = rect.shrink2(egui::vec2(4.0, rect.height() * 0.35));
    let visuals = ui.style().interact(&response);
    painter.rect_filled(track, 2.0, ui.visuals().extreme_bg_color);
    let x = track.min.x + track.width() * slider_t(*v, soft, log).clamp(0.0, 1.0);
    painter.rect_filled(Rect::from_min_max(track.min, Pos2::new(x, track.max.y)), 2.0, ui.visuals().selection.bg_fill);
    painter.circle_filled(Pos2::new(x, rect.center().y), rect.height() * 0.3, visuals.fg_stroke.color);
    *v != before
}

/// `path` as a path parameter writes it: relative to `base_dir` when it lies under it.
pub fn relative_to(base_dir: Option<&std::path::Path>, path: &std::path::Path) -> String {
    base_dir.and_then(|d| path.strip_prefix(d).ok()).unwrap_or(path).to_string_lossy().into_owned()
}

fn param_row(
    ui: &mut egui::Ui,
    id: &str,
    node: &mut Node,
    p: &ParamView<'_>,
    wire: Option<&crate::graph::Source>,
    files: &mut FileAsk<'_>,
) {
    let base_dir = files.base_dir;
    let label = ui.label(p.name).on_hover_text(p.doc).id;
    // A wired input's value comes from the wire: its field would change nothing.
    if let Some(src) = wire {
        let from = match &src.output {
            Some(o) => format!("from {}.{o}", src.node),
            None => format!("from {}", src.node),
        };
        let tip = "Set by the wire into this input; disconnect it to set the value here";
        ui.label(egui::RichText::new(from).weak()).on_hover_text(tip);
        return;
    }
    // Values that do not resolve (a hand-edited file) show their default until edited.
    let value = resolve_param(&p.kind, node.params.get(p.name))
        .unwrap_or_else(|_| resolve_param(&p.kind, None).expect("declared defaults are valid"));
    let mut set = |v: ParamValue| {
        node.params.insert(p.name.to_string(), v);
    };
    match (&p.kind, value) {
        (ParamKind::Float { min, max, .. }, ParamVal::Float(mut f)) => {
            if float_field(ui, &mut f, (*min, *max), p.slider, label) {
                set(ParamValue::Float(f as f64));
            }
        }
        (ParamKind::Int { min, max, .. }, ParamVal::Int(mut i)) => {
            ui.horizontal(|ui| {
                let changed = if (*max as i64 - *min as i64) <= 64 {
                    ui.add(egui::Slider::new(&mut i, *min..=*max)).labelled_by(label).changed()
                } else {
                    ui.add(egui::DragValue::new(&mut i).range(*min..=*max)).labelled_by(label).changed()
                };
                let reroll = p.name == "seed" && ui.button("re-roll").on_hover_text("Another random seed").clicked();
                if reroll {
                    i = reroll_seed(i, ui.input(|inp| inp.time));
                }
                if changed || reroll {
                    set(ParamValue::Int(i as i64));
                }
            });
        }
        (ParamKind::Bool { .. }, ParamVal::Bool(mut b)) => {
            if ui.checkbox(&mut b, "").changed() {
                set(ParamValue::Bool(b));
            }
        }
        (ParamKind::Enum { options, .. }, ParamVal::Enum(k)) => {
            let mut chosen = k;
            egui::ComboBox::from_id_salt(("enum", p.name))
                .selected_text(options[k])
                .show_ui(ui, |ui| {
                    for (j, o) in options.iter().enumerate() {
                        ui.selectable_value(&mut chosen, j, *o);
                    }
                })
                .response
                .labelled_by(label);
            if chosen != k {
                set(ParamValue::Text(options[chosen].to_string()));
            }
        }
        (ParamKind::Color { .. }, ParamVal::Color(mut c)) => {
            if ui.color_edit_button_rgba_unmultiplied(&mut c).changed() {
                set(ParamValue::numbers(&c));
            }
        }
        (ParamKind::Vec3 { min, max, .. }, ParamVal::Vec3(mut v)) => {
            let mut changed = false;
            ui.horizontal(|ui| {
                for x in &mut v {
                    changed |= ui.add(egui::DragValue::new(x).range(*min..=*max).speed(0.01)).changed();
                }
            });
            if changed {
                set(ParamValue::numbers(&v));
            }
        }
        (ParamKind::Rotation { .. }, ParamVal::Rotation { degrees: mut v, .. }) => {
            let mut changed = false;
            ui.horizontal(|ui| {
                for x in &mut v {
                    let angle = egui::DragValue::new(x).range(-360.0..=360.0).speed(0.5).suffix("°");
                    changed |= ui.add(angle).changed();
                }
            });
            if changed {
                set(ParamValue::numbers(&v));
            }
        }
        (ParamKind::Ramp { .. }, ParamVal::Ramp(mut stops)) => {
            if ramp_editor(ui, &mut stops, p.name) {
                set(ramp_value(&stops));
            }
        }
        (ParamKind::Path { extensions, empty }, ParamVal::Text(mut text)) => {
            let before = text.clone();
            ui.horizontal(|ui| {
                let embedded = text.starts_with(crate::buffer::EMBEDDED_PREFIX);
                if embedded {
                    ui.label(format!("embedded ({} KB)", text.len() * 3 / 4 / 1024));
                } else {
                    ui.add(egui::TextEdit::singleline(&mut text).hint_text(*empty).desired_width(80.0));
                }
                if ui.button("Browse...").on_hover_text(format!("Choose a {} file", extensions.join(" or "))).clicked()
                {
                    let purpose =
                        super::files::Purpose::Image { node: id.to_string(), param: p.name.to_string(), extensions };
                    if let Some(path) = files.picker.request(purpose, base_dir, "", files.recent) {
                        text = relative_to(base_dir, &path);
                    }
                }
                let file = crate::buffer::resolve_path(base_dir, &text);
                let embeddable = !embedded && !text.is_empty() && file.is_file();
                let tip = "Store the file inside the graph, so the graph file works anywhere";
                if ui.add_enabled(embeddable, egui::Button::new("Embed")).on_hover_text(tip).clicked() {
                    if let Ok(bytes) = std::fs::read(&file) {
                        text = crate::buffer::embed(&bytes);
                    }
                }
            });
            if text != before {
                set(ParamValue::Text(text));
            }
        }
        (ParamKind::Resolution { .. }, ParamVal::Resolution(r)) => {
            if let Some(r) = resolution_field(ui, r, label) {
                set(resolution_value(r));
            }
        }
        _ => {
            ui.weak("?");
        }
    }
    if ui.small_button("reset").on_hover_text("Reset to default").clicked() {
        node.params.insert(p.name.to_string(), default_value(&p.kind));
    }
}

/// A buffer size: a factor of the output's size from a menu, or a fixed number of
/// texels; the new value if it changed.
fn resolution_field(ui: &mut egui::Ui, r: Resolution, label: egui::Id) -> Option<Resolution> {
    let mut chosen = r;
    ui.horizontal(|ui| {
        let shown = match r {
            Resolution::Relative(0) => "x1 (output)".to_string(),
            Resolution::Absolute(_) => "fixed".to_string(),
            r => r.to_string(),
        };
        egui::ComboBox::from_id_salt(("resolution", label))
            .selected_text(shown)
            .show_ui(ui, |ui| {
                for f in Resolution::factors() {
                    let text = if f == Resolution::OUTPUT { "x1 (output)".to_string() } else { f.to_string() };
                    ui.selectable_value(&mut chosen, f, text).on_hover_text("A factor of the size baked or previewed");
                }
                let fixed = Resolution::Absolute(match r {
                    Resolution::Absolute(n) => n,
                    _ => 512,
                });
                ui.selectable_value(&mut chosen, fixed, "fixed").on_hover_text("The same number of texels at any size");
            })
            .response
            .on_hover_text("Side of the node's image")
            .labelled_by(label);
        if let Resolution::Absolute(mut n) = chosen {
            let drag = egui::DragValue::new(&mut n).range(MIN_RESOLUTION..=MAX_RESOLUTION).suffix(" px");
            if ui.add(drag).changed() {
                chosen = Resolution::Absolute(n);
            }
        }
    });
    (chosen != r).then_some(chosen)
}

/// A new seed from the current time, different from `old`.
fn reroll_seed(old: i32, time: f64) -> i32 {
    let h = crate::kernels::hash::finalize(time.to_bits() as u32 ^ (time.to_bits() >> 32) as u32 ^ old as u32);
    let seed = (h & 0x7fff_ffff) as i32;
    if seed == old {
        seed ^ 1
    } else {
        seed
    }
}

/// The colour-ramp editor: a gradient bar whose stops can be dragged; a click on the bar
/// adds a stop; each stop has a position, a colour and a delete button.
fn ramp_editor(ui: &mut egui::Ui, stops: &mut Vec<(f32, [f32; 4])>, name: &str) -> bool {
    let mut changed = false;
    ui.vertical(|ui| {
        // Within the panel's width, so that selecting a ramp never widens the panel.
        let width = (ui.available_width() - 4.0).clamp(100.0, 220.0);
        let (rect, response) = ui.allocate_exact_size(Vec2::new(width, 26.0), Sense::click_and_drag());
        let painter = ui.painter_at(rect);
        let steps = 64;
        for k in 0..steps {
            let t = (k as f32 + 0.5) / steps as f32;
            let c = crate::nodes::color_ramp::ramp_at(stops, 0, t);
            let x0 = rect.min.x + rect.width() * k as f32 / steps as f32;
            let x1 = rect.min.x + rect.width() * (k + 1) as f32 / steps as f32;
            painter.rect_filled(
                Rect::from_min_max(Pos2::new(x0, rect.min.y), Pos2::new(x1, rect.max.y)),
                0.0,
                to_color32(c),
            );
        }
        painter.rect_stroke(rect, 0.0, Stroke::new(1.0, Color32::GRAY), StrokeKind::Inside);
        let id = egui::Id::unique(("patina-ramp-drag", name));
        let mut dragging: Option<usize> = ui.data(|d| d.get_temp(id)).flatten();
        for (k, (pos, _)) in stops.iter().enumerate() {
            let x = rect.min.x + rect.width() * pos;
            let marker = [
                Pos2::new(x, rect.max.y - 8.0),
                Pos2::new(x - 5.0, rect.max.y + 2.0),
                Pos2::new(x + 5.0, rect.max.y + 2.0),
            ];
            let color = if dragging == Some(k) { Color32::YELLOW } else { Color32::WHITE };
            painter.add(egui::Shape::convex_polygon(marker.to_vec(), color, Stroke::new(1.0, Color32::BLACK)));
        }
        if let Some(p) = response.interact_pointer_pos() {
            // Stops land on thousandths, like the ones typed in the fields.
            let t = (((p.x - rect.min.x) / rect.width()).clamp(0.0, 1.0) * 1000.0).round() / 1000.0;
            if response.drag_started() {
                dragging = stops.iter().position(|(pos, _)| ((rect.min.x + rect.width() * pos) - p.x).abs() < 6.0);
            }
            if response.dragged() {
                if let Some(k) = dragging {
                    stops[k].0 = t;
                    changed = true;
                }
            }
            if response.clicked() && !stops.iter().any(|(pos, _)| ((rect.min.x + rect.width() * pos) - p.x).abs() < 6.0)
            {
                stops.push((t, crate::nodes::color_ramp::ramp_at(stops, 0, t)));
                changed = true;
            }
        }
        if response.drag_stopped() {
            dragging = None;
        }
        ui.data_mut(|d| d.insert_temp(id, dragging));
        let mut remove = None;
        for (k, (pos, color)) in stops.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                changed |= ui.add(egui::DragValue::new(pos).range(0.0..=1.0).speed(0.005).max_decimals(3)).changed();
                changed |= ui.color_edit_button_rgba_unmultiplied(color).changed();
                if ui.small_button("delete").on_hover_text("Delete this stop").clicked() {
                    remove = Some(k);
                }
            });
        }
        if let Some(k) = remove.filter(|_| stops.len() > 1) {
            stops.remove(k);
            changed = true;
        }
    });
    changed
}

fn to_color32(c: [f32; 4]) -> Color32 {
    let q = |v: f32| (crate::bake::srgb_encode(v) * 255.0).round() as u8;
    Color32::from_rgb(q(c[0]), q(c[1]), q(c[2]))
}
