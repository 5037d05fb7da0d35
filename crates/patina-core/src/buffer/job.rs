//! One buffer node's computation: its parameters, its size, its rasterised inputs.

use super::env::{BufferAccelerator, BufferEnv};
use super::files::resolve_path;
use crate::eval::{NodeOutputEval, Params};
use crate::ir::{Binding, CompiledNode, Program};
use crate::value::{Batch, Value, MAX_LANES};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Points per side a texel on a mask's edge is sampled at by [`BufferJob::coverage`].
pub const SUPERSAMPLE: usize = 6;

/// One buffer node's computation: what its [`crate::node::BufferFn`] reads. Its
/// parameters are read through [`Params`] (`job.float("radius")`).
pub struct BufferJob<'a> {
    pub(super) params: Params<'a>,
    pub(super) program: &'a Program,
    pub(super) node: &'a CompiledNode,
    pub(super) env: &'a BufferEnv<'a>,
    pub(super) size: usize,
    pub(super) shared: &'a SharedRasters,
    /// The outputs to compute ([`crate::ir::output_bit`]s; see [`BufferJob::wants`]).
    pub(super) outputs: u64,
}

/// Where several buffer nodes of one [`Program::prepare_buffers`] rasterise the same
/// output at the same size and type (a bevel and a flood fill of one mask), the raster
/// made for the first, kept until the last has taken it.
#[derive(Default)]
pub(super) struct SharedRasters {
    /// By (node, output, type, side): how many takers are still to come, and the raster.
    rasters: std::sync::Mutex<HashMap<RasterKey, Taken>>,
}

/// A shared raster's key: the node, its output, the type it is read as, the side.
type RasterKey = (usize, usize, u8, usize);
/// How many takers are still to come, and the raster once made.
type Taken = (usize, Option<Arc<Value>>);

impl SharedRasters {
    /// Counts the rasters `nodes` (about to be computed, each at its side) will take.
    pub(super) fn plan(program: &Program, nodes: &[(usize, usize)]) -> SharedRasters {
        let mut counts: HashMap<RasterKey, Taken> = HashMap::new();
        for &(i, side) in nodes {
            let node = &program.nodes[i];
            for ((b, def), ty) in node.inputs.iter().zip(node.def.inputs).zip(&node.input_types) {
                if let (Binding::Wire { node, output }, true) = (b, def.sampling.is_field()) {
                    counts.entry((*node, *output, *ty as u8, side)).or_default().0 += 1;
                }
            }
        }
        // Only what more than one node takes is kept.
        counts.retain(|_, (n, _)| *n > 1);
        SharedRasters { rasters: std::sync::Mutex::new(counts) }
    }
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

    /// Whether anything reads output `name`: a bake reads only the outputs wires take, and
    /// a node may leave the others' planes zero (never read) and skip computing them.
    pub fn wants(&self, name: &str) -> bool {
        let k = self.node.def.outputs.iter().position(|o| o.name == name).expect("declared output");
        self.outputs & crate::ir::output_bit(k) != 0
    }

    /// Whether a wire feeds input `name`.
    pub fn is_connected(&self, name: &str) -> bool {
        let i = self.node.def.input_index(name).expect("declared input");
        matches!(self.node.inputs[i], Binding::Wire { .. })
    }

    /// Input `name` evaluated at every texel centre of the `size x size` grid over the unit
    /// square (`p = ((x + 0.5) / size, (y + 0.5) / size, 0)`, flat normal), row-major.
    /// Two nodes that rasterise the same output at the same size share one raster.
    pub fn raster(&self, name: &str) -> Arc<Value> {
        let i = self.node.def.input_index(name).expect("declared input");
        let ty = self.node.input_types[i];
        let Binding::Wire { node, output } = self.node.inputs[i] else { return Arc::new(self.rasterise(i)) };
        let key = (node, output, ty as u8, self.size);
        let found = match self.shared.rasters.lock() {
            Ok(mut shared) => match shared.get_mut(&key) {
                Some((left, raster)) => {
                    *left = left.saturating_sub(1);
                    let found = raster.clone();
                    if *left == 0 {
                        shared.remove(&key);
                    }
                    found.map(Ok).unwrap_or(Err(true))
                }
                None => Err(false),
            },
            Err(_) => Err(false),
        };
        match found {
            Ok(raster) => raster,
            Err(keep) => {
                let raster = Arc::new(self.rasterise(i));
                if keep {
                    if let Ok(mut shared) = self.shared.rasters.lock() {
                        if let Some((_, slot)) = shared.get_mut(&key) {
                            *slot = Some(raster.clone());
                        }
                    }
                }
                raster
            }
        }
    }

