//! What buffer computation needs from its caller: the cache, caps, cancellation,
//! progress and an optional accelerator.

use super::cache::BufferCache;
use std::path::{Path, PathBuf};

/// The output side a [`BufferEnv::new`] sizes relative buffers for (tests, benchmarks);
/// bakes and previews say their own.
pub const DEFAULT_OUTPUT: u32 = 512;

/// What buffer computation needs from its caller.
pub struct BufferEnv<'a> {
    /// Where images are looked up and stored.
    pub cache: &'a BufferCache,
    /// The folder that relative paths (example images) are read from: the graph file's.
    pub base_dir: Option<PathBuf>,
    /// The side of what the buffers feed (a bake's larger side, a preview's): what
    /// relative resolutions are factors of.
    pub output_size: u32,
    /// Caps every buffer's resolution (quick previews, tests); `u32::MAX` for none.
    pub max_resolution: u32,
    /// The most bytes the images may take at once; more is refused before any work.
    pub max_memory: u64,
    /// Caps every iteration count (simulation steps); `u32::MAX` for none.
    pub max_iterations: u32,
    /// Polled during long computations; `true` abandons them.
    pub cancel: &'a (dyn Fn() -> bool + Sync),
    /// Told which node is being computed and how far along it is, in `[0, 1]`.
    pub progress: &'a (dyn Fn(&str, f32) + Sync),
    /// A GPU (or anything else) that nodes with a compute-shader twin (reaction-diffusion)
    /// may run on; `None` computes everything on the CPU (the reference).
    pub gpu: Option<&'a dyn BufferAccelerator>,
    /// Whether a buffer node computes only the outputs some wire reads (a bake, which
    /// reads nothing else), or all of them (the editor, whose thumbnails show every
    /// output). The node given to [`crate::ir::Program::prepare_buffers`] as its root
    /// computes all of its outputs either way.
    pub read_outputs_only: bool,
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
    /// Relative sizes for a 512 output, no cap, no memory limit, no base folder, no progress, never cancelled.
    pub fn new(cache: &'a BufferCache) -> BufferEnv<'a> {
        BufferEnv {
            cache,
            base_dir: None,
            output_size: DEFAULT_OUTPUT,
            max_resolution: u32::MAX,
            max_memory: u64::MAX,
            max_iterations: u32::MAX,
            cancel: &|| false,
            progress: &|_, _| {},
            gpu: None,
            read_outputs_only: false,
        }
    }

    /// This environment, with buffer nodes computing only the outputs wires read (see
    /// [`BufferEnv::read_outputs_only`]).
    pub fn reading_wired_outputs_only(mut self) -> BufferEnv<'a> {
        self.read_outputs_only = true;
        self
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

    /// This environment sizing relative buffers for an output `side` texels a side.
    pub fn with_output_size(mut self, side: u32) -> BufferEnv<'a> {
        self.output_size = side.max(1);
        self
    }

    /// This environment refusing buffers that need more than `bytes` of memory.
    pub fn with_max_memory(mut self, bytes: u64) -> BufferEnv<'a> {
        self.max_memory = bytes;
        self
    }

    /// This environment with resolution and iteration caps.
    pub fn with_limits(mut self, resolution: u32, iterations: u32) -> BufferEnv<'a> {
        self.max_resolution = resolution;
        self.max_iterations = iterations;
        self
    }
}
