//! A glTF 2.0 scene for baked textures: one mesh (a plane or a UV sphere) with a
//! metallic-roughness material whose textures are the exported PNGs beside it, so that
//! an export opens as it is in any glTF viewer, in Blender and in engines.
//!
//! Written as `NAME.gltf` (JSON) and `NAME.bin` (positions, normals, tangents, texture
//! coordinates and indices). glTF is +Y up with texture coordinates from the image's top
//! left, as Patina's bakes are, so uv go across unchanged.

use crate::bake::BakeError;
use crate::bake::Written;
use crate::json::quote;
use crate::mesh::{Mesh, Shape};
use glam::{Vec2, Vec3};
use std::fmt::Write as _;
use std::path::Path;

/// The mesh of a glTF export.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GltfMesh {
    /// A unit square facing +Z (the viewer), the image upright on it.
    #[default]
    Plane,
    /// A unit sphere, uv as in the editor's 3D view.
    Sphere,
}

impl GltfMesh {
    /// `plane` or `sphere`.
    pub fn from_name(name: &str) -> Option<GltfMesh> {
        match name {
            "plane" => Some(GltfMesh::Plane),
            "sphere" => Some(GltfMesh::Sphere),
            _ => None,
        }
    }

    /// The triangles, +Y up.
    fn mesh(self) -> Mesh {
        match self {
            GltfMesh::Plane => Mesh {
                positions: vec![[-0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.5, -0.5, 0.0], [-0.5, -0.5, 0.0]],
                normals: vec![[0.0, 0.0, 1.0]; 4],
                uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
                indices: vec![0, 3, 2, 0, 2, 1],
            },
            GltfMesh::Sphere => {
                let mut mesh = Shape::Sphere.mesh(64);
                // Patina's meshes are z up; glTF is y up: a quarter turn about x.
                let turn = |[x, y, z]: [f32; 3]| [x, z, -y];
                mesh.positions.iter_mut().for_each(|p| *p = turn(*p));
                mesh.normals.iter_mut().for_each(|n| *n = turn(*n));
                mesh
            }
        }
    }
}

/// The texture files (relative to the .gltf) a material uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Textures {
    /// Base colour (sRGB).
    pub base_color: Option<String>,
    /// Roughness in G, metallic in B.
    pub metallic_roughness: Option<String>,
    /// Occlusion in R.
    pub occlusion: Option<String>,
    /// Normal map, OpenGL convention.
    pub normal: Option<String>,
}

/// Per-vertex tangents for normal mapping (xyz along +u, w the handedness that makes
/// `cross(normal, tangent) * w` point up the image, as OpenGL normal maps expect).
pub fn tangents(mesh: &Mesh) -> Vec<[f32; 4]> {
    let n = mesh.positions.len();
    let (mut along_u, mut along_v) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
        let p = [a, b, c].map(|i| Vec3::from(mesh.positions[i]));
        let uv = [a, b, c].map(|i| Vec2::from(mesh.uvs[i]));
        let (e1, e2, d1, d2) = (p[1] - p[0], p[2] - p[0], uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 {
            continue;
        }
        let du = (e1 * d2.y - e2 * d1.y) / det;
        let dv = (e2 * d1.x - e1 * d2.x) / det;
        for i in [a, b, c] {
            along_u[i] += du;
            along_v[i] += dv;
        }
    }
    (0..n)
        .map(|i| {
            let normal = Vec3::from(mesh.normals[i]);
            let t = along_u[i] - normal * normal.dot(along_u[i]);
            let t = t.try_normalize().unwrap_or_else(|| normal.any_orthonormal_vector());
            let w = if normal.cross(t).dot(-along_v[i]) < 0.0 { -1.0 } else { 1.0 };
            [t.x, t.y, t.z, w]
        })
        .collect()
}

/// Writes `NAME.gltf` and `NAME.bin` into `dir`.
pub fn write(dir: &Path, name: &str, shape: GltfMesh, textures: &Textures) -> Result<Vec<Written>, BakeError> {
    let mesh = shape.mesh();
    let tangents = tangents(&mesh);
    let (bin, views) = buffer(&mesh, &tangents);
    let bin_name = format!("{name}.bin");
    let json = document(name, &mesh, &views, bin.len(), &uri(&bin_name), textures);
    let (gltf_path, bin_path) = (dir.join(format!("{name}.gltf")), dir.join(&bin_name));
    for (path, bytes) in [(&bin_path, &bin), (&gltf_path, &json.into_bytes())] {
        crate::file::write_atomic(path, bytes)
            .map_err(|e| BakeError::Write { path: path.display().to_string(), message: e.to_string() })?;
    }
    Ok(vec![
        Written { path: gltf_path, holds: "glTF scene".into(), format: "gltf", bits: 0 },
        Written { path: bin_path, holds: "mesh data".into(), format: "bin", bits: 0 },
    ])
}

/// The binary buffer and the (offset, length) of its five views: positions, normals,
/// tangents, uvs, indices.
fn buffer(mesh: &Mesh, tangents: &[[f32; 4]]) -> (Vec<u8>, [(usize, usize); 5]) {
    let mut bin = Vec::new();
    let mut views = [(0, 0); 5];
    let mut put = |k: usize, floats: &mut dyn Iterator<Item = u32>| {
        let start = bin.len();
        floats.for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
        views[k] = (start, bin.len() - start);
    };
    put(0, &mut mesh.positions.iter().flatten().map(|f| f.to_bits()));
    put(1, &mut mesh.normals.iter().flatten().map(|f| f.to_bits()));
    put(2, &mut tangents.iter().flatten().map(|f| f.to_bits()));
    put(3, &mut mesh.uvs.iter().flatten().map(|f| f.to_bits()));
    put(4, &mut mesh.indices.iter().copied());
    (bin, views)
}

