//! The node canvas: draws the graph and turns pointer and keyboard input into edits.
//!
//! Everything here is UI state (pan and zoom as one transform, selection, the drag in
//! progress, the add-node menu); the graph itself is only changed through `edit`'s
//! functions. One file a concern, as egui splits `text_edit/`: node shapes (`shape`),
//! input (`input`), painting (`paint`), wires and reroutes (`wires`), the add-node menu
//! (`add_menu`), automatic layout (`arrange`), the clipboard (`clipboard`), frames and
//! comments (`layout`). A frame of the canvas starts with its [`View`].

mod add_menu;
mod arrange;
mod clipboard;
mod input;
pub mod layout;
mod paint;
mod shape;
mod wires;

pub use add_menu::{accepting_input, library_entries, menu_entries, AddMenu};
pub(crate) use arrange::positions;
pub use shape::{node_height, shape_of, type_color, Interfaces, NodeShape, PortShape};

use crate::compile::Diagnostic;
use crate::editor::thumbnails::Thumbnails;
use crate::graph::{Graph, NodeId};
use egui::emath::TSTransform;
use egui::{Color32, Pos2, Rect, Sense, Vec2};
use input::Drag;
use shape::last_shape;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Width of a node in canvas units.
pub const NODE_WIDTH: f32 = 176.0;
/// The canvas's colour, under the nodes.
pub const BACKGROUND: Color32 = Color32::from_rgb(28, 30, 34);
/// Height of a node's header in canvas units.
const HEADER: f32 = 22.0;
/// Side of a reroute point in canvas units.
const REROUTE: f32 = 16.0;
/// Height of a port's row in canvas units.
const ROW: f32 = 18.0;
/// Side of a node's thumbnail in canvas units.
pub const THUMB: f32 = 64.0;

/// The canvas's UI state.
#[derive(Debug, Clone)]
pub struct CanvasState {
    /// Pan and zoom: from canvas units to screen pixels, relative to the panel's top-left
    /// corner (`scaling` is screen pixels per canvas unit, `translation` where the
    /// canvas's origin is).
    pub transform: TSTransform,
    /// Selected node ids.
    pub selection: BTreeSet<NodeId>,
    drag: Option<Drag>,
    /// The add-node menu, when open.
    pub menu: Option<AddMenu>,
    /// A message shown near the pointer for a moment (a refused wire).
    pub toast: Option<(String, f64)>,
    /// Whether "frame all" should run on the next frame (set by F / Home and on load).
    pub frame_all: bool,
    /// Where the canvas was drawn last frame, on screen.
    pub rect: Rect,
    /// Nodes drawn last (on top), the most recently added, pasted or clicked last.
    pub raised: Vec<NodeId>,
    /// Every node's shape as drawn last frame.
    pub shapes: BTreeMap<NodeId, Arc<NodeShape>>,
    /// Where the graph's subgraphs resolve (for the wiring checks).
    pub resolver: Arc<crate::subgraph::Resolver>,
    /// The library graphs the add-node menu offers.
    pub library: Arc<Vec<crate::subgraph::LibraryEntry>>,
    /// The library graphs' sphere pictures made so far, by name.
    pub pictures: std::collections::BTreeMap<String, egui::TextureId>,
    /// The selected frame or comment (the inspector edits it).
    pub item: Option<layout::Item>,
    /// Set where the window is cleared to [`BACKGROUND`] before egui paints (the eframe
    /// application; the editor sets it every frame): the canvas then leaves its background
    /// unpainted. A software adapter fills pixels at about 15 ns each, so a canvas-sized
    /// fill is a fifth of a frame.
    pub cleared_to_background: bool,
    typing: bool,
    space_menu: bool,
    auto_frame: bool,
}

impl Default for CanvasState {
    fn default() -> Self {
        CanvasState {
            transform: TSTransform::from_translation(Vec2::new(40.0, 40.0)),
            selection: BTreeSet::new(),
            drag: None,
            menu: None,
            toast: None,
            frame_all: true,
            rect: Rect::NOTHING,
            raised: Vec::new(),
            shapes: BTreeMap::new(),
            resolver: Arc::default(),
            library: Arc::default(),
            pictures: Default::default(),
            item: None,
            cleared_to_background: false,
            typing: false,
            space_menu: false,
            auto_frame: true,
        }
    }
}

impl CanvasState {
    /// Opens the add-node menu at screen point `at` (the node lands there).
    pub fn open_menu(&mut self, at: Pos2) {
        self.menu = Some(AddMenu::new(at, self.to_canvas(at), None));
    }

    /// The canvas position under screen point `at`.
    pub fn to_canvas(&self, at: Pos2) -> Pos2 {
        self.to_screen().inverse() * at
    }

    /// From canvas units to screen pixels, where the canvas was drawn last.
    pub fn to_screen(&self) -> TSTransform {
        TSTransform::from_translation(self.rect.min.to_vec2()) * self.transform
    }

