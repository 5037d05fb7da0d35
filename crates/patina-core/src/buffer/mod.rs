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

mod cache;
mod env;
mod files;
mod job;
pub mod size;
mod stored;

pub use cache::BufferCache;
pub use env::{AcceleratorError, BufferAccelerator, BufferEnv, Stencil, DEFAULT_OUTPUT};
pub use files::{embed, embedded_bytes, read_image, resolve_path, BufferError, ImageReadError, EMBEDDED_PREFIX};
pub use job::BufferJob;
pub use size::{
    bytes, default_memory_limit, node_side, Footprint, MemoryError, NodeFootprint, Resolution, MAX_RESOLUTION,
    MIN_RESOLUTION,
};
pub use stored::{Levels, PlaneUser, Stored};

use crate::diagnostic::Diagnostic;
use crate::eval::{Eval, Params};
use crate::ir::{Binding, ParamVal, Program};
use crate::kernels::{floor_i, lerp, wrap};
use crate::node::ParamKind;
use crate::value::Value;
use std::hash::{Hash, Hasher};
use std::sync::atomic::Ordering;
use std::sync::Arc;

/// The WGSL template of every buffer node: its outputs read from its image.
pub const SAMPLE_WGSL: &str = include_str!("../../../../shaders/nodes/buffer.wgsl");

/// A computed buffer: `channels` square planes of `size x size` texels, row-major, one
/// after the other. The channels are the node's outputs' channels in declaration order.
#[derive(Clone, PartialEq)]
pub struct BufferImage {
    /// Side in texels.
    pub size: usize,
    /// Number of planes.
    pub channels: usize,
    /// `channels * size * size` values, plane after plane (empty when `stored` holds them).
    pub data: Vec<f32>,
    /// Whether the image is periodic: sampling wraps around its edges (tileable results),
    /// or else clamps to the edge texels.
    pub wrap: bool,
    /// The image node's picture as its file stores it, decoded texel by texel as it is
    /// read (its five planes are not kept as `f32`).
    pub stored: Option<Stored>,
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
        BufferImage::from_planes(size, channels, crate::kernels::plane::zeroed(size * size * channels))
    }

    /// A periodic image of `channels` planes held in `data`, one after the other.
    pub fn from_planes(size: usize, channels: usize, data: Vec<f32>) -> BufferImage {
        debug_assert_eq!(data.len(), size * size * channels);
        BufferImage { size, channels, data, wrap: true, stored: None }
    }

    /// A periodic image of the image node's five planes read from `stored`, `size` a side.
    pub fn from_stored(size: usize, stored: Stored) -> BufferImage {
        debug_assert_eq!(stored.texels(), size * size);
        BufferImage { size, channels: 5, data: Vec::new(), wrap: true, stored: Some(stored) }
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
        let mut data = crate::kernels::plane::with_capacity(size * size * channels);
        for v in values {
            for c in 0..v.ty().channels() {
                data.extend_from_slice(v.channel(c));
            }
        }
        BufferImage::from_planes(size, channels, data)
    }

    /// Plane `c` of an image computed as planes (not a [`Stored`] picture).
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
        self.data.len() * 4 + self.stored.as_ref().map_or(0, Stored::bytes)
    }

    /// Every plane as `f32`, one after the other (a stored picture decoded).
    pub fn planes(&self) -> std::borrow::Cow<'_, [f32]> {
        match &self.stored {
            Some(stored) => std::borrow::Cow::Owned(stored.planes()),
            None => std::borrow::Cow::Borrowed(&self.data),
        }
    }

    /// Values in all planes.
    pub fn len(&self) -> usize {
        self.channels * self.size * self.size
    }

    /// Whether the image has no texels.
    pub fn is_empty(&self) -> bool {
        self.size == 0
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
        self.read_with(&|k| plane[k])
    }

    #[inline(always)]
    fn read_with(&self, texel: &impl Fn(usize) -> f32) -> f32 {
        let a = lerp(texel(self.row0 + self.x0), texel(self.row0 + self.x1), self.tx);
        let b = lerp(texel(self.row1 + self.x0), texel(self.row1 + self.x1), self.tx);
        lerp(a, b, self.ty)
    }
}

/// Plane reads of a [`Stored`] picture, lane `i` at `tap(i)`.
struct ReadTaps<'a, T> {
    tap: &'a T,
    out: &'a mut [f32],
}

