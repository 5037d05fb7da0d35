//! The 3D preview renderer: a mesh shaded with the graph's generated WGSL, with
//! displacement in the vertex shader, normals from height in the fragment shader, simple
//! physically based shading with two lights, and cut-out or blended alpha.
//!
//! It draws into its own colour and depth textures, so the same code serves the editor
//! (which shows the texture) and headless tests (which read it back).

mod camera;
mod settings;

pub use camera::{drawn_detail, eye, view_projection};
pub use settings::{AlphaMode, Evaluation, Mapping, Settings, UserMesh};

use crate::mesh::{Mesh, Shape};
use crate::GpuError;
use camera::view_uniform;
use patina_core::bake::MaterialMaps;
use patina_core::compile::Program;
use patina_core::wgsl::{self, ParamSource, Root};
use wgpu::util::DeviceExt;

/// The harness appended to the graph's module: vertex and fragment shaders. It reads the
/// mapping through `patina_mapping_mode()`, which the module it is appended to defines
/// (the view uniform's word for a graph's module, a constant in [`baked_module`]).
pub const HARNESS: &str = include_str!("../../../../shaders/preview3d.wgsl");

/// The harness's `patina_mapping_mode()`, returning the WGSL expression `value`: the view
/// uniform's word for a graph's module (switching the mapping only rewrites the uniform),
/// a constant in [`baked_module`].
fn mapping_mode_fn(value: &str) -> String {
    format!("fn patina_mapping_mode() -> u32 {{\n    return {value};\n}}\n")
}

/// Colour format of the preview texture (values are stored sRGB-encoded).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The format the preview draws through: an sRGB view of the texture, so that the adapter
/// encodes (and blends in linear light) as it stores, not the shader with `pow`.
const DRAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A mesh uploaded for drawing: (shape, detail, user mesh identity), vertices, indices, index count.
type GpuMesh = ((Shape, u32, usize), wgpu::Buffer, wgpu::Buffer, u32);

/// The bind group of the parameters and the view, its buffers, and `pipelines_built` when
/// it was made.
struct Binding {
    group: wgpu::BindGroup,
    params: wgpu::Buffer,
    view: wgpu::Buffer,
    pipeline: usize,
}

/// What a pipeline is built from: the WGSL and its fixed-function state.
type PipelineKey = (String, Raster);

/// The fixed-function state of a preview pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Raster {
    /// Back faces dropped (closed meshes, whose back faces are hidden: a software adapter
    /// would shade them first, then paint over them).
    culled: bool,
    /// Alpha blended over the background ([`AlphaMode::Blend`] only: an opaque or
    /// cut-out fragment writes alpha 1, and blending it would cost a software adapter a
    /// read of every covered pixel).
    blended: bool,
    /// Depth tested: unless the surface never covers itself (a built-in convex or flat
    /// shape, not displaced), where the test changes no pixel and costs a software
    /// adapter a read and a write of every covered one.
    depth: bool,
}

impl Raster {
    fn of(settings: &Settings) -> Self {
        let builtin = settings.user_mesh.is_none();
        Raster {
            culled: builtin && settings.shape.closed(),
            blended: settings.alpha == AlphaMode::Blend,
            depth: !builtin || settings.shape.covers_itself() || settings.displacement != 0.0,
        }
    }
}

/// GPU state of the preview: pipeline (rebuilt only when the WGSL changes), mesh, targets.
pub struct Preview3d {
    /// How many pipelines were built (a parameter edit must not add one).
    pub pipelines_built: usize,
    pipeline: Option<(PipelineKey, wgpu::RenderPipeline)>,
    building: Option<(PipelineKey, std::thread::JoinHandle<Result<wgpu::RenderPipeline, GpuError>>)>,
    mesh: Option<GpuMesh>,
    targets: Option<((u32, u32), wgpu::Texture, wgpu::TextureView, wgpu::TextureView)>,
    /// Group 0 (parameters, view) with its buffers and the pipeline count it was made for:
    /// rewritten in place while their sizes and the pipeline stay the same.
    bind: Option<Binding>,
    /// The buffer images (group 1), for graphs with buffer nodes, or the baked textures
    /// (group 1 of the baked module), with the identity of the maps they hold.
    atlas: Option<(usize, wgpu::BindGroup)>,
    clear: wgpu::Color,
}

