//! Rays against a mesh: a compressed wide BVH from the `obvhs` crate over its triangles.

use crate::mesh::Mesh;
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::{builder::build_cwbvh_from_tris, CwBvh};
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

/// A mesh ready for rays.
pub struct Scene {
    bvh: CwBvh,
    /// The triangles in the BVH's order.
    triangles: Vec<RtTriangle>,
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
        let triangles = original.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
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
        let uv = tri.compute_barycentric(&ray);
        Some(Hit {
            triangle: self.original[hit.primitive_id as usize],
            t: hit.t,
            bary: [1.0 - uv.x - uv.y, uv.x, uv.y],
            // `ng` is e1 x e2 = (v0 - v1) x (v2 - v0): the winding's normal reversed.
            front: tri.ng.dot(ray.direction) > 0.0,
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

/// The distance along `ray` to `tri` within its range, or infinity: Möller and Trumbore's
/// test as `obvhs` has it, but with barycentric coordinates a hair below zero accepted, so
/// that a ray through an edge (or a vertex) meets one of the triangles there rather than
/// slipping between them (the crate's own test refuses a coordinate of -0.0 on both sides).
fn intersect(tri: &RtTriangle, ray: &Ray) -> f32 {
    const SLACK: f32 = -1e-6;
    let c = tri.v0 - ray.origin;
    let r = ray.direction.cross(c);
    let det = tri.ng.dot(ray.direction);
    if det == 0.0 {
        return f32::INFINITY;
    }
    let inv_det = 1.0 / det;
    let u = r.dot(tri.e2) * inv_det;
    let v = r.dot(tri.e1) * inv_det;
    if u >= SLACK && v >= SLACK && 1.0 - u - v >= SLACK {
        let t = tri.ng.dot(c) * inv_det;
        if t >= ray.tmin && t <= ray.tmax {
            return t;
        }
    }
    f32::INFINITY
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
