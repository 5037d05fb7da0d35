//! The node canvas: draws the graph and turns pointer and keyboard input into edits.
//!
//! Everything here is UI state (pan, zoom, selection, the drag in progress, the add-node
//! menu); the graph itself is only changed through `edit`'s functions.

use super::edit;
use crate::compile::Diagnostic;
use crate::graph::{Graph, NodeId, Position, Source};
use crate::node::{InputType, NodeDef, OutputType};
use crate::nodes::{self, REGISTRY};
use crate::value::ValueType;
use egui::{Align2, Color32, CornerRadius, FontId, Key, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Vec2};
use std::collections::{BTreeMap, BTreeSet};

/// Width of a node in canvas units.
pub const NODE_WIDTH: f32 = 176.0;
const HEADER: f32 = 22.0;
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
            typing: false,
            space_menu: false,
            auto_frame: true,
        }
    }
}

#[derive(Debug, Clone)]
enum Drag {
    Move { last: Pos2 },
    Wire { from: Source, ty: ValueType },
    Box { start: Pos2 },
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

/// The declared type of an input, for drawing (generic inputs show as scalar).
fn input_type(def: &NodeDef, k: usize) -> ValueType {
    match def.inputs[k].ty {
        InputType::Fixed(t) => t,
        InputType::Any => ValueType::Scalar,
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

/// Where each node sits. Nodes without a layout entry (a graph written by hand) are laid
/// out in columns by their depth in the graph, sources on the left, so that wires run
/// left to right.
fn positions(graph: &Graph) -> BTreeMap<NodeId, Pos2> {
    let missing = graph.nodes.keys().any(|id| !graph.layout.contains_key(id));
    let auto = if missing { layered(graph) } else { BTreeMap::new() };
    graph
        .nodes
        .keys()
        .map(|id| {
            let p = graph.layout.get(id).copied().map(|p| Pos2::new(p.x, p.y));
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
        *y += nodes::find(&node.kind).map_or(120.0, node_height) + 30.0;
    }
    out
}

impl CanvasState {
    /// Where a node's box was drawn last frame, on screen.
    pub fn node_rect(&self, graph: &Graph, id: &str) -> Option<Rect> {
        let p = *positions(graph).get(id)?;
        let def = nodes::find(&graph.nodes.get(id)?.kind)?;
        let min = self.rect.min + self.pan + p.to_vec2() * self.zoom;
        Some(Rect::from_min_size(min, Vec2::new(NODE_WIDTH, node_height(def)) * self.zoom))
    }

    /// Where input (`output == false`) or output port `port` of node `id` was drawn.
    pub fn port_pos(&self, graph: &Graph, id: &str, output: bool, port: &str) -> Option<Pos2> {
        let r = self.node_rect(graph, id)?;
        let def = nodes::find(&graph.nodes.get(id)?.kind)?;
        let k = if output { def.output_index(port)? } else { def.input_index(port)? };
        let y = r.min.y + (HEADER + THUMB + 8.0 + ROW / 2.0 + k as f32 * ROW) * self.zoom;
        Some(Pos2::new(if output { r.max.x } else { r.min.x }, y))
    }
}

/// What the canvas did this frame that the editor must know.
#[derive(Default)]
pub struct CanvasOutput {
    /// The selection changed.
    pub selection_changed: bool,
}

/// Draws the canvas over the whole of `ui` and applies its edits to `graph`.
pub fn show(
    ui: &mut egui::Ui,
    state: &mut CanvasState,
    graph: &mut Graph,
    diagnostics: &[Diagnostic],
    thumbnails: &BTreeMap<NodeId, egui::TextureHandle>,
) -> CanvasOutput {
    let mut out = CanvasOutput::default();
    let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
    let rect = response.rect;
    // Until the user pans or zooms, keep the graph framed as the panels settle their sizes.
    if state.auto_frame && state.rect != rect {
        state.frame_all = true;
    }
    state.rect = rect;
    painter.rect_filled(rect, 0.0, Color32::from_rgb(28, 30, 34));
    let pos = positions(graph);

    if state.frame_all && !pos.is_empty() {
        state.frame_all = false;
        let mut bounds = Rect::NOTHING;
        for (id, p) in &pos {
            let h = graph.nodes.get(id).and_then(|n| nodes::find(&n.kind)).map_or(100.0, node_height);
            bounds = bounds.union(Rect::from_min_size(*p, Vec2::new(NODE_WIDTH, h)));
        }
        let zoom =
            (rect.width() / (bounds.width() + 80.0)).min(rect.height() / (bounds.height() + 80.0)).clamp(0.2, 1.5);
        state.zoom = zoom;
        state.pan = rect.size() / 2.0 - bounds.center().to_vec2() * zoom;
    }

    let (pan, zoom, origin) = (state.pan, state.zoom, rect.min);
    let to_screen = |p: Pos2| origin + pan + p.to_vec2() * zoom;
    let to_canvas = |s: Pos2| Pos2::new((s.x - origin.x - pan.x) / zoom, (s.y - origin.y - pan.y) / zoom);

    // Geometry of every node and port, in screen space.
    struct Geo<'d> {
        rect: Rect,
        def: Option<&'d NodeDef>,
        inputs: Vec<Pos2>,
        outputs: Vec<Pos2>,
    }
    let mut geo: BTreeMap<NodeId, Geo> = BTreeMap::new();
    for (id, node) in &graph.nodes {
        let def = nodes::find(&node.kind);
        let h = def.map_or(HEADER + 30.0, node_height);
        let r = Rect::from_min_size(to_screen(pos[id]), Vec2::new(NODE_WIDTH, h) * zoom);
        let row0 = r.min.y + (HEADER + THUMB + 8.0 + ROW / 2.0) * zoom;
        let inputs = def.map_or(vec![], |d| {
            (0..d.inputs.len()).map(|k| Pos2::new(r.min.x, row0 + k as f32 * ROW * zoom)).collect()
        });
        let wireable = def.filter(|d| d.id != crate::compile::OUTPUT_KIND);
        let outputs = wireable.map_or(vec![], |d| {
            (0..d.outputs.len()).map(|k| Pos2::new(r.max.x, row0 + k as f32 * ROW * zoom)).collect()
        });
        geo.insert(id.clone(), Geo { rect: r, def, inputs, outputs });
    }
    let port_radius = 6.0 * zoom.max(0.6);
    let hit_port = |p: Pos2, ports: &[Pos2]| ports.iter().position(|q| q.distance(p) <= port_radius * 1.6);

    let input = ui.input(|i| i.clone());
    let pointer = input.pointer.interact_pos().or(input.pointer.hover_pos());
    let over_canvas = pointer.is_some_and(|p| rect.contains(p)) && response.hovered();
    // Whether a text field had the keyboard before this frame: egui's Tab focus traversal
    // runs first and would otherwise make every Tab look like typing.
    let typing = state.typing;
    state.typing = ui.ctx().egui_wants_keyboard_input();

    // Zoom around the cursor.
    if over_canvas && state.menu.is_none() {
        let scroll = input.smooth_scroll_delta.y;
        let factor = input.zoom_delta() * (scroll * 0.0015).exp();
        if (factor - 1.0).abs() > 1e-4 {
            if let Some(p) = pointer {
                let c = to_canvas(p);
                state.auto_frame = false;
                state.zoom = (state.zoom * factor).clamp(0.15, 4.0);
                state.pan = p - origin - c.to_vec2() * state.zoom;
            }
        }
    }

    // Pointer presses start a drag.
    if let Some(p) = pointer.filter(|_| over_canvas && state.menu.is_none()) {
        if input.pointer.button_pressed(egui::PointerButton::Middle)
            || (input.pointer.primary_pressed() && input.key_down(Key::Space) && !typing)
        {
            state.drag = Some(Drag::Pan);
        } else if input.pointer.primary_pressed() {
            let mut started = None;
            for (id, g) in geo.iter().rev() {
                if let Some(o) = hit_port(p, &g.outputs) {
                    let ty = output_type(graph, id, o, 0);
                    let name = g.def.map(|d| d.outputs[o].name).unwrap_or("value");
                    started = Some(Drag::Wire { from: Source::port(id, name), ty });
                    break;
                }
                if let Some(k) = hit_port(p, &g.inputs) {
                    let name = g.def.map(|d| d.inputs[k].name).unwrap_or("value");
                    if let Some(src) = edit::disconnect(graph, id, name) {
                        if !input.modifiers.alt {
                            // Re-drag: the wire comes off this input and follows the pointer.
                            let idx = graph
                                .nodes
                                .get(&src.node)
                                .and_then(|n| nodes::find(&n.kind))
                                .and_then(|d| src.output.as_deref().and_then(|o| d.output_index(o)))
                                .unwrap_or(0);
                            let ty = output_type(graph, &src.node, idx, 0);
                            started = Some(Drag::Wire { from: src, ty });
                        }
                    }
                    if started.is_none() {
                        started = Some(Drag::Pan);
                        state.drag = None;
                    }
                    break;
                }
                if g.rect.contains(p) {
                    if input.modifiers.command || input.modifiers.shift {
                        if !state.selection.remove(id) {
                            state.selection.insert(id.clone());
                        }
                    } else if !state.selection.contains(id) {
                        state.selection = [id.clone()].into();
                    }
                    out.selection_changed = true;
                    started = Some(Drag::Move { last: p });
                    break;
                }
            }
            state.drag = match started {
                Some(Drag::Pan) => None,
                Some(d) => Some(d),
                None => {
                    if !input.modifiers.command && !input.modifiers.shift && !state.selection.is_empty() {
                        state.selection.clear();
                        out.selection_changed = true;
                    }
                    Some(Drag::Box { start: p })
                }
            };
        } else if input.pointer.secondary_clicked() {
            state.menu = Some(AddMenu::new(p, to_canvas(p), None));
        }
    }

    // Drags in progress.
    let delta = input.pointer.delta();
    match &mut state.drag {
        Some(Drag::Pan) => {
            state.auto_frame = false;
            state.pan += delta;
        }
        Some(Drag::Move { last }) => {
            if let Some(p) = pointer {
                let d = (p - *last) / zoom;
                *last = p;
                for id in &state.selection {
                    let cur = pos.get(id).copied().unwrap_or_default();
                    let q = graph.layout.entry(id.clone()).or_insert(pos2_to_position(cur));
                    q.x += d.x;
                    q.y += d.y;
                }
            }
        }
        _ => {}
    }

    // Releases finish them.
    if input.pointer.any_released() {
        match state.drag.take() {
            Some(Drag::Wire { from, ty }) => {
                let target = pointer.and_then(|p| {
                    geo.iter().find_map(|(id, g)| {
                        hit_port(p, &g.inputs).map(|k| (id.clone(), g.def.map(|d| d.inputs[k].name)))
                    })
                });
                match target {
                    Some((id, Some(name))) => {
                        if let Err(why) = edit::connect(graph, from, &id, name) {
                            state.toast = Some((format!("Cannot connect: {why}"), input.time));
                        }
                    }
                    _ => {
                        if let Some(p) = pointer.filter(|p| rect.contains(*p)) {
                            state.menu = Some(AddMenu::new(p, to_canvas(p), Some((from, ty))));
                        }
                    }
                }
            }
            Some(Drag::Box { start }) => {
                if let Some(p) = pointer {
                    let sel = Rect::from_two_pos(start, p);
                    if sel.area() > 16.0 {
                        for (id, g) in &geo {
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

    // Keyboard.
    if over_canvas && !typing && state.menu.is_none() {
        // Space opens the menu when it is released without having been used to pan.
        if input.key_pressed(Key::Space) {
            state.space_menu = true;
        }
        if input.key_down(Key::Space) && input.pointer.any_down() {
            state.space_menu = false;
        }
        let space_menu = input.key_released(Key::Space) && std::mem::take(&mut state.space_menu);
        if input.key_pressed(Key::Tab) || space_menu {
            // Take the keyboard back from whatever Tab focused.
            ui.ctx().memory_mut(|m| {
                if let Some(id) = m.focused() {
                    m.surrender_focus(id);
                }
            });
            if let Some(p) = pointer {
                state.menu = Some(AddMenu::new(p, to_canvas(p), None));
            }
        }
        if input.key_pressed(Key::F) || input.key_pressed(Key::Home) {
            state.frame_all = true;
        }
        if input.key_pressed(Key::Delete) || input.key_pressed(Key::Backspace) {
            edit::delete_nodes(graph, &state.selection);
            state.selection.clear();
            out.selection_changed = true;
        }
        if input.modifiers.command && input.key_pressed(Key::D) {
            state.selection = edit::duplicate(graph, &state.selection);
            out.selection_changed = true;
        }
    }
    if over_canvas && !typing {
        for event in &input.events {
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
                    let offset = pointer.map(|p| pos2_to_position(to_canvas(p))).unwrap_or_default();
                    match paste_at(graph, text, offset) {
                        Ok(ids) => {
                            state.selection = ids;
                            out.selection_changed = true;
                        }
                        Err(e) => state.toast = Some((format!("Cannot paste: {e}"), input.time)),
                    }
                }
                _ => {}
            }
        }
    }

    // Wires.
    for (id, node) in &graph.nodes {
        let Some(g) = geo.get(id) else { continue };
        let Some(def) = g.def else { continue };
        for (k, i) in def.inputs.iter().enumerate() {
            let Some(src) = node.inputs.get(i.name) else { continue };
            let Some(sg) = geo.get(&src.node) else { continue };
            let o = sg.def.and_then(|d| src.output.as_deref().map_or(Some(0), |n| d.output_index(n))).unwrap_or(0);
            if let (Some(a), Some(b)) = (sg.outputs.get(o), g.inputs.get(k)) {
                wire(&painter, *a, *b, type_color(output_type(graph, &src.node, o, 0)), zoom);
            }
        }
    }
    if let (Some(Drag::Wire { from, ty }), Some(p)) = (&state.drag, pointer) {
        if let Some(sg) = geo.get(&from.node) {
            let o = sg.def.and_then(|d| from.output.as_deref().and_then(|n| d.output_index(n))).unwrap_or(0);
            if let Some(a) = sg.outputs.get(o) {
                wire(&painter, *a, p, type_color(*ty), zoom);
            }
        }
    }

    // Nodes.
    // The worst diagnostic of each node: errors, else warnings (an expensive node, a missing
    // input), drawn under it.
    let mut errors: BTreeMap<&str, &Diagnostic> = BTreeMap::new();
    for d in diagnostics {
        if let Some(n) = d.node.as_deref() {
            if errors.get(n).is_none_or(|e| d.severity > e.severity) {
                errors.insert(n, d);
            }
        }
    }
    let font = FontId::proportional(12.0 * zoom.clamp(0.5, 1.5));
    for (id, g) in &geo {
        let selected = state.selection.contains(id);
        let error = errors.get(id.as_str());
        let r = g.rect;
        painter.rect_filled(r, CornerRadius::same(6), Color32::from_rgb(48, 51, 58));
        let header = Rect::from_min_max(r.min, Pos2::new(r.max.x, r.min.y + HEADER * zoom));
        painter.rect_filled(
            header,
            CornerRadius { nw: 6, ne: 6, sw: 0, se: 0 },
            category_color(g.def.map_or("", |d| d.category)),
        );
        let title = g.def.map_or(format!("{id} (unknown)"), |d| {
            if id.as_str() == d.id {
                d.label.to_string()
            } else {
                format!("{} · {id}", d.label)
            }
        });
        painter.text(
            header.left_center() + Vec2::new(6.0 * zoom, 0.0),
            Align2::LEFT_CENTER,
            title,
            font.clone(),
            Color32::WHITE,
        );
        let thumb = Rect::from_min_size(
            Pos2::new(r.center().x - THUMB * zoom / 2.0, header.max.y + 4.0 * zoom),
            Vec2::splat(THUMB * zoom),
        );
        match thumbnails.get(id) {
            Some(t) => {
                painter.image(t.id(), thumb, Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)), Color32::WHITE);
            }
            None => {
                painter.rect_filled(thumb, 0.0, Color32::from_gray(36));
            }
        }
        // A buffer node computes an image of its own: say how large, since that sets its
        // cost and its detail.
        if let (Some(def), Some(node)) = (g.def.filter(|d| d.buffer.is_some()), graph.nodes.get(id)) {
            let side = node.params.get("resolution").and_then(|v| v.as_f64()).or_else(|| {
                def.param("resolution").and_then(|p| match p.kind {
                    crate::node::ParamKind::Int { default, .. } => Some(default as f64),
                    _ => None,
                })
            });
            if let Some(side) = side {
                let font = FontId::proportional(10.0 * zoom.clamp(0.5, 1.5));
                let galley = painter.layout_no_wrap(format!("{side}\u{b2}"), font, Color32::WHITE);
                let at = thumb.right_bottom() - galley.size() - Vec2::splat(2.0 * zoom);
                let back = Rect::from_min_size(at, galley.size()).expand(1.5 * zoom);
                painter.rect_filled(back, 2.0, Color32::from_black_alpha(170));
                painter.galley(at, galley, Color32::WHITE);
            }
        }
        if let Some(def) = g.def {
            for (k, i) in def.inputs.iter().enumerate() {
                let p = g.inputs[k];
                painter.circle_filled(p, port_radius, type_color(input_type(def, k)));
                painter.text(
                    p + Vec2::new(10.0 * zoom, 0.0),
                    Align2::LEFT_CENTER,
                    i.name,
                    font.clone(),
                    Color32::from_gray(210),
                );
            }
            // The material output's outputs are the bake's channels, not something to wire.
            let outputs = if def.id == crate::compile::OUTPUT_KIND { &[][..] } else { def.outputs };
            for (k, o) in outputs.iter().enumerate() {
                let p = g.outputs[k];
                painter.circle_filled(p, port_radius, type_color(output_type(graph, id, k, 0)));
                painter.text(
                    p - Vec2::new(10.0 * zoom, 0.0),
                    Align2::RIGHT_CENTER,
                    o.name,
                    font.clone(),
                    Color32::from_gray(210),
                );
            }
        }
        let outline = if error.is_some_and(|d| d.severity == crate::compile::Severity::Error) {
            Stroke::new(2.5, Color32::from_rgb(230, 70, 60))
        } else if selected {
            Stroke::new(2.0, Color32::from_rgb(255, 210, 90))
        } else {
            Stroke::new(1.0, Color32::from_gray(20))
        };
        painter.rect_stroke(r, CornerRadius::same(6), outline, StrokeKind::Outside);
        if let Some(d) = error {
            let color = match d.severity {
                crate::compile::Severity::Error => Color32::from_rgb(255, 140, 130),
                crate::compile::Severity::Warning => Color32::from_rgb(240, 190, 90),
            };
            let galley =
                painter.layout(d.message.clone(), FontId::proportional(11.0), color, NODE_WIDTH * zoom.max(1.0) * 1.6);
            painter.galley(Pos2::new(r.min.x, r.max.y + 4.0), galley, Color32::WHITE);
        }
    }

    // The box being dragged.
    if let (Some(Drag::Box { start }), Some(p)) = (&state.drag, pointer) {
        let b = Rect::from_two_pos(*start, p);
        painter.rect_filled(b, 0.0, Color32::from_rgba_unmultiplied(255, 210, 90, 20));
        painter.rect_stroke(b, 0.0, Stroke::new(1.0, Color32::from_rgb(255, 210, 90)), StrokeKind::Inside);
    }

    // A refused wire's reason, for three seconds.
    if let Some((message, since)) = &state.toast {
        if input.time - since < 3.0 {
            let at = pointer.unwrap_or(rect.center()) + Vec2::new(14.0, 14.0);
            let galley = painter.layout(message.clone(), FontId::proportional(13.0), Color32::WHITE, 360.0);
            let bg = Rect::from_min_size(at, galley.size()).expand(6.0);
            painter.rect_filled(bg, 4.0, Color32::from_rgb(120, 30, 30));
            painter.galley(at, galley, Color32::WHITE);
            ui.ctx().request_repaint();
        } else {
            state.toast = None;
        }
    }

    add_menu(ui, state, graph, &mut out);
    out
}

fn paste_at(graph: &mut Graph, text: &str, at: Position) -> Result<BTreeSet<NodeId>, String> {
    // Shift the pasted group so that its top-left node lands at the pointer.
    let part = crate::file::from_str(text, "clipboard").map_err(|e| e.to_string())?;
    let min = part
        .layout
        .values()
        .fold(Position { x: f32::MAX, y: f32::MAX }, |m, p| Position { x: m.x.min(p.x), y: m.y.min(p.y) });
    let offset = if min.x.is_finite() { Position { x: at.x - min.x, y: at.y - min.y } } else { at };
    edit::paste_text(graph, text, offset)
}

fn pos2_to_position(p: Pos2) -> Position {
    Position { x: p.x, y: p.y }
}

fn wire(painter: &egui::Painter, a: Pos2, b: Pos2, color: Color32, zoom: f32) {
    let dx = ((b.x - a.x).abs() * 0.5).max(40.0 * zoom);
    let points = [a, a + Vec2::new(dx, 0.0), b - Vec2::new(dx, 0.0), b];
    painter.add(Shape::CubicBezier(egui::epaint::CubicBezierShape::from_points_stroke(
        points,
        false,
        Color32::TRANSPARENT,
        Stroke::new(2.0 * zoom.clamp(0.6, 1.5), color),
    )));
}

fn category_color(category: &str) -> Color32 {
    match category {
        "input" => Color32::from_rgb(70, 90, 120),
        "noise" | "fractal" => Color32::from_rgb(110, 70, 130),
        "pattern" => Color32::from_rgb(120, 90, 50),
        "transform" => Color32::from_rgb(50, 110, 110),
        "color" => Color32::from_rgb(130, 70, 70),
        "math" => Color32::from_rgb(70, 100, 70),
        "output" => Color32::from_rgb(150, 120, 40),
        "buffer" => Color32::from_rgb(40, 90, 140),
        "synthesis" => Color32::from_rgb(40, 120, 90),
        "weathering" => Color32::from_rgb(120, 80, 40),
        _ => Color32::from_gray(90),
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
                || d.category.contains(&needle)
        })
        .filter(|d| wire.is_none_or(|t| accepting_input(d, t).is_some()))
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
    let area = egui::Area::new(egui::Id::unique("patina-add-node"))
        .fixed_pos(menu.screen)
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
                if search.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                    chosen = entries.first().copied();
                }
                egui::ScrollArea::vertical().max_height(320.0).show(ui, |ui| {
                    let mut category = "";
                    for def in &entries {
                        if def.category != category {
                            category = def.category;
                            ui.weak(category);
                        }
                        if ui.button(def.label).on_hover_text(def.doc).clicked() {
                            chosen = Some(def);
                        }
                    }
                });
            });
        });
    if ui.input(|i| i.key_pressed(Key::Escape)) {
        close = true;
    }
    if let Some(def) = chosen {
        if let Some(id) = edit::add_node(graph, def.id, menu.at) {
            if let Some((from, ty)) = menu.wire.take() {
                if let Some(input) = accepting_input(def, ty) {
                    if let Err(why) = edit::connect(graph, from, &id, input) {
                        state.toast = Some((format!("Cannot connect: {why}"), ui.input(|i| i.time)));
                    }
                }
            }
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
