//! Buffer nodes: textures that are not a function of one point (blur, reaction-diffusion,
//! example-based synthesis, weathering).
//!
//! A buffer node rasterises its inputs over the texture domain (the unit square, `p.xy`
//! in `[0, 1)^2`) at a resolution it chooses, computes an image from them
//! ([`crate::node::BufferFn`]), and is then read like any other field: at a context `p`
//! its outputs are the image bilinearly sampled at `p.xy`, wrapping (the domain repeats,
//! so a periodic image tiles; a non-periodic one clamps to its edges). Images are computed before any point is evaluated, by
//! [`Program::prepare_buffers`], in topological order (a buffer may read another one), and
//! kept in a [`BufferCache`] under a hash of everything upstream plus the node's own
//! parameters, so an edit elsewhere in the graph does not recompute them.
//!
//! The CPU computes every image (the reference, multi-threaded with rayon). The GPU reads
//! the same images: [`atlas`] concatenates them into one storage buffer bound at
//! `@group(1) @binding(0)` of the generated module, and the WGSL twin of [`sample`]
//! (`shaders/kernels/buffer.wgsl`) does the same bilinear arithmetic.

use crate::diagnostic::Diagnostic;
use crate::eval::{Eval, Params};
use crate::ir::{Binding, CompiledNode, ParamVal, Program};
use crate::kernels::{floor_i, lerp, wrap};
use crate::node::ParamKind;
use crate::value::{Batch, Value, MAX_LANES};
use rayon::prelude::*;
use std::collections::{HashMap, VecDeque};
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The WGSL template of every buffer node: its outputs read from its image.
pub const SAMPLE_WGSL: &str = include_str!("../../../shaders/nodes/buffer.wgsl");

/// The largest resolution a buffer node may ask for.
pub const MAX_RESOLUTION: i32 = 4096;

/// A computed buffer: `channels` square planes of `size x size` texels, row-major, one
/// after the other. The channels are the node's outputs' channels in declaration order.
#[derive(Clone, PartialEq)]
pub struct BufferImage {
    /// Side in texels.
    pub size: usize,
    /// Number of planes.
    pub channels: usize,
    /// `channels * size * size` values, plane after plane.
    pub data: Vec<f32>,
    /// Whether the image is periodic: sampling wraps around its edges (tileable results),
    /// or else clamps to the edge texels.
    pub wrap: bool,
}

impl std::fmt::Debug for BufferImage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let edges = if self.wrap { "wrapping" } else { "clamped" };
        write!(f, "BufferImage({}x{}, {} channels, {edges})", self.size, self.size, self.channels)
    }
}

impl BufferImage {
    /// A periodic image of zeros.
    pub fn new(size: usize, channels: usize) -> BufferImage {
        BufferImage { size, channels, data: vec![0.0; size * size * channels], wrap: true }
    }

    /// This image, sampled wrapping (`true`) or clamped at its edges.
    pub fn wrapping(mut self, wrap: bool) -> BufferImage {
        self.wrap = wrap;
        self
    }

    /// A periodic image whose planes are the channels of `values` (each `size * size`
    /// long), in order.
    pub fn from_values(size: usize, values: &[&Value]) -> BufferImage {
        let channels = values.iter().map(|v| v.ty().channels()).sum();
        let mut data = Vec::with_capacity(size * size * channels);
        for v in values {
            for c in 0..v.ty().channels() {
                data.extend_from_slice(v.channel(c));
            }
        }
        BufferImage { size, channels, data, wrap: true }
    }

    /// Plane `c`.
    pub fn plane(&self, c: usize) -> &[f32] {
        let n = self.size * self.size;
        &self.data[c * n..(c + 1) * n]
    }

    /// Plane `c`, writable.
    pub fn plane_mut(&mut self, c: usize) -> &mut [f32] {
        let n = self.size * self.size;
        &mut self.data[c * n..(c + 1) * n]
    }

