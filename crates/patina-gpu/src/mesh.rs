//! Meshes for the 3D preview: the shapes and OBJ parsing live in the engine
//! ([`patina_core::mesh`], also used by glTF export), mesh files in its mesh bakers
//! ([`patina_core::mesh_bake`]); this makes a preview mesh of a user's file.

pub use patina_core::mesh::*;
use patina_core::mesh_bake::{MeshBakeError, SourceMesh};

/// Reads a mesh file (.obj, .gltf, .glb) into a preview mesh fitted into the unit sphere;
/// an error names the file and what is wrong with it.
pub fn load_mesh(path: &std::path::Path) -> Result<crate::preview3d::UserMesh, MeshBakeError> {
    let source = patina_core::mesh_bake::load(path)?;
    let name = path.file_name().map_or("mesh".into(), |n| n.to_string_lossy().into_owned());
    Ok(preview_mesh(name, source))
}

/// A mesh read for baking, as a preview mesh fitted into the unit sphere (its uvs kept, so
/// maps baked from it lie on it as they were baked).
pub fn preview_mesh(name: String, source: SourceMesh) -> crate::preview3d::UserMesh {
    let mut mesh = source.scene.mesh;
    mesh.fit_unit();
    crate::preview3d::UserMesh { name, mesh: std::sync::Arc::new(mesh) }
}
