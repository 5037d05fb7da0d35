//! Rays against a mesh: a compressed wide BVH from the `obvhs` crate over its triangles.

use crate::mesh::Mesh;
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::{builder::build_cwbvh_from_tris, CwBvh};
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

/// A mesh ready for rays.
pub struct Scene {
    bvh: CwBvh,
    /// The triangles in the BVH's order.
    triangles: Vec<Prepared>,
    /// Each of them's index in the mesh.
    original: Vec<u32>,
}

/// Where a ray meets the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The triangle (its index in the mesh).
    pub triangle: u32,
    /// The distance along the ray (its direction is a unit vector).
    pub t: f32,
    /// Barycentric coordinates of the hit in the triangle.
    pub bary: [f32; 3],
    /// Whether the ray met the triangle's front (the side its winding faces).
    pub front: bool,
}

impl Scene {
    /// Builds the BVH of `mesh`'s triangles.
    pub fn new(mesh: &Mesh) -> Scene {
        let tris = triangles(mesh);
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut std::time::Duration::default());
        let original = bvh.primitive_indices.clone();
        let triangles = original.iter().map(|&i| prepared(&tris[i as usize])).collect();
        Scene { bvh, triangles, original }
    }

    /// The nearest surface along `origin + t dir` for `t` in `[tmin, tmax]`.
    pub fn closest(&self, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Option<Hit> {
        let ray = ray(origin, dir, tmin, tmax);
        let mut hit = RayHit::none();
        if !self.bvh.ray_traverse(ray, &mut hit, |r, id| intersect(&self.triangles[id], r)) {
            return None;
        }
        let tri = &self.triangles[hit.primitive_id as usize];
        let (c, d) = (tri[0] - origin, Vec3::from(ray.direction));
        let [u, v] = crossing(tri, c, tri[3].dot(c), d).uv;
        Some(Hit {
            triangle: self.original[hit.primitive_id as usize],
            t: hit.t,
            bary: [1.0 - u - v, u, v],
            // `ng` is the winding's normal reversed.
            front: tri[3].dot(d) > 0.0,
        })
    }

    /// Whether anything lies along `origin + t dir` for `t` in `[tmin, tmax]` (ambient
    /// occlusion traces packets instead, `packet.rs`; this is what they are checked against).
    #[cfg(test)]
    pub fn occluded(&self, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> bool {
        let ray = ray(origin, dir, tmin, tmax);
        !self.bvh.ray_traverse_miss(ray, |r, id| intersect(&self.triangles[id], r))
    }
}

/// `mesh`'s triangles as the BVH builders take them.
pub fn triangles(mesh: &Mesh) -> Vec<Triangle> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [v0, v1, v2] = [t[0], t[1], t[2]].map(|i| Vec3A::from(mesh.positions[i as usize]));
            Triangle { v0, v1, v2 }
        })
        .collect()
}

/// A triangle ready for ray tests, as `obvhs` lays one out: `v0`, `e1 = v0 - v1`,
/// `e2 = v2 - v0` and `ng = e1 x e2` (the winding's normal reversed).
pub type Prepared = [Vec3; 4];

/// `t` as [`Prepared`].
pub fn prepared(t: &Triangle) -> Prepared {
    let (v0, e1, e2) = (Vec3::from(t.v0), Vec3::from(t.v0 - t.v1), Vec3::from(t.v2 - t.v0));
    [v0, e1, e2, e1.cross(e2)]
}

/// Where a ray meets a triangle's plane, and whether inside the triangle.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    /// Whether the ray crosses the plane inside the triangle (edges included).
    pub inside: bool,
    /// The distance along the ray (negative behind its origin).
    pub t: f32,
    /// The barycentric weights of `v1` and `v2`.
    pub uv: [f32; 2],
}

/// Möller and Trumbore's test of a ray along `d` from a point `c` short of `tri`'s `v0`
/// (`c = v0 - origin`, `nc = ng . c`, shared by the rays of a packet), with barycentric
/// coordinates a hair below zero accepted: a ray through an edge (or a vertex) meets one of
/// the triangles there rather than slipping between them (`obvhs`'s own test refuses a
/// coordinate of -0.0 on both sides).
#[inline(always)]
pub fn crossing(tri: &Prepared, c: Vec3, nc: f32, d: Vec3) -> Crossing {
    const SLACK: f32 = -1e-6;
    let [_, e1, e2, ng] = *tri;
    let r = d.cross(c);
    let det = ng.dot(d);
    let inv = 1.0 / det;
    let (u, v) = (r.dot(e2) * inv, r.dot(e1) * inv);
    let inside = (det != 0.0) & (u >= SLACK) & (v >= SLACK) & (1.0 - u - v >= SLACK);
    Crossing { inside, t: nc * inv, uv: [u, v] }
}

/// The distance along `ray` to `tri` within its range, or infinity.
fn intersect(tri: &Prepared, ray: &Ray) -> f32 {
    let c = tri[0] - Vec3::from(ray.origin);
    let x = crossing(tri, c, tri[3].dot(c), Vec3::from(ray.direction));
    if x.inside && x.t >= ray.tmin && x.t <= ray.tmax {
        x.t
    } else {
        f32::INFINITY
    }
}

/// The BVH's ray. Its traversal picks the octant from the sign bits of the direction, and a
/// negative zero (from `-Vec3::Z`) picks the wrong one and misses: zeros are made positive.
fn ray(origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Ray {
    Ray::new(origin.into(), (dir + Vec3::ZERO).into(), tmin, tmax)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hit_gives_the_triangle_distance_barycentrics_and_side() {
        let mesh = Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            uvs: vec![[0.0, 0.0]; 3],
            indices: vec![0, 1, 2],
        };
        let scene = Scene::new(&mesh);
        let hit = scene.closest(Vec3::new(0.2, 0.3, 2.0), -Vec3::Z, 0.0, 10.0).unwrap();
        assert_eq!(hit.triangle, 0);
        assert!((hit.t - 2.0).abs() < 1e-6);
        let [a, b, c] = hit.bary;
        assert!((a - 0.5).abs() < 1e-6 && (b - 0.2).abs() < 1e-6 && (c - 0.3).abs() < 1e-6, "{:?}", hit.bary);
        assert!(hit.front);
        let below = scene.closest(Vec3::new(0.2, 0.3, -1.0), Vec3::Z, 0.0, 10.0).unwrap();
        assert!(!below.front);
        assert!(scene.occluded(Vec3::new(0.2, 0.3, -1.0), Vec3::Z, 0.0, 10.0));
        assert!(!scene.occluded(Vec3::new(0.2, 0.3, -1.0), Vec3::Z, 0.0, 0.5));
        assert!(scene.closest(Vec3::new(2.0, 2.0, 1.0), -Vec3::Z, 0.0, 10.0).is_none());
    }
}
