//! Headless GPU evaluation through wgpu: the generated WGSL in compute passes, read back
//! as `f32`, for `patina bake --gpu` and the CPU = GPU conformance tests.
//!
//! wgpu panics on invalid shaders by default; here every module is validated by naga
//! first, pipeline creation runs inside an error scope, and an uncaptured-error handler is
//! installed, so a GPU failure is an error value, never a panic.

use patina_core::bake::{srgb_encode, Channel, Image};
use patina_core::compile::{Diagnostic, Program};
use patina_core::wgsl::{self, ParamSource, Root};
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

/// Why a GPU evaluation could not be done.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter: no GPU, or no Vulkan driver.
    #[error(
        "no GPU adapter found (without a GPU, Mesa's software Vulkan works: apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter,
    /// The adapter refused to open a device.
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    /// The generated module failed naga validation.
    #[error("the generated shader is invalid: {}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Shader(Vec<Diagnostic>),
    /// wgpu reported an error (pipeline creation, a buffer, a lost device).
    #[error("GPU error: {0}")]
    Runtime(String),
    /// The buffer nodes' images are larger than the GPU can bind at once.
    #[error(
        "the buffer nodes' images take {needed} MiB but this GPU binds at most {limit} MiB: lower their resolution (the CPU has no such limit)"
    )]
    BuffersTooLarge {
        /// MiB the images take.
        needed: u64,
        /// MiB the adapter can bind.
        limit: u64,
    },
}

/// A compiled bake pipeline for one graph structure.
pub struct BakePipeline {
    pipeline: wgpu::ComputePipeline,
    uses_buffers: bool,
    /// The generated WGSL it was built from.
    pub source: String,
}

/// A compiled pipeline evaluating one node output at points.
pub struct NodePipeline {
    pipeline: wgpu::ComputePipeline,
    uses_buffers: bool,
    /// The generated WGSL it was built from (equal sources can share the pipeline).
    pub source: String,
}

/// An open GPU device.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter's name and backend, for messages ("llvmpipe (LLVM 15.0.6, 256 bits), Vulkan").
    pub adapter: String,
    software: bool,
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// The last uploaded buffer images and their storage buffer: thumbnails of every node
    /// and parameter edits elsewhere in the graph reuse it instead of uploading again.
    /// Holding the images keeps their addresses from being reused by others.
    atlas_cache: Mutex<Option<UploadedAtlas>>,
}

/// Buffer images (by node) and the storage buffer they were uploaded to.
type UploadedAtlas = (Vec<Option<Arc<patina_core::buffer::BufferImage>>>, Arc<wgpu::Buffer>);

/// Evaluates `patina_root` at explicit contexts: point `p` and normal `n` (two vec4s
/// each), `uv = p.xy` as in [`patina_core::value::Batch::points`].
const POINTS_HARNESS: &str = include_str!("../../../shaders/harness/points.wgsl");

/// Bakes a band of rows of the unit square, as `bake::bake_rows` does on the CPU.
const BAKE_HARNESS: &str = include_str!("../../../shaders/harness/bake.wgsl");