    /// Bytes of memory the texels take.
    pub fn bytes(&self) -> usize {
        self.data.len() * 4
    }
}

/// The four texels and weights of one bilinear sample (the same arithmetic as
/// `patina_buffer_sample` in `shaders/kernels/buffer.wgsl`).
#[derive(Clone, Copy)]
struct Taps {
    row0: usize,
    row1: usize,
    x0: usize,
    x1: usize,
    tx: f32,
    ty: f32,
}

impl Taps {
    #[inline(always)]
    fn at(size: usize, periodic: bool, x: f32, y: f32) -> Taps {
        let s = size as f32;
        let (fx, fy) = (x * s - 0.5, y * s - 0.5);
        let (ix, iy) = (floor_i(fx), floor_i(fy));
        let (tx, ty) = (fx - ix as f32, fy - iy as f32);
        let n = size as i32;
        let (x0, x1, y0, y1) = if periodic {
            let (x0, y0) = (wrap(ix, n), wrap(iy, n));
            (x0, wrap(x0 + 1, n), y0, wrap(y0 + 1, n))
        } else {
            // `ix + 1` cannot overflow: `floor_i` stays below 2^31 - 128.
            let edge = |i: i32| i.clamp(0, n - 1);
            (edge(ix), edge(ix + 1), edge(iy), edge(iy + 1))
        };
        Taps { row0: y0 as usize * size, row1: y1 as usize * size, x0: x0 as usize, x1: x1 as usize, tx, ty }
    }

    #[inline(always)]
    fn read(&self, plane: &[f32]) -> f32 {
        let a = lerp(plane[self.row0 + self.x0], plane[self.row0 + self.x1], self.tx);
        let b = lerp(plane[self.row1 + self.x0], plane[self.row1 + self.x1], self.tx);
        lerp(a, b, self.ty)
    }
}

/// The CPU kernel of every buffer node: its outputs are its image sampled at `p.xy`
/// (zero until the image is computed).
pub fn sample(call: &mut Eval<'_>) {
    let Some(image) = call.buffer_image() else { return };
    if image.size == 0 {
        return;
    }
    let batch = call.batch();
    let taps: Vec<Taps> =
        batch.p[0].iter().zip(&batch.p[1]).map(|(&x, &y)| Taps::at(image.size, image.wrap, x, y)).collect();
    let mut plane = 0;
    for o in 0..call.outputs() {
        let ty = call.output_type(o);
        let out = call.out(o);
        for c in 0..ty.channels() {
            if plane < image.channels {
                let texels = image.plane(plane);
                for (v, t) in out.channel_mut(c).iter_mut().zip(&taps) {
                    *v = t.read(texels);
                }
            }
            plane += 1;
        }
    }
}

/// The images of every computed buffer of `program`, one after the other in node order,
/// as the GPU reads them (never empty: wgpu refuses zero-sized bindings).
pub fn atlas(program: &Program) -> Vec<f32> {
    let mut data = Vec::new();
    for image in program.buffers.iter().flatten() {
        data.extend_from_slice(&image.data);
    }
    data.resize(data.len().max(4), 0.0);
    data
}

/// Where each buffer node's image starts in [`atlas`], its side and whether it wraps, by
/// node index (`[0, 0, 0]` for a node without an image): the node's hidden parameter words.
pub fn atlas_places(program: &Program) -> Vec<[u32; 3]> {
    let mut next = 0u32;
    program
        .buffers
        .iter()
        .map(|b| match b {
            Some(image) => {
                let at = next;
                next = next.saturating_add(image.data.len() as u32);
                [at, image.size as u32, image.wrap as u32]
            }
            None => [0, 0, 0],
        })
        .collect()
}

/// Computed images by the hash of what they depend on, bounded in memory (oldest out
/// first). Shared between the editor's threads; a bake uses its own.
pub struct BufferCache {
    inner: Mutex<CacheInner>,
    computed: AtomicUsize,
    generation: AtomicU64,
    limit: usize,
}

