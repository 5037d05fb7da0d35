//! Rays in packets: rays that leave nearby points in nearly the same direction cross the
//! same BVH nodes (`tiles` gathers them so). Thirty-two rays go down an `obvhs` binary BVH
//! together, each node and triangle tested for eight of them at once (plain `f32` lanes,
//! compiled for AVX-512 and AVX2 as the CPU allows; a node the first eight enter needs no
//! test of the others, a leaf's triangles meet only the eights that enter it): for occlusion a ray leaves the packet
//! at its first hit, for distances each ray's range shrinks to its nearest hit so far.
//! Each ray's answer is the one it would get alone: packets change the speed, not the bits.

use super::scene::{crossing, prepared, triangles, Prepared};
use crate::mesh::Mesh;
use glam::Vec3;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::{builder::build_bvh2_from_tris, Bvh2};
use obvhs::BvhBuildParams;

/// Rays in a packet.
pub const LANES: usize = 32;

/// The most triangles a leaf holds: each costs a test of every eight lanes that reach it.
const LEAF: u32 = 4;

/// A mesh's triangles under a binary BVH, for packets.
pub struct Packets {
    nodes: Vec<Bvh2Node>,
    /// The triangles in the BVH's order.
    triangles: Vec<Prepared>,
}

/// Rays lane by lane: origins and unit directions; lanes past `count` are unused.
pub struct Packet {
    /// Origins' x, y, z.
    pub origin: [[f32; LANES]; 3],
    /// Directions' x, y, z.
    pub dir: [[f32; LANES]; 3],
    /// How many lanes hold rays.
    pub count: usize,
}

impl Packets {
    /// Builds the BVH of `mesh`'s triangles.
    pub fn new(mesh: &Mesh) -> Packets {
        let tris = triangles(mesh);
        let params = BvhBuildParams { max_prims_per_leaf: LEAF, ..BvhBuildParams::medium_build() };
        let bvh: Bvh2 = build_bvh2_from_tris(&tris, params, &mut std::time::Duration::default());
        let triangles = bvh.primitive_indices.iter().map(|&i| prepared(&tris[i as usize])).collect();
        Packets { nodes: bvh.nodes, triangles }
    }

    /// Which of the packet's rays meet a triangle within `(0, tmax]`: bit `l` for lane `l`.
    pub fn occluded(&self, packet: &Packet, tmax: f32) -> u32 {
        let mut mask = 0;
        let (packets, hits) = (self, &mut mask);
        occluded_dispatch(packets, packet, tmax, hits);
        mask
    }

    /// Each ray's distance to the nearest triangle within `(0, tmax]`, or infinity.
    pub fn distances(&self, packet: &Packet, tmax: f32) -> [f32; LANES] {
        let mut out = [f32::INFINITY; LANES];
        let (packets, t) = (self, &mut out);
        distances_dispatch(packets, packet, tmax, t);
        out
    }
}

/// [`occluded_lanes`] compiled for the best SIMD level the CPU has.
fn occluded_dispatch(packets: &Packets, packet: &Packet, tmax: f32, hits: &mut u32) {
    crate::kernels::simd_call!(occluded_lanes(packets: &Packets, packet: &Packet, tmax: f32, hits: &mut u32))
}

/// [`distances_lanes`] compiled for the best SIMD level the CPU has.
fn distances_dispatch(packets: &Packets, packet: &Packet, tmax: f32, t: &mut [f32; LANES]) {
    crate::kernels::simd_call!(distances_lanes(packets: &Packets, packet: &Packet, tmax: f32, t: &mut [f32; LANES]))
}

/// A packet's rays prepared for slab tests: inverse directions and each ray's far end
/// (below zero once it is no longer looked for, so it enters no box and meets nothing).
struct Slabs {
    inv: [[f32; LANES]; 3],
    tmax: [f32; LANES],
}

/// The far end of a ray no longer looked for.
const DONE: f32 = -1.0;

impl Slabs {
    #[inline(always)]
    fn of(packet: &Packet, tmax: f32) -> Slabs {
        let mut slabs = Slabs { inv: [[0.0; LANES]; 3], tmax: [tmax; LANES] };
        for l in 0..LANES {
            if l >= packet.count {
                slabs.tmax[l] = DONE;
            }
            for a in 0..3 {
                let d = packet.dir[a][l];
                // As `obvhs`'s rays: no infinities from an axis-parallel direction.
                slabs.inv[a][l] = if d.abs() <= f32::EPSILON { 1.0 / f32::EPSILON.copysign(d) } else { 1.0 / d };
            }
        }
        slabs
    }
}