    /// Draws `ids` on top of every other node from now on.
    pub fn raise<'a>(&mut self, ids: impl IntoIterator<Item = &'a NodeId>) {
        for id in ids {
            self.raised.retain(|r| r != id);
            self.raised.push(id.clone());
        }
    }

    /// The order nodes are drawn in (the last on top): by id, then the raised ones.
    fn draw_order<'g, T>(&self, geo: &'g BTreeMap<NodeId, T>) -> Vec<(&'g NodeId, &'g T)> {
        let rank = |id: &NodeId| self.raised.iter().position(|r| r == id);
        let mut order: Vec<(&NodeId, &T)> = geo.iter().collect();
        order.sort_by_key(|(id, _)| rank(id).map_or(0, |r| r + 1));
        order
    }
}

impl CanvasState {
    /// Where a node's box was drawn last frame, on screen.
    pub fn node_rect(&self, graph: &Graph, id: &str) -> Option<Rect> {
        let p = *positions(graph).get(id)?;
        let shape = last_shape(self, graph, id)?;
        let zoom = self.transform.scaling;
        Some(Rect::from_min_size(self.to_screen() * p, Vec2::new(shape.width(), shape.height()) * zoom))
    }

    /// Where input (`output == false`) or output port `port` of node `id` was drawn.
    pub fn port_pos(&self, graph: &Graph, id: &str, output: bool, port: &str) -> Option<Pos2> {
        let r = self.node_rect(graph, id)?;
        let shape = last_shape(self, graph, id)?;
        let k = if output { shape.output_index(Some(port))? } else { shape.input_index(port)? };
        if shape.compact {
            return Some(Pos2::new(if output { r.max.x } else { r.min.x }, r.center().y));
        }
        let y = r.min.y + (HEADER + THUMB + 8.0 + ROW / 2.0 + k as f32 * ROW) * self.transform.scaling;
        Some(Pos2::new(if output { r.max.x } else { r.min.x }, y))
    }
}

/// What the canvas did this frame that the editor must know.
#[derive(Default)]
pub struct CanvasOutput {
    /// The selection changed.
    pub selection_changed: bool,
    /// A subgraph instance was double-clicked: open it.
    pub open: Option<NodeId>,
}

/// Geometry of a node and its ports, in screen space.
struct Geo {
    rect: Rect,
    shape: Arc<NodeShape>,
    inputs: Vec<Pos2>,
    outputs: Vec<Pos2>,
}

/// What every phase of one frame of the canvas reads: where it is on screen and how it is
/// panned and zoomed, where nodes and ports are, and the input.
struct View {
    rect: Rect,
    /// From canvas units to screen pixels.
    to_screen: TSTransform,
    /// Node positions on the canvas (laid out for nodes without one).
    pos: BTreeMap<NodeId, Pos2>,
    geo: BTreeMap<NodeId, Geo>,
    input: egui::InputState,
    pointer: Option<Pos2>,
    over_canvas: bool,
    /// Whether a text field had the keyboard before this frame: egui's Tab focus traversal
    /// runs first and would otherwise make every Tab look like typing.
    typing: bool,
    port_radius: f32,
}

impl View {
    /// The canvas position under screen point `s`.
    fn to_canvas(&self, s: Pos2) -> Pos2 {
        self.to_screen.inverse() * s
    }

    /// Screen pixels per canvas unit.
    fn zoom(&self) -> f32 {
        self.to_screen.scaling
    }

    /// The port of `ports` under `p`, if any.
    fn hit_port(&self, p: Pos2, ports: &[Pos2]) -> Option<usize> {
        ports.iter().position(|q| q.distance(p) <= self.port_radius * 1.6)
    }
}

/// Draws the canvas over the whole of `ui` and applies its edits to `graph`: the view and
/// input first, then pointer presses, drags and releases, keys and the clipboard; then it
/// draws wires, nodes and overlays.
pub fn show(
    ui: &mut egui::Ui,
    state: &mut CanvasState,
    graph: &mut Graph,
    diagnostics: &[Diagnostic],
    thumbnails: &Thumbnails,
    interfaces: &Interfaces,
) -> CanvasOutput {
    let mut out = CanvasOutput::default();
    let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
    if !state.cleared_to_background {
        painter.rect_filled(response.rect, 0.0, BACKGROUND);
    }
    update_shapes(state, graph, interfaces);
    let mut view = view(ui, state, graph, &response);
    input::zoom_at_cursor(state, &view);
    input::presses(state, graph, &view, &mut out);
    input::drags(state, graph, &view);
    input::releases(state, graph, &view, &mut out);
    input::keys(ui, state, graph, &view, &mut out);
    clipboard::clipboard(ui, state, graph, &view, &mut out);
    // Edits may have added or removed nodes: draw what the graph is now.
    update_shapes(state, graph, interfaces);
    view.pos = positions(graph);
    view.geo = geometry(&state.shapes, &view.pos, view.to_screen);
    layout::draw(&painter, state, graph, &view);
    wires::draw_wires(&painter, state, graph, &view);
    paint::draw_nodes(&painter, state, graph, &view, diagnostics, thumbnails);
    paint::draw_overlays(ui, &painter, state, &view);
    // A refused edit's reason is shown at the pointer: no port tooltip over it meanwhile.
    if state.drag.is_none() && state.menu.is_none() && state.toast.is_none() {
        if let Some(tip) = input::port_tooltip(state, graph, &view) {
            response.on_hover_text_at_pointer(tip);
        }
    }
    add_menu::add_menu(ui, state, graph, &mut out);
    out
}

