//! The maps made of many short rays (ambient occlusion, curvature), traced a tile of
//! texels at a time: a texel's rays spread over a hemisphere or a sphere, so a packet of
//! one texel's rays soon splits up in the BVH. Neighbouring texels' rays leave nearly the
//! same point, so a tile's rays are sorted by direction and traced thirty-two at a time, each
//! packet a narrow beam that crosses the same nodes. Each ray's answer is the one it gets
//! alone, and each texel folds its rays' answers in its own order, so the bytes do not
//! depend on the tiles, the packets or the threads.

use super::maps::{seed, Context, Surface};
use super::packet::{Packet, Packets, LANES};
use super::raster::{Coverage, Texel};
use super::{MapKind, MeshBakeError, Watch};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The side of a tile in texels.
const TILE: usize = 8;

/// A map traced a tile at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Traced {
    /// Ambient occlusion: whether each ray is stopped.
    Ao,
    /// Curvature: each ray's distance to the surface.
    Curvature,
}

impl Traced {
    /// The traced map `kind` is, if it is one.
    pub fn of(kind: MapKind) -> Option<Traced> {
        match kind {
            MapKind::Ao => Some(Traced::Ao),
            MapKind::Curvature => Some(Traced::Curvature),
            _ => None,
        }
    }
}

/// How many of `kinds` are traced.
pub fn count(kinds: &[MapKind]) -> usize {
    kinds.iter().filter(|k| Traced::of(**k).is_some()).count()
}

/// The traced maps' values, texel by texel.
#[derive(Default)]
pub struct TracedMaps {
    planes: Vec<(Traced, Vec<f32>)>,
}

impl TracedMaps {
    /// `kind`'s value at texel `pixel` (a traced map of the bake, at a covered texel).
    pub fn value(&self, kind: Traced, pixel: u32) -> f32 {
        self.planes.iter().find(|(k, _)| *k == kind).map_or(f32::NAN, |(_, plane)| plane[pixel as usize])
    }
}

/// Traces every map of `kinds` that is traced ([`Traced`]) at every covered texel, calling
/// `progress` with the share done over all of them.
pub fn trace(
    coverage: &Coverage,
    kinds: &[MapKind],
    context: &Context<'_>,
    watch: &Watch<'_>,
) -> Result<TracedMaps, MeshBakeError> {
    let traced: Vec<(usize, Traced)> =
        kinds.iter().enumerate().filter_map(|(k, &m)| Some((k, Traced::of(m)?))).collect();
    let Some(packets) = context.packets.filter(|_| !traced.is_empty()) else { return Ok(TracedMaps::default()) };
    let size = coverage.size;
    let bands = size.div_ceil(TILE);
    let (done, stop) = (AtomicUsize::new(0), AtomicBool::new(false));
    let mut planes = Vec::with_capacity(traced.len());
    for &(k, kind) in &traced {
        let mut plane = vec![f32::NAN; size * size];
        plane.par_chunks_mut(size * TILE).enumerate().for_each(|(band, rows)| {
            if stop.load(Ordering::Relaxed) || (watch.cancel)() {
                stop.store(true, Ordering::Relaxed);
                return;
            }
            let trace = Tracer { coverage, context, packets, kind, k };
            let mut scratch = Scratch::default();
            for x0 in (0..size).step_by(TILE) {
                trace.tile(band * TILE, x0, rows, &mut scratch);
            }
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            (watch.progress)(d as f32 / (bands * traced.len()) as f32);
        });
        if stop.load(Ordering::Relaxed) {
            return Err(MeshBakeError::Cancelled);
        }
        planes.push((kind, plane));
    }
    Ok(TracedMaps { planes })
}

/// What tracing one map reads.
struct Tracer<'a> {
    coverage: &'a Coverage,
    context: &'a Context<'a>,
    packets: &'a Packets,
    kind: Traced,
    /// The map's place in the bake's list (its rays' seed).
    k: usize,
}

/// A tile's rays and what they found, kept from tile to tile.
#[derive(Default)]
struct Scratch {
    texels: Vec<Texel>,
    rays: Vec<(Vec3, Vec3)>,
    cells: Vec<u32>,
    order: Vec<u32>,
    found: Vec<f32>,
}