/// The glTF JSON.
fn document(
    name: &str,
    mesh: &Mesh,
    views: &[(usize, usize); 5],
    bin_len: usize,
    bin_uri: &str,
    textures: &Textures,
) -> String {
    let (lo, hi) = mesh.bounds();
    let count = mesh.positions.len();
    let mut j = String::new();
    let _ = write!(j, r#"{{"asset": {{"version": "2.0", "generator": "Patina {}"}}, "#, env!("CARGO_PKG_VERSION"));
    let _ =
        write!(j, r#""scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0, "name": {}}}], "#, quote(name));
    let _ = write!(
        j,
        r#""meshes": [{{"name": {}, "primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TANGENT": 2, "TEXCOORD_0": 3}}, "indices": 4, "material": 0}}]}}], "#,
        quote(name)
    );
    let accessor = |view: usize, count: usize, kind: &str, component: u32| {
        format!(r#"{{"bufferView": {view}, "componentType": {component}, "count": {count}, "type": "{kind}""#)
    };
    let _ = write!(
        j,
        r#""accessors": [{}, "min": [{}], "max": [{}]}}, {}}}, {}}}, {}}}, {}}}], "#,
        accessor(0, count, "VEC3", 5126),
        floats(&lo.to_array()),
        floats(&hi.to_array()),
        accessor(1, count, "VEC3", 5126),
        accessor(2, count, "VEC4", 5126),
        accessor(3, count, "VEC2", 5126),
        accessor(4, mesh.indices.len(), "SCALAR", 5125),
    );
    let view_list: Vec<String> = views
        .iter()
        .enumerate()
        .map(|(k, (offset, len))| {
            let target = if k == 4 { 34963 } else { 34962 };
            format!(r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {len}, "target": {target}}}"#)
        })
        .collect();
    let _ = write!(j, r#""bufferViews": [{}], "#, view_list.join(", "));
    let _ = write!(j, r#""buffers": [{{"byteLength": {bin_len}, "uri": {}}}]"#, quote(bin_uri));
    j.push_str(&material(name, textures));
    j.push_str("}\n");
    j
}

/// `, "materials": [...], "textures": [...], "images": [...], "samplers": [...]`: one
/// image and texture per distinct file (an ORM file serves occlusion and metal-roughness).
fn material(name: &str, t: &Textures) -> String {
    let mut images: Vec<String> = Vec::new();
    let mut index = |file: &Option<String>| -> Option<usize> {
        let file = file.as_deref()?;
        Some(images.iter().position(|i| i == file).unwrap_or_else(|| {
            images.push(file.to_string());
            images.len() - 1
        }))
    };
    let (base, mr, occ, normal) =
        (index(&t.base_color), index(&t.metallic_roughness), index(&t.occlusion), index(&t.normal));
    let mut pbr = Vec::new();
    if let Some(i) = base {
        pbr.push(format!(r#""baseColorTexture": {{"index": {i}}}"#));
    }
    if let Some(i) = mr {
        pbr.push(format!(r#""metallicRoughnessTexture": {{"index": {i}}}"#));
    }
    let mut m =
        vec![format!(r#""name": {}"#, quote(name)), format!(r#""pbrMetallicRoughness": {{{}}}"#, pbr.join(", "))];
    if let Some(i) = normal {
        m.push(format!(r#""normalTexture": {{"index": {i}}}"#));
    }
    if let Some(i) = occ {
        m.push(format!(r#""occlusionTexture": {{"index": {i}}}"#));
    }
    let mut out = format!(r#", "materials": [{{{}}}]"#, m.join(", "));
    if !images.is_empty() {
        let tex: Vec<String> = (0..images.len()).map(|i| format!(r#"{{"sampler": 0, "source": {i}}}"#)).collect();
        let img: Vec<String> = images.iter().map(|f| format!(r#"{{"uri": {}}}"#, quote(&uri(f)))).collect();
        let _ = write!(
            out,
            r#", "textures": [{}], "images": [{}], "samplers": [{{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}}]"#,
            tex.join(", "),
            img.join(", ")
        );
    }
    out
}

fn floats(v: &[f32]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ")
}

/// A file name as a relative URI: everything but unreserved characters percent-encoded.
fn uri(name: &str) -> String {
    let mut out = String::new();
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_tangents_point_along_u_and_up_the_image() {
        let mesh = GltfMesh::Plane.mesh();
        for t in tangents(&mesh) {
            assert_eq!(t, [1.0, 0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn sphere_tangents_are_unit_and_perpendicular() {
        let mesh = GltfMesh::Sphere.mesh();
        for (t, n) in tangents(&mesh).iter().zip(&mesh.normals) {
            let tv = Vec3::new(t[0], t[1], t[2]);
            assert!((tv.length() - 1.0).abs() < 1e-4, "{t:?}");
            assert!(tv.dot(Vec3::from(*n)).abs() < 1e-4);
            assert!(t[3] == 1.0 || t[3] == -1.0);
        }
    }

    #[test]
    fn names_become_uris() {
        assert_eq!(uri("my wood_orm.png"), "my%20wood_orm.png");
    }
}