#[derive(Default)]
struct CacheInner {
    images: HashMap<u64, Arc<BufferImage>>,
    order: VecDeque<u64>,
    bytes: usize,
}

impl Default for BufferCache {
    fn default() -> Self {
        BufferCache::new()
    }
}

impl BufferCache {
    /// An empty cache holding up to 1 GiB of texels.
    pub fn new() -> BufferCache {
        BufferCache::with_limit(1 << 30)
    }

    /// An empty cache holding up to `bytes` of texels (the newest image is always kept).
    pub fn with_limit(bytes: usize) -> BufferCache {
        BufferCache {
            inner: Mutex::new(CacheInner::default()),
            computed: AtomicUsize::new(0),
            generation: AtomicU64::new(0),
            limit: bytes,
        }
    }

    /// The image stored under `key`.
    pub fn get(&self, key: u64) -> Option<Arc<BufferImage>> {
        self.inner.lock().ok()?.images.get(&key).cloned()
    }

    fn insert(&self, key: u64, image: Arc<BufferImage>) {
        let Ok(mut inner) = self.inner.lock() else { return };
        inner.bytes += image.bytes();
        if let Some(old) = inner.images.insert(key, image) {
            inner.bytes -= old.bytes();
        } else {
            inner.order.push_back(key);
        }
        while inner.bytes > self.limit && inner.order.len() > 1 {
            let Some(oldest) = inner.order.pop_front() else { break };
            if let Some(old) = inner.images.remove(&oldest) {
                inner.bytes -= old.bytes();
            }
        }
        self.generation.fetch_add(1, Ordering::Relaxed);
    }

    /// How many images have been computed (not found) through this cache: what the
    /// tests read to see that an unrelated edit recomputes nothing.
    pub fn computed(&self) -> usize {
        self.computed.load(Ordering::Relaxed)
    }

    /// Changes whenever an image is added, so a reader knows to look again.
    pub fn generation(&self) -> u64 {
        self.generation.load(Ordering::Relaxed)
    }
}

/// What buffer computation needs from its caller.
pub struct BufferEnv<'a> {
    /// Where images are looked up and stored.
    pub cache: &'a BufferCache,
    /// The folder that relative paths (example images) are read from: the graph file's.
    pub base_dir: Option<PathBuf>,
    /// Caps every buffer's resolution (quick previews, tests); `u32::MAX` for none.
    pub max_resolution: u32,
    /// Caps every iteration count (simulation steps); `u32::MAX` for none.
    pub max_iterations: u32,
    /// Polled during long computations; `true` abandons them.
    pub cancel: &'a (dyn Fn() -> bool + Sync),
    /// Told which node is being computed and how far along it is, in `[0, 1]`.
    pub progress: &'a (dyn Fn(&str, f32) + Sync),
    /// A GPU (or anything else) that nodes with a compute-shader twin (reaction-diffusion)
    /// may run on; `None` computes everything on the CPU (the reference).
    pub gpu: Option<&'a dyn BufferAccelerator>,
}

/// A stencil computation for a [`BufferAccelerator`]: a compute shader run `steps` times
/// over a `size x size` grid in workgroups of 8 x 8. Bindings of group 0: 0 the uniform
/// words `uniform`, then one read-only storage buffer per plane of `fixed`, one per plane
/// of the state (read), and one per plane of the state again (written); the state
/// ping-pongs between the two sets.
pub struct Stencil<'a> {
    /// The WGSL module.
    pub source: &'a str,
    /// Its entry point.
    pub entry: &'a str,
    /// The uniform words.
    pub uniform: &'a [u32],
    /// Planes read by every step.
    pub fixed: &'a [&'a [f32]],
    /// Side of the grid.
    pub size: u32,
    /// How many steps.
    pub steps: u32,
}

