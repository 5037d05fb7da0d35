//! Normal and height maps from a high-poly mesh onto the low one: a ray per texel along the
//! low mesh's normal, from outside it (or from the cage) inwards, to the high mesh's surface.

use super::maps::{interpolate, Surface};
use super::scene::Scene;
use super::tangent::Frames;
use super::SourceMesh;
use glam::Vec3;

/// The high mesh and how it is looked for.
pub struct Transfer<'a> {
    /// The detailed mesh.
    pub high: &'a SourceMesh,
    /// Its BVH.
    pub scene: &'a Scene,
    /// The low mesh with its vertices moved out, where rays start instead.
    pub cage: Option<&'a SourceMesh>,
    /// The low mesh's tangent frames (for the normal map).
    pub frames: Option<&'a Frames>,
    /// How far outside (and inside) the low surface the high one is looked for.
    pub distance: f32,
    /// The low mesh.
    pub low: &'a SourceMesh,
}

/// The high mesh's surface found for a texel.
#[derive(Clone, Copy, Debug)]
pub struct Found {
    /// Its interpolated normal, unit, in world space.
    pub normal: Vec3,
    /// How far it lies above the low surface, along the low normal.
    pub offset: f32,
}

impl Transfer<'_> {
    /// The high surface seen from the low point `s`: the first one a ray meets coming in
    /// along the normal from `distance` outside (or from the cage) down to `distance` inside.
    pub fn find(&self, s: &Surface) -> Option<Found> {
        let (origin, dir, tmax) = match self.cage {
            Some(cage) => {
                let start = interpolate(&cage.mesh.positions, &cage.mesh, s.triangle, s.bary);
                let to = s.p - start;
                match to.try_normalize() {
                    Some(dir) => (start, dir, to.length() + self.distance),
                    None => (s.p + s.n * self.distance, -s.n, 2.0 * self.distance),
                }
            }
            None => (s.p + s.n * self.distance, -s.n, 2.0 * self.distance),
        };
        let hit = self.scene.closest(origin, dir, 0.0, tmax)?;
        let normal = interpolate(&self.high.mesh.normals, &self.high.mesh, hit.triangle, hit.bary);
        let point = origin + dir * hit.t;
        Some(Found { normal: normal.normalize_or(s.n), offset: (point - s.p).dot(s.n) })
    }

    /// The normal map's colour for high normal `n` at low point `s`.
    pub fn tangent_normal(&self, s: &Surface, n: Vec3) -> [f32; 3] {
        let local = self.frames.map_or(Vec3::Z, |f| f.to_tangent(&self.low.mesh, s, n));
        (local * 0.5 + 0.5).to_array()
    }
}