/// Every node's shape, kept while it stays the same (cheap to compare, costly to rebuild
/// for a large graph every frame only in allocations).
fn update_shapes(state: &mut CanvasState, graph: &Graph, interfaces: &Interfaces) {
    state.shapes.retain(|id, _| graph.nodes.contains_key(id));
    for id in graph.nodes.keys() {
        let shape = shape_of(graph, id, interfaces);
        let same = state.shapes.get(id).is_some_and(|s| same_shape(s, &shape));
        if !same {
            state.shapes.insert(id.clone(), Arc::new(shape));
        }
    }
}

fn same_shape(a: &NodeShape, b: &NodeShape) -> bool {
    let ports = |x: &[PortShape], y: &[PortShape]| {
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| p.name == q.name && p.ty == q.ty)
    };
    a.label == b.label && a.color == b.color && ports(&a.inputs, &b.inputs) && ports(&a.outputs, &b.outputs)
}

/// The view of this frame (framing everything first when asked to), node geometry and
/// the input.
fn view(ui: &egui::Ui, state: &mut CanvasState, graph: &Graph, response: &egui::Response) -> View {
    let rect = response.rect;
    // Until the user pans or zooms, keep the graph framed as the panels settle their sizes.
    if state.auto_frame && state.rect != rect {
        state.frame_all = true;
    }
    state.rect = rect;
    // Deleted nodes leave the draw order too.
    state.raised.retain(|id| graph.nodes.contains_key(id));
    let pos = positions(graph);
    if state.frame_all && !pos.is_empty() {
        state.frame_all = false;
        frame_all(state, &pos, rect);
    }
    let to_screen = state.to_screen();
    let zoom = to_screen.scaling;
    let geo = geometry(&state.shapes, &pos, to_screen);
    let input = ui.input(|i| i.clone());
    let pointer = input.pointer.interact_pos().or(input.pointer.hover_pos());
    let over_canvas = pointer.is_some_and(|p| rect.contains(p)) && response.hovered();
    let typing = state.typing;
    state.typing = ui.ctx().egui_wants_keyboard_input();
    let port_radius = 6.0 * zoom.max(0.6);
    View { rect, to_screen, pos, geo, input, pointer, over_canvas, typing, port_radius }
}

/// Zoom and pan so that every node fits in `rect`.
fn frame_all(state: &mut CanvasState, pos: &BTreeMap<NodeId, Pos2>, rect: Rect) {
    let mut bounds = Rect::NOTHING;
    for (id, p) in pos {
        let size = state.shapes.get(id).map_or(Vec2::new(NODE_WIDTH, 100.0), |s| Vec2::new(s.width(), s.height()));
        bounds = bounds.union(Rect::from_min_size(*p, size));
    }
    // Readable: never past 100% (a lone output node is not shown twice its size), and only
    // below 60% for graphs too large to fit otherwise.
    let fit = (rect.width() / (bounds.width() + 80.0)).min(rect.height() / (bounds.height() + 80.0));
    let zoom = fit.clamp(0.2, 1.0);
    state.transform = TSTransform::new(rect.size() / 2.0 - bounds.center().to_vec2() * zoom, zoom);
}

/// Where every node and port is on screen, through `to_screen`.
fn geometry(
    shapes: &BTreeMap<NodeId, Arc<NodeShape>>,
    pos: &BTreeMap<NodeId, Pos2>,
    to_screen: TSTransform,
) -> BTreeMap<NodeId, Geo> {
    let zoom = to_screen.scaling;
    let mut geo = BTreeMap::new();
    for (id, shape) in shapes {
        let Some(p) = pos.get(id) else { continue };
        let r = Rect::from_min_size(to_screen * *p, Vec2::new(shape.width(), shape.height()) * zoom);
        if shape.compact {
            let (a, b) = (Pos2::new(r.min.x, r.center().y), Pos2::new(r.max.x, r.center().y));
            geo.insert(id.clone(), Geo { rect: r, shape: shape.clone(), inputs: vec![a], outputs: vec![b] });
            continue;
        }
        let row0 = r.min.y + (HEADER + THUMB + 8.0 + ROW / 2.0) * zoom;
        let inputs = (0..shape.inputs.len()).map(|k| Pos2::new(r.min.x, row0 + k as f32 * ROW * zoom)).collect();
        let outputs = (0..shape.outputs.len()).map(|k| Pos2::new(r.max.x, row0 + k as f32 * ROW * zoom)).collect();
        geo.insert(id.clone(), Geo { rect: r, shape: shape.clone(), inputs, outputs });
    }
    geo
}