/// What runs a buffer node's compute-shader twin: the core defines it and knows no GPU;
/// `patina-gpu`'s device implements it, and a caller lends one through
/// [`BufferEnv::with_gpu`].
pub trait BufferAccelerator: Sync {
    /// Runs `stencil` from `state` and returns the final state, or `Ok(None)` if `cancel`
    /// (polled between submissions) said so; `progress` hears how far along it is. On an
    /// `Err` the caller computes on the CPU.
    fn iterate(
        &self,
        stencil: &Stencil<'_>,
        state: Vec<Vec<f32>>,
        progress: &dyn Fn(f32),
        cancel: &dyn Fn() -> bool,
    ) -> Result<Option<Vec<Vec<f32>>>, AcceleratorError>;
}

/// Why an accelerator could not run a stencil (the caller then computes on the CPU): the
/// accelerator's own error, which the core cannot name.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct AcceleratorError(pub Box<dyn std::error::Error + Send + Sync>);

impl<'a> BufferEnv<'a> {
    /// Full resolution, no base folder, no progress, never cancelled.
    pub fn new(cache: &'a BufferCache) -> BufferEnv<'a> {
        BufferEnv {
            cache,
            base_dir: None,
            max_resolution: u32::MAX,
            max_iterations: u32::MAX,
            cancel: &|| false,
            progress: &|_, _| {},
            gpu: None,
        }
    }

    /// This environment letting nodes with a compute-shader twin run on `gpu`.
    pub fn with_gpu(mut self, gpu: Option<&'a dyn BufferAccelerator>) -> BufferEnv<'a> {
        self.gpu = gpu;
        self
    }

    /// This environment reading relative paths from `dir`.
    pub fn with_base_dir(mut self, dir: Option<&Path>) -> BufferEnv<'a> {
        self.base_dir = dir.map(Path::to_path_buf);
        self
    }

    /// This environment with resolution and iteration caps.
    pub fn with_limits(mut self, resolution: u32, iterations: u32) -> BufferEnv<'a> {
        self.max_resolution = resolution;
        self.max_iterations = iterations;
        self
    }
}

/// Why [`Program::prepare_buffers`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    /// The caller's `cancel` said so.
    #[error("buffer computation was cancelled")]
    Cancelled,
    /// Some buffers could not be computed (each diagnostic names its node); the others were.
    #[error("{}", .0.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n"))]
    Failed(Vec<Diagnostic>),
}

impl Program {
    /// Whether any node of the program is a buffer node.
    pub fn has_buffers(&self) -> bool {
        self.nodes.iter().any(|n| n.def.buffer.is_some())
    }

    /// Computes (or finds in the cache) the image of every buffer node, or only of those
    /// upstream of node `root`. A node that fails keeps no image (it reads as zero) and
    /// is reported; the others are still computed.
    pub fn prepare_buffers(&mut self, env: &BufferEnv<'_>, root: Option<usize>) -> Result<(), PrepareError> {
        let wanted = match root {
            Some(r) => ancestors(self, r),
            None => vec![true; self.nodes.len()],
        };
        let keys = signatures(self, env);
        let mut failed = Vec::new();
        let mut broken = vec![false; self.nodes.len()];
        for i in 0..self.nodes.len() {
            let node = &self.nodes[i];
            // A node downstream of a failed buffer is not computed from zeros.
            broken[i] = node.inputs.iter().any(|b| matches!(b, Binding::Wire { node, .. } if broken[*node]));
            let Some(compute) = node.def.buffer else { continue };
            if !wanted[i] || broken[i] {
                continue;
            }
            if let Some(image) = env.cache.get(keys[i]) {
                self.buffers[i] = Some(image);
                continue;
            }
            if (env.cancel)() {
                return Err(PrepareError::Cancelled);
            }
            (env.progress)(&node.id, 0.0);
            let size = resolution(node, env);
            let params = Params::of(self, node);
            let mut job = BufferJob { params, program: self, node, env, size };
            let result = compute(&mut job);
            if (env.cancel)() {
                return Err(PrepareError::Cancelled);
            }
            match result {
                Ok(image) => {
                    let expected: usize = node.output_types.iter().map(|t| t.channels()).sum();
                    debug_assert_eq!(image.channels, expected, "`{}` computed the wrong channel count", node.def.id);
                    let image = Arc::new(image);
                    env.cache.computed.fetch_add(1, Ordering::Relaxed);
                    env.cache.insert(keys[i], image.clone());
                    self.buffers[i] = Some(image);
                    (env.progress)(&self.nodes[i].id, 1.0);
                }
                Err(e) => {
                    broken[i] = true;
                    failed.push(Diagnostic::error(&node.id, e.to_string()));
                }
            }
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(PrepareError::Failed(failed))
        }
    }