impl Tracer<'_> {
    /// Traces the tile at (`x0`, `y0`): its covered texels' rays in packets of similar
    /// directions, then each texel's value into `rows` (the band of rows from `y0`).
    fn tile(&self, y0: usize, x0: usize, rows: &mut [f32], scratch: &mut Scratch) {
        let size = self.coverage.size;
        let Scratch { texels, rays, cells, order, found } = scratch;
        texels.clear();
        rays.clear();
        for y in y0..(y0 + TILE).min(size) {
            for x in x0..(x0 + TILE).min(size) {
                if let Some(&texel) = self.coverage.texel_at(y * size + x) {
                    let s = Surface::of(&self.context.low.mesh, texel.triangle, texel.bary);
                    self.context.rays(self.kind, &s, seed(texel.pixel, self.k), rays);
                    texels.push(texel);
                }
            }
        }
        if texels.is_empty() {
            return;
        }
        by_direction(rays, cells, order);
        found.clear();
        found.resize(rays.len(), 0.0);
        for chunk in order.chunks(LANES) {
            self.packet(chunk, rays, found);
        }
        let per_texel = rays.len() / texels.len();
        for (texel, found) in texels.iter().zip(found.chunks_exact(per_texel)) {
            rows[texel.pixel as usize - y0 * size] = self.context.fold(self.kind, found);
        }
    }

    /// Traces the rays `chunk` names as one packet.
    fn packet(&self, chunk: &[u32], rays: &[(Vec3, Vec3)], found: &mut [f32]) {
        let mut packet = Packet { origin: [[0.0; LANES]; 3], dir: [[0.0; LANES]; 3], count: chunk.len() };
        for (l, &i) in chunk.iter().enumerate() {
            let (o, d) = rays[i as usize];
            for axis in 0..3 {
                packet.origin[axis][l] = o[axis];
                packet.dir[axis][l] = d[axis];
            }
        }
        let reach = self.context.reach(self.kind);
        match self.kind {
            Traced::Ao => {
                let hits = self.packets.occluded(&packet, reach);
                for (l, &i) in chunk.iter().enumerate() {
                    found[i as usize] = ((hits >> l) & 1) as f32;
                }
            }
            Traced::Curvature => {
                let t = self.packets.distances(&packet, reach);
                for (l, &i) in chunk.iter().enumerate() {
                    found[i as usize] = t[l];
                }
            }
        }
    }
}

/// The indices of `rays` in the order of their directions' cells (a counting sort: ties
/// in the rays' order).
fn by_direction(rays: &[(Vec3, Vec3)], cells: &mut Vec<u32>, order: &mut Vec<u32>) {
    cells.clear();
    cells.extend(rays.iter().map(|&(_, d)| direction_cell(d)));
    let mut start = [0u32; CELLS + 1];
    for &c in cells.iter() {
        start[c as usize + 1] += 1;
    }
    for c in 0..CELLS {
        start[c + 1] += start[c];
    }
    order.clear();
    order.resize(rays.len(), 0);
    for (i, &c) in cells.iter().enumerate() {
        order[start[c as usize] as usize] = i as u32;
        start[c as usize] += 1;
    }
}

/// How many cells [`direction_cell`] has.
const CELLS: usize = 64 * 64;

/// The cell of unit direction `d` on a 64 x 64 grid over the octahedron's unfolding,
/// numbered along a Z-order curve, so cells close in number hold close directions.
fn direction_cell(d: Vec3) -> u32 {
    // (One division: the cell only orders the rays, it changes no answer.)
    let p = d * (1.0 / (d.x.abs() + d.y.abs() + d.z.abs()).max(f32::MIN_POSITIVE));
    let (u, v) =
        if p.z >= 0.0 { (p.x, p.y) } else { ((1.0 - p.y.abs()).copysign(p.x), (1.0 - p.x.abs()).copysign(p.y)) };
    let cell = |a: f32| (((a + 1.0) * 32.0) as u32).min(63);
    spread(cell(u)) | (spread(cell(v)) << 1)
}

/// The bits of a 6-bit `x` spread to the even places.
fn spread(x: u32) -> u32 {
    let x = (x | (x << 4)) & 0x0f0f;
    let x = (x | (x << 2)) & 0x3333;
    (x | (x << 1)) & 0x5555
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreading_interleaves_the_bits() {
        assert_eq!(spread(0b111111), 0b010101010101);
        assert_eq!(spread(0b100001), 0b010000000001);
    }

    #[test]
    fn close_directions_share_a_cell_opposite_ones_do_not() {
        let a = direction_cell(Vec3::new(0.3, 0.4, 0.866).normalize());
        let b = direction_cell(Vec3::new(0.301, 0.4, 0.866).normalize());
        assert_eq!(a, b);
        assert_ne!(direction_cell(Vec3::Z), direction_cell(-Vec3::Z));
        assert!(direction_cell(Vec3::new(0.0, 0.0, -1.0)) < CELLS as u32);
    }
}
