//! Thumbnails and the 2D preview, rendered on the CPU on a worker thread so that the UI
//! never waits: the UI sends the graph whenever it changes and shows the newest images
//! it has; stale jobs are dropped unread.

use crate::bake::{self, srgb_encode, Channel};
use crate::buffer::{BufferCache, BufferEnv, PrepareError};
use crate::compile::{compile_in, Diagnostic, Program};
use crate::graph::{Graph, NodeId};
use crate::kernels::clamp01;
use crate::value::{Batch, ValueType, CHUNK_LANES};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What the 2D preview shows.
#[derive(Clone, Debug, PartialEq)]
pub enum PreviewTarget {
    /// The first output of a node.
    Node(NodeId),
    /// A material channel of the output node, as baked.
    Channel(Channel),
}

/// A rendering request.
struct Job {
    generation: u64,
    graph: Graph,
    base_dir: Option<PathBuf>,
    resolver: Arc<crate::subgraph::Resolver>,
    preview: Option<(PreviewTarget, u32)>,
    thumbnails: u32,
    /// The nodes whose thumbnails to draw, in this order (`None`: every node).
    only: Option<Vec<NodeId>>,
}

/// The nodes of `new` whose thumbnails may differ from `old`'s: the nodes that changed or
/// were added and every node downstream of them, nearest first from the changed ones (by
/// their places on the canvas), so that the thumbnails beside an edit refresh first.
/// `None` when every node may have changed (the graph's exposed parameters or embedded
/// subgraphs changed).
pub fn affected(old: &Graph, new: &Graph) -> Option<Vec<NodeId>> {
    if old.params != new.params || old.subgraphs != new.subgraphs {
        return None;
    }
    let changed: Vec<&NodeId> =
        new.nodes.iter().filter(|(id, n)| old.nodes.get(*id) != Some(*n)).map(|(id, _)| id).collect();
    let mut consumers: std::collections::BTreeMap<&NodeId, Vec<&NodeId>> = Default::default();
    for (id, node) in &new.nodes {
        for source in node.inputs.values() {
            consumers.entry(&source.node).or_default().push(id);
        }
    }
    let mut seen: std::collections::BTreeSet<&NodeId> = changed.iter().copied().collect();
    let mut stack = changed.clone();
    while let Some(id) = stack.pop() {
        for &c in consumers.get(id).map(Vec::as_slice).unwrap_or(&[]) {
            if seen.insert(c) {
                stack.push(c);
            }
        }
    }
    let at = |id: &NodeId| new.layout.nodes.get(id).map(|p| (p.x, p.y));
    let places: Vec<(f32, f32)> = changed.iter().filter_map(|id| at(id)).collect();
    let centre = places.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let n = places.len().max(1) as f32;
    let centre = (centre.0 / n, centre.1 / n);
    let distance = |id: &NodeId| at(id).map_or(f32::MAX, |(x, y)| (x - centre.0).hypot(y - centre.1));
    let mut list: Vec<NodeId> = seen.into_iter().cloned().collect();
    list.sort_by(|a, b| distance(a).total_cmp(&distance(b)).then_with(|| a.cmp(b)));
    Some(list)
}

/// A finished image: RGBA8, square.
pub struct Rendered {
    /// The job it answers.
    pub generation: u64,
    /// `None` for the preview, else the node whose thumbnail it is.
    pub node: Option<NodeId>,
    /// Side in pixels.
    pub size: u32,
    /// `size * size * 4` bytes.
    pub rgba: Vec<u8>,
    /// The numbers behind the preview (`None` for a thumbnail).
    pub values: Option<Values>,
    /// How long the whole job had taken when this image was done.
    pub elapsed: Duration,
}

/// Where thumbnails are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Device {
    /// On a hardware GPU if there is one, else on the CPU (a software rasteriser is
    /// slower than the CPU evaluator, so it is not used by default).
    Auto,
    /// Always on the CPU.
    Cpu,
    /// On whatever GPU adapter there is, software ones included (tests use this).
    Gpu,
}

/// What the worker reports about buffer nodes (reaction-diffusion, quilting, ...), whose
/// images it computes before drawing.
#[derive(Clone, Debug, Default)]
pub struct BufferStatus {
    /// The job this is about.
    pub generation: u64,
    /// The node being computed and how far along it is, in `[0, 1]`.
    pub computing: Option<(NodeId, f32)>,
    /// Buffers that could not be computed (an unreadable example image...), by node.
    pub errors: Vec<Diagnostic>,
}