    /// Fills in the images the cache already holds, computing nothing (what a UI thread
    /// does while a worker computes the rest). Returns whether every buffer was found.
    pub fn attach_cached_buffers(&mut self, env: &BufferEnv<'_>) -> bool {
        let keys = signatures(self, env);
        let mut all = true;
        for i in 0..self.nodes.len() {
            if self.nodes[i].def.buffer.is_some() {
                self.buffers[i] = env.cache.get(keys[i]);
                all &= self.buffers[i].is_some();
            }
        }
        all
    }
}

/// Nodes upstream of `root` through any wire (itself included).
fn ancestors(program: &Program, root: usize) -> Vec<bool> {
    let mut seen = vec![false; program.nodes.len()];
    seen[root] = true;
    for i in (0..=root).rev() {
        if seen[i] {
            for b in &program.nodes[i].inputs {
                if let Binding::Wire { node, .. } = b {
                    seen[*node] = true;
                }
            }
        }
    }
    seen
}

/// The effective side of node `node`'s image: its `resolution` parameter, capped.
fn resolution(node: &CompiledNode, env: &BufferEnv<'_>) -> usize {
    let asked = match node.param("resolution") {
        Some(ParamVal::Int(r)) => *r as u32,
        _ => 256,
    };
    asked.clamp(1, env.max_resolution.max(1)) as usize
}

/// A hash of everything node `i`'s value depends on, for every node: its type, its
/// parameters (a path also by the file's size and modification time), its inputs'
/// hashes, the seed offset and the caps. (Not whether a GPU computed it: a cache is used
/// either with a GPU or without one; see `editor::render`.) Stable within a run (not written anywhere).
fn signatures(program: &Program, env: &BufferEnv<'_>) -> Vec<u64> {
    let mut keys: Vec<u64> = Vec::with_capacity(program.nodes.len());
    for node in &program.nodes {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        node.def.id.hash(&mut h);
        program.seed_offset.hash(&mut h);
        if node.def.buffer.is_some() {
            (env.max_resolution, env.max_iterations).hash(&mut h);
        }
        for (p, def) in node.params.iter().zip(node.def.params) {
            hash_param(p, &mut h);
            if let (ParamVal::Text(t), ParamKind::Path { .. }) = (p, &def.kind) {
                if t.starts_with(EMBEDDED_PREFIX) {
                    continue;
                }
                let path = resolve_path(env.base_dir.as_deref(), t);
                path.hash(&mut h);
                if let Ok(meta) = std::fs::metadata(&path) {
                    meta.len().hash(&mut h);
                    meta.modified().ok().hash(&mut h);
                }
            }
        }
        for (b, ty) in node.inputs.iter().zip(&node.input_types) {
            (*ty as u8).hash(&mut h);
            match b {
                Binding::Wire { node, output } => (0u8, keys[*node], *output).hash(&mut h),
                Binding::Constant(lane) => (1u8, lane.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).hash(&mut h),
                Binding::Builtin => 2u8.hash(&mut h),
            }
        }
        keys.push(h.finish());
    }
    keys
}

