//! The searchable add-node menu: the node types and library graphs it offers for a search
//! (or for a dropped wire), and adding the chosen one.

use crate::editor::canvas::clipboard::pos2_to_position;
use crate::editor::canvas::shape::node_label;
use crate::editor::canvas::{CanvasOutput, CanvasState};
use crate::editor::edit;
use crate::graph::{Graph, Position, Source};
use crate::node::{InputType, NodeDef};
use crate::nodes::REGISTRY;
use crate::value::ValueType;
use egui::{Key, Pos2, Vec2};

/// The searchable add-node menu.
#[derive(Debug, Clone)]
pub struct AddMenu {
    /// Where it opened, on screen.
    pub screen: Pos2,
    /// Where the new node goes, in canvas units.
    pub at: Position,
    /// The search text.
    pub search: String,
    /// A wire being dropped: only nodes with an input that accepts it are listed, and the
    /// new node is wired to it.
    pub wire: Option<(Source, ValueType)>,
    focused: bool,
    /// The height its list took when last drawn (the same whatever the search, so the
    /// menu never shrinks to a few rows).
    pub list_height: f32,
}

impl AddMenu {
    /// A menu opening at `screen`, adding its node at canvas point `at`.
    pub(super) fn new(screen: Pos2, at: Pos2, wire: Option<(Source, ValueType)>) -> AddMenu {
        AddMenu { screen, at: pos2_to_position(at), search: String::new(), wire, focused: false, list_height: 0.0 }
    }
}

/// The node types the menu offers for `search` (and a dropped wire of type `ty`).
pub fn menu_entries(search: &str, wire: Option<ValueType>) -> Vec<&'static NodeDef> {
    let needle = search.trim().to_lowercase();
    REGISTRY
        .iter()
        .copied()
        .filter(|d| d.id != "output")
        .filter(|d| {
            needle.is_empty()
                || d.id.contains(&needle)
                || d.label.to_lowercase().contains(&needle)
                || d.category.name().contains(&needle)
        })
        .filter(|d| wire.is_none_or(|t| accepting_input(d, t).is_some()))
        .collect()
}

/// The library graphs the menu offers for `search` (by name, tag or doc).
pub fn library_entries(all: &[crate::subgraph::LibraryEntry], search: &str) -> Vec<crate::subgraph::LibraryEntry> {
    let needle = search.trim().to_lowercase();
    all.iter()
        .filter(|e| {
            needle.is_empty()
                || e.name.contains(&needle)
                || e.tags.iter().any(|t| t.to_lowercase().contains(&needle))
                || e.doc.to_lowercase().contains(&needle)
                || "library".contains(&needle)
        })
        .cloned()
        .collect()
}

/// The first input of `def` that a wire of type `t` may feed.
pub fn accepting_input(def: &NodeDef, t: ValueType) -> Option<&'static str> {
    def.inputs
        .iter()
        .find(|i| match i.ty {
            InputType::Fixed(want) => t.converts_to(want),
            InputType::Any => true,
        })
        .map(|i| i.name)
}

/// The height of the menu's list, in points.
const LIST_HEIGHT: f32 = 320.0;

