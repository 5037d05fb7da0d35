//! The node canvas: draws the graph and turns pointer and keyboard input into edits.
//!
//! Everything here is UI state (pan, zoom, selection, the drag in progress, the add-node
//! menu); the graph itself is only changed through `edit`'s functions.

pub mod layout;

use super::edit;
use super::thumbnails::Thumbnails;
use crate::compile::Diagnostic;
use crate::graph::{Graph, NodeId, Position, Source};
use crate::node::{InputType, NodeDef, OutputType};
use crate::nodes::{self, REGISTRY};
use crate::value::ValueType;
use egui::{Align2, Color32, CornerRadius, FontId, Key, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Vec2};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Each subgraph instance's interface (or why it cannot be read), by node id: what the
/// editor resolved when the graph last changed.
pub type Interfaces = BTreeMap<NodeId, Result<crate::subgraph::Interface, String>>;

/// What the canvas draws of a node: its title, colour and ports, from its type or, for a
/// subgraph instance, from its graph's interface.
#[derive(Clone, Debug)]
pub struct NodeShape {
    /// The type's label (`fBm`, `brick_wall`).
    pub label: String,
    /// Header colour.
    pub color: Color32,
    /// Input ports in order.
    pub inputs: Vec<PortShape>,
    /// Output ports in order (none on the material output: its channels are not wired on).
    pub outputs: Vec<PortShape>,
    /// The node type, for nodes of the library.
    pub def: Option<&'static NodeDef>,
    /// Whether it is a subgraph instance (double click opens it).
    pub instance: bool,
    /// A reroute point: a dot, not a box.
    pub compact: bool,
}

/// A port as the canvas draws it.
#[derive(Clone, Debug)]
pub struct PortShape {
    /// The port's name.
    pub name: String,
    /// Its type; `None` for a generic port (it takes what is wired in).
    pub ty: Option<ValueType>,
    /// What it means.
    pub doc: String,
    /// Whether the node re-samples it (field inputs).
    pub field: bool,
}

/// The shape of node `id` of `graph`.
pub fn shape_of(graph: &Graph, id: &str, interfaces: &Interfaces) -> NodeShape {
    let node = &graph.nodes[id];
    if let Some(def) = nodes::find(&node.kind) {
        let port = |name: &str, ty: Option<ValueType>, doc: &str, field: bool| PortShape {
            name: name.to_string(),
            ty,
            doc: doc.to_string(),
            field,
        };
        let inputs = def
            .inputs
            .iter()
            .map(|i| {
                let ty = match i.ty {
                    InputType::Fixed(t) => Some(t),
                    InputType::Any => None,
                };
                port(i.name, ty, i.doc, i.sampling.is_field())
            })
            .collect();
        let outputs = if def.id == crate::compile::OUTPUT_KIND {
            Vec::new()
        } else {
            def.outputs.iter().map(|o| port(o.name, None, o.doc, false)).collect()
        };
        return NodeShape {
            label: def.label.to_string(),
            color: category_color(def.category),
            inputs,
            outputs,
            def: Some(def),
            instance: false,
            compact: def.id == "reroute",
        };
    }
    if node.kind != crate::subgraph::SUBGRAPH_KIND {
        return NodeShape {
            label: format!("{} (unknown)", node.kind),
            color: Color32::from_gray(90),
            inputs: Vec::new(),
            outputs: Vec::new(),
            def: None,
            instance: false,
            compact: false,
        };
    }
    instance_shape(graph, id, interfaces.get(id))
}

/// An instance's shape from its interface; when that cannot be read, the ports its wires
/// name (so that no wire disappears from view).
fn instance_shape(
    graph: &Graph,
    id: &str,
    interface: Option<&Result<crate::subgraph::Interface, String>>,
) -> NodeShape {
    let port =
        |p: &crate::subgraph::Port| PortShape { name: p.name.clone(), ty: p.ty, doc: p.doc.clone(), field: false };
    let color = category_color(crate::node::Category::Graph);
    if let Some(Ok(i)) = interface {
        return NodeShape {
            label: i.label.clone(),
            color: Color32::from_rgb(60, 110, 140),
            inputs: i.inputs.iter().map(port).collect(),
            outputs: i.outputs.iter().map(port).collect(),
            def: None,
            instance: true,
            compact: false,
        };
    }
    let loose = |name: &str| PortShape { name: name.to_string(), ty: None, doc: String::new(), field: false };
    let inputs = graph.nodes[id].inputs.keys().map(|n| loose(n)).collect();
    let mut outputs: BTreeSet<String> = BTreeSet::new();
    for n in graph.nodes.values() {
        for s in n.inputs.values().filter(|s| s.node == id) {
            outputs.insert(s.output.clone().unwrap_or_else(|| "value".into()));
        }
    }
    NodeShape {
        label: "subgraph (unreadable)".into(),
        color,
        inputs,
        outputs: outputs.iter().map(|n| loose(n)).collect(),
        def: None,
        instance: true,
        compact: false,
    }
}

impl NodeShape {
    /// The index of input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    /// The index of output `name` (`None`: the first).
    pub fn output_index(&self, name: Option<&str>) -> Option<usize> {
        match name {
            None => (!self.outputs.is_empty()).then_some(0),
            Some(n) => self.outputs.iter().position(|p| p.name == n),
        }
    }

    /// The height of the node's box in canvas units.
    pub fn height(&self) -> f32 {
        if self.compact {
            return REROUTE;
        }
        HEADER + THUMB + 8.0 + self.inputs.len().max(self.outputs.len()) as f32 * ROW + 6.0
    }

    /// The width of the node's box in canvas units.
    pub fn width(&self) -> f32 {
        if self.compact {
            REROUTE
        } else {
            NODE_WIDTH
        }
    }
}

/// Width of a node in canvas units.
pub const NODE_WIDTH: f32 = 176.0;
/// The canvas's colour, under the nodes.
pub const BACKGROUND: Color32 = Color32::from_rgb(28, 30, 34);
const HEADER: f32 = 22.0;
/// Side of a reroute point in canvas units.
const REROUTE: f32 = 16.0;
const ROW: f32 = 18.0;
/// Side of a node's thumbnail in canvas units.
pub const THUMB: f32 = 64.0;

