//! What the 3D preview shows: the mesh, the mapping from surface to the graph's point,
//! alpha, the camera, lights and background, and whether the graph is evaluated per
//! fragment or baked into textures first.

use crate::mesh::{Mesh, Shape};

/// How the graph's point is formed from the surface (SPEC section 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    /// The mesh's uv: `p = (u, v, 0)`, as a flat bake sees it.
    MeshUv,
    /// `u = atan2(y, x) / 2pi + 1/2`, `v = z / h` (h = 1.6, the cylinder's height) + 1/2.
    Cylindrical,
    /// `u` as cylindrical, `v = asin(z / |p|) / pi + 1/2`.
    Spherical,
    /// `u = x / l`, `v = y / l` (l = 1): stretches on steep slopes.
    Planar,
    /// The graph at the object-space point itself.
    Solid,
    /// Three planar projections blended by the normal (mu = 4).
    Triplanar,
}

impl Mapping {
    /// Every mapping, in menu order.
    pub const ALL: [Mapping; 6] = [
        Mapping::MeshUv,
        Mapping::Cylindrical,
        Mapping::Spherical,
        Mapping::Planar,
        Mapping::Solid,
        Mapping::Triplanar,
    ];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Mapping::MeshUv => "mesh uv",
            Mapping::Cylindrical => "cylindrical",
            Mapping::Spherical => "spherical",
            Mapping::Planar => "planar",
            Mapping::Solid => "solid",
            Mapping::Triplanar => "tri-planar",
        }
    }
}

/// How alpha is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlphaMode {
    /// Ignored.
    Opaque,
    /// Fragments below 0.5 are discarded (fences, leaves).
    Cutout,
    /// Blended over what is behind.
    Blend,
}

/// A mesh the user loaded (an OBJ file). Compared by identity, not by content, so that
/// checking whether the preview must redraw stays cheap.
#[derive(Clone, Debug)]
pub struct UserMesh {
    /// Where it came from, for display.
    pub name: String,
    /// The mesh, fitted into the unit sphere.
    pub mesh: std::sync::Arc<Mesh>,
}

impl PartialEq for UserMesh {
    fn eq(&self, other: &UserMesh) -> bool {
        std::sync::Arc::ptr_eq(&self.mesh, &other.mesh)
    }
}

/// What the preview shows and from where.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The mesh.
    pub shape: Shape,
    /// A loaded mesh shown instead of `shape`.
    pub user_mesh: Option<UserMesh>,
    /// Its tessellation.
    pub detail: u32,
    /// How the graph's point is formed.
    pub mapping: Mapping,
    /// Camera angle around z, radians.
    pub yaw: f32,
    /// Camera elevation, radians.
    pub pitch: f32,
    /// Camera distance from the target.
    pub distance: f32,
    /// The point the camera looks at.
    pub target: [f32; 3],
    /// Key light angle around z and elevation, radians.
    pub light: [f32; 2],
    /// Height times this moves vertices along their normal.
    pub displacement: f32,
    /// Height slope scale for the shading normal.
    pub normal_strength: f32,
    /// Alpha handling.
    pub alpha: AlphaMode,
    /// Background colour (linear).
    pub background: [f32; 3],
    /// Whether the graph runs per fragment or is sampled from baked textures.
    pub evaluation: Evaluation,
}

/// How the preview gets the material at a surface point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// The graph's WGSL per fragment, exact at any zoom (the default on a GPU).
    PerFragment,
    /// The graph baked on the CPU into textures ([`MaterialMaps`]) that a fixed shader
    /// samples: a structural edit builds no pipeline and a frame costs the same for any
    /// graph (the default on a software adapter). Solid mapping and graphs that read the
    /// surface normal are always evaluated per fragment.
    Baked,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            shape: Shape::Sphere,
            user_mesh: None,
            detail: 128,
            mapping: Mapping::MeshUv,
            yaw: 0.6,
            pitch: 0.45,
            distance: 3.2,
            target: [0.0; 3],
            light: [0.9, 0.8],
            displacement: 0.0,
            normal_strength: 0.05,
            alpha: AlphaMode::Opaque,
            background: [0.03, 0.035, 0.04],
            evaluation: Evaluation::PerFragment,
        }
    }
}