/// The worker thread and its queues.
pub struct Renderer {
    jobs: Sender<Job>,
    done: Receiver<Rendered>,
    generation: u64,
    latest: Arc<AtomicU64>,
    status: Arc<Mutex<BufferStatus>>,
    /// Buffer images computed by the worker, shared with the 3D view.
    pub cache: Arc<BufferCache>,
    /// Whether the worker computes some buffers on its GPU: their images may then differ
    /// in the last bits from the CPU reference, so a bake must not reuse `cache`.
    pub buffers_on_gpu: Arc<std::sync::atomic::AtomicBool>,
    /// The folder relative paths in the graph are read from (the graph file's).
    pub base_dir: Option<PathBuf>,
    /// Where the graph's subgraphs resolve.
    pub resolver: Arc<crate::subgraph::Resolver>,
    /// Woken (asked to repaint) whenever the worker has something new to show, so that
    /// the UI sleeps instead of polling.
    waker: Waker,
}

/// The UI's context, once it is known: the worker asks it for a repaint when a result or
/// a new status arrives.
#[derive(Clone, Default)]
struct Waker(Arc<Mutex<Option<egui::Context>>>);

impl Waker {
    fn wake(&self) {
        if let Some(ctx) = self.0.lock().ok().and_then(|c| c.clone()) {
            ctx.request_repaint();
        }
    }
}

impl Default for Renderer {
    fn default() -> Self {
        Renderer::new()
    }
}

impl Renderer {
    /// Starts the worker, choosing the device automatically.
    pub fn new() -> Renderer {
        Renderer::on(Device::Auto)
    }

    /// Starts the worker on `device`.
    pub fn on(device: Device) -> Renderer {
        let (jobs, inbox) = channel::<Job>();
        let (outbox, done) = channel();
        let latest = Arc::new(AtomicU64::new(0));
        let status = Arc::new(Mutex::new(BufferStatus::default()));
        let cache = Arc::new(BufferCache::new());
        let buffers_on_gpu = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let waker = Waker::default();
        let shared =
            Shared { latest: latest.clone(), status: status.clone(), cache: cache.clone(), waker: waker.clone() };
        let on_gpu = buffers_on_gpu.clone();
        std::thread::Builder::new()
            .name("patina-previews".into())
            .spawn(move || {
                let gpu = match device {
                    Device::Cpu => None,
                    Device::Auto => crate::gpu::Gpu::new().ok().filter(|g| !g.is_software()),
                    Device::Gpu => crate::gpu::Gpu::new().ok(),
                };
                on_gpu.store(gpu.is_some(), Ordering::Relaxed);
                worker(inbox, outbox, gpu, shared)
            })
            .expect("the preview thread starts");
        Renderer {
            jobs,
            done,
            generation: 0,
            latest,
            status,
            cache,
            buffers_on_gpu,
            base_dir: None,
            resolver: Arc::default(),
            waker,
        }
    }

    /// The context to wake when results arrive (the editor's, set on its first frame).
    pub fn set_waker(&self, ctx: &egui::Context) {
        if let Ok(mut w) = self.waker.0.lock() {
            if w.is_none() {
                *w = Some(ctx.clone());
            }
        }
    }

    /// The worker's latest word on buffer nodes.
    pub fn buffer_status(&self) -> BufferStatus {
        self.status.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Asks for new thumbnails (`thumbnails` pixels, 0 for none) and a preview; returns
    /// the job's generation.
    /// `only` limits the thumbnails to these nodes, drawn in this order (see [`affected`]).
    pub fn request(
        &mut self,
        graph: &Graph,
        preview: Option<(PreviewTarget, u32)>,
        thumbnails: u32,
        only: Option<Vec<NodeId>>,
    ) -> u64 {
        self.generation += 1;
        self.latest.store(self.generation, Ordering::Relaxed);
        let job = Job {
            generation: self.generation,
            graph: graph.clone(),
            base_dir: self.base_dir.clone(),
            resolver: self.resolver.clone(),
            preview,
            thumbnails,
            only,
        };
        let _ = self.jobs.send(job);
        self.generation
    }

    /// Images finished since the last call.
    pub fn poll(&self) -> Vec<Rendered> {
        self.done.try_iter().collect()
    }

    /// The newest generation requested.
    pub fn generation(&self) -> u64 {
        self.generation
    }
}

/// What the worker shares with the UI thread.
struct Shared {
    latest: Arc<AtomicU64>,
    status: Arc<Mutex<BufferStatus>>,
    cache: Arc<BufferCache>,
    waker: Waker,
}

impl Shared {
    /// Whether a newer job has been requested since `generation`: the work is then
    /// pointless, and every loop checks this once per batch of points.
    fn stale(&self, generation: u64) -> bool {
        self.latest.load(Ordering::Relaxed) != generation
    }