/// The canvas's UI state.
#[derive(Debug, Clone)]
pub struct CanvasState {
    /// Screen offset of the canvas origin from the panel's top-left corner.
    pub pan: Vec2,
    /// Screen pixels per canvas unit.
    pub zoom: f32,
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
            pan: Vec2::new(40.0, 40.0),
            zoom: 1.0,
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
        Pos2::new((at.x - self.rect.min.x - self.pan.x) / self.zoom, (at.y - self.rect.min.y - self.pan.y) / self.zoom)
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

#[derive(Debug, Clone)]
enum Drag {
    Move {
        last: Pos2,
        moved: bool,
    },
    /// A frame by its title, with the nodes inside it.
    Frame {
        index: usize,
        last: Pos2,
        nodes: Vec<NodeId>,
    },
    /// A frame's corner.
    Resize {
        index: usize,
        last: Pos2,
    },
    Comment {
        index: usize,
        last: Pos2,
    },
    Wire {
        from: Source,
        ty: ValueType,
    },
    Box {
        start: Pos2,
    },
    Pan,
}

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
}

impl AddMenu {
    /// A menu opening at `screen`, adding its node at canvas point `at`.
    fn new(screen: Pos2, at: Pos2, wire: Option<(Source, ValueType)>) -> AddMenu {
        AddMenu { screen, at: pos2_to_position(at), search: String::new(), wire, focused: false }
    }
}

/// Colour of a port type.
pub fn type_color(t: ValueType) -> Color32 {
    match t {
        ValueType::Scalar => Color32::from_gray(170),
        ValueType::Vec3 => Color32::from_rgb(90, 150, 240),
        ValueType::Color => Color32::from_rgb(240, 170, 60),
    }
}

/// The type of output `o` of `node` in `graph`, following generic nodes' inputs.
pub fn output_type(graph: &Graph, node: &str, o: usize, depth: usize) -> ValueType {
    let Some(n) = graph.nodes.get(node) else { return ValueType::Scalar };
    let Some(def) = nodes::find(&n.kind) else { return ValueType::Scalar };
    match def.outputs.get(o).map(|d| d.ty) {
        Some(OutputType::Fixed(t)) => t,
        Some(OutputType::Widest(names)) if depth < 64 => names
            .iter()
            .filter_map(|name| n.inputs.get(*name))
            .map(|s| {
                let src = graph.nodes.get(&s.node).and_then(|m| nodes::find(&m.kind));
                let idx = match (&s.output, src) {
                    (Some(name), Some(d)) => d.output_index(name).unwrap_or(0),
                    _ => 0,
                };
                output_type(graph, &s.node, idx, depth + 1)
            })
            .max()
            .unwrap_or(ValueType::Scalar),
        _ => ValueType::Scalar,
    }
}

/// The height of a node's box in canvas units.
pub fn node_height(def: &NodeDef) -> f32 {
    HEADER + THUMB + 8.0 + def.inputs.len().max(def.outputs.len()) as f32 * ROW + 6.0
}

/// The shape drawn last frame for node `id`, else the one its type gives.
fn last_shape(state: &CanvasState, graph: &Graph, id: &str) -> Option<Arc<NodeShape>> {
    match state.shapes.get(id) {
        Some(s) => Some(s.clone()),
        None => graph.nodes.contains_key(id).then(|| Arc::new(shape_of(graph, id, &Interfaces::new()))),
    }
}

/// Where each node sits. Nodes without a layout entry (a graph written by hand) are laid
/// out in columns by their depth in the graph, sources on the left, so that wires run
/// left to right.
pub(crate) fn positions(graph: &Graph) -> BTreeMap<NodeId, Pos2> {
    let missing = graph.nodes.keys().any(|id| !graph.layout.nodes.contains_key(id));
    let auto = if missing { layered(graph) } else { BTreeMap::new() };
    graph
        .nodes
        .keys()
        .map(|id| {
            let p = graph.layout.nodes.get(id).copied().map(|p| Pos2::new(p.x, p.y));
            (id.clone(), p.or_else(|| auto.get(id).copied()).unwrap_or(Pos2::ZERO))
        })
        .collect()
}