impl<T: Fn(usize) -> Taps> PlaneUser<()> for ReadTaps<'_, T> {
    #[inline(always)]
    fn run(self, texel: impl Fn(usize) -> f32) {
        for (i, v) in self.out.iter_mut().enumerate() {
            *v = (self.tap)(i).read_with(&texel);
        }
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
    let (size, wrap) = (image.size, image.wrap);
    let (xs, ys) = (&batch.p[0][..batch.len()], &batch.p[1][..batch.len()]);
    if let Some(first) = texel_run(size, wrap, xs, ys) {
        return read_run(call, image, first);
    }
    let read = (0..call.outputs()).filter(|&o| call.wants(o)).map(|o| call.output_type(o).channels()).sum::<usize>();
    if read <= 1 {
        // One plane read (a mask, a height): each lane's taps as it is read.
        return read_planes(call, image, |i| Taps::at(size, wrap, xs[i], ys[i]));
    }
    let mut taps = [Taps { row0: 0, row1: 0, x0: 0, x1: 0, tx: 0.0, ty: 0.0 }; crate::value::MAX_LANES];
    for ((t, &x), &y) in taps.iter_mut().zip(xs).zip(ys) {
        *t = Taps::at(size, wrap, x, y);
    }
    read_planes(call, image, |i| taps[i]);
}

/// The first lane's taps when the lanes are the texel centres of one row, one texel
/// after the other (a flat bake at the image's own size): every weight is zero.
fn texel_run(size: usize, wrap: bool, xs: &[f32], ys: &[f32]) -> Option<Taps> {
    let (&x, &y) = (xs.first()?, ys.first()?);
    let first = Taps::at(size, wrap, x, y);
    // As `Taps::at` computes them: the first lane's texel, not wrapped nor clamped.
    let fx = x * size as f32 - 0.5;
    if first.tx != 0.0 || first.ty != 0.0 || fx != first.x0 as f32 || first.x0 + xs.len() > size {
        return None;
    }
    // Then lane `i` has the same row, and column `x0 + i` with no weight, when its point
    // is `i` texels on exactly (whole numbers below 2^24 are exact in f32). No early
    // exit: the test runs in SIMD.
    let mut on_run = true;
    for (i, (&x, &y)) in xs.iter().zip(ys).enumerate() {
        on_run &= (x * size as f32 - 0.5 == fx + i as f32) & (y == ys[0]);
    }
    on_run.then_some(first)
}

/// [`read_planes`] for a [`texel_run`] starting at `first`: a stored picture whose
/// texels are exact at centres reads one texel a lane; anything else takes the four taps
/// of each lane as [`Taps::at`] would give them (the same bits either way).
fn read_run(call: &mut Eval<'_>, image: &BufferImage, first: Taps) {
    let (size, wrap) = (image.size, image.wrap);
    let last = if wrap { 0 } else { size - 1 };
    let tap = |i: usize| {
        let x0 = first.x0 + i;
        Taps { x0, x1: if x0 + 1 < size { x0 + 1 } else { last }, ..first }
    };
    let mut plane = 0;
    for o in 0..call.outputs() {
        let channels = call.output_type(o).channels();
        if call.wants(o) && plane + channels <= image.channels {
            let out = call.out_to_fill(o);
            for c in 0..channels {
                let out = out.channel_mut(c);
                match &image.stored {
                    Some(stored) if stored.exact_at_centres() => {
                        stored.with_plane(plane + c, ReadRun { start: first.row0 + first.x0, out })
                    }
                    Some(stored) => stored.with_plane(plane + c, ReadTaps { tap: &tap, out }),
                    None => lerp_run(image.plane(plane + c), size, first, out, &tap),
                }
            }
        }
        plane += channels;
    }
}

/// The bilinear samples of a [`texel_run`] starting at `first` in a plane of `size`
/// texels a row: the lanes whose right-hand neighbour is the next texel in memory
/// together (in SIMD), the one at the last column, if any, by its own taps `tap(i)`.
#[inline(always)]
fn lerp_run(texels: &[f32], size: usize, first: Taps, out: &mut [f32], tap: &impl Fn(usize) -> Taps) {
    let n = out.len();
    let inner = if first.x0 + n < size { n } else { n - 1 };
    let (x, tx, ty) = (first.x0, first.tx, first.ty);
    let (a0, a1) = (&texels[first.row0 + x..][..inner], &texels[first.row0 + x + 1..][..inner]);
    let (b0, b1) = (&texels[first.row1 + x..][..inner], &texels[first.row1 + x + 1..][..inner]);
    for ((((o, &a0), &a1), &b0), &b1) in out[..inner].iter_mut().zip(a0).zip(a1).zip(b0).zip(b1) {
        *o = lerp(lerp(a0, a1, tx), lerp(b0, b1, tx), ty);
    }
    for (i, o) in out.iter_mut().enumerate().skip(inner) {
        *o = tap(i).read(texels);
    }
}

/// Plane reads of a [`Stored`] picture, lane `i` at texel `start + i`.
struct ReadRun<'a> {
    start: usize,
    out: &'a mut [f32],
}

impl PlaneUser<()> for ReadRun<'_> {
    #[inline(always)]
    fn run(self, texel: impl Fn(usize) -> f32) {
        for (i, v) in self.out.iter_mut().enumerate() {
            *v = texel(self.start + i);
        }
    }
}