/// What a walk does at a leaf: tests its triangles against the packet's live rays, and
/// says whether to stop. A trait rather than a closure, so it is inlined into the SIMD
/// copies (a closure is compiled on its own, at the baseline level).
trait Leaf {
    /// Tests `triangles` against lanes `first..first + GROUP`; true to stop.
    fn triangles(&mut self, triangles: &[Prepared], packet: &Packet, slabs: &mut Slabs, first: usize) -> bool;
}

/// Walks the BVH with the packet, handing `leaf` each leaf's triangles that some live ray
/// reaches. Children go in the BVH's order: sorting them by distance cost more than it
/// saved (a fifth of a curvature bake).
#[inline(always)]
fn walk(packets: &Packets, packet: &Packet, slabs: &mut Slabs, leaf: &mut impl Leaf) {
    let mut stack = [0u32; 64];
    let mut top = 1;
    while top > 0 {
        top -= 1;
        let node = &packets.nodes[stack[top] as usize];
        if node.prim_count > 0 {
            // A leaf's triangles are tested only for the groups of lanes that reach its box.
            let first = node.first_index as usize;
            let triangles = &packets.triangles[first..first + node.prim_count as usize];
            let mut group = 0;
            while group < LANES {
                if enters_from(node, packet, slabs, group) && leaf.triangles(triangles, packet, slabs, group) {
                    return;
                }
                group += GROUP;
            }
            continue;
        }
        if top + 2 <= stack.len() && any_enters(node, packet, slabs) {
            stack[top] = node.first_index + 1;
            stack[top + 1] = node.first_index;
            top += 2;
        }
    }
}

/// Occlusion: which rays hit something (a ray leaves the packet at its first hit).
struct Occlusion {
    mask: u32,
    all: u32,
}

impl Leaf for Occlusion {
    #[inline(always)]
    fn triangles(&mut self, triangles: &[Prepared], packet: &Packet, slabs: &mut Slabs, first: usize) -> bool {
        for tri in triangles {
            let t = lane_distances(tri, packet, first);
            for (i, l) in (first..first + GROUP).enumerate() {
                let hit = t[i] <= slabs.tmax[l];
                self.mask |= u32::from(hit) << l;
                slabs.tmax[l] = if hit { DONE } else { slabs.tmax[l] };
            }
            if self.mask == self.all {
                return true;
            }
        }
        false
    }
}

/// Distances: each ray's nearest hit so far (its range shrinks to it).
struct Nearest<'a> {
    out: &'a mut [f32; LANES],
}

impl Leaf for Nearest<'_> {
    #[inline(always)]
    fn triangles(&mut self, triangles: &[Prepared], packet: &Packet, slabs: &mut Slabs, first: usize) -> bool {
        for tri in triangles {
            let t = lane_distances(tri, packet, first);
            for (i, l) in (first..first + GROUP).enumerate() {
                let nearer = t[i] <= slabs.tmax[l];
                slabs.tmax[l] = if nearer { t[i] } else { slabs.tmax[l] };
                self.out[l] = if nearer { t[i] } else { self.out[l] };
            }
        }
        false
    }
}

#[inline(always)]
fn occluded_lanes(packets: &Packets, packet: &Packet, tmax: f32, hits: &mut u32) {
    let mut slabs = Slabs::of(packet, tmax);
    let all = if packet.count >= 32 { u32::MAX } else { (1u32 << packet.count) - 1 };
    let mut occlusion = Occlusion { mask: 0, all };
    walk(packets, packet, &mut slabs, &mut occlusion);
    *hits = occlusion.mask;
}

#[inline(always)]
fn distances_lanes(packets: &Packets, packet: &Packet, tmax: f32, out: &mut [f32; LANES]) {
    let mut slabs = Slabs::of(packet, tmax);
    walk(packets, packet, &mut slabs, &mut Nearest { out });
}

/// Whether some live ray of the packet enters `node`'s box within its range, eight lanes
/// at a time: in a packet of nearly parallel rays, when one ray of the first eight enters
/// a box the others mostly do too, and need no test. (At a leaf, each eight is tested on
/// its own, and meets the triangles only if it enters.)
#[inline(always)]
fn any_enters(node: &Bvh2Node, packet: &Packet, slabs: &Slabs) -> bool {
    // (Not an iterator's `any`: its closure would run at the baseline level.)
    let mut first = 0;
    while first < LANES {
        if enters_from(node, packet, slabs, first) {
            return true;
        }
        first += GROUP;
    }
    false
}