/// Column = longest chain of wires from a source (bounded, so a cycle cannot loop),
/// nodes stacked by id within a column.
fn layered(graph: &Graph) -> BTreeMap<NodeId, Pos2> {
    let n = graph.nodes.len();
    let mut depth: BTreeMap<&str, usize> = graph.nodes.keys().map(|id| (id.as_str(), 0)).collect();
    for _ in 0..n {
        let mut changed = false;
        for (id, node) in &graph.nodes {
            for source in node.inputs.values() {
                let Some(&d) = depth.get(source.node.as_str()) else { continue };
                if d + 1 > depth[id.as_str()] && d < n {
                    depth.insert(id, d + 1);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut next_y: BTreeMap<usize, f32> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for (id, node) in &graph.nodes {
        let column = depth[id.as_str()];
        let y = next_y.entry(column).or_insert(0.0);
        out.insert(id.clone(), Pos2::new(column as f32 * 230.0, *y));
        *y += nodes::find(&node.kind).map_or(HEADER + THUMB + 8.0 + 3.0 * ROW + 6.0, node_height) + 30.0;
    }
    out
}

impl CanvasState {
    /// Where a node's box was drawn last frame, on screen.
    pub fn node_rect(&self, graph: &Graph, id: &str) -> Option<Rect> {
        let p = *positions(graph).get(id)?;
        let shape = last_shape(self, graph, id)?;
        let min = self.rect.min + self.pan + p.to_vec2() * self.zoom;
        Some(Rect::from_min_size(min, Vec2::new(shape.width(), shape.height()) * self.zoom))
    }

    /// Where input (`output == false`) or output port `port` of node `id` was drawn.
    pub fn port_pos(&self, graph: &Graph, id: &str, output: bool, port: &str) -> Option<Pos2> {
        let r = self.node_rect(graph, id)?;
        let shape = last_shape(self, graph, id)?;
        let k = if output { shape.output_index(Some(port))? } else { shape.input_index(port)? };
        if shape.compact {
            return Some(Pos2::new(if output { r.max.x } else { r.min.x }, r.center().y));
        }
        let y = r.min.y + (HEADER + THUMB + 8.0 + ROW / 2.0 + k as f32 * ROW) * self.zoom;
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

/// What every phase of one canvas frame reads: the view, where nodes and ports are, and
/// the input.
struct Frame {
    rect: Rect,
    origin: Pos2,
    pan: Vec2,
    zoom: f32,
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

impl Frame {
    fn to_canvas(&self, s: Pos2) -> Pos2 {
        Pos2::new((s.x - self.origin.x - self.pan.x) / self.zoom, (s.y - self.origin.y - self.pan.y) / self.zoom)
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
    let mut f = frame(ui, state, graph, &response);
    zoom_at_cursor(state, &f);
    presses(state, graph, &f, &mut out);
    drags(state, graph, &f);
    releases(state, graph, &f, &mut out);
    keys(ui, state, graph, &f, &mut out);
    clipboard(ui, state, graph, &f, &mut out);
    // Edits may have added or removed nodes: draw what the graph is now.
    update_shapes(state, graph, interfaces);
    f.pos = positions(graph);
    f.geo = geometry(&state.shapes, &f.pos, f.origin + f.pan, f.zoom);
    layout::draw(&painter, state, graph, &f);
    draw_wires(&painter, state, graph, &f);
    draw_nodes(&painter, state, graph, &f, diagnostics, thumbnails);
    draw_overlays(ui, &painter, state, &f);
    if state.drag.is_none() && state.menu.is_none() {
        if let Some(tip) = port_tooltip(graph, &f) {
            response.on_hover_text_at_pointer(tip);
        }
    }
    add_menu(ui, state, graph, &mut out);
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
fn frame(ui: &egui::Ui, state: &mut CanvasState, graph: &Graph, response: &egui::Response) -> Frame {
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
    let (pan, zoom, origin) = (state.pan, state.zoom, rect.min);
    let geo = geometry(&state.shapes, &pos, origin + pan, zoom);
    let input = ui.input(|i| i.clone());
    let pointer = input.pointer.interact_pos().or(input.pointer.hover_pos());
    let over_canvas = pointer.is_some_and(|p| rect.contains(p)) && response.hovered();
    let typing = state.typing;
    state.typing = ui.ctx().egui_wants_keyboard_input();
    let port_radius = 6.0 * zoom.max(0.6);
    Frame { rect, origin, pan, zoom, pos, geo, input, pointer, over_canvas, typing, port_radius }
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
    state.zoom = zoom;
    state.pan = rect.size() / 2.0 - bounds.center().to_vec2() * zoom;
}

/// Where every node and port is on screen, for a canvas whose origin is at `offset`.
fn geometry(
    shapes: &BTreeMap<NodeId, Arc<NodeShape>>,
    pos: &BTreeMap<NodeId, Pos2>,
    offset: Pos2,
    zoom: f32,
) -> BTreeMap<NodeId, Geo> {
    let mut geo = BTreeMap::new();
    for (id, shape) in shapes {
        let Some(p) = pos.get(id) else { continue };
        let r = Rect::from_min_size(offset + p.to_vec2() * zoom, Vec2::new(shape.width(), shape.height()) * zoom);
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

/// The wheel and pinch zoom around the cursor.
fn zoom_at_cursor(state: &mut CanvasState, f: &Frame) {
    if !f.over_canvas || state.menu.is_some() {
        return;
    }
    let scroll = f.input.smooth_scroll_delta.y;
    let factor = f.input.zoom_delta() * (scroll * 0.0015).exp();
    if (factor - 1.0).abs() > 1e-4 {
        if let Some(p) = f.pointer {
            let c = f.to_canvas(p);
            state.auto_frame = false;
            state.zoom = (state.zoom * factor).clamp(0.15, 4.0);
            state.pan = p - f.origin - c.to_vec2() * state.zoom;
        }
    }
}

/// Pointer presses start a drag: a pan, a wire from an output (or off an input), a move
/// of the selection, or a selection box; a right click opens the add-node menu.
fn presses(state: &mut CanvasState, graph: &mut Graph, f: &Frame, out: &mut CanvasOutput) {
    let Some(p) = f.pointer.filter(|_| f.over_canvas && state.menu.is_none()) else { return };
    let input = &f.input;
    if input.pointer.button_pressed(egui::PointerButton::Middle)
        || (input.pointer.primary_pressed() && input.key_down(Key::Space) && !f.typing)
    {
        state.drag = Some(Drag::Pan);
    } else if input.pointer.button_double_clicked(egui::PointerButton::Primary) {
        let order = state.draw_order(&f.geo);
        let hit = order.iter().rev().find(|(_, g)| g.rect.contains(p)).map(|(id, g)| ((*id).clone(), g.shape.instance));
        match hit {
            Some((id, true)) => out.open = Some(id),
            Some(_) => {}
            // A double click on a wire puts a reroute point there.
            None => add_reroute(state, graph, f, p),
        }
    } else if input.pointer.primary_pressed() {
        let started = press_on_node(state, graph, f, p, out);
        if started.is_some() {
            state.item = None;
        }
        let started = started.or_else(|| layout::press(state, graph, f, p));
        state.drag = match started {
            Some(Drag::Pan) => None,
            Some(d) => Some(d),
            None => {
                state.item = None;
                if !input.modifiers.command && !input.modifiers.shift && !state.selection.is_empty() {
                    state.selection.clear();
                    out.selection_changed = true;
                }
                Some(Drag::Box { start: p })
            }
        };
    } else if input.pointer.secondary_clicked() {
        state.menu = Some(AddMenu::new(p, f.to_canvas(p), None));
    }
}

/// What a primary press at `p` on a node or port starts (`Drag::Pan` for nothing, `None`
/// for empty canvas).
fn press_on_node(
    state: &mut CanvasState,
    graph: &mut Graph,
    f: &Frame,
    p: Pos2,
    out: &mut CanvasOutput,
) -> Option<Drag> {
    let order = state.draw_order(&f.geo);
    for &(id, g) in order.iter().rev() {
        if let Some(o) = f.hit_port(p, &g.outputs) {
            let ty = output_type(graph, id, o, 0);
            return Some(Drag::Wire { from: Source::port(id, &g.shape.outputs[o].name), ty });
        }
        if let Some(k) = f.hit_port(p, &g.inputs) {
            let name = g.shape.inputs[k].name.clone();
            let Some(src) = edit::disconnect(graph, id, &name) else { return Some(Drag::Pan) };
            if f.input.modifiers.alt {
                return Some(Drag::Pan);
            }
            // Re-drag: the wire comes off this input and follows the pointer.
            let idx = f.geo.get(&src.node).and_then(|sg| sg.shape.output_index(src.output.as_deref())).unwrap_or(0);
            let ty = output_type(graph, &src.node, idx, 0);
            return Some(Drag::Wire { from: src, ty });
        }
        if g.rect.contains(p) {
            if f.input.modifiers.command || f.input.modifiers.shift {
                if !state.selection.remove(id) {
                    state.selection.insert(id.clone());
                }
            } else if !state.selection.contains(id) {
                state.selection = [id.clone()].into();
            }
            out.selection_changed = true;
            state.raise([id]);
            return Some(Drag::Move { last: p, moved: false });
        }
    }
    None
}

/// Drags in progress: panning, and moving the selected nodes.
fn drags(state: &mut CanvasState, graph: &mut Graph, f: &Frame) {
    let delta = f.input.pointer.delta();
    match &mut state.drag {
        Some(Drag::Pan) => {
            state.auto_frame = false;
            state.pan += delta;
        }
        Some(d @ (Drag::Frame { .. } | Drag::Resize { .. } | Drag::Comment { .. })) => {
            if let Some(p) = f.pointer {
                let last = match d {
                    Drag::Frame { last, .. } | Drag::Resize { last, .. } | Drag::Comment { last, .. } => last,
                    _ => unreachable!("matched above"),
                };
                let delta = (p - *last) / f.zoom;
                *last = p;
                let d = d.clone();
                layout::drag(graph, &d, delta, f);
            }
        }
        Some(Drag::Move { last, moved }) => {
            if let Some(p) = f.pointer {
                let d = (p - *last) / f.zoom;
                *moved |= d != Vec2::ZERO;
                *last = p;
                for id in &state.selection {
                    let cur = f.pos.get(id).copied().unwrap_or_default();
                    let q = graph.layout.nodes.entry(id.clone()).or_insert(pos2_to_position(cur));
                    q.x += d.x;
                    q.y += d.y;
                }
            }
        }
        _ => {}
    }
}

/// Releases finish drags: a wire connects (or opens the menu of nodes that accept it), a
/// box selects.
fn releases(state: &mut CanvasState, graph: &mut Graph, f: &Frame, out: &mut CanvasOutput) {
    if !f.input.pointer.any_released() {
        return;
    }
    match state.drag.take() {
        Some(Drag::Wire { from, ty }) => {
            let target = f.pointer.and_then(|p| {
                f.geo
                    .iter()
                    .find_map(|(id, g)| f.hit_port(p, &g.inputs).map(|k| (id.clone(), g.shape.inputs[k].name.clone())))
            });
            match target {
                Some((id, name)) => {
                    let what = format!(
                        "{} to {}'s `{name}`",
                        node_label(state, graph, &from.node),
                        node_label(state, graph, &id)
                    );
                    if let Err(why) = edit::connect_in(graph, from, &id, &name, &state.resolver.context()) {
                        state.toast = Some((format!("Cannot connect {what}: {why}"), f.input.time));
                    }
                }
                _ => {
                    if let Some(p) = f.pointer.filter(|p| f.rect.contains(*p)) {
                        state.menu = Some(AddMenu::new(p, f.to_canvas(p), Some((from, ty))));
                    }
                }
            }
        }
        Some(Drag::Move { moved: true, .. }) => drop_on_wire(state, graph, f),
        Some(Drag::Box { start }) => {
            if let Some(p) = f.pointer {
                let sel = Rect::from_two_pos(start, p);
                if sel.area() > 16.0 {
                    for (id, g) in &f.geo {
                        if sel.intersects(g.rect) {
                            state.selection.insert(id.clone());
                        }
                    }
                    out.selection_changed = true;
                }
            }
        }
        _ => {}
    }
}

/// Keys over the canvas: Tab or a lone Space opens the add-node menu, F or Home frames
/// everything, Delete deletes, Ctrl+D duplicates.
fn keys(ui: &egui::Ui, state: &mut CanvasState, graph: &mut Graph, f: &Frame, out: &mut CanvasOutput) {
    if !f.over_canvas || f.typing || state.menu.is_some() {
        return;
    }
    let input = &f.input;
    // Space opens the menu when it is released without having been used to pan.
    if input.key_pressed(Key::Space) {
        state.space_menu = true;
    }
    if input.key_down(Key::Space) && input.pointer.any_down() {
        state.space_menu = false;
    }
    let space_menu = input.key_released(Key::Space) && std::mem::take(&mut state.space_menu);
    // Shift+A as in Blender; Ctrl+A selects all, as everywhere.
    let shift_a = input.modifiers.shift && !input.modifiers.command && input.key_pressed(Key::A);
    if input.key_pressed(Key::Tab) || space_menu || shift_a {
        // Take the keyboard back from whatever Tab focused.
        ui.ctx().memory_mut(|m| {
            if let Some(id) = m.focused() {
                m.surrender_focus(id);
            }
        });
        if let Some(p) = f.pointer {
            state.menu = Some(AddMenu::new(p, f.to_canvas(p), None));
        }
    }
    if input.key_pressed(Key::F) || input.key_pressed(Key::Home) {
        state.frame_all = true;
    }
    if input.key_pressed(Key::M) && !input.modifiers.command {
        edit::toggle_mute(graph, &state.selection);
    }
    if input.key_pressed(Key::Delete) || input.key_pressed(Key::Backspace) {
        if let Some(item) = state.item.take() {
            layout::remove(graph, item);
        }
        edit::delete_nodes(graph, &state.selection);
        state.selection.clear();
        out.selection_changed = true;
    }
    if pressed_with_command(input, Key::A) {
        state.selection = graph.nodes.keys().cloned().collect();
        out.selection_changed = true;
    }
    // Read from the key event itself, so that a quick tap (Ctrl released within the same
    // frame) still counts.
    if pressed_with_command(input, Key::D) && !state.selection.is_empty() {
        state.selection = edit::duplicate(graph, &state.selection);
        state.raise(&state.selection.clone());
        out.selection_changed = true;
    }
}

/// A node as the canvas titles it: its type's label, with its id where that differs
/// (`fBm · grain`).
fn node_label(state: &CanvasState, graph: &Graph, id: &str) -> String {
    match last_shape(state, graph, id) {
        Some(s) => title(&s, id),
        None => id.to_string(),
    }
}

/// The header title of node `id` of shape `shape`: the type's label, with the id where
/// it differs.
fn title(shape: &NodeShape, id: &str) -> String {
    match shape.def {
        Some(d) if d.id == id => d.label.to_string(),
        _ if shape.label == id => shape.label.clone(),
        _ => format!("{} · {id}", shape.label),
    }
}

/// Whether `key` went down with Ctrl (Cmd on macOS) held, judged by the key event's own
/// modifiers.
fn pressed_with_command(input: &egui::InputState, key: Key) -> bool {
    input.events.iter().any(
        |e| matches!(e, egui::Event::Key { key: k, pressed: true, modifiers, .. } if *k == key && modifiers.command),
    )
}

/// The port under the pointer, for its tooltip: the port's name, type and doc.
fn port_tooltip(graph: &Graph, f: &Frame) -> Option<String> {
    let p = f.pointer?;
    for (id, g) in &f.geo {
        if let Some(k) = f.hit_port(p, &g.inputs) {
            let i = &g.shape.inputs[k];
            let kind = if i.field { ", re-sampled" } else { "" };
            let ty = i.ty.map_or("any", |t| t.name());
            return Some(format!("input `{}` ({ty}{kind})\n{}", i.name, i.doc));
        }
        if let Some(k) = f.hit_port(p, &g.outputs) {
            let o = &g.shape.outputs[k];
            return Some(format!("output `{}` ({})\n{}", o.name, output_type(graph, id, k, 0).name(), o.doc));
        }
    }
    None
}

/// Copy, cut and paste of nodes as RON text.
fn clipboard(ui: &egui::Ui, state: &mut CanvasState, graph: &mut Graph, f: &Frame, out: &mut CanvasOutput) {
    if !f.over_canvas || f.typing {
        return;
    }
    for event in &f.input.events {
        match event {
            egui::Event::Copy if !state.selection.is_empty() => {
                ui.ctx().copy_text(edit::copy_text(graph, &state.selection))
            }
            egui::Event::Cut if !state.selection.is_empty() => {
                ui.ctx().copy_text(edit::copy_text(graph, &state.selection));
                edit::delete_nodes(graph, &state.selection);
                state.selection.clear();
            }
            egui::Event::Paste(text) => {
                let offset = f.pointer.map(|p| pos2_to_position(f.to_canvas(p))).unwrap_or_default();
                match paste_at(graph, text, offset) {
                    Ok(ids) => {
                        state.raise(&ids);
                        state.selection = ids;
                        out.selection_changed = true;
                    }
                    Err(e) => state.toast = Some((format!("Cannot paste: {e}"), f.input.time)),
                }
            }
            _ => {}
        }
    }
}

/// Every wire, and the one being dragged.
fn draw_wires(painter: &egui::Painter, state: &CanvasState, graph: &Graph, f: &Frame) {
    for (id, node) in &graph.nodes {
        let Some(g) = f.geo.get(id) else { continue };
        for (k, i) in g.shape.inputs.iter().enumerate() {
            let Some(src) = node.inputs.get(&i.name) else { continue };
            let Some(sg) = f.geo.get(&src.node) else { continue };
            let o = sg.shape.output_index(src.output.as_deref()).unwrap_or(0);
            if let (Some(a), Some(b)) = (sg.outputs.get(o), g.inputs.get(k)) {
                // The curve lies within its control points: one off the canvas is skipped.
                let hull = Rect::from_points(&wire_points(*a, *b, f.zoom)).expand(4.0);
                if hull.intersects(f.rect) {
                    wire(painter, *a, *b, type_color(output_type(graph, &src.node, o, 0)), f.zoom);
                }
            }
        }
    }
    if let (Some(Drag::Wire { from, ty }), Some(p)) = (&state.drag, f.pointer) {
        if let Some(sg) = f.geo.get(&from.node) {
            let o = sg.shape.output_index(from.output.as_deref()).unwrap_or(0);
            if let Some(a) = sg.outputs.get(o) {
                wire(painter, *a, p, type_color(*ty), f.zoom);
            }
        }
    }
}

/// Every node: box, header, thumbnail, ports, outline, and its worst diagnostic under it
/// (errors, else warnings: an expensive node, a missing input).
///
/// Nodes are painted in runs of nodes that do not overlap, each in three passes (what is
/// under the thumbnails, the thumbnails, what is over them), so that a run is three draw
/// calls whatever its size, not a few per node: the thumbnails share a texture of
/// their own, and each change of texture between shapes starts a draw call.
fn draw_nodes(
    painter: &egui::Painter,
    state: &CanvasState,
    graph: &Graph,
    f: &Frame,
    diagnostics: &[Diagnostic],
    thumbnails: &Thumbnails,
) {
    let worst = worst_diagnostics(diagnostics);
    let nodes: Vec<Painted> = state
        .draw_order(&f.geo)
        .into_iter()
        .map(|(id, g)| {
            let note = worst.get(id.as_str()).map(|d| diagnostic_galley(painter, d, f.zoom));
            Painted { id, g, thumbnail: thumbnails.get(id), note }
        })
        // Off the canvas, a node costs nothing: no text laid out, no shape made.
        .filter(|n| n.extent(f.zoom).intersects(f.rect))
        .collect();
    for run in runs(&nodes, f.zoom) {
        for n in run {
            draw_node_under(painter, state, graph, n, f);
        }
        let mut images: Vec<&Painted> = run.iter().filter(|n| n.thumbnail.is_some() && !n.g.shape.compact).collect();
        images.sort_by_key(|n| n.thumbnail.map(|(t, _)| t));
        for n in images {
            if let Some((texture, uv)) = n.thumbnail {
                painter.image(texture, thumb_rect(n.g, f.zoom), uv, Color32::WHITE);
            }
        }
        for n in run {
            draw_node_over(painter, state, graph, n, worst.get(n.id.as_str()), f);
        }
    }
}

/// A node as this frame paints it.
struct Painted<'a> {
    id: &'a NodeId,
    g: &'a Geo,
    /// Its thumbnail's texture and uv, once computed.
    thumbnail: Option<(egui::TextureId, Rect)>,
    /// Its worst diagnostic, laid out.
    note: Option<Arc<egui::Galley>>,
}

impl Painted<'_> {
    /// Everything the node paints: its box with the outline and the stack edge of an
    /// instance, and its diagnostic under it.
    fn extent(&self, zoom: f32) -> Rect {
        let r = self.g.rect.expand(3.0 * zoom + 3.0);
        match &self.note {
            Some(note) => r.union(Rect::from_min_size(self.g.rect.left_bottom(), note.size() + Vec2::new(0.0, 4.0))),
            None => r,
        }
    }
}

/// `nodes` (in draw order) cut into runs in which no two overlap: within a run, the order
/// of painting changes no pixel.
fn runs<'n, 'a>(nodes: &'n [Painted<'a>], zoom: f32) -> Vec<&'n [Painted<'a>]> {
    let mut runs = Vec::new();
    let (mut start, mut taken): (usize, Vec<Rect>) = (0, Vec::new());
    for (k, n) in nodes.iter().enumerate() {
        let extent = n.extent(zoom);
        if taken.iter().any(|r| r.intersects(extent)) {
            runs.push(&nodes[start..k]);
            start = k;
            taken.clear();
        }
        taken.push(extent);
    }
    if start < nodes.len() {
        runs.push(&nodes[start..]);
    }
    runs
}

/// The worst diagnostic of each node. One from inside a subgraph (`wall/mortar`) shows on
/// its instance, naming the inner node.
fn worst_diagnostics(diagnostics: &[Diagnostic]) -> BTreeMap<&str, Diagnostic> {
    let mut worst: BTreeMap<&str, Diagnostic> = BTreeMap::new();
    for d in diagnostics {
        if let Some(path) = d.node.as_deref() {
            let (n, inner) = path.split_once('/').map_or((path, None), |(a, b)| (a, Some(b)));
            if worst.get(n).is_none_or(|e| d.severity > e.severity) {
                let mut shown = d.clone();
                if let Some(inner) = inner {
                    shown.message = format!("{inner}: {}", d.message);
                }
                worst.insert(n, shown);
            }
        }
    }
    worst
}

fn diagnostic_galley(painter: &egui::Painter, d: &Diagnostic, zoom: f32) -> Arc<egui::Galley> {
    let color = match d.severity {
        crate::compile::Severity::Error => Color32::from_rgb(255, 140, 130),
        crate::compile::Severity::Warning => Color32::from_rgb(240, 190, 90),
    };
    let width = NODE_WIDTH * zoom.max(1.0) * 1.6;
    painter.layout(d.message.clone(), FontId::proportional(11.0), color, width)
}

/// What lies under a node's thumbnail: its box, header and title, the thumbnail's place
/// while it has none, and the ports (a reroute is all of it: a dot).
fn draw_node_under(painter: &egui::Painter, state: &CanvasState, graph: &Graph, n: &Painted, f: &Frame) {
    let g = n.g;
    if g.shape.compact {
        let selected = state.selection.contains(n.id);
        let ring = if selected { Color32::from_rgb(255, 210, 90) } else { Color32::from_gray(20) };
        painter.circle(g.rect.center(), g.rect.width() / 2.0, Color32::from_gray(150), Stroke::new(1.5, ring));
        return;
    }
    draw_node_box(painter, n.id, g, f.zoom);
    if n.thumbnail.is_none() {
        painter.rect_filled(thumb_rect(g, f.zoom), 0.0, Color32::from_gray(36));
    }
    draw_ports(painter, graph, n.id, g, f);
}

/// What lies over a node's thumbnail: the image size of a buffer node, the veil of a
/// muted one, the outline (selected, or in error) and the diagnostic under the box.
fn draw_node_over(
    painter: &egui::Painter,
    state: &CanvasState,
    graph: &Graph,
    n: &Painted,
    diagnostic: Option<&Diagnostic>,
    f: &Frame,
) {
    let (id, g) = (n.id, n.g);
    if g.shape.compact {
        return;
    }
    if let (Some(def), Some(node)) = (g.shape.def, graph.nodes.get(id)) {
        draw_resolution(painter, def, node, thumb_rect(g, f.zoom), f.zoom);
    }
    let outline = if diagnostic.is_some_and(|d| d.severity == crate::compile::Severity::Error) {
        Stroke::new(2.5, Color32::from_rgb(230, 70, 60))
    } else if state.selection.contains(id) {
        Stroke::new(2.0, Color32::from_rgb(255, 210, 90))
    } else {
        Stroke::new(1.0, Color32::from_gray(20))
    };
    if graph.nodes.get(id).is_some_and(|n| n.muted) {
        // Muted: dimmed, and saying so, since the node now only passes its input through.
        painter.rect_filled(g.rect, corner(f.zoom), Color32::from_black_alpha(150));
        let font = FontId::proportional(11.0 * f.zoom.clamp(0.5, 1.5));
        let at = Pos2::new(g.rect.max.x - 6.0 * f.zoom, g.rect.min.y + HEADER * f.zoom / 2.0);
        painter.text(at, Align2::RIGHT_CENTER, "muted", font, Color32::from_gray(230));
    }
    painter.rect_stroke(g.rect, corner(f.zoom), outline, StrokeKind::Outside);
    if let Some(note) = &n.note {
        painter.galley(Pos2::new(g.rect.min.x, g.rect.max.y + 4.0), note.clone(), Color32::WHITE);
    }
}

/// Where a node's thumbnail goes, under its header.
fn thumb_rect(g: &Geo, zoom: f32) -> Rect {
    let r = g.rect;
    Rect::from_min_size(
        Pos2::new(r.center().x - THUMB * zoom / 2.0, r.min.y + (HEADER + 4.0) * zoom),
        Vec2::splat(THUMB * zoom),
    )
}

/// A node's box and coloured header with its title (a long one cut short with an ellipsis:
/// the full title is in the inspector).
fn draw_node_box(painter: &egui::Painter, id: &str, g: &Geo, zoom: f32) {
    let r = g.rect;
    painter.rect_filled(r, corner(zoom), Color32::from_rgb(48, 51, 58));
    let header = Rect::from_min_max(r.min, Pos2::new(r.max.x, r.min.y + HEADER * zoom));
    let top = corner(zoom).nw;
    painter.rect_filled(header, CornerRadius { nw: top, ne: top, sw: 0, se: 0 }, g.shape.color);
    if g.shape.instance {
        // A subgraph: a second edge under the box, like a stack of cards.
        let under = r.translate(Vec2::splat(3.0 * zoom));
        painter.rect_stroke(under, corner(zoom), Stroke::new(1.0, g.shape.color), StrokeKind::Outside);
    }
    let font = FontId::proportional(12.0 * zoom.clamp(0.5, 1.5));
    if fits(&font, header.height()) {
        let mut job = egui::text::LayoutJob::simple_singleline(title(&g.shape, id), font, Color32::WHITE);
        job.wrap = egui::text::TextWrapping::truncate_at_width((header.width() - 10.0 * zoom).max(0.0));
        let galley = painter.layout_job(job);
        let at = header.left_center() + Vec2::new(6.0 * zoom, -galley.size().y / 2.0);
        painter.galley(at, galley, Color32::WHITE);
    }
}

/// A buffer node computes an image of its own: say how large on its thumbnail, since
/// that sets its cost and its detail.
fn draw_resolution(painter: &egui::Painter, def: &NodeDef, node: &crate::graph::Node, thumb: Rect, zoom: f32) {
    if def.buffer.is_none() {
        return;
    }
    let side = node.params.get("resolution").and_then(|v| v.as_f64()).or_else(|| {
        def.param("resolution").and_then(|p| match p.kind {
            crate::node::ParamKind::Int { default, .. } => Some(default as f64),
            _ => None,
        })
    });
    let font = FontId::proportional(10.0 * zoom.clamp(0.5, 1.5));
    if let Some(side) = side.filter(|s| *s > 0.0 && fits(&font, thumb.height() / 3.0)) {
        let galley = painter.layout_no_wrap(format!("{side}\u{b2}"), font, Color32::WHITE);
        let at = thumb.right_bottom() - galley.size() - Vec2::splat(2.0 * zoom);
        let back = Rect::from_min_size(at, galley.size()).expand(1.5 * zoom);
        painter.rect_filled(back, 2.0, Color32::from_black_alpha(170));
        painter.galley(at, galley, Color32::WHITE);
    }
}

/// A node's input and output ports with their names, coloured by type.
fn draw_ports(painter: &egui::Painter, graph: &Graph, id: &str, g: &Geo, f: &Frame) {
    let font = FontId::proportional(12.0 * f.zoom.clamp(0.5, 1.5));
    // Names only where they fit their row: zoomed further out they would overlap.
    let named = fits(&font, ROW * f.zoom);
    let label = Color32::from_gray(210);
    for (k, i) in g.shape.inputs.iter().enumerate() {
        let p = g.inputs[k];
        painter.circle_filled(p, f.port_radius, type_color(i.ty.unwrap_or(ValueType::Scalar)));
        if named {
            painter.text(p + Vec2::new(10.0 * f.zoom, 0.0), Align2::LEFT_CENTER, &i.name, font.clone(), label);
        }
    }
    for (k, o) in g.shape.outputs.iter().enumerate() {
        let p = g.outputs[k];
        painter.circle_filled(p, f.port_radius, type_color(output_type(graph, id, k, 0)));
        if named {
            painter.text(p - Vec2::new(10.0 * f.zoom, 0.0), Align2::RIGHT_CENTER, &o.name, font.clone(), label);
        }
    }
}

/// The selection box being dragged, and a refused edit's reason for three seconds.
fn draw_overlays(ui: &egui::Ui, painter: &egui::Painter, state: &mut CanvasState, f: &Frame) {
    if let (Some(Drag::Box { start }), Some(p)) = (&state.drag, f.pointer) {
        let b = Rect::from_two_pos(*start, p);
        painter.rect_filled(b, 0.0, Color32::from_rgba_unmultiplied(255, 210, 90, 20));
        painter.rect_stroke(b, 0.0, Stroke::new(1.0, Color32::from_rgb(255, 210, 90)), StrokeKind::Inside);
    }
    if let Some((message, since)) = &state.toast {
        let left = 3.0 - (f.input.time - since);
        if left > 0.0 {
            // Wrapped to fit, and kept inside the canvas (never under the side panel).
            let width = 360.0f32.min(f.rect.width() - 24.0).max(80.0);
            let galley = painter.layout(message.clone(), FontId::proportional(13.0), Color32::WHITE, width);
            let want = f.pointer.unwrap_or(f.rect.center()) + Vec2::new(14.0, 14.0);
            let size = galley.size() + Vec2::splat(12.0);
            let at = Pos2::new(
                want.x.min(f.rect.max.x - size.x).max(f.rect.min.x + 6.0),
                want.y.min(f.rect.max.y - size.y).max(f.rect.min.y + 6.0),
            );
            let bg = Rect::from_min_size(at, galley.size()).expand(6.0);
            painter.rect_filled(bg, 4.0, Color32::from_rgb(120, 30, 30));
            painter.galley(at, galley, Color32::WHITE);
            // Wake once more to take it down, rather than redrawing every frame meanwhile.
            ui.ctx().request_repaint_after(std::time::Duration::from_secs_f64(left));
        } else {
            state.toast = None;
        }
    }
}

fn paste_at(graph: &mut Graph, text: &str, at: Position) -> Result<BTreeSet<NodeId>, String> {
    // Shift the pasted group so that its top-left node lands at the pointer.
    let part = crate::file::from_str(text, "clipboard").map_err(|e| e.to_string())?;
    let min = part
        .layout
        .nodes
        .values()
        .fold(Position { x: f32::MAX, y: f32::MAX }, |m, p| Position { x: m.x.min(p.x), y: m.y.min(p.y) });
    let offset = if min.x.is_finite() { Position { x: at.x - min.x, y: at.y - min.y } } else { at };
    edit::paste_text(graph, text, offset)
}

fn pos2_to_position(p: Pos2) -> Position {
    Position { x: p.x, y: p.y }
}

/// The control points of the curve of a wire from `a` to `b`.
fn wire_points(a: Pos2, b: Pos2, zoom: f32) -> [Pos2; 4] {
    let dx = ((b.x - a.x).abs() * 0.5).max(40.0 * zoom);
    [a, a + Vec2::new(dx, 0.0), b - Vec2::new(dx, 0.0), b]
}

/// The wire passing within `reach` of `p` (its consumer and input), leaving out wires
/// that touch node `except`.
fn wire_under(graph: &Graph, f: &Frame, p: Pos2, reach: f32, except: &str) -> Option<(NodeId, String)> {
    for (id, node) in &graph.nodes {
        let Some(g) = f.geo.get(id).filter(|_| id != except) else { continue };
        for (k, i) in g.shape.inputs.iter().enumerate() {
            let Some(src) = node.inputs.get(&i.name).filter(|s| s.node != except) else { continue };
            let Some(sg) = f.geo.get(&src.node) else { continue };
            let o = sg.shape.output_index(src.output.as_deref()).unwrap_or(0);
            let (Some(a), Some(b)) = (sg.outputs.get(o), g.inputs.get(k)) else { continue };
            let curve = egui::epaint::CubicBezierShape::from_points_stroke(
                wire_points(*a, *b, f.zoom),
                false,
                Color32::TRANSPARENT,
                Stroke::NONE,
            );
            let samples: Vec<Pos2> = (0..=32).map(|s| curve.sample(s as f32 / 32.0)).collect();
            if samples.windows(2).any(|w| egui::emath::Rect::from_two_pos(w[0], w[1]).expand(reach).contains(p)) {
                return Some((id.clone(), i.name.clone()));
            }
        }
    }
    None
}

/// Splices a reroute point into the wire under `p`, if there is one.
fn add_reroute(state: &mut CanvasState, graph: &mut Graph, f: &Frame, p: Pos2) {
    let Some((to, input)) = wire_under(graph, f, p, 6.0 * f.zoom, "") else { return };
    let at = f.to_canvas(p) - Vec2::splat(REROUTE / 2.0);
    let id = edit::fresh_id(graph, "reroute", &BTreeSet::new());
    graph.nodes.insert(id.clone(), edit::new_node(&crate::nodes::interface::REROUTE));
    graph.layout.nodes.insert(id.clone(), pos2_to_position(at));
    if let Err(why) = edit::insert_on_wire(graph, &id, &to, &input, &state.resolver.context()) {
        graph.nodes.remove(&id);
        graph.layout.nodes.remove(&id);
        state.toast = Some((format!("Cannot reroute that wire: {why}"), f.input.time));
        return;
    }
    state.selection = [id].into();
}

/// A lone, unwired node dropped onto a wire is spliced into it.
fn drop_on_wire(state: &mut CanvasState, graph: &mut Graph, f: &Frame) {
    let [id] = state.selection.iter().collect::<Vec<_>>()[..] else { return };
    let id = id.clone();
    let wired_in = graph.nodes.get(&id).is_some_and(|n| !n.inputs.is_empty());
    let read = graph.nodes.values().any(|n| n.inputs.values().any(|s| s.node == id));
    let Some(rect) = state.node_rect(graph, &id) else { return };
    if wired_in || read {
        return;
    }
    if let Some((to, input)) = wire_under(graph, f, rect.center(), 10.0 * f.zoom, &id) {
        if let Err(why) = edit::insert_on_wire(graph, &id, &to, &input, &state.resolver.context()) {
            let what = format!(
                "{} into the wire to {}'s `{input}`",
                node_label(state, graph, &id),
                node_label(state, graph, &to)
            );
            state.toast = Some((format!("Cannot insert {what}: {why}"), f.input.time));
        }
    }
}

fn wire(painter: &egui::Painter, a: Pos2, b: Pos2, color: Color32, zoom: f32) {
    let points = wire_points(a, b, zoom);
    let curve = egui::epaint::CubicBezierShape::from_points_stroke(
        points,
        false,
        Color32::TRANSPARENT,
        Stroke::new(2.0 * zoom.clamp(0.6, 1.5), color),
    );
    // Flattened to within a quarter of a pixel (egui's default is a tenth): the same curve
    // to the eye in half the triangles, which a software adapter draws one by one.
    painter.extend(curve.to_path_shapes(Some(WIRE_TOLERANCE), None).into_iter().map(Shape::Path));
}

/// How far a drawn wire may stray from its curve, in pixels.
const WIRE_TOLERANCE: f32 = 0.25;

/// The corners of a node's box at `zoom`: rounded in proportion, and square once the
/// rounding would be under 3 pixels (too small to see, and a polygon of 12 sides to draw).
fn corner(zoom: f32) -> CornerRadius {
    let radius = (6.0 * zoom).round().min(9.0);
    CornerRadius::same(if radius < 3.0 { 0 } else { radius as u8 })
}

/// Whether text in `font` fits a row `height` pixels tall (else it is left out, as it
/// would overlap its neighbours).
fn fits(font: &FontId, height: f32) -> bool {
    font.size <= height
}

fn category_color(category: crate::node::Category) -> Color32 {
    let [r, g, b] = category.rgb();
    Color32::from_rgb(r, g, b)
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

/// The library graphs the menu offers for `search` (by name or doc).
pub fn library_entries(all: &[crate::subgraph::LibraryEntry], search: &str) -> Vec<crate::subgraph::LibraryEntry> {
    let needle = search.trim().to_lowercase();
    all.iter()
        .filter(|e| {
            needle.is_empty()
                || e.name.contains(&needle)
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

fn add_menu(ui: &mut egui::Ui, state: &mut CanvasState, graph: &mut Graph, out: &mut CanvasOutput) {
    let Some(menu) = &mut state.menu else { return };
    // The click that opened the menu must not close it.
    let fresh = !menu.focused;
    let mut close = false;
    let mut chosen: Option<&'static NodeDef> = None;
    let mut chosen_graph: Option<crate::subgraph::LibraryEntry> = None;
    let library = state.library.clone();
    // Opened near the bottom or the right edge, the menu moves up or left so that its
    // whole list shows (rather than two rows and a scroll bar).
    const MENU_SIZE: Vec2 = Vec2::new(240.0, 400.0);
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
                egui::ScrollArea::vertical().max_height(320.0).show(ui, |ui| {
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
                        let from = e.file.as_ref().map_or("shipped with Patina".into(), |f| f.display().to_string());
                        if ui.button(&e.name).on_hover_text(format!("{}\n({from})", e.doc)).clicked() {
                            chosen_graph = Some(e.clone());
                        }
                    }
                });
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
