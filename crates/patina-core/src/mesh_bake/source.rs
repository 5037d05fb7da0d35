//! The meshes a bake reads: OBJ and glTF (`.gltf` with its buffers, `.glb`) files, with each
//! triangle's part and material, checked before any work.

use super::{IdBy, MeshBakeError};
use crate::mesh::{index_of, Mesh, ObjScene};
use glam::{Mat3, Mat4, Vec3};
use std::path::Path;

/// A mesh to bake from or onto: its file, and its triangles with their parts and
/// materials (an [`ObjScene`], whatever file it came from: its fields read through).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SourceMesh {
    /// The file, as messages name it.
    pub path: String,
    /// The triangles, in the file's units (uvs with v growing downwards, as image rows),
    /// with each one's part and material.
    pub scene: ObjScene,
}

impl std::ops::Deref for SourceMesh {
    type Target = ObjScene;

    fn deref(&self) -> &ObjScene {
        &self.scene
    }
}

impl std::ops::DerefMut for SourceMesh {
    fn deref_mut(&mut self) -> &mut ObjScene {
        &mut self.scene
    }
}

/// Reads a mesh file: `.obj`, `.gltf` or `.glb`.
pub fn load(path: &Path) -> Result<SourceMesh, MeshBakeError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| MeshBakeError::Read { path: name.clone(), source })?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    parse(&name, &bytes, Some(&ext), path.parent())
}

/// The kind of mesh file `bytes` hold, from their first bytes: `glb`, `gltf` or `obj`.
pub fn sniff(bytes: &[u8]) -> &'static str {
    match bytes {
        [b'g', b'l', b'T', b'F', ..] => "glb",
        _ if bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{') => "gltf",
        _ => "obj",
    }
}

/// Parses a mesh file's bytes, of the kind its extension says (or [`sniff`] finds, for
/// `None`: a mesh embedded in a graph); a glTF's external buffers are read from `dir`.
pub fn parse(name: &str, bytes: &[u8], ext: Option<&str>, dir: Option<&Path>) -> Result<SourceMesh, MeshBakeError> {
    let invalid = |message: String| MeshBakeError::Invalid { path: name.to_string(), message };
    match ext.unwrap_or_else(|| sniff(bytes)) {
        "obj" => {
            let text =
                std::str::from_utf8(bytes).map_err(|_| invalid("an OBJ file is text, and this is not".into()))?;
            let scene = ObjScene::parse(text).map_err(|e| invalid(e.to_string()))?;
            Ok(SourceMesh { path: name.to_string(), scene })
        }
        "gltf" | "glb" => read_gltf(name, bytes, dir).map_err(invalid),
        _ => Err(invalid("Patina reads meshes from .obj, .gltf and .glb files".into())),
    }
}

impl SourceMesh {
    /// A mesh of one part and one material (the built-in shapes, tests).
    pub fn from_mesh(path: &str, mesh: Mesh) -> SourceMesh {
        let n = mesh.indices.len() / 3;
        let scene = ObjScene {
            mesh,
            has_uvs: true,
            triangle_parts: vec![0; n],
            triangle_materials: vec![0; n],
            parts: vec!["default".into()],
            materials: vec!["default".into()],
        };
        SourceMesh { path: path.to_string(), scene }
    }

    /// Its triangle count.
    pub fn triangles(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    /// The id triangle `t` has in the id map.
    pub fn id(&self, t: usize, by: IdBy) -> u32 {
        match by {
            IdBy::Material => self.triangle_materials[t],
            IdBy::Part => self.triangle_parts[t],
        }
    }

    /// Refuses a mesh maps cannot be baked onto: no triangles, positions or uvs that are
    /// not numbers, no uvs at all.
    pub fn check_bakeable(&self) -> Result<(), MeshBakeError> {
        self.check_triangles()?;
        let invalid = |message: String| MeshBakeError::Invalid { path: self.path.clone(), message };
        if !self.has_uvs {
            return Err(invalid(
                "the mesh has no texture coordinates; maps follow its uv layout (unwrap it first, \
                 in Blender: UV > Smart UV Project)"
                    .into(),
            ));
        }
        if let Some(i) = self.mesh.uvs.iter().position(|t| !(t[0].is_finite() && t[1].is_finite())) {
            return Err(invalid(format!("vertex {} has a texture coordinate that is not a number", i + 1)));
        }
        Ok(())
    }

    /// Refuses a mesh without triangles or with positions that are not numbers (any mesh
    /// of a bake, the high one included).
    pub fn check_triangles(&self) -> Result<(), MeshBakeError> {
        let invalid = |message: String| MeshBakeError::Invalid { path: self.path.clone(), message };
        if self.mesh.indices.is_empty() {
            return Err(invalid("the mesh has no triangles".into()));
        }
        let finite = |p: &[f32; 3]| p.iter().all(|x| x.is_finite());
        if let Some(i) = self.mesh.positions.iter().position(|p| !finite(p)) {
            return Err(invalid(format!("vertex {} has a position that is not a number", i + 1)));
        }
        Ok(())
    }

    /// Refuses a cage that is not this mesh with other positions.
    pub fn check_cage_of(&self, low: &SourceMesh) -> Result<(), MeshBakeError> {
        self.check_triangles()?;
        if self.mesh.indices.len() != low.mesh.indices.len() {
            return Err(MeshBakeError::Invalid {
                path: self.path.clone(),
                message: format!(
                    "a cage is the low mesh with its vertices moved out: it has {} triangles and {} has {}",
                    self.triangles(),
                    low.path,
                    low.triangles()
                ),
            });
        }
        Ok(())
    }
}

/// Reads a glTF file (JSON with external or embedded buffers, or binary): every triangle
/// primitive of the default scene's nodes, placed by their transforms.
fn read_gltf(name: &str, bytes: &[u8], dir: Option<&Path>) -> Result<SourceMesh, String> {
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| format!("not a glTF file: {e}"))?;
    let buffers = gltf.buffers().map(|b| buffer_data(&gltf, b, dir)).collect::<Result<Vec<Vec<u8>>, String>>()?;
    let scene = ObjScene { has_uvs: true, ..ObjScene::default() };
    let mut out = SourceMesh { path: name.to_string(), scene };
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next()).ok_or("the file has no scene")?;
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            add_gltf_mesh(&mut out, &mesh, world, &buffers)?;
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    if out.mesh.indices.is_empty() {
        return Err("the file's scene has no triangles".into());
    }
    Ok(out)
}