impl Default for Preview3d {
    fn default() -> Self {
        Preview3d::new()
    }
}

impl Preview3d {
    /// An empty preview; [`Preview3d::update`] creates its resources.
    pub fn new() -> Preview3d {
        Preview3d {
            pipelines_built: 0,
            pipeline: None,
            building: None,
            mesh: None,
            targets: None,
            bind: None,
            atlas: None,
            clear: wgpu::Color::BLACK,
        }
    }

    /// Brings the GPU state up to date with `program` and `settings` at `size`, building
    /// a new pipeline first if the structure changed. A parameter edit only uploads
    /// buffers; if a build fails, the last good pipeline and picture are kept and the error
    /// returned.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        program: &Program,
        settings: &Settings,
        size: (u32, u32),
    ) -> Result<(), GpuError> {
        self.update_with(device, queue, program, settings, size, true).map(|_| ())
    }

    /// [`Preview3d::update`] that does not wait for a new pipeline: a structural edit
    /// starts the build on another thread and returns `Ok(false)` (the old picture stays
    /// on screen, untouched) until the pipeline is ready; then the picture updates.
    pub fn update_with(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        program: &Program,
        settings: &Settings,
        size: (u32, u32),
        wait: bool,
    ) -> Result<bool, GpuError> {
        let size = (size.0.max(1), size.1.max(1));
        let module = wgsl::generate(program, Root::Material, ParamSource::Buffer).map_err(GpuError::Shader)?;
        let module = module.with_appended(&mapping_mode_fn("patina_view_flags.mapping.x")).with_appended(HARNESS);
        if !self.ensure_pipeline(device, &module, settings, wait)? {
            return Ok(false);
        }
        self.ensure_mesh_and_targets(device, settings, size);
        self.bind_params(
            device,
            queue,
            &wgsl::pack_params(program),
            &view_uniform(settings, size, [0.0, 0.0, 1.0, 1.0]),
        );
        let atlas = if module.uses_buffers { patina_core::buffer::atlas(program) } else { Vec::new() };
        let limit = device.limits().max_storage_buffer_binding_size;
        if atlas.len() as u64 * 4 > limit {
            let needed = (atlas.len() as u64 * 4).div_ceil(1 << 20);
            return Err(GpuError::BuffersTooLarge { needed, limit: limit >> 20 });
        }
        let (_, pipeline) = self.pipeline.as_ref().expect("built above");
        self.atlas = module.uses_buffers.then(|| {
            let images = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("buffers"),
                contents: bytemuck::cast_slice(&atlas),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("buffers"),
                layout: &pipeline.get_bind_group_layout(1),
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: images.as_entire_binding() }],
            });
            (0, group)
        });
        self.set_clear(settings);
        Ok(true)
    }

    /// Brings the GPU state up to date for drawing `maps` (the material baked on the CPU,
    /// identified by `maps_id`: a new id uploads them) with the fixed baked shader, whose
    /// pipeline is built once. Returns `Ok(false)` while that first build runs, as
    /// [`Preview3d::update_with`] does.
    #[allow(clippy::too_many_arguments)]
    pub fn update_baked(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        maps: &MaterialMaps,
        maps_id: usize,
        settings: &Settings,
        size: (u32, u32),
        wait: bool,
    ) -> Result<bool, GpuError> {
        let size = (size.0.max(1), size.1.max(1));
        if !self.ensure_pipeline(device, baked_module(settings.mapping), settings, wait)? {
            return Ok(false);
        }
        self.ensure_mesh_and_targets(device, settings, size);
        // The baked module has no graph parameters; its binding needs a word.
        self.bind_params(device, queue, &[0], &view_uniform(settings, size, maps.domain));
        if self.atlas.as_ref().is_none_or(|(id, _)| *id != maps_id || maps_id == 0) {
            let (_, pipeline) = self.pipeline.as_ref().expect("built above");
            let group = upload_maps(device, queue, maps, &pipeline.get_bind_group_layout(1));
            self.atlas = Some((maps_id, group));
        }
        self.set_clear(settings);
        Ok(true)
    }

    /// Makes `module` the pipeline, building it on another thread when it changed; false
    /// while that build runs and `wait` is not set.
    fn ensure_pipeline(
        &mut self,
        device: &wgpu::Device,
        module: &wgsl::Module,
        settings: &Settings,
        wait: bool,
    ) -> Result<bool, GpuError> {
        let raster = Raster::of(settings);
        let same = |key: &PipelineKey| key.0 == module.source && key.1 == raster;
        if self.pipeline.as_ref().is_some_and(|(k, _)| same(k)) {
            return Ok(true);
        }
        // A build for an older structure is dropped when it finishes.
        if self.building.as_ref().is_none_or(|(k, _)| !same(k)) {
            if let Some((_, handle)) = self.building.take() {
                let _ = handle.join();
            }
            let (device, source) = (device.clone(), module.source.clone());
            let key = (source.clone(), raster);
            let module = module.clone();
            let handle = std::thread::spawn(move || {
                module.validate().map_err(GpuError::Shader)?;
                let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
                let fragment = if source.contains("fn patina_baked_fs(") { "patina_baked_fs" } else { "patina_fs" };
                let pipeline = build_pipeline(&device, &source, fragment, raster);
                match pollster::block_on(scope.pop()) {
                    Some(e) => Err(GpuError::Runtime(e.to_string())),
                    None => Ok(pipeline),
                }
            });
            self.building = Some((key, handle));
        }
        let finished = self.building.as_ref().is_some_and(|(_, h)| h.is_finished());
        if !wait && !finished {
            return Ok(false);
        }
        let (key, handle) = self.building.take().expect("a build was started");
        let built = handle.join().map_err(|_| GpuError::Runtime("the pipeline build panicked".into()))?;
        self.pipeline = Some((key, built?));
        self.pipelines_built += 1;
        // The old pipeline's group 1 does not fit the new one.
        self.atlas = None;
        Ok(true)
    }

    /// The mesh of `settings` and the colour and depth targets at `size`, made when they
    /// change.
    fn ensure_mesh_and_targets(&mut self, device: &wgpu::Device, settings: &Settings, size: (u32, u32)) {
        let user = settings.user_mesh.as_ref().map_or(0, |u| std::sync::Arc::as_ptr(&u.mesh) as usize);
        let detail = drawn_detail(settings, size);
        let key = (settings.shape, detail, user);
        if self.mesh.as_ref().is_none_or(|m| m.0 != key) {
            let mesh = match &settings.user_mesh {
                Some(u) => (*u.mesh).clone(),
                None => settings.shape.mesh(detail),
            };
            let (vertices, indices) = buffers(device, &mesh);
            self.mesh = Some((key, vertices, indices, mesh.indices.len() as u32));
        }
        if self.targets.as_ref().is_none_or(|t| t.0 != size) {
            let texture = |format, usage, view_formats: &[wgpu::TextureFormat]| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("patina preview"),
                    size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats,
                })
            };
            let color = texture(
                COLOR_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                &[DRAW_FORMAT],
            );
            let depth = texture(DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT, &[]);
            let cv =
                color.create_view(&wgpu::TextureViewDescriptor { format: Some(DRAW_FORMAT), ..Default::default() });
            let dv = depth.create_view(&Default::default());
            self.targets = Some((size, color, cv, dv));
        }
    }

    /// Group 0: the parameter words and the view uniform.
    fn bind_params(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, params: &[u32], view: &[u32]) {
        let (params, view): (&[u8], &[u8]) = (bytemuck::cast_slice(params), bytemuck::cast_slice(view));
        if let Some(b) = &self.bind {
            if b.pipeline == self.pipelines_built
                && b.params.size() == params.len() as u64
                && b.view.size() == view.len() as u64
            {
                queue.write_buffer(&b.params, 0, params);
                queue.write_buffer(&b.view, 0, view);
                return;
            }
        }
        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: params,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let view = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view"),
            contents: view,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let (_, pipeline) = self.pipeline.as_ref().expect("built before binding");
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: view.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: view.as_entire_binding() },
            ],
        });
        self.bind = Some(Binding { group, params, view, pipeline: self.pipelines_built });
    }

    fn set_clear(&mut self, settings: &Settings) {
        let [r, g, b] = settings.background.map(f64::from);
        self.clear = wgpu::Color { r, g, b, a: 1.0 };
    }

    /// Records the draw into `encoder`.
    pub fn draw(&self, encoder: &mut wgpu::CommandEncoder) {
        let (Some((_, pipeline)), Some((_, vertices, indices, count)), Some((_, _, color, depth)), Some(bind)) =
            (&self.pipeline, &self.mesh, &self.targets, &self.bind)
        else {
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("patina preview"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(self.clear), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind.group, &[]);
        if let Some((_, atlas)) = &self.atlas {
            pass.set_bind_group(1, atlas, &[]);
        }
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..*count, 0, 0..1);
    }

    /// The colour texture drawn into.
    pub fn texture(&self) -> Option<&wgpu::Texture> {
        self.targets.as_ref().map(|t| &t.1)
    }
}

