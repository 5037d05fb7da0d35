//! Meshes for the 3D preview: the shapes and OBJ parsing live in the engine
//! ([`patina_core::mesh`], also used by glTF export); this adds loading a user's OBJ file.

pub use patina_core::mesh::*;

/// Reads an OBJ file into a preview mesh fitted into the unit sphere; an error names the
/// file and what is wrong with it.
pub fn load_obj(path: &std::path::Path) -> Result<crate::preview3d::UserMesh, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut mesh = Mesh::from_obj(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    mesh.fit_unit();
    let name = path.file_name().map_or("mesh".into(), |n| n.to_string_lossy().into_owned());
    Ok(crate::preview3d::UserMesh { name, mesh: std::sync::Arc::new(mesh) })
}
