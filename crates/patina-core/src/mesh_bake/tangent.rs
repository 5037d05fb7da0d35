//! Tangent frames by MikkTSpace (the `bevy_mikktspace` crate, byte for byte the reference C
//! code), the frames Blender, Unity and Unreal decode tangent-space normal maps with.

use super::maps::{interpolate, Surface};
use crate::mesh::Mesh;
use glam::{Mat3, Vec3};

/// Each triangle corner's tangent, with the bitangent's sign in `w`.
pub struct Frames {
    corners: Vec<[f32; 4]>,
}

/// The mesh as MikkTSpace reads it: triangles, and uvs with v growing upwards (as Blender
/// and OpenGL-style normal maps have them: green points up the image).
struct Geometry<'a> {
    mesh: &'a Mesh,
    corners: Vec<[f32; 4]>,
}

impl bevy_mikktspace::Geometry for Geometry<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.indices[face * 3 + vert] as usize]
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.mesh.indices[face * 3 + vert] as usize]
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let [u, v] = self.mesh.uvs[self.mesh.indices[face * 3 + vert] as usize];
        [u, 1.0 - v]
    }

    fn set_tangent(&mut self, tangent_space: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        self.corners[face * 3 + vert] = tangent_space.unwrap_or_default().tangent_encoded();
    }
}

impl Frames {
    /// The MikkTSpace frames of `mesh`'s triangle corners.
    pub fn of(mesh: &Mesh) -> Frames {
        let mut geometry = Geometry { mesh, corners: vec![[1.0, 0.0, 0.0, 1.0]; mesh.indices.len()] };
        // The error type has no values: generation cannot fail.
        let _ = bevy_mikktspace::generate_tangents(&mut geometry);
        Frames { corners: geometry.corners }
    }

    /// World-space unit normal `n` in the tangent space at `s`, as MikkTSpace asks: the
    /// tangent and normal interpolated and not normalised, the bitangent their cross product
    /// with the corner's sign, `n` through the inverse of that basis, then normalised.
    pub fn to_tangent(&self, mesh: &Mesh, s: &Surface, n: Vec3) -> Vec3 {
        let k = s.triangle as usize * 3;
        let [t0, t1, t2] = [0, 1, 2].map(|i| Vec3::from_slice(&self.corners[k + i][..3]));
        let t = t0 * s.bary[0] + t1 * s.bary[1] + t2 * s.bary[2];
        let sign = self.corners[k][3];
        let normal = interpolate(&mesh.normals, mesh, s.triangle, s.bary);
        let b = normal.cross(t) * sign;
        let basis = Mat3::from_cols(t, b, normal);
        if basis.determinant().abs() < 1e-12 {
            return Vec3::Z;
        }
        (basis.inverse() * n).normalize_or(Vec3::Z)
    }
}
