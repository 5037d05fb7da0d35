//! Meshes for the 3D preview: the shapes and OBJ parsing live in the engine
//! ([`patina_core::mesh`], also used by glTF export); this adds loading a user's OBJ file.

pub use patina_core::mesh::*;

/// Why a user's mesh file cannot be shown; the message names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshFileError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not a mesh.
    #[error("{path}: {source}")]
    Obj {
        /// The file.
        path: String,
        /// What is wrong with it.
        source: ObjError,
    },
}

/// Reads an OBJ file into a preview mesh fitted into the unit sphere; an error names the
/// file and what is wrong with it.
pub fn load_obj(path: &std::path::Path) -> Result<crate::preview3d::UserMesh, MeshFileError> {
    let name = || path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| MeshFileError::Read { path: name(), source })?;
    let mut mesh = Mesh::from_obj(&text).map_err(|source| MeshFileError::Obj { path: name(), source })?;
    mesh.fit_unit();
    let name = path.file_name().map_or("mesh".into(), |n| n.to_string_lossy().into_owned());
    Ok(crate::preview3d::UserMesh { name, mesh: std::sync::Arc::new(mesh) })
}