    /// Sends `r` to the UI and wakes it; `false` once the UI is gone.
    fn send(&self, outbox: &Sender<Rendered>, r: Rendered) -> bool {
        let sent = outbox.send(r).is_ok();
        self.waker.wake();
        sent
    }
}

/// Computes `program`'s buffers through the shared cache, reporting progress and errors;
/// `false` if a newer job made the work pointless. Nodes with a compute-shader twin
/// (reaction-diffusion) run on the worker's GPU when it has one (a hardware adapter,
/// unless asked otherwise); bakes keep the CPU reference.
fn prepare(program: &mut Program, job: &Job, shared: &Shared, gpu: Option<&crate::gpu::Gpu>) -> bool {
    if !program.has_buffers() {
        if let Ok(mut s) = shared.status.lock() {
            *s = BufferStatus { generation: job.generation, ..Default::default() };
        }
        return true;
    }
    let cancel = || shared.stale(job.generation);
    let progress = |node: &str, fraction: f32| {
        if let Ok(mut s) = shared.status.lock() {
            s.generation = job.generation;
            s.computing = (fraction < 1.0).then(|| (node.to_string(), fraction));
        }
    };
    let env = BufferEnv { cancel: &cancel, progress: &progress, ..super::buffer_env(&shared.cache, None) }
        .with_base_dir(job.base_dir.as_deref())
        .with_max_memory(crate::buffer::default_memory_limit().unwrap_or(u64::MAX))
        .with_gpu(gpu.map(|g| g as &dyn crate::buffer::BufferAccelerator));
    let errors = match program.prepare_buffers(&env, None) {
        Ok(()) => Vec::new(),
        Err(PrepareError::Cancelled) => return false,
        Err(PrepareError::Failed(errors)) => errors,
        // Said on the node that needs the most, with the remedy.
        Err(PrepareError::Memory(e)) => vec![crate::compile::Diagnostic::error(&e.node, e.to_string())],
    };
    if let Ok(mut s) = shared.status.lock() {
        *s = BufferStatus { generation: job.generation, computing: None, errors };
    }
    shared.waker.wake();
    true
}

fn worker(inbox: Receiver<Job>, outbox: Sender<Rendered>, gpu: Option<crate::gpu::Gpu>, shared: Shared) {
    // Pipelines by generated source: a parameter edit keeps the source, so it reuses the
    // pipeline and only uploads new parameters.
    let mut pipelines: std::collections::HashMap<String, crate::gpu::NodePipeline> = Default::default();
    while let Ok(mut job) = inbox.recv() {
        // Only the newest request matters; the nodes skipped requests would have drawn
        // are drawn with it.
        while let Ok(mut newer) = inbox.try_recv() {
            newer.only = match (job.only.take(), newer.only.take()) {
                (Some(mut older), Some(only)) => {
                    older.retain(|id| !only.contains(id));
                    Some(only.into_iter().chain(older).collect())
                }
                _ => None,
            };
            job = newer;
        }
        let start = Instant::now();
        let Ok(mut program) = compile_in(&job.graph, &job.resolver.context()) else { continue };
        if !prepare(&mut program, &job, &shared, gpu.as_ref()) {
            continue;
        }
        let cancel = || shared.stale(job.generation);
        if let Some((target, size)) = &job.preview {
            let rendered = match target {
                PreviewTarget::Node(id) => {
                    match program.node_of(id, None).map(|(n, o)| passed_on(&program, &job.graph, n, o)) {
                        Some(Some((n, o))) => render_output_values(&program, n, o, *size, &cancel),
                        // A muted node with nothing to pass on gives nothing.
                        Some(None) => {
                            let n = (*size * *size) as usize;
                            Some(([0, 0, 0, 255].repeat(n), Values { channels: 1, data: vec![0.0; n], colour: false }))
                        }
                        None => None,
                    }
                }
                PreviewTarget::Channel(c) => render_channel_values(&program, *c, *size, &cancel),
            };
            if let Some((rgba, values)) = rendered {
                let r = Rendered {
                    generation: job.generation,
                    node: None,
                    size: *size,
                    rgba,
                    values: Some(values),
                    elapsed: start.elapsed(),
                };
                if !shared.send(&outbox, r) {
                    return;
                }
            }
        }
        if job.thumbnails > 0 {
            // The graph's own nodes (an instance shows its first output), not the nodes
            // inside its subgraphs.
            let all: Vec<NodeId> = job.graph.nodes.keys().cloned().collect();
            for id in job.only.as_ref().unwrap_or(&all) {
                let Some((i, _)) = program.node_of(id, None) else { continue };
                let on_gpu = gpu.as_ref().and_then(|g| render_node_gpu(g, &mut pipelines, &program, i, job.thumbnails));
                let Some(rgba) = on_gpu.or_else(|| render_node(&program, i, job.thumbnails, &cancel)) else {
                    break;
                };
                let r = Rendered {
                    generation: job.generation,
                    node: Some(id.clone()),
                    size: job.thumbnails,
                    rgba,
                    values: None,
                    elapsed: start.elapsed(),
                };
                if !shared.send(&outbox, r) {
                    return;
                }
            }
        }
    }
}

/// [`render_node`] on the GPU, or `None` (the caller falls back to the CPU) if the GPU
/// path fails.
pub fn render_node_gpu(
    gpu: &crate::gpu::Gpu,
    pipelines: &mut std::collections::HashMap<String, crate::gpu::NodePipeline>,
    program: &Program,
    node: usize,
    size: u32,
) -> Option<Vec<u8>> {
    let source =
        crate::wgsl::generate(program, crate::wgsl::Root::Node { node, output: 0 }, crate::wgsl::ParamSource::Buffer)
            .ok()?
            .source;
    if !pipelines.contains_key(&source) {
        let prepared = gpu.prepare_node(program, node, 0).ok()?;
        pipelines.insert(source.clone(), prepared);
    }
    let points: Vec<[f32; 3]> = (0..size * size)
        .map(|k| [((k % size) as f32 + 0.5) / size as f32, ((k / size) as f32 + 0.5) / size as f32, 0.0])
        .collect();
    let values = gpu.eval_prepared(&pipelines[&source], program, &points).ok()?;
    let ty = program.nodes[node].output_types[0];
    Some(values.iter().flat_map(|v| display_pixel(ty, |c| v[c])).collect())
}

/// One display pixel of a value of type `ty` whose channel `c` is `channel(c)`.
fn display_pixel(ty: ValueType, channel: impl Fn(usize) -> f32) -> [u8; 4] {
    let px = match ty {
        ValueType::Scalar => {
            let g = clamp01(channel(0));
            [g, g, g]
        }
        ValueType::Vec3 => [0, 1, 2].map(|c| clamp01(0.5 + 0.5 * channel(c))),
        ValueType::Color => [0, 1, 2].map(|c| srgb_encode(channel(c))),
    };
    let q = |c: f32| bake::quantize(c, 255.0) as u8;
    [q(px[0]), q(px[1]), q(px[2]), 255]
}

/// The first output of node `node` over the unit square, as display RGBA8: numbers as
/// grey (clamped to [0, 1]), vectors as `0.5 + 0.5 v`, colours sRGB-encoded. `None` when
/// `cancel` said so, which it is asked before every batch of points.
pub fn render_node(program: &Program, node: usize, size: u32, cancel: &(dyn Fn() -> bool + Sync)) -> Option<Vec<u8>> {
    render_output(program, node, 0, size, cancel)
}

/// What output `output` of node `node` gives downstream: itself, or for a muted node what
/// it passes on (its first wired input of a type that converts, through muted chains, as
/// `compile` wires it); `None` when a muted node has nothing to pass on.
pub fn passed_on(program: &Program, graph: &Graph, mut node: usize, mut output: usize) -> Option<(usize, usize)> {
    loop {
        let n = &program.nodes[node];
        if !graph.nodes.get(&n.id).is_some_and(|g| g.muted) {
            return Some((node, output));
        }
        let want = n.output_types[output];
        (node, output) = n.inputs.iter().find_map(|b| match b {
            crate::compile::Binding::Wire { node: src, output: o }
                if program.nodes[*src].output_types[*o].converts_to(want) =>
            {
                Some((*src, *o))
            }
            _ => None,
        })?;
    }
}

/// Output `output` of node `node` over the unit square, as RGBA8 (`None` if cancelled).
pub fn render_output(
    program: &Program,
    node: usize,
    output: usize,
    size: u32,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<u8>> {
    render_output_values(program, node, output, size, cancel).map(|(rgba, _)| rgba)
}

/// [`render_output`] and the numbers behind it.
pub fn render_output_values(
    program: &Program,
    node: usize,
    output: usize,
    size: u32,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<(Vec<u8>, Values)> {
    let ty = program.nodes[node].output_types[output];
    let channels = ty.channels().min(3);
    let rows: Option<Vec<(Vec<u8>, Vec<f32>)>> = (0..size)
        .into_par_iter()
        .map(|y| {
            let v = (y as f32 + 0.5) / size as f32;
            let u: Vec<f32> = (0..size).map(|x| (x as f32 + 0.5) / size as f32).collect();
            let mut row = Vec::with_capacity(size as usize * 4);
            let mut numbers = Vec::with_capacity(size as usize * channels);
            // Small batches: a newer edit stops a preview within a few hundred pixels.
            for chunk in u.chunks(CHUNK_LANES) {
                if cancel() {
                    return None;
                }
                let batch = Batch::flat(chunk.to_vec(), vec![v; chunk.len()]);
                let value = program.eval_node(node, &batch).swap_remove(output);
                row.extend((0..chunk.len()).flat_map(|i| display_pixel(value.ty(), |c| value.channel(c)[i])));
                numbers.extend(
                    (0..chunk.len()).flat_map(|i| (0..channels).map(move |c| (i, c))).map(|(i, c)| value.channel(c)[i]),
                );
            }
            Some((row, numbers))
        })
        .collect();
    let (rgba, data): (Vec<Vec<u8>>, Vec<Vec<f32>>) = rows?.into_iter().unzip();
    Some((rgba.concat(), Values { channels, data: data.concat(), colour: ty == ValueType::Color }))
}

/// The numbers behind a picture, for the 2D view's probe and histogram: `channels` values
/// a pixel, row-major (a colour's linear RGB, a vector's components, or one number).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    /// Values a pixel: 1 or 3.
    pub channels: usize,
    /// `channels` values for each pixel.
    pub data: Vec<f32>,
    /// Whether they are a linear colour (shown sRGB-encoded).
    pub colour: bool,
}

impl Values {
    /// Pixel `k`'s values.
    pub fn pixel(&self, k: usize) -> &[f32] {
        self.data.get(k * self.channels..(k + 1) * self.channels).unwrap_or(&[])
    }
}

/// A material channel baked exactly as `patina bake` does, as RGBA8 (`None` if cancelled).
pub fn render_channel(
    program: &Program,
    channel: Channel,
    size: u32,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<u8>> {
    render_channel_values(program, channel, size, cancel).map(|(rgba, _)| rgba)
}

/// [`render_channel`] and the numbers behind it (the base colour decoded to linear).
pub fn render_channel_values(
    program: &Program,
    channel: Channel,
    size: u32,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<(Vec<u8>, Values)> {
    let images = bake::bake(program, size, size, &[channel], &|_, _| {}, cancel).ok()?;
    let comps = channel.components();
    let Some(image) = images.first() else {
        let values = Values { channels: comps, data: vec![0.0; (size * size) as usize * comps], colour: false };
        return Some((vec![0; (size * size * 4) as usize], values));
    };
    let rgba = image
        .data
        .chunks(comps)
        .flat_map(|px| {
            let q = |v: f32| bake::quantize(v, 255.0) as u8;
            if comps == 3 {
                [q(px[0]), q(px[1]), q(px[2]), 255]
            } else {
                [q(px[0]), q(px[0]), q(px[0]), 255]
            }
        })
        .collect();
    let colour = channel == Channel::BaseColor;
    let data = match colour {
        true => image.data.iter().map(|&v| bake::srgb_decode(v)).collect(),
        false => image.data.clone(),
    };
    Some((rgba, Values { channels: comps, data, colour }))
}
