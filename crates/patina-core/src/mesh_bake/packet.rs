//! Rays in packets: a texel's rays leave one point, so they cross the same BVH nodes near
//! it. Sixteen rays go down an `obvhs` binary BVH together, each node and triangle tested
//! for all of them at once (plain `f32` lanes, compiled for AVX-512 and AVX2 as the CPU
//! allows): for occlusion a ray leaves the packet at its first hit, for distances each
//! ray's range shrinks to its nearest hit so far.

use super::scene::{crossing, prepared, triangles, Prepared};
use crate::mesh::Mesh;
use glam::Vec3;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::{builder::build_bvh2_from_tris, Bvh2};
use obvhs::BvhBuildParams;

/// Rays in a packet.
pub const LANES: usize = 16;

/// The most triangles a leaf holds: each costs a test of every lane.
const LEAF: u32 = 4;

/// A mesh's triangles under a binary BVH, for packets.
pub struct Packets {
    nodes: Vec<Bvh2Node>,
    /// The triangles in the BVH's order.
    triangles: Vec<Prepared>,
}

/// Rays from one origin: directions (unit) lane by lane; lanes past `count` are unused.
pub struct Packet {
    /// The shared origin.
    pub origin: Vec3,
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

    /// How many of the packet's rays meet a triangle within `(0, tmax]`.
    pub fn occluded(&self, packet: &Packet, tmax: f32) -> u32 {
        let mut count = 0;
        let (packets, hits) = (self, &mut count);
        occluded_dispatch(packets, packet, tmax, hits);
        count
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

/// A packet's rays prepared for slab tests: inverse directions, each ray's far end, and
/// whether it is still looked for.
struct Slabs {
    inv: [[f32; LANES]; 3],
    tmax: [f32; LANES],
    live: [bool; LANES],
}

impl Slabs {
    #[inline(always)]
    fn of(packet: &Packet, tmax: f32) -> Slabs {
        let mut slabs = Slabs { inv: [[0.0; LANES]; 3], tmax: [tmax; LANES], live: [false; LANES] };
        for l in 0..LANES {
            slabs.live[l] = l < packet.count;
            for a in 0..3 {
                let d = packet.dir[a][l];
                // As `obvhs`'s rays: no infinities from an axis-parallel direction.
                slabs.inv[a][l] = if d.abs() <= f32::EPSILON { 1.0 / f32::EPSILON.copysign(d) } else { 1.0 / d };
            }
        }
        slabs
    }
}

/// Walks the BVH with the packet, nearer child first, calling `leaf` with each leaf's
/// triangles that some live ray reaches; `leaf` returns true to stop.
#[inline(always)]
fn walk(packets: &Packets, packet: &Packet, slabs: &mut Slabs, mut leaf: impl FnMut(&[Prepared], &mut Slabs) -> bool) {
    let mut stack = [0u32; 64];
    let mut top = 1;
    while top > 0 {
        top -= 1;
        let node = &packets.nodes[stack[top] as usize];
        if !any_enters(node, packet.origin, slabs) {
            continue;
        }
        if node.prim_count == 0 {
            let (a, b) = (node.first_index, node.first_index + 1);
            // The nearer child last on the stack, so it is visited first.
            let near_a = centre_distance(&packets.nodes[a as usize], packet.origin)
                <= centre_distance(&packets.nodes[b as usize], packet.origin);
            if top + 2 > stack.len() {
                continue;
            }
            stack[top] = if near_a { b } else { a };
            stack[top + 1] = if near_a { a } else { b };
            top += 2;
            continue;
        }
        let first = node.first_index as usize;
        if leaf(&packets.triangles[first..first + node.prim_count as usize], slabs) {
            return;
        }
    }
}

#[inline(always)]
fn occluded_lanes(packets: &Packets, packet: &Packet, tmax: f32, hits: &mut u32) {
    let mut slabs = Slabs::of(packet, tmax);
    let mut left = packet.count;
    walk(packets, packet, &mut slabs, |triangles, slabs| {
        for tri in triangles {
            let hit = lane_hits(tri, packet, slabs);
            for l in 0..LANES {
                left -= usize::from(hit[l]);
                slabs.live[l] &= !hit[l];
            }
            if left == 0 {
                return true;
            }
        }
        false
    });
    *hits = (packet.count - left) as u32;
}

#[inline(always)]
fn distances_lanes(packets: &Packets, packet: &Packet, tmax: f32, out: &mut [f32; LANES]) {
    let mut slabs = Slabs::of(packet, tmax);
    walk(packets, packet, &mut slabs, |triangles, slabs| {
        for tri in triangles {
            let t = lane_distances(tri, packet);
            for l in 0..LANES {
                let nearer = slabs.live[l] & (t[l] <= slabs.tmax[l]);
                if nearer {
                    slabs.tmax[l] = t[l];
                    out[l] = t[l];
                }
            }
        }
        false
    });
}

/// The squared distance from `p` to the centre of `node`'s box.
#[inline(always)]
fn centre_distance(node: &Bvh2Node, p: Vec3) -> f32 {
    (Vec3::from(node.aabb.min + node.aabb.max) * 0.5 - p).length_squared()
}

/// Whether some live ray of the packet enters `node`'s box within its range.
#[inline(always)]
fn any_enters(node: &Bvh2Node, origin: Vec3, slabs: &Slabs) -> bool {
    let (lo, hi) = (Vec3::from(node.aabb.min) - origin, Vec3::from(node.aabb.max) - origin);
    let mut any = false;
    for l in 0..LANES {
        let (ix, iy, iz) = (slabs.inv[0][l], slabs.inv[1][l], slabs.inv[2][l]);
        let (x0, x1) = (lo.x * ix, hi.x * ix);
        let (y0, y1) = (lo.y * iy, hi.y * iy);
        let (z0, z1) = (lo.z * iz, hi.z * iz);
        let near = x0.min(x1).max(y0.min(y1)).max(z0.min(z1)).max(0.0);
        let far = x0.max(x1).min(y0.max(y1)).min(z0.max(z1)).min(slabs.tmax[l]);
        any |= slabs.live[l] & (near <= far);
    }
    any
}

/// Which live lanes meet one triangle within their range (occlusion needs no distance).
#[inline(always)]
fn lane_hits(tri: &Prepared, packet: &Packet, slabs: &Slabs) -> [bool; LANES] {
    let t = lane_distances(tri, packet);
    let mut hit = [false; LANES];
    for l in 0..LANES {
        hit[l] = slabs.live[l] & (t[l] <= slabs.tmax[l]);
    }
    hit
}

/// Each lane's distance to one triangle, or infinity where it misses or lies behind (the
/// origin's part of the test computed once for all lanes).
#[inline(always)]
fn lane_distances(tri: &Prepared, packet: &Packet) -> [f32; LANES] {
    let c = tri[0] - packet.origin;
    let nc = tri[3].dot(c);
    let mut out = [f32::INFINITY; LANES];
    for l in 0..LANES {
        let d = Vec3::new(packet.dir[0][l], packet.dir[1][l], packet.dir[2][l]);
        let x = crossing(tri, c, nc, d);
        out[l] = if x.inside & (x.t > 0.0) { x.t } else { f32::INFINITY };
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
        let mut k = 0u32;
        for i in 0..40 {
            let origin = Vec3::new(0.7 + 0.01 * i as f32, 0.0, 0.35);
            let mut packet = Packet { origin, dir: [[0.0; LANES]; 3], count: 13 };
            let mut expected = 0;
            for l in 0..13 {
                k += 1;
                let (a, b) = (k as f32 * 0.754_877_7 % 1.0, k as f32 * 0.569_840_3 % 1.0);
                let z = 1.0 - 2.0 * a;
                let r = (1.0 - z * z).sqrt();
                let d = Vec3::new(r * (std::f32::consts::TAU * b).cos(), r * (std::f32::consts::TAU * b).sin(), z);
                for (axis, v) in d.to_array().into_iter().enumerate() {
                    packet.dir[axis][l] = v;
                }
                expected += u32::from(scene.occluded(origin, d, 0.0, 0.6));
            }
            assert_eq!(packets.occluded(&packet, 0.6), expected, "origin {origin}");
            let t = packets.distances(&packet, 0.6);
            for l in 0..13 {
                let d = Vec3::new(packet.dir[0][l], packet.dir[1][l], packet.dir[2][l]);
                let single = scene.closest(origin, d, 0.0, 0.6).map_or(f32::INFINITY, |h| h.t);
                assert!(t[l] == single || (t[l] - single).abs() < 1e-6, "lane {l}: {} {single}", t[l]);
            }
            assert!(t[13..].iter().all(|t| t.is_infinite()));
        }
    }
}