/// Lanes tested together (one AVX2 vector).
const GROUP: usize = 8;

/// Whether one of lanes `first..first + GROUP` enters `node`'s box within its range.
#[inline(always)]
fn enters_from(node: &Bvh2Node, packet: &Packet, slabs: &Slabs, first: usize) -> bool {
    let (lo, hi) = (Vec3::from(node.aabb.min), Vec3::from(node.aabb.max));
    let [ox, oy, oz] = &packet.origin;
    let mut any = false;
    for l in first..first + GROUP {
        let (ix, iy, iz) = (slabs.inv[0][l], slabs.inv[1][l], slabs.inv[2][l]);
        let (x0, x1) = ((lo.x - ox[l]) * ix, (hi.x - ox[l]) * ix);
        let (y0, y1) = ((lo.y - oy[l]) * iy, (hi.y - oy[l]) * iy);
        let (z0, z1) = ((lo.z - oz[l]) * iz, (hi.z - oz[l]) * iz);
        let near = max(max(min(x0, x1), min(y0, y1)), max(min(z0, z1), 0.0));
        let far = min(min(max(x0, x1), max(y0, y1)), min(max(z0, z1), slabs.tmax[l]));
        any |= near <= far;
    }
    any
}

/// The smaller of two numbers that are never NaN (one `minps`, where `f32::min`'s care for
/// NaN costs a compare and a blend more).
#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// The larger of two numbers that are never NaN (see [`min`]).
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// Lanes `first..first + GROUP`'s distances to one triangle, or infinity where they miss
/// or it lies behind.
#[inline(always)]
fn lane_distances(tri: &Prepared, packet: &Packet, first: usize) -> [f32; GROUP] {
    let mut out = [f32::INFINITY; GROUP];
    for (i, l) in (first..first + GROUP).enumerate() {
        let c = tri[0] - Vec3::new(packet.origin[0][l], packet.origin[1][l], packet.origin[2][l]);
        let nc = tri[3].dot(c);
        let d = Vec3::new(packet.dir[0][l], packet.dir[1][l], packet.dir[2][l]);
        let x = crossing(tri, c, nc, d);
        out[i] = if x.inside & (x.t > 0.0) { x.t } else { f32::INFINITY };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Shape;

    #[test]
    fn packets_count_the_rays_single_rays_find_blocked() {
        let mesh = Shape::Torus.mesh(48);
        let (packets, scene) = (Packets::new(&mesh), super::super::scene::Scene::new(&mesh));
        // Rays in every eight of the lanes but the last few.
        const RAYS: usize = LANES - 3;
        let mut k = 0u32;
        for i in 0..40 {
            let origin = Vec3::new(0.7 + 0.01 * i as f32, 0.0, 0.35);
            let mut packet = Packet { origin: [[0.0; LANES]; 3], dir: [[0.0; LANES]; 3], count: RAYS };
            let mut expected = 0;
            for l in 0..RAYS {
                k += 1;
                let (a, b) = (k as f32 * 0.754_877_7 % 1.0, k as f32 * 0.569_840_3 % 1.0);
                let z = 1.0 - 2.0 * a;
                let r = (1.0 - z * z).sqrt();
                let d = Vec3::new(r * (std::f32::consts::TAU * b).cos(), r * (std::f32::consts::TAU * b).sin(), z);
                // Every other ray leaves a point a little further along.
                let o = origin + Vec3::X * (0.003 * (l % 2) as f32);
                for axis in 0..3 {
                    packet.dir[axis][l] = d[axis];
                    packet.origin[axis][l] = o[axis];
                }
                expected |= u32::from(scene.occluded(o, d, 0.0, 0.6)) << l;
            }
            assert_eq!(packets.occluded(&packet, 0.6), expected, "origin {origin}");
            let t = packets.distances(&packet, 0.6);
            for l in 0..RAYS {
                let d = Vec3::new(packet.dir[0][l], packet.dir[1][l], packet.dir[2][l]);
                let o = Vec3::new(packet.origin[0][l], packet.origin[1][l], packet.origin[2][l]);
                let single = scene.closest(o, d, 0.0, 0.6).map_or(f32::INFINITY, |h| h.t);
                assert!(t[l] == single || (t[l] - single).abs() < 1e-6, "lane {l}: {} {single}", t[l]);
            }
            assert!(t[RAYS..].iter().all(|t| t.is_infinite()));
        }
    }
}