/// Writes the wanted outputs of a buffer node from `image`, lane `i` read at `tap(i)`.
#[inline(always)]
fn read_planes(call: &mut Eval<'_>, image: &BufferImage, tap: impl Fn(usize) -> Taps) {
    let mut plane = 0;
    for o in 0..call.outputs() {
        let channels = call.output_type(o).channels();
        if call.wants(o) && plane + channels <= image.channels {
            let out = call.out_to_fill(o);
            for c in 0..channels {
                let out = out.channel_mut(c);
                match &image.stored {
                    Some(stored) => stored.with_plane(plane + c, ReadTaps { tap: &tap, out }),
                    None => {
                        let texels = image.plane(plane + c);
                        for (i, v) in out.iter_mut().enumerate() {
                            *v = tap(i).read(texels);
                        }
                    }
                }
            }
        }
        plane += channels;
    }
}

/// The images of every computed buffer of `program`, one after the other in node order,
/// as the GPU reads them (never empty: wgpu refuses zero-sized bindings).
pub fn atlas(program: &Program) -> Vec<f32> {
    let mut data = Vec::new();
    for image in program.buffers.iter().flatten() {
        data.extend_from_slice(&image.planes());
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
                next = next.saturating_add(image.len() as u32);
                [at, image.size as u32, image.wrap as u32]
            }
            None => [0, 0, 0],
        })
        .collect()
}

/// Why [`Program::prepare_buffers`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    /// The caller's `cancel` said so.
    #[error("buffer computation was cancelled")]
    Cancelled,
    /// The images would need more memory than the caller allows; nothing was computed.
    #[error(transparent)]
    Memory(#[from] MemoryError),
    /// Some buffers could not be computed (each diagnostic names its node); the others were.
    #[error("{}", .0.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n"))]
    Failed(Vec<Diagnostic>),
}

impl Program {
    /// Whether any node of the program is a buffer node.
    pub fn has_buffers(&self) -> bool {
        self.nodes.iter().any(|n| n.def.buffer.is_some())
    }

    /// What the images of the buffer nodes (upstream of node `root`, or all) cost in
    /// memory for an output `output` texels a side, before computing any.
    pub fn buffer_footprint(&self, output: u32, root: Option<usize>) -> Footprint {
        Footprint::of(self, &wanted(self, root), output, u32::MAX)
    }

    /// Computes (or finds in the cache) the image of every buffer node, or only of those
    /// upstream of node `root`. Refused, before any work, if the images would need more
    /// than `env.max_memory`. A node that fails keeps no image (it reads as zero) and
    /// is reported; the others are still computed.
    pub fn prepare_buffers(&mut self, env: &BufferEnv<'_>, root: Option<usize>) -> Result<(), PrepareError> {
        let wanted = wanted(self, root);
        Footprint::of(self, &wanted, env.output_size, env.max_resolution).check(env.max_memory)?;
        let keys = signatures(self, env, root);
        let to_compute: Vec<(usize, usize)> = (0..self.nodes.len())
            .filter(|&i| wanted[i] && self.nodes[i].def.buffer.is_some() && env.cache.get(keys[i]).is_none())
            .map(|i| (i, node_side(&self.nodes[i], env.output_size, env.max_resolution)))
            .collect();
        let shared = job::SharedRasters::plan(self, &to_compute);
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
            let size = node_side(node, env.output_size, env.max_resolution);
            let params = Params::of(self, node);
            let outputs = computed_outputs(self, env, root, i);
            let mut job = BufferJob { params, program: self, node, env, size, shared: &shared, outputs };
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
        let keys = signatures(self, env, None);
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

/// The outputs buffer node `i` computes ([`crate::ir::output_bit`]s): those wires read
/// when the environment asks for no more and `i` is not the root, else all.
fn computed_outputs(program: &Program, env: &BufferEnv<'_>, root: Option<usize>, i: usize) -> u64 {
    match env.read_outputs_only && root != Some(i) {
        true => program.read_outputs[i],
        false => u64::MAX,
    }
}

/// Nodes upstream of `root` (itself included), or all of them.
fn wanted(program: &Program, root: Option<usize>) -> Vec<bool> {
    match root {
        Some(r) => ancestors(program, r),
        None => vec![true; program.nodes.len()],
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

/// A hash of everything node `i`'s value depends on, for every node: its type, its
/// parameters (a path also by the file's size and modification time), its inputs'
/// hashes, the seed offset, the image's side, the iteration cap and the outputs it
/// computes. (Not whether a GPU computed it: a cache is used
/// either with a GPU or without one; see `editor::render`.) Stable within a run (not written anywhere).
fn signatures(program: &Program, env: &BufferEnv<'_>, root: Option<usize>) -> Vec<u64> {
    let mut keys: Vec<u64> = Vec::with_capacity(program.nodes.len());
    for (i, node) in program.nodes.iter().enumerate() {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        node.def.id.hash(&mut h);
        program.seed_offset.hash(&mut h);
        if node.def.buffer.is_some() {
            let side = node_side(node, env.output_size, env.max_resolution);
            (side, env.max_iterations, computed_outputs(program, env, root, i)).hash(&mut h);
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
        ParamVal::Resolution(r) => (8u8, r).hash(h),
    }
}