/// The material read from baked textures under `mapping`, in place of a graph's module
/// (the prelude and the kernels the harness calls, then
/// `shaders/harness/baked_material.wgsl`), with the harness appended. The same text for
/// every graph: its pipeline is built once per mapping. The mapping is a constant of the
/// module, so a shader compiler drops the other mappings' code: a software adapter runs
/// every branch of a shader under a mask, and spent half a frame on mappings not in use.
pub fn baked_module(mapping: Mapping) -> &'static wgsl::Module {
    static MODULES: [std::sync::OnceLock<wgsl::Module>; 6] = [const { std::sync::OnceLock::new() }; 6];
    let mode = mapping_mode(mapping);
    MODULES[mode as usize].get_or_init(|| {
        let mut source = String::from("@group(0) @binding(0) var<storage, read> patina_params: array<u32>;\n\n");
        source.push_str(wgsl::PRELUDE);
        for (_, text) in wgsl::KERNELS {
            source.push_str(text);
            source.push('\n');
        }
        source.push_str(include_str!("../../../../shaders/harness/baked_material.wgsl"));
        source.push('\n');
        source.push_str(&mapping_mode_fn(&format!("{mode}u")));
        wgsl::Module::plain(&source).with_appended(HARNESS)
    })
}

/// The mapping's number in the harness (`PatinaView::mapping.x`): its place in [`Mapping::ALL`].
pub(super) fn mapping_mode(mapping: Mapping) -> u32 {
    Mapping::ALL.iter().position(|m| *m == mapping).unwrap_or(0) as u32
}