/// One glTF buffer's bytes: the binary chunk, a data URI, or a file beside the glTF.
fn buffer_data(gltf: &gltf::Gltf, buffer: gltf::Buffer, dir: Option<&Path>) -> Result<Vec<u8>, String> {
    use base64::Engine;
    match buffer.source() {
        gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| "the binary buffer is missing".to_string()),
        gltf::buffer::Source::Uri(uri) => match uri.split_once(";base64,") {
            Some((head, data)) if head.starts_with("data:") => base64::engine::general_purpose::STANDARD
                .decode(data)
                .map_err(|e| format!("buffer {}: {e}", buffer.index())),
            _ => {
                let path = dir.map_or_else(|| Path::new(uri).to_path_buf(), |d| d.join(uri));
                std::fs::read(&path).map_err(|e| format!("buffer `{uri}` ({}): {e}", path.display()))
            }
        },
    }
}

/// Appends a glTF mesh's triangle primitives, transformed by `world`.
fn add_gltf_mesh(out: &mut SourceMesh, mesh: &gltf::Mesh, world: Mat4, buffers: &[Vec<u8>]) -> Result<(), String> {
    let part = index_of(&mut out.parts, &mesh.name().map_or_else(|| format!("mesh {}", mesh.index()), str::to_string));
    for primitive in mesh.primitives().filter(|p| p.mode() == gltf::mesh::Mode::Triangles) {
        let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let Some((triangles, has_uvs)) = read_primitive(&reader, world) else { continue };
        let triangles_count = triangles.indices.len() / 3;
        let count = triangles.positions.len();
        if triangles.uvs.len() != count || triangles.indices.iter().any(|&i| i as usize >= count) {
            return Err(format!("mesh {} has a primitive whose accessors disagree", mesh.index()));
        }
        let material = primitive.material();
        let material_name = material.name().map_or_else(
            || material.index().map_or("default".to_string(), |i| format!("material {i}")),
            str::to_string,
        );
        let material = index_of(&mut out.materials, &material_name);
        out.has_uvs &= has_uvs;
        out.mesh.append(&triangles);
        out.triangle_parts.extend(std::iter::repeat_n(part, triangles_count));
        out.triangle_materials.extend(std::iter::repeat_n(material, triangles_count));
    }
    Ok(())
}

/// One triangle primitive as a mesh of its own, placed by `world` (normals from its faces
/// where the file has none), and whether it has uvs; `None` without positions.
fn read_primitive<'a, F>(reader: &gltf::mesh::Reader<'a, 'a, F>, world: Mat4) -> Option<(Mesh, bool)>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'a [u8]>,
{
    let positions = reader.read_positions()?;
    let mut mesh = Mesh {
        positions: positions.map(|p| world.transform_point3(Vec3::from(p)).to_array()).collect(),
        ..Mesh::default()
    };
    let count = mesh.positions.len();
    let uvs = reader.read_tex_coords(0).map(|t| t.into_f32().collect::<Vec<_>>());
    let has_uvs = uvs.is_some();
    mesh.uvs = uvs.unwrap_or_else(|| vec![[0.0, 0.0]; count]);
    mesh.indices = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..count as u32).collect(),
    };
    mesh.indices.truncate(mesh.indices.len() / 3 * 3);
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let turn = |n: [f32; 3]| (normal_matrix * Vec3::from(n)).normalize_or(Vec3::Z).to_array();
    mesh.normals = reader.read_normals().map(|n| n.map(turn).collect()).unwrap_or_default();
    // None in the file (or not one a vertex): from the faces, where the indices allow.
    if mesh.normals.len() != count && mesh.indices.iter().all(|&i| (i as usize) < count) {
        mesh.compute_normals();
    }
    Some((mesh, has_uvs))
}