pub(super) fn add_menu(ui: &mut egui::Ui, state: &mut CanvasState, graph: &mut Graph, out: &mut CanvasOutput) {
    let Some(menu) = &mut state.menu else { return };
    // The click that opened the menu must not close it.
    let fresh = !menu.focused;
    let mut close = false;
    let mut chosen: Option<&'static NodeDef> = None;
    let mut chosen_graph: Option<crate::subgraph::LibraryEntry> = None;
    let library = state.library.clone();
    // Opened near the bottom or the right edge, the menu moves up or left so that its
    // whole list shows (rather than two rows and a scroll bar).
    const MENU_SIZE: Vec2 = Vec2::new(240.0, LIST_HEIGHT + 80.0);
    let screen = ui.ctx().content_rect();
    let at = Pos2::new(
        menu.screen.x.min(screen.max.x - MENU_SIZE.x).max(screen.min.x),
        menu.screen.y.min(screen.max.y - MENU_SIZE.y).max(screen.min.y),
    );
    let area = egui::Area::new(egui::Id::unique("patina-add-node"))
        .fixed_pos(at)
        .constrain(true)
        .order(egui::Order::Foreground)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_min_width(220.0);
                ui.label(if menu.wire.is_some() { "Add a node for this wire" } else { "Add node" });
                let search = ui.add(
                    egui::TextEdit::singleline(&mut menu.search)
                        .hint_text("search…")
                        .id(egui::Id::unique("patina-add-node-search")),
                );
                if !menu.focused {
                    search.request_focus();
                    menu.focused = true;
                }
                let entries = menu_entries(&menu.search, menu.wire.as_ref().map(|w| w.1));
                let graphs = if menu.wire.is_some() { Vec::new() } else { library_entries(&library, &menu.search) };
                if search.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                    chosen = entries.first().copied();
                    if chosen.is_none() {
                        chosen_graph = graphs.first().cloned();
                    }
                }
                // A list of one height whatever the search: a narrow search must not leave
                // the menu two rows high the next time it opens (an area keeps its size).
                let list = egui::ScrollArea::vertical().max_height(LIST_HEIGHT).auto_shrink([true, false]);
                menu.list_height = list
                    .show(ui, |ui| {
                        let mut category = None;
                        for def in &entries {
                            if category != Some(def.category) {
                                category = Some(def.category);
                                ui.weak(def.category.name());
                            }
                            if ui.button(def.label).on_hover_text(def.doc).clicked() {
                                chosen = Some(def);
                            }
                        }
                        if !graphs.is_empty() {
                            ui.weak("library");
                        }
                        for e in &graphs {
                            let from =
                                e.file.as_ref().map_or("shipped with Patina".into(), |f| f.display().to_string());
                            let hint = format!("{}\n({from})", e.description());
                            let picture = state.pictures.get(&e.name);
                            let button = match picture {
                                Some(t) => egui::Button::image_and_text(
                                    egui::load::SizedTexture::new(*t, egui::vec2(28.0, 28.0)),
                                    &e.name,
                                ),
                                None => egui::Button::new(&e.name),
                            };
                            let response = ui.add(button).on_hover_ui(|ui| {
                                if let Some(t) = picture {
                                    ui.image(egui::load::SizedTexture::new(*t, egui::vec2(128.0, 128.0)));
                                }
                                ui.label(&hint);
                            });
                            if response.clicked() {
                                chosen_graph = Some(e.clone());
                            }
                        }
                    })
                    .inner_rect
                    .height();
            });
        });
    if ui.input(|i| i.key_pressed(Key::Escape)) {
        close = true;
    }
    if let Some(entry) = chosen_graph {
        let at = menu.at;
        let id = edit::add_instance(graph, crate::graph::GraphRef::Library(entry.name.clone()), &entry.name, at);
        state.menu = None;
        state.raise([&id]);
        state.selection = [id].into();
        out.selection_changed = true;
        return;
    }
    if let Some(def) = chosen {
        if let Some(id) = edit::add_node(graph, def.id, menu.at) {
            if let Some((from, ty)) = menu.wire.take() {
                if let Some(input) = accepting_input(def, ty) {
                    let what = format!(
                        "{} to {}'s `{input}`",
                        node_label(state, graph, &from.node),
                        node_label(state, graph, &id)
                    );
                    if let Err(why) = edit::connect_in(graph, from, &id, input, &state.resolver.context()) {
                        state.toast = Some((format!("Cannot connect {what}: {why}"), ui.input(|i| i.time)));
                    }
                }
            }
            state.raise([&id]);
            state.selection = [id].into();
            out.selection_changed = true;
        }
        close = true;
    } else if !fresh
        && ui.input(|i| {
            i.pointer.any_pressed() && i.pointer.interact_pos().is_some_and(|p| !area.response.rect.contains(p))
        })
    {
        close = true;
    }
    if close {
        state.menu = None;
    }
}