impl Gpu {
    /// Opens the first GPU adapter wgpu finds (Vulkan), or says there is none.
    pub fn new() -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|_| GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("patina"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut errors) = sink.lock() {
                errors.push(e.to_string());
            }
        }));
        let software = info.device_type == wgpu::DeviceType::Cpu;
        Ok(Gpu {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
            software,
            uncaptured,
            atlas_cache: Mutex::new(None),
        })
    }

    /// Fails with any error wgpu reported outside an error scope since the last check.
    fn check_uncaptured(&self) -> Result<(), GpuError> {
        let mut errors = self.uncaptured.lock().map_err(|_| GpuError::Runtime("error log poisoned".into()))?;
        if errors.is_empty() {
            Ok(())
        } else {
            Err(GpuError::Runtime(std::mem::take(&mut *errors).join("; ")))
        }
    }

    /// Builds a compute pipeline from a validated module plus a harness.
    fn pipeline(&self, module: &wgsl::Module, harness: &str, entry: &str) -> Result<wgpu::ComputePipeline, GpuError> {
        let checked = module.with_appended(harness);
        checked.validate().map_err(GpuError::Shader)?;
        let source = checked.source;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("patina graph"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: None,
            module: &shader,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Runtime(e.to_string()));
        }
        Ok(pipeline)
    }

    fn storage(&self, label: &str, bytes: &[u8], writable: bool) -> wgpu::Buffer {
        let mut usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        if !writable {
            usage |= wgpu::BufferUsages::COPY_DST;
        }
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents: bytes, usage })
    }

    fn output(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    }

    /// The buffer images of `program` ([`patina_core::buffer::atlas`]) in a storage buffer, if
    /// the module reads them.
    fn atlas(&self, program: &Program, uses_buffers: bool) -> Result<Option<Arc<wgpu::Buffer>>, GpuError> {
        if !uses_buffers {
            return Ok(None);
        }
        let same = |a: &Option<Arc<patina_core::buffer::BufferImage>>,
                    b: &Option<Arc<patina_core::buffer::BufferImage>>| match (a, b) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        let mut cached = self.atlas_cache.lock().map_err(|_| GpuError::Runtime("atlas cache poisoned".into()))?;
        if let Some((images, buffer)) = cached.as_ref() {
            if images.len() == program.buffers.len() && images.iter().zip(&program.buffers).all(|(a, b)| same(a, b)) {
                return Ok(Some(buffer.clone()));
            }
        }
        let data = patina_core::buffer::atlas(program);
        let limit = self.device.limits().max_storage_buffer_binding_size;
        let needed = data.len() as u64 * 4;
        if needed > limit {
            return Err(GpuError::BuffersTooLarge { needed: needed.div_ceil(1 << 20), limit: limit >> 20 });
        }
        let buffer = Arc::new(self.storage("buffers", as_bytes_f32(&data), false));
        *cached = Some((program.buffers.clone(), buffer.clone()));
        Ok(Some(buffer))
    }

    /// Runs `pipeline` with `buffers` bound at 0.. (and `atlas` at group 1) and reads back
    /// the buffers listed in `read` (indices into `buffers`) as `f32`s.
    fn run(
        &self,
        pipeline: &wgpu::ComputePipeline,
        buffers: &[&wgpu::Buffer],
        atlas: Option<&wgpu::Buffer>,
        workgroups: (u32, u32),
        read: &[usize],
    ) -> Result<Vec<Vec<f32>>, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let atlas_group = atlas.map(|a| {
            self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("buffers"),
                layout: &pipeline.get_bind_group_layout(1),
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: a.as_entire_binding() }],
            })
        });
        let layout = pipeline.get_bind_group_layout(0);
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &layout,
            entries: &entries,
        });
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass =
                encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes: None });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            if let Some(group) = &atlas_group {
                pass.set_bind_group(1, group, &[]);
            }
            pass.dispatch_workgroups(workgroups.0, workgroups.1, 1);
        }
        self.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Runtime(e.to_string()));
        }
        let mut out = Vec::with_capacity(read.len());
        for &i in read {
            out.push(self.read_back(buffers[i])?);
        }
        self.check_uncaptured()?;
        Ok(out)
    }

    /// Runs a buffer node's stencil shader `steps` times (`source`, entry point `entry`,
    /// workgroups of 8 x 8 over a `size x size` grid). Bindings of group 0: 0 the uniform
    /// words `uniform`, then one read-only storage buffer per plane of `fixed`, one per
    /// plane of `state` (read), and one per plane of `state` again (written). The state
    /// ping-pongs between two sets of buffers; the final state is read back. `cancel` is
    /// polled between submissions of at most 64 steps; `None` if it said so.
    #[allow(clippy::too_many_arguments)]
    pub fn iterate(
        &self,
        source: &str,
        entry: &str,
        uniform: &[u32],
        fixed: &[&[f32]],
        state: Vec<Vec<f32>>,
        size: u32,
        steps: u32,
        progress: &dyn Fn(f32),
        cancel: &dyn Fn() -> bool,
    ) -> Result<Option<Vec<Vec<f32>>>, GpuError> {
        let pipeline = self.pipeline(&wgsl::Module::plain(source), "", entry)?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let words = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("stencil uniform"),
            contents: as_bytes(uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let fixed: Vec<wgpu::Buffer> =
            fixed.iter().map(|p| self.storage("stencil input", as_bytes_f32(p), false)).collect();
        let sides: [Vec<wgpu::Buffer>; 2] = [
            state.iter().map(|p| self.storage("stencil state", as_bytes_f32(p), true)).collect(),
            state.iter().map(|p| self.output("stencil state", p.len() as u64 * 4)).collect(),
        ];
        let layout = pipeline.get_bind_group_layout(0);
        let group = |from: usize| {
            let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: words.as_entire_binding() }];
            let buffers = fixed.iter().chain(&sides[from]).chain(&sides[1 - from]);
            for (i, b) in buffers.enumerate() {
                entries.push(wgpu::BindGroupEntry { binding: i as u32 + 1, resource: b.as_entire_binding() });
            }
            self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &layout,
                entries: &entries,
            })
        };
        let groups = [group(0), group(1)];
        let tiles = size.div_ceil(8);
        let mut done = 0;
        while done < steps {
            if cancel() {
                return Ok(None);
            }
            let batch = (steps - done).min(64);
            let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            {
                let mut pass =
                    encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes: None });
                pass.set_pipeline(&pipeline);
                for k in done..done + batch {
                    pass.set_bind_group(0, &groups[(k % 2) as usize], &[]);
                    pass.dispatch_workgroups(tiles, tiles, 1);
                }
            }
            self.queue.submit([encoder.finish()]);
            self.device
                .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
                .map_err(|e| GpuError::Runtime(e.to_string()))?;
            done += batch;
            progress(done as f32 / steps as f32);
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Runtime(e.to_string()));
        }
        // After an even number of steps the state is back in the first set.
        let last = &sides[(steps % 2) as usize];
        let mut out = Vec::with_capacity(last.len());
        for b in last {
            out.push(self.read_back(b)?);
        }
        self.check_uncaptured()?;
        Ok(Some(out))
    }

    /// The contents of storage buffer `buffer` (which has `COPY_SRC`) as `f32`s.
    fn read_back(&self, buffer: &wgpu::Buffer) -> Result<Vec<f32>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: buffer.size(),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, buffer.size());
        self.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        rx.recv().map_err(|e| GpuError::Runtime(e.to_string()))?.map_err(|e| GpuError::Runtime(e.to_string()))?;
        let view = staging.get_mapped_range(..).map_err(|e| GpuError::Runtime(format!("{e:?}")))?;
        let values = view.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        drop(view);
        staging.unmap();
        Ok(values)
    }

    /// The wgpu device (for renderers that draw with it, such as the 3D preview).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The wgpu queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Whether the adapter is a software rasteriser (lavapipe, llvmpipe, WARP).
    pub fn is_software(&self) -> bool {
        self.software
    }

    /// Generates, validates and builds the pipeline evaluating output `output` of node
    /// `node`. Reusable for every parameter edit of the same structure.
    pub fn prepare_node(&self, program: &Program, node: usize, output: usize) -> Result<NodePipeline, GpuError> {
        let module =
            wgsl::generate(program, Root::Node { node, output }, ParamSource::Buffer).map_err(GpuError::Shader)?;
        let pipeline = self.pipeline(&module, POINTS_HARNESS, "patina_eval_points")?;
        Ok(NodePipeline { pipeline, uses_buffers: module.uses_buffers, source: module.source })
    }

    /// Output `output` of node `node` at `points`, each padded to 4 channels.
    pub fn eval_node(
        &self,
        program: &Program,
        node: usize,
        output: usize,
        points: &[[f32; 3]],
    ) -> Result<Vec<[f32; 4]>, GpuError> {
        let prepared = self.prepare_node(program, node, output)?;
        self.eval_prepared(&prepared, program, points)
    }

    /// [`Gpu::eval_node`] with a prepared pipeline: uploads `program`'s parameters only.
    pub fn eval_prepared(
        &self,
        prepared: &NodePipeline,
        program: &Program,
        points: &[[f32; 3]],
    ) -> Result<Vec<[f32; 4]>, GpuError> {
        let flat: Vec<[f32; 3]> = vec![[0.0, 0.0, 1.0]; points.len()];
        self.eval_contexts(prepared, program, points, &flat)
    }

    /// [`Gpu::eval_prepared`] with a normal per point (tri-planar and mappings read it).
    pub fn eval_contexts(
        &self,
        prepared: &NodePipeline,
        program: &Program,
        points: &[[f32; 3]],
        normals: &[[f32; 3]],
    ) -> Result<Vec<[f32; 4]>, GpuError> {
        let params = self.storage("params", as_bytes(&wgsl::pack_params(program)), false);
        let atlas = self.atlas(program, prepared.uses_buffers)?;
        let mut result = Vec::with_capacity(points.len());
        // One dispatch covers up to 4M points (x: 65536 groups of 64, y: rows of that).
        for (chunk, normals) in points.chunks(1 << 22).zip(normals.chunks(1 << 22)) {
            let packed: Vec<f32> =
                chunk.iter().zip(normals).flat_map(|(p, n)| [p[0], p[1], p[2], 0.0, n[0], n[1], n[2], 0.0]).collect();
            let pts = self.storage("points", as_bytes_f32(&packed), false);
            let values = self.output("values", chunk.len() as u64 * 16);
            let groups = (chunk.len() as u32).div_ceil(64);
            let out = self.run(&prepared.pipeline, &[&params, &pts, &values], atlas.as_deref(), (groups, 1), &[2])?;
            result.extend(out[0].chunks_exact(4).take(chunk.len()).map(|c| [c[0], c[1], c[2], c[3]]));
        }
        Ok(result)
    }

    /// Generates, validates and builds the bake pipeline of `program`'s structure. It can
    /// be reused for every parameter edit of the same structure ([`Gpu::bake_with`]).
    pub fn prepare_bake(&self, program: &Program) -> Result<BakePipeline, GpuError> {
        let module = wgsl::generate(program, Root::Material, ParamSource::Buffer).map_err(GpuError::Shader)?;
        let pipeline = self.pipeline(&module, BAKE_HARNESS, "patina_bake_rows")?;
        Ok(BakePipeline { pipeline, uses_buffers: module.uses_buffers, source: module.source })
    }

    /// Bakes `channels` of `program` like [`patina_core::bake::bake`], on the GPU: the same
    /// pixel contexts, the same normal derivation, then the same encoding on the CPU.
    pub fn bake(
        &self,
        program: &Program,
        width: u32,
        height: u32,
        channels: &[Channel],
    ) -> Result<Vec<Image>, GpuError> {
        let prepared = self.prepare_bake(program)?;
        self.bake_with(&prepared, program, width, height, channels)
    }

    /// [`Gpu::bake`] with a pipeline prepared for a graph of the same structure.
    pub fn bake_with(
        &self,
        prepared: &BakePipeline,
        program: &Program,
        width: u32,
        height: u32,
        channels: &[Channel],
    ) -> Result<Vec<Image>, GpuError> {
        let pipeline = &prepared.pipeline;
        let params = self.storage("params", as_bytes(&wgsl::pack_params(program)), false);
        let atlas = self.atlas(program, prepared.uses_buffers)?;
        let normals = channels.contains(&Channel::Normal);
        let strength = program.nodes[program.output].float("normal_strength").unwrap_or(0.0);
        let eps = 1.0 / width.max(height) as f32;
        // Bands of rows keep GPU memory bounded (three f32 RGBA buffers of about 16 MiB).
        let band = (1u32 << 20).div_euclid(width.max(1)).clamp(1, height.max(1));
        let mut images: Vec<Image> = channels.iter().map(|&c| Image::empty(c, width, height)).collect();
        let mut row0 = 0;
        while row0 < height {
            let rows = band.min(height - row0);
            let uniform: [u32; 8] = [width, height, row0, rows, normals as u32, eps.to_bits(), strength.to_bits(), 0];
            let dims = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("bake"),
                contents: as_bytes(&uniform),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let pixels = (width * rows) as u64;
            let color = self.output("color", pixels * 16);
            let data = self.output("data", pixels * 16);
            let normal = self.output("normal", if normals { pixels * 16 } else { 16 });
            let extra = self.output("extra", pixels * 16);
            let out = self.run(
                pipeline,
                &[&params, &dims, &color, &data, &normal, &extra],
                atlas.as_deref(),
                (width.div_ceil(8), rows.div_ceil(8)),
                &[2, 3, 4, 5],
            )?;
            let (color, data, normal, extra) = (&out[0], &out[1], &out[2], &out[3]);
            for image in &mut images {
                for i in 0..pixels as usize {
                    let px = &color[i * 4..i * 4 + 4];
                    let d = &data[i * 4..i * 4 + 4];
                    match image.channel {
                        Channel::BaseColor => image.data.extend(px[..3].iter().map(|&c| srgb_encode(c))),
                        Channel::Normal => image.data.extend_from_slice(&normal[i * 4..i * 4 + 3]),
                        Channel::Height => image.data.push(d[0]),
                        Channel::Roughness => image.data.push(d[1]),
                        Channel::Metallic => image.data.push(d[2]),
                        Channel::Alpha => image.data.push(d[3]),
                        Channel::Occlusion => image.data.push(extra[i * 4]),
                    }
                }
            }
            row0 += rows;
        }
        Ok(images)
    }
}

fn as_bytes(words: &[u32]) -> &[u8] {
    bytemuck::cast_slice(words)
}

fn as_bytes_f32(values: &[f32]) -> &[u8] {
    bytemuck::cast_slice(values)
}

/// The device runs buffer nodes' compute-shader twins (reaction-diffusion) for the core.
impl patina_core::buffer::BufferAccelerator for Gpu {
    fn iterate(
        &self,
        stencil: &patina_core::buffer::Stencil<'_>,
        state: Vec<Vec<f32>>,
        progress: &dyn Fn(f32),
        cancel: &dyn Fn() -> bool,
    ) -> Result<Option<Vec<Vec<f32>>>, patina_core::buffer::AcceleratorError> {
        let s = stencil;
        Gpu::iterate(self, s.source, s.entry, s.uniform, s.fixed, state, s.size, s.steps, progress, cancel)
            .map_err(|e| patina_core::buffer::AcceleratorError(Box::new(e)))
    }
}