fn hash_param(p: &ParamVal, h: &mut impl Hasher) {
    match p {
        ParamVal::Float(f) => (0u8, f.to_bits()).hash(h),
        ParamVal::Int(i) => (1u8, *i).hash(h),
        ParamVal::Bool(b) => (2u8, *b).hash(h),
        ParamVal::Enum(k) => (3u8, *k).hash(h),
        ParamVal::Color(c) => (4u8, c.map(f32::to_bits)).hash(h),
        ParamVal::Vec3(v) => (5u8, v.map(f32::to_bits)).hash(h),
        ParamVal::Rotation { degrees, .. } => (7u8, degrees.map(f32::to_bits)).hash(h),
        ParamVal::Ramp(stops) => {
            6u8.hash(h);
            for (pos, c) in stops {
                (pos.to_bits(), c.map(f32::to_bits)).hash(h);
            }
        }
        ParamVal::Text(t) => (7u8, t).hash(h),
    }
}

/// How a file embedded in a path parameter starts (the rest is the PNG file in base64), so
/// that a graph file can carry its example image with it.
pub const EMBEDDED_PREFIX: &str = "data:image/png;base64,";

/// `bytes` (a PNG file) as an embedded path parameter value.
pub fn embed(bytes: &[u8]) -> String {
    use base64::Engine as _;
    format!("{EMBEDDED_PREFIX}{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// Decodes the image a path parameter holds: the file itself when `text` embeds it (see
/// [`embed`]), else the file at `path` (`text` resolved). The error says what is wrong
/// with the image; callers say which one it is.
pub fn read_image(text: &str, path: &Path) -> Result<image::DynamicImage, ImageReadError> {
    match text.strip_prefix(EMBEDDED_PREFIX) {
        Some(data) => {
            use base64::Engine as _;
            let bytes = base64::engine::general_purpose::STANDARD.decode(data.trim())?;
            Ok(image::load_from_memory(&bytes)?)
        }
        None => Ok(image::ImageReader::open(path)?.with_guessed_format()?.decode()?),
    }
}

/// Why [`read_image`] cannot decode an image.
#[derive(Debug, thiserror::Error)]
pub enum ImageReadError {
    /// An embedded image whose text is not base64.
    #[error("the embedded image is not valid base64: {0}")]
    Base64(#[from] base64::DecodeError),
    /// The file cannot be read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The bytes are not an image the decoder knows.
    #[error("{0}")]
    Decode(#[from] image::ImageError),
}

/// Why a buffer node's image could not be computed: a diagnostic on the node, which then
/// reads as zero.
#[derive(Debug, thiserror::Error)]
pub enum BufferError {
    /// The caller cancelled the computation.
    #[error("cancelled")]
    Cancelled,
    /// A file the node's parameters name cannot be used.
    #[error("cannot read {what}: {source}")]
    Read {
        /// Which file, for people (`image `bricks.png` (/home/me/bricks.png)`).
        what: String,
        /// What is wrong with it.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An image larger or smaller than the node takes.
    #[error("image `{text}` is {width} x {height} pixels; images may be 1 to {cap} on a side")]
    ImageSize {
        /// The parameter's text.
        text: String,
        /// Its width in pixels.
        width: usize,
        /// Its height in pixels.
        height: usize,
        /// The largest side allowed.
        cap: usize,
    },
}

impl BufferError {
    /// A [`BufferError::Read`] of the file that path parameter text `text` names (at
    /// `path`): `the embedded {noun}` or `{noun} `text` (path)`.
    pub fn read(noun: &str, text: &str, path: &Path, source: impl std::error::Error + Send + Sync + 'static) -> Self {
        let what = match text.starts_with(EMBEDDED_PREFIX) {
            true => format!("the embedded {noun}"),
            false => format!("{noun} `{text}` ({})", path.display()),
        };
        BufferError::Read { what, source: Box::new(source) }
    }
}

/// `text` read relative to `base` (unless absolute).
pub fn resolve_path(base: Option<&Path>, text: &str) -> PathBuf {
    let path = Path::new(text);
    match base {
        Some(dir) if path.is_relative() => dir.join(path),
        _ => path.to_path_buf(),
    }
}

/// One buffer node's computation: what its [`crate::node::BufferFn`] reads. Its
/// parameters are read through [`Params`] (`job.float("radius")`).
pub struct BufferJob<'a> {
    params: Params<'a>,
    program: &'a Program,
    node: &'a CompiledNode,
    env: &'a BufferEnv<'a>,
    size: usize,
}

impl<'a> std::ops::Deref for BufferJob<'a> {
    type Target = Params<'a>;

    fn deref(&self) -> &Params<'a> {
        &self.params
    }
}

impl<'a> BufferJob<'a> {
    /// The side of the image to compute, in texels.
    pub fn size(&self) -> usize {
        self.size
    }

    /// The largest side the environment lets a buffer have (quick previews, tests cap it).
    pub fn max_resolution(&self) -> usize {
        self.env.max_resolution.max(1) as usize
    }

    /// An iteration count parameter, capped by the environment.
    pub fn iterations(&self, name: &str) -> u32 {
        (self.int(name).max(0) as u32).min(self.env.max_iterations)
    }

    /// A path parameter as written, and where it points (relative to the graph's folder).
    pub fn path(&self, name: &str) -> (&'a str, PathBuf) {
        let text = self.params.text(name);
        (text, resolve_path(self.env.base_dir.as_deref(), text))
    }

    /// Whether a wire feeds input `name`.
    pub fn is_connected(&self, name: &str) -> bool {
        let i = self.node.def.input_index(name).expect("declared input");
        matches!(self.node.inputs[i], Binding::Wire { .. })
    }

    /// Input `name` evaluated at every texel centre of the `size x size` grid over the unit
    /// square (`p = ((x + 0.5) / size, (y + 0.5) / size, 0)`, flat normal), row-major.
    pub fn raster(&self, name: &str) -> Value {
        let size = self.size;
        let i = self.node.def.input_index(name).expect("declared input");
        let ty = self.node.input_types[i];
        let n = size * size;
        match &self.node.inputs[i] {
            Binding::Wire { node, output } => {
                let rows: Vec<Value> = (0..size)
                    .into_par_iter()
                    .map(|y| {
                        let v = (y as f32 + 0.5) / size as f32;
                        let u: Vec<f32> = (0..size).map(|x| (x as f32 + 0.5) / size as f32).collect();
                        let mut row = Value::zeros(ty, size);
                        for (k, chunk) in u.chunks(MAX_LANES).enumerate() {
                            // A cancelled computation's image is dropped: stop within a batch.
                            if self.cancelled() {
                                break;
                            }
                            let batch = Batch::flat(chunk.to_vec(), vec![v; chunk.len()]);
                            let value = self.program.eval_node(*node, &batch).swap_remove(*output).convert(ty);
                            for c in 0..ty.channels() {
                                row.channel_mut(c)[k * MAX_LANES..k * MAX_LANES + chunk.len()]
                                    .copy_from_slice(value.channel(c));
                            }
                        }
                        row
                    })
                    .collect();
                let mut out = Value::zeros(ty, n);
                for (y, row) in rows.iter().enumerate() {
                    for c in 0..ty.channels() {
                        out.channel_mut(c)[y * size..(y + 1) * size].copy_from_slice(row.channel(c));
                    }
                }
                out
            }
            Binding::Constant(lane) => Value::splat(ty, n, lane),
            Binding::Builtin => Value::zeros(ty, n),
        }
    }

    /// Reports progress in `[0, 1]`.
    pub fn progress(&self, fraction: f32) {
        (self.env.progress)(&self.node.id, fraction);
    }

    /// Whether the caller wants the computation abandoned (its result is then dropped).
    pub fn cancelled(&self) -> bool {
        (self.env.cancel)()
    }

    /// The GPU the caller lets this computation use, if any.
    pub fn gpu(&self) -> Option<&'a dyn BufferAccelerator> {
        self.env.gpu
    }
}