    /// Input `i` evaluated at every texel centre (see [`BufferJob::raster`]).
    fn rasterise(&self, i: usize) -> Value {
        let size = self.size;
        let ty = self.node.input_types[i];
        let n = size * size;
        let (node, output) = match &self.node.inputs[i] {
            Binding::Wire { node, output } => (*node, *output),
            Binding::Constant(lane) => return Value::splat(ty, n, lane),
            Binding::Builtin => return Value::zeros(ty, n),
        };
        let mut out = Value::zeros(ty, n);
        let u: Vec<f32> = (0..size).map(|x| (x as f32 + 0.5) / size as f32).collect();
        // Each channel's plane cut into rows, written in place by the row's thread.
        let mut planes: Vec<std::slice::ChunksMut<'_, f32>> =
            out.channels_mut().into_iter().map(|c| c.chunks_mut(size)).collect();
        let rows: Vec<Vec<&mut [f32]>> =
            (0..size).map(|_| planes.iter_mut().filter_map(|p| p.next()).collect()).collect();
        // Per thread: the evaluation and one batch per chunk of a row (`v` rewritten).
        let init = || {
            let batches: Vec<Batch> =
                u.chunks(MAX_LANES).map(|u| Batch::flat(u.to_vec(), vec![0.0; u.len()])).collect();
            (NodeOutputEval::new(self.program, node, output), batches)
        };
        rows.into_par_iter().enumerate().for_each_init(init, |(eval, batches), (y, mut row)| {
            let v = (y as f32 + 0.5) / size as f32;
            for (k, batch) in batches.iter_mut().enumerate() {
                // A cancelled computation's image is dropped: stop within a batch.
                if self.cancelled() {
                    break;
                }
                batch.p[1].fill(v);
                batch.uv[1].fill(v);
                let value = eval.run(batch);
                let converted;
                let value = match value.ty() == ty {
                    true => value,
                    false => {
                        converted = value.convert(ty);
                        &converted
                    }
                };
                for (c, plane) in row.iter_mut().enumerate() {
                    plane[k * MAX_LANES..k * MAX_LANES + batch.len()].copy_from_slice(value.channel(c));
                }
            }
        });
        out
    }

    /// Scalar input `name` as the coverage of the region where it is at least 0.5: 1 for
    /// a texel wholly inside, 0 wholly outside, and for a texel the 0.5 crossing runs
    /// through (one of its eight neighbours lies on the other side) the fraction of
    /// `SUPERSAMPLE^2` points across it that are inside. So a hard-edged shape's edge is
    /// known to a fraction of a texel, at any size.
    /// `periodic`: the neighbours of an edge texel wrap around the image (else clamp).
    pub fn coverage(&self, name: &str, periodic: bool) -> Vec<f32> {
        let size = self.size;
        let mask = self.raster(name);
        let m = mask.channel(0);
        let i = self.node.def.input_index(name).expect("declared input");
        let n = size as isize;
        let edge = |i: isize| crate::kernels::image::edge(i, n, periodic);
        let mut out = crate::kernels::plane::zeroed(size * size);
        out.par_chunks_mut(size).enumerate().for_each_init(
            || (vec![0u8; 3 * (size + 2)], Vec::new()),
            |(sides, edges), (y, row)| {
                for (o, &v) in row.iter_mut().zip(&m[y * size..(y + 1) * size]) {
                    *o = (v >= 0.5) as u8 as f32;
                }
                let Binding::Wire { node, output } = self.node.inputs[i] else { return };
                // The three rows around this one, each side of 0.5 (1 inside), with the texel past
                // each end (wrapped or clamped).
                for (side, dy) in sides.chunks_exact_mut(size + 2).zip(-1..=1) {
                    let line = &m[edge(y as isize + dy) * size..][..size];
                    for (s, &v) in side[1..=size].iter_mut().zip(line) {
                        *s = (v >= 0.5) as u8;
                    }
                    side[0] = (line[edge(-1)] >= 0.5) as u8;
                    side[size + 1] = (line[edge(n)] >= 0.5) as u8;
                }
                // A texel is on an edge unless its 3 x 3 neighbours are all inside (9) or all
                // outside (0).
                let (above, rest) = sides.split_at(size + 2);
                let (here, below) = rest.split_at(size + 2);
                edges.clear();
                edges.extend((0..size).filter(|&x| {
                    let count: u8 = [above, here, below].iter().map(|r| r[x] + r[x + 1] + r[x + 2]).sum();
                    count != 0 && count != 9
                }));
                if edges.is_empty() || self.cancelled() {
                    return;
                }
                let k = SUPERSAMPLE;
                let (mut px, mut py) = (Vec::new(), Vec::new());
                for &x in edges.iter() {
                    for j in 0..k * k {
                        px.push((x as f32 + ((j % k) as f32 + 0.5) / k as f32) / size as f32);
                        py.push((y as f32 + ((j / k) as f32 + 0.5) / k as f32) / size as f32);
                    }
                }
                let mut inside = Vec::with_capacity(px.len());
                let mut eval = NodeOutputEval::new(self.program, node, output);
                for (xs, ys) in px.chunks(MAX_LANES).zip(py.chunks(MAX_LANES)) {
                    let value = eval.run(&Batch::flat(xs.to_vec(), ys.to_vec()));
                    inside.extend(value.channel(0).iter().map(|&v| (v >= 0.5) as u32));
                }
                for (&x, points) in edges.iter().zip(inside.chunks(k * k)) {
                    row[x] = points.iter().sum::<u32>() as f32 / (k * k) as f32;
                }
            },
        );
        out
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