/// Whether the preview can show `program` from baked textures under `mapping`: not for
/// solid mapping (the graph sees the 3D point) nor for graphs that read the surface
/// normal (the `normal` input, tri-planar nodes), which a flat bake does not have.
pub fn can_bake(program: &Program, mapping: Mapping) -> bool {
    if mapping == Mapping::Solid {
        return false;
    }
    wgsl::generate(program, Root::Material, ParamSource::Buffer).is_ok_and(|m| !m.source.contains("ctx.n"))
}

/// The uv rectangle `[u0, v0, du, dv]` a mapping reaches on meshes within the unit
/// sphere (every built-in mesh, and OBJ files, which are fitted into it): the unit square
/// for mesh uv and spherical; beyond it where planar projections (l = 1) and the cylinder's
/// height (h = 1.6) reach.
pub fn bake_domain(mapping: Mapping) -> [f32; 4] {
    match mapping {
        Mapping::MeshUv | Mapping::Spherical | Mapping::Solid => [0.0, 0.0, 1.0, 1.0],
        Mapping::Cylindrical => [0.0, 0.5 - 1.0 / 1.6, 1.0, 2.0 / 1.6],
        Mapping::Planar | Mapping::Triplanar => [-0.5, -0.5, 2.0, 2.0],
    }
}

/// Uploads `maps` as the baked module's group 1 (see `baked_material.wgsl` for the
/// formats), with a bilinear sampler that repeats the unit square and clamps a larger
/// domain.
fn upload_maps(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    maps: &MaterialMaps,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::BindGroup {
    let size = wgpu::Extent3d { width: maps.width.max(1), height: maps.height.max(1), depth_or_array_layers: 1 };
    let texture = |format: wgpu::TextureFormat, bytes: &[u8], texel_bytes: u32| {
        let t = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("baked material"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        if !bytes.is_empty() {
            let layout = wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(size.width * texel_bytes),
                rows_per_image: None,
            };
            queue.write_texture(t.as_image_copy(), bytes, layout, size);
        }
        t.create_view(&Default::default())
    };
    // Plain 8-bit formats, the colour's sRGB levels included (decoded in the shader).
    let views = [
        texture(wgpu::TextureFormat::Rgba8Unorm, &maps.color, 4),
        texture(wgpu::TextureFormat::Rgba8Unorm, &maps.surface, 4),
        texture(wgpu::TextureFormat::R32Float, bytemuck::cast_slice(&maps.heights), 4),
    ];
    let address =
        if maps.domain == [0.0, 0.0, 1.0, 1.0] { wgpu::AddressMode::Repeat } else { wgpu::AddressMode::ClampToEdge };
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("baked material"),
        address_mode_u: address,
        address_mode_v: address,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let view = |k: usize| wgpu::BindingResource::TextureView(&views[k]);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("baked material"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: view(0) },
            wgpu::BindGroupEntry { binding: 1, resource: view(1) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&sampler) },
            wgpu::BindGroupEntry { binding: 3, resource: view(2) },
        ],
    })
}

