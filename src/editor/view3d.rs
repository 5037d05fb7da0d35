//! The 3D preview panel: [`crate::preview3d`] drawn inside egui through an egui_wgpu
//! paint callback. The preview renders into its own texture in `prepare` (with its own
//! depth buffer), and `paint` copies that texture into egui's pass.

use crate::bake::MaterialMaps;
use crate::compile::Program;
use crate::preview3d::{Evaluation, Mapping, Preview3d, Settings};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// GPU resources kept in egui_wgpu's callback resources.
pub struct Resources {
    preview: Preview3d,
    /// What the texture shows now: the program (by identity), settings and size. The
    /// preview is only redrawn when one of them changes, so an idle editor costs nothing.
    shown: Option<(usize, Settings, (u32, u32))>,
    blit: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    bind: Option<wgpu::BindGroup>,
    /// Whether the adapter runs on the CPU (lavapipe, llvmpipe): its draws then run inside
    /// the frame, so their size is held to [`SOFTWARE_FRAME_EVALUATIONS`].
    software: bool,
}

/// The most kernel evaluations one frame of the preview may take on a software adapter
/// (about 2 s: measured about 18 ns an evaluation on lavapipe, two cores). A costlier
/// material is drawn at a lower resolution, never left to freeze the editor.
pub const SOFTWARE_FRAME_EVALUATIONS: f64 = 1.2e8;

/// Evaluations of the material per fragment: the point and four for the normal.
const TAPS_PER_FRAGMENT: f64 = 5.0;

/// Whether `render_state`'s adapter is a software one.
pub fn is_software(render_state: &eframe::egui_wgpu::RenderState) -> bool {
    render_state.adapter.get_info().device_type == wgpu::DeviceType::Cpu
}

/// The size to draw `program` at for a panel of `size` physical pixels: `size` itself on a
/// hardware adapter; on a software one scaled down (keeping the aspect, at least 32 pixels
/// a side) so that a frame stays within [`SOFTWARE_FRAME_EVALUATIONS`].
pub fn draw_size(program: &Program, size: (u32, u32), software: bool) -> (u32, u32) {
    if !software {
        return size;
    }
    let per_pixel = program.cost(program.output).max(1.0) * TAPS_PER_FRAGMENT;
    let pixels = (size.0 as f64 * size.1 as f64).max(1.0);
    let scale = (SOFTWARE_FRAME_EVALUATIONS / (per_pixel * pixels)).sqrt().min(1.0);
    let side = |s: u32| ((s as f64 * scale) as u32).clamp(32.min(s), s.max(1));
    (side(size.0), side(size.1))
}

const BLIT: &str = include_str!("../../shaders/harness/blit.wgsl");

/// What a picture shows, by identity: the baked maps it is drawn from, else the program.
fn identity(maps: Option<&Arc<MaterialMaps>>, program: &Arc<Program>) -> usize {
    maps.map_or(Arc::as_ptr(program) as usize, |m| Arc::as_ptr(m) as usize)
}