/// Builds the preview's pipeline with the fixed-function state `raster`.
fn build_pipeline(device: &wgpu::Device, source: &str, fragment: &str, raster: Raster) -> wgpu::RenderPipeline {
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("patina preview"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("patina preview"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("patina_vs"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 32,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
            })],
        },
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: DRAW_FORMAT,
                blend: raster.blended.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: wgpu::PrimitiveState { cull_mode: raster.culled.then_some(wgpu::Face::Back), ..Default::default() },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(raster.depth),
            depth_compare: Some(if raster.depth { wgpu::CompareFunction::Less } else { wgpu::CompareFunction::Always }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    })
}

fn buffers(device: &wgpu::Device, mesh: &Mesh) -> (wgpu::Buffer, wgpu::Buffer) {
    let vertices: Vec<f32> = (0..mesh.positions.len())
        .flat_map(|i| {
            let (p, n, t) = (mesh.positions[i], mesh.normals[i], mesh.uvs[i]);
            [p[0], p[1], p[2], n[0], n[1], n[2], t[0], t[1]]
        })
        .collect();
    let v = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let i = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("indices"),
        contents: bytemuck::cast_slice(&mesh.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (v, i)
}

/// Renders the preview of `maps` (baked textures) headlessly and reads it back as RGBA8.
pub fn render_baked_offscreen(
    gpu: &crate::Gpu,
    maps: &MaterialMaps,
    settings: &Settings,
    size: (u32, u32),
) -> Result<Vec<u8>, GpuError> {
    let mut preview = Preview3d::new();
    preview.update_baked(gpu.device(), gpu.queue(), maps, 1, settings, size, true)?;
    read_back(gpu, &preview, size)
}

/// Renders the preview headlessly and reads it back as RGBA8 (tests, thumbnails).
pub fn render_offscreen(
    gpu: &crate::Gpu,
    program: &Program,
    settings: &Settings,
    size: (u32, u32),
) -> Result<Vec<u8>, GpuError> {
    let mut preview = Preview3d::new();
    preview.update(gpu.device(), gpu.queue(), program, settings, size)?;
    read_back(gpu, &preview, size)
}

/// Draws `preview` (already updated at `size`) and reads the picture back as RGBA8.
pub fn read_back(gpu: &crate::Gpu, preview: &Preview3d, size: (u32, u32)) -> Result<Vec<u8>, GpuError> {
    let (device, queue) = (gpu.device(), gpu.queue());
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut encoder = device.create_command_encoder(&Default::default());
    preview.draw(&mut encoder);
    let row = (size.0 * 4).div_ceil(256) * 256;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("preview readback"),
        size: (row * size.1) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: preview.texture().expect("updated"),
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(size.1) },
        },
        wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
    );
    queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Runtime(e.to_string()));
    }
    let (tx, rx) = std::sync::mpsc::channel();
    readback.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
        .map_err(|e| GpuError::Runtime(e.to_string()))?;
    rx.recv().map_err(|e| GpuError::Runtime(e.to_string()))?.map_err(|e| GpuError::Runtime(e.to_string()))?;
    let data = readback.get_mapped_range(..).map_err(|e| GpuError::Runtime(format!("{e:?}")))?;
    let mut rgba = Vec::with_capacity((size.0 * size.1 * 4) as usize);
    for y in 0..size.1 as usize {
        rgba.extend_from_slice(&data[y * row as usize..y * row as usize + size.0 as usize * 4]);
    }
    Ok(rgba)
}