/// Sets up the preview's resources in eframe's wgpu renderer.
pub fn install(render_state: &eframe::egui_wgpu::RenderState) {
    let device = &render_state.device;
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("blit"),
        source: wgpu::ShaderSource::Wgsl(BLIT.into()),
    });
    let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("patina preview blit"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("blit_vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("blit_fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: render_state.target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    render_state.renderer.write().callback_resources.insert(Resources {
        software: is_software(render_state),
        preview: Preview3d::new(),
        shown: None,
        blit,
        sampler,
        bind: None,
    });
}

/// One frame's request to draw the preview.
pub struct PreviewCallback {
    /// The graph to show.
    pub program: Arc<Program>,
    /// Camera, mesh, mapping, lights.
    pub settings: Settings,
    /// Size in physical pixels.
    pub size: (u32, u32),
    /// Where a failed build reports (the last good picture stays).
    pub error: Arc<Mutex<Option<String>>>,
    /// Set while a new pipeline is building, so the panel keeps repainting.
    pub building: Arc<std::sync::atomic::AtomicBool>,
    /// The program (by identity) whose picture was last finished.
    pub drawn: Arc<std::sync::atomic::AtomicUsize>,
    /// With baked evaluation, the material maps to draw (the newest finished ones).
    pub maps: Option<Arc<MaterialMaps>>,
}

impl eframe::egui_wgpu::CallbackTrait for PreviewCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &eframe::egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut eframe::egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = resources.get_mut::<Resources>() else { return Vec::new() };
        let shows = identity(self.maps.as_ref(), &self.program);
        let key = (shows, self.settings.clone(), self.size);
        if r.shown.as_ref() == Some(&key) && r.bind.is_some() {
            return Vec::new();
        }
        r.shown = Some(key);
        // The pipeline of a new structure builds on another thread; until it is ready the
        // last picture stays and the frame is asked for again. Baked maps cost the same
        // per fragment for any graph: drawn at full size.
        let result = match &self.maps {
            Some(maps) => r.preview.update_baked(device, queue, maps, shows, &self.settings, self.size, false),
            None => {
                let size = draw_size(&self.program, self.size, r.software);
                r.preview.update_with(device, queue, &self.program, &self.settings, size, false)
            }
        };
        if matches!(result, Ok(false)) {
            r.shown = None;
            self.building.store(true, std::sync::atomic::Ordering::Relaxed);
            return Vec::new();
        }
        self.building.store(false, std::sync::atomic::Ordering::Relaxed);
        self.drawn.store(shows, std::sync::atomic::Ordering::Relaxed);
        if let Ok(mut e) = self.error.lock() {
            *e = result.err().map(|e| e.to_string());
        }
        r.preview.draw(encoder);
        if let Some(texture) = r.preview.texture() {
            let view = texture.create_view(&Default::default());
            r.bind = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &r.blit.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&r.sampler) },
                ],
            }));
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &eframe::egui_wgpu::CallbackResources,
    ) {
        let Some(r) = resources.get::<Resources>() else { return };
        let Some(bind) = &r.bind else { return };
        pass.set_pipeline(&r.blit);
        pass.set_bind_group(0, bind, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The editor's 3D preview state.
pub struct View3d {
    /// Camera, mesh, mapping and lights.
    pub settings: Settings,
    /// The last graph that compiled (a graph with errors keeps showing this one).
    pub program: Option<Arc<Program>>,
    /// The last build error, if the newest graph's shader failed.
    pub error: Arc<Mutex<Option<String>>>,
    /// Why the last mesh file could not be loaded.
    pub load_error: Option<String>,
    /// The mesh map node's mesh the view follows (its parameter text and the graph's
    /// folder), so it is read once, not at every edit.
    pub followed: Option<(String, Option<std::path::PathBuf>)>,
    /// Set by the paint callback while a pipeline builds.
    pub building: Arc<std::sync::atomic::AtomicBool>,
    /// Set by the paint callback to the program whose picture it finished.
    pub drawn: Arc<std::sync::atomic::AtomicUsize>,
    /// Whether the adapter is a software one (see [`draw_size`]).
    pub software: bool,
    /// The baked material maps: the newest finished, and the bake in flight.
    pub baked: Baked,
}

/// The 3D view's baked maps ([`Evaluation::Baked`]): computed on their own thread for
/// each new program, the last finished ones shown until the next arrive.
#[derive(Default)]
pub struct Baked {
    /// The finished maps: for which program (identity) and mapping.
    pub ready: Arc<Mutex<Option<BakedFor>>>,
    /// The program (identity) and mapping being baked, and its cancel flag.
    pending: Option<(usize, Mapping, Arc<AtomicBool>)>,
    /// Whether the program (identity) under the mapping can be baked (cached: asking
    /// generates its WGSL).
    bakeable: Option<(usize, Mapping, bool)>,
}

/// Baked maps, with the program (identity) and mapping they were baked for.
pub type BakedFor = (usize, Mapping, Arc<MaterialMaps>);

/// Texels per unit of uv in the 3D view's baked maps (the unit square is 512 x 512).
pub const BAKED_TEXELS_PER_UNIT: f32 = 512.0;

impl Baked {
    /// The maps to draw `program` with under `mapping`, starting their bake when the
    /// program or the mapping changed; `None` when the graph cannot be baked (solid
    /// mapping, a graph that reads the surface normal) or nothing is ready yet.
    fn maps_for(&mut self, program: &Arc<Program>, mapping: Mapping, ctx: &egui::Context) -> Option<Arc<MaterialMaps>> {
        let id = Arc::as_ptr(program) as usize;
        if self.bakeable.is_none_or(|(p, m, _)| p != id || m != mapping) {
            self.bakeable = Some((id, mapping, crate::preview3d::can_bake(program, mapping)));
        }
        if !self.bakeable.is_some_and(|(_, _, ok)| ok) {
            return None;
        }
        let ready = self.ready.lock().ok().and_then(|r| r.clone());
        let current = ready.as_ref().is_some_and(|(p, m, _)| *p == id && *m == mapping);
        let started = self.pending.as_ref().is_some_and(|(p, m, _)| *p == id && *m == mapping);
        if !current && !started {
            if let Some((_, _, cancel)) = self.pending.take() {
                cancel.store(true, Ordering::Relaxed);
            }
            let cancel = Arc::new(AtomicBool::new(false));
            self.pending = Some((id, mapping, cancel.clone()));
            let (program, ready, ctx) = (program.clone(), self.ready.clone(), ctx.clone());
            std::thread::spawn(move || {
                let domain = crate::preview3d::bake_domain(mapping);
                let (w, h) = ((BAKED_TEXELS_PER_UNIT * domain[2]) as u32, (BAKED_TEXELS_PER_UNIT * domain[3]) as u32);
                let stop = || cancel.load(Ordering::Relaxed);
                if let Some(maps) = crate::bake::material_maps(&program, w, h, domain, &stop) {
                    if let Ok(mut r) = ready.lock() {
                        *r = Some((id, mapping, Arc::new(maps)));
                    }
                    ctx.request_repaint();
                }
            });
        }
        // The last maps of this mapping stay on screen while the new ones bake.
        ready.filter(|(_, m, _)| *m == mapping).map(|(_, _, maps)| maps)
    }
}

pub use crate::mesh::load_mesh;

impl Default for View3d {
    fn default() -> Self {
        View3d {
            settings: Settings::default(),
            program: None,
            error: Arc::new(Mutex::new(None)),
            load_error: None,
            followed: None,
            building: Default::default(),
            drawn: Default::default(),
            software: false,
            baked: Baked::default(),
        }
    }
}

impl View3d {
    /// Shows the mesh file at `path` (.obj, .gltf, .glb), or says why it cannot.
    pub fn load_mesh(&mut self, path: &std::path::Path) {
        self.show_mesh(load_mesh(path));
    }

    /// Shows a mesh that was read, or says why it could not be.
    fn show_mesh(&mut self, mesh: Result<crate::preview3d::UserMesh, crate::mesh_bake::MeshBakeError>) {
        match mesh {
            Ok(u) => {
                self.settings.user_mesh = Some(u);
                self.load_error = None;
            }
            Err(e) => self.load_error = Some(e.to_string()),
        }
    }

    /// Shows the mesh a graph's mesh map node reads (`text` is its `mesh` parameter, read
    /// from the graph's folder `dir`), in its uv layout, so the maps lie on the asset as
    /// they were baked. Nothing changes while the node keeps naming the same mesh: the
    /// person may have chosen another one meanwhile; a map file (.png) names no mesh.
    pub fn follow_mesh_map(&mut self, text: Option<&str>, dir: Option<&std::path::Path>) {
        let key = text.map(|t| (t.to_string(), dir.map(std::path::Path::to_path_buf)));
        if self.followed == key {
            return;
        }
        self.followed = key;
        let Some(text) = text else { return };
        use crate::nodes::mesh_map::{named, Named};
        let shown = match named(text, &crate::buffer::resolve_path(dir, text)) {
            Ok(Named::Map) => return,
            Ok(Named::Mesh(name, mesh)) => Ok(crate::mesh::preview_mesh(name, *mesh)),
            Err(e) => Err(e),
        };
        if shown.is_ok() {
            self.settings.mapping = crate::preview3d::Mapping::MeshUv;
        }
        self.show_mesh(shown);
    }

    /// The panel: settings, then the picture with orbit (drag), pan (secondary or middle
    /// drag), zoom (wheel) and light direction (Shift + drag).
    /// An OBJ is chosen through `picker` (its in-app browser's choice arrives later, through
    /// [`View3d::load_mesh`]).
    pub fn ui(&mut self, ui: &mut egui::Ui, picker: &mut super::files::Picker, recent: &[std::path::PathBuf]) {
        self.settings_rows(ui, picker, recent);
        let rect = self.navigation(ui);
        self.picture(ui, rect);
    }

    /// The rows above the picture: mesh, mapping, detail, displacement, evaluation, alpha.
    fn settings_rows(&mut self, ui: &mut egui::Ui, picker: &mut super::files::Picker, recent: &[std::path::PathBuf]) {
        use crate::mesh::Shape;
        use crate::preview3d::{AlphaMode, Mapping};
        let mut chosen_mesh = None;
        let s = &mut self.settings;
        ui.horizontal_wrapped(|ui| {
            let shown = s.user_mesh.as_ref().map_or(s.shape.name().to_string(), |u| u.name.clone());
            let label = ui.label("Mesh");
            let combo = egui::ComboBox::from_id_salt("preview-mesh").selected_text(shown).show_ui(ui, |ui| {
                for shape in Shape::ALL {
                    if ui.selectable_label(s.user_mesh.is_none() && s.shape == shape, shape.name()).clicked() {
                        s.shape = shape;
                        s.user_mesh = None;
                    }
                }
            });
            combo.response.labelled_by(label.id);
            if ui.button("Mesh…").on_hover_text("Show a mesh of your own (OBJ, glTF)").clicked() {
                if let Some(path) = picker.request(super::files::Purpose::Mesh, None, "", recent) {
                    chosen_mesh = Some(path);
                }
            }
        });
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("Mapping");
            let combo =
                egui::ComboBox::from_id_salt("preview-mapping").selected_text(s.mapping.name()).show_ui(ui, |ui| {
                    for m in Mapping::ALL {
                        ui.selectable_value(&mut s.mapping, m, m.name());
                    }
                });
            combo.response.labelled_by(label.id);
        });
        if let Some(path) = chosen_mesh {
            self.load_mesh(&path);
        }
        let s = &mut self.settings;
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("Detail").on_hover_text(
                "Segments around the mesh. Without displacement the preview draws only as many as \
                 keep the outline within half a pixel at this size and zoom.",
            );
            ui.add(egui::Slider::new(&mut s.detail, 8..=256).show_value(false)).labelled_by(label.id);
            ui.add(egui::DragValue::new(&mut s.detail).range(8..=256)).labelled_by(label.id);
        });
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("Displace");
            // The useful span is small: a tenth of the mesh's size already reads as deep
            // relief; the field takes more (up to half its size).
            let slider = egui::Slider::new(&mut s.displacement, 0.0..=0.1).show_value(false);
            ui.add(slider.clamping(egui::SliderClamping::Never)).labelled_by(label.id);
            let field = egui::DragValue::new(&mut s.displacement).range(0.0..=0.5).speed(0.001).max_decimals(3);
            ui.add(field).labelled_by(label.id);
        });
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("Evaluate");
            let per = ui.selectable_value(&mut s.evaluation, Evaluation::PerFragment, "per fragment");
            per.on_hover_text("The graph's shader at every pixel: exact at any zoom; needs a GPU to orbit smoothly");
            let baked = ui.selectable_value(&mut s.evaluation, Evaluation::Baked, "baked");
            baked.labelled_by(label.id).on_hover_text(
                "The graph baked on the CPU into textures the view samples: smooth on any machine, \
                 no shader to build after an edit (solid mapping and graphs reading the normal run per fragment)",
            );
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("Alpha");
            ui.selectable_value(&mut s.alpha, AlphaMode::Opaque, "opaque");
            ui.selectable_value(&mut s.alpha, AlphaMode::Cutout, "cut-out");
            ui.selectable_value(&mut s.alpha, AlphaMode::Blend, "blend");
            let light = s.background[0] > 0.5;
            if ui.selectable_label(light, "light bg").clicked() {
                s.background = if light { [0.03, 0.035, 0.04] } else { [0.8, 0.8, 0.82] };
            }
            if ui.button("reset view").clicked() {
                let d = Settings::default();
                (s.yaw, s.pitch, s.distance, s.target, s.light) = (d.yaw, d.pitch, d.distance, d.target, d.light);
            }
        });
    }

    /// The picture's square, with orbit (drag), pan (secondary or middle drag), zoom
    /// (wheel) and light direction (Shift + drag).
    fn navigation(&mut self, ui: &mut egui::Ui) -> egui::Rect {
        let s = &mut self.settings;
        let side = ui.available_width().min(ui.available_height()).max(64.0);
        let (rect, response) = ui.allocate_exact_size(egui::Vec2::splat(side), egui::Sense::click_and_drag());
        let d = response.drag_delta();
        let shift = ui.input(|i| i.modifiers.shift);
        if response.dragged_by(egui::PointerButton::Primary) && shift {
            s.light[0] -= d.x * 0.01;
            s.light[1] = (s.light[1] + d.y * 0.01).clamp(-1.5, 1.5);
        } else if response.dragged_by(egui::PointerButton::Primary) {
            s.yaw -= d.x * 0.01;
            s.pitch = (s.pitch + d.y * 0.01).clamp(-1.5, 1.5);
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let k = s.distance * 0.002;
            let (sy, cy) = s.yaw.sin_cos();
            s.target[0] += (sy * d.x) * k;
            s.target[1] -= (cy * d.x) * k;
            s.target[2] += d.y * k;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            s.distance = (s.distance * (-scroll * 0.002).exp()).clamp(0.5, 20.0);
        }
        rect
    }

    /// The picture (through the paint callback, from baked maps where they serve), what
    /// it is drawn at, and the errors.
    fn picture(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let s = &self.settings;
        let maps = match (&self.program, s.evaluation) {
            (Some(program), Evaluation::Baked) => self.baked.maps_for(program, s.mapping, ui.ctx()),
            _ => None,
        };
        let waiting_for_maps = s.evaluation == Evaluation::Baked && maps.is_none() && self.baked.pending.is_some();
        if let (Some(program), false) = (&self.program, waiting_for_maps) {
            let ppp = ui.ctx().pixels_per_point();
            let size = ((rect.width() * ppp) as u32, (rect.height() * ppp) as u32);
            let callback = PreviewCallback {
                maps: maps.clone(),
                program: program.clone(),
                settings: s.clone(),
                size,
                error: self.error.clone(),
                building: self.building.clone(),
                drawn: self.drawn.clone(),
            };
            ui.painter().add(eframe::egui_wgpu::Callback::new_paint_callback(rect, callback));
        }
        if let (Some(program), None) = (&self.program, &maps) {
            let ppp = ui.ctx().pixels_per_point();
            let full = ((rect.width() * ppp) as u32, (rect.height() * ppp) as u32);
            let drawn = draw_size(program, full, self.software);
            if drawn != full {
                ui.weak(format!(
                    "drawn at {} x {}: one pixel costs {} evaluations, and this software renderer runs them on the CPU",
                    drawn.0,
                    drawn.1,
                    crate::cost::format_cost(program.cost(program.output) * TAPS_PER_FRAGMENT)
                ));
            }
        }
        // Until the callback has finished the current program's picture (its pipeline
        // builds on another thread, and the callback only learns that when it runs), ask
        // for frames: nothing else would wake the editor to show it.
        let shown = self.drawn.load(std::sync::atomic::Ordering::Relaxed);
        let pending = self.program.as_ref().is_some_and(|p| identity(maps.as_ref(), p) != shown);
        if self.building.load(std::sync::atomic::Ordering::Relaxed) {
            ui.weak("building the new shader…");
        }
        if pending || self.building.load(std::sync::atomic::Ordering::Relaxed) {
            ui.ctx().request_repaint_after(std::time::Duration::from_millis(30));
        }
        if let Some(e) = &self.load_error {
            ui.colored_label(egui::Color32::LIGHT_RED, e);
        }
        if let Some(e) = self.error.lock().ok().and_then(|e| e.clone()) {
            ui.colored_label(egui::Color32::LIGHT_RED, format!("Preview keeps the last good picture: {e}"));
        }
    }
}
