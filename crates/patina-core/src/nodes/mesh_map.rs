//! The mesh map node: what an asset's own shape says about each point of its uv square
//! (occlusion in its cavities, curvature on its edges, its position, normals, thickness,
//! material ids), baked from the mesh or read from a map baked before, so a graph can put
//! wear on the asset's convex edges and dirt in its crevices.

use crate::buffer::{
    embedded_bytes, read_image, BufferError, BufferImage, BufferJob, Resolution, EMBEDDED_PREFIX, SAMPLE_WGSL,
};
use crate::kernels::srgb_decode;
use crate::mesh_bake::{self, example, MapKind, MeshBakeError, Meshes, Settings, SourceMesh, Watch};
use crate::node::{
    choice, color_out, float, int, resolution, scalar_out, NodeDef, Options, ParamDef, ParamKind, Slider,
};
use rayon::prelude::*;

/// The mesh parameter.
const MESH: ParamDef = ParamDef {
    name: "mesh",
    doc: "The asset (.obj, .gltf, .glb) whose uv layout the texture follows, relative to the graph file; \
          or a map baked before (.png, from `patina bake-mesh`). Empty reads the example crate \
          (`graphs/meshes/crate.obj`).",
    kind: ParamKind::Path { extensions: &["obj", "gltf", "glb", "png"], empty: "built-in" },
    slider: Slider::PLAIN,
};

/// The high-poly mesh parameter.
const HIGH: ParamDef = ParamDef {
    name: "high",
    doc: "A detailed mesh over the same shape, for the `normal` and `height` maps.",
    kind: ParamKind::Path { extensions: &["obj", "gltf", "glb"], empty: "none" },
    slider: Slider::PLAIN,
};

/// The mesh map node.
pub static MESH_MAP: NodeDef = NodeDef {
    id: "mesh_map",
    discontinuity: None,
    buffer: Some(compute),
    work: crate::node::Work::BUFFER,
    label: "Mesh map",
    category: crate::node::Category::Input,
    doc: "A map of the mesh the texture is for, over its uv layout: `ao` (1 open, 0 where nearby \
          surfaces hide the sky), `curvature` (0.5 flat, towards 1 on convex edges, towards 0 in \
          creases: the share of a small ball around the point outside the mesh, after Pottmann \
          et al. 2007), `position` (in the mesh's bounding box, 0 to 1 a side), `world_normal` \
          (`0.5 + 0.5 n`), `thickness` (0 thin, 1 thick), `id` (a colour per material), and from \
          the `high` mesh `normal` (tangent space, MikkTSpace) and `height` (0.5 on the low \
          surface; both flat without one). Baked at the node's resolution with `rays` per texel, spread past the uv \
          islands so filtering does not bleed. Use the same mesh, with mesh-uv mapping, in the \
          3D view. `value` is a grey map (or a colour map's first component), `color` the map.",
    params: &[
        MESH,
        choice("map", "Which map.", "ao", MapKind::NAMES),
        HIGH,
        int("rays", "Rays per texel for ao, curvature and thickness (more: smoother, slower).", 32, 1, 1024),
        float(
            "reach",
            "How far the rays look, as a multiple of each map's own default (occlusion: a fifth \
             of the mesh's diagonal; curvature: 1.5 %, the width of the edge bands; thickness: \
             half; high mesh: 2 %).",
            1.0,
            0.01,
            50.0,
        )
        .soft(0.1, 5.0)
        .log(),
        resolution(Resolution::OUTPUT),
    ],
    inputs: &[],
    outputs: &[scalar_out("value", "A grey map, or a colour map's first component."), color_out("color", "The map.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

/// Bakes (or reads) the map at the node's side: planes value, r, g, b, a.
fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let kind = job.option::<MapKind>("map");
    let (text, path) = job.path("mesh");
    let (rgb, comps) = match named(text, &path).map_err(|e| BufferError::read("mesh", text, &path, e))? {
        Named::Map => (read_map(text, &path, size)?, 3),
        Named::Mesh(_, low) => (bake(job, *low, kind, size)?, kind.components()),
    };
    let mut image = BufferImage::new(size, 5).wrapping(false);
    let n = size * size;
    let (value, rest) = image.data.split_at_mut(n);
    let decode = kind == MapKind::Id;
    value.par_iter_mut().enumerate().for_each(|(i, v)| *v = rgb[i * comps]);
    for c in 0..4 {
        let plane = &mut rest[c * n..(c + 1) * n];
        plane.par_iter_mut().enumerate().for_each(|(i, v)| {
            *v = match c {
                3 => 1.0,
                _ if decode => srgb_decode(rgb[i * comps + c.min(comps - 1)]),
                _ => rgb[i * comps + c.min(comps - 1)],
            }
        });
    }
    Ok(image)
}

/// The map baked from `low` (the node's mesh, or the example crate), `comps` values a texel.
fn bake(job: &BufferJob<'_>, low: SourceMesh, kind: MapKind, size: usize) -> Result<Vec<f32>, BufferError> {
    let (text, path) = job.path("mesh");
    let fail = |e: MeshBakeError| BufferError::read("mesh", text, &path, e);
    let (high_text, high_path) = job.path("high");
    let high = match (!high_text.is_empty()).then(|| named(high_text, &high_path)) {
        None => None,
        Some(Ok(Named::Mesh(_, high))) => Some(*high),
        Some(Ok(Named::Map)) => {
            return Err(fail(MeshBakeError::Settings(format!("`{high_text}` is a map, not a high mesh"))))
        }
        Some(Err(e)) => return Err(BufferError::read("mesh", high_text, &high_path, e)),
    };
    // Without a high mesh the low one stands in: its own normals and height are flat.
    let high = high.or_else(|| kind.needs_high().then(|| low.clone()));
    let (reach, d) = (job.float("reach"), mesh_bake::default_distances(&low));
    let settings = Settings {
        size,
        rays: job.int("rays").clamp(1, 1024) as u32,
        ao_distance: Some(reach * d.ao),
        curvature_radius: Some(reach * d.curvature),
        thickness_distance: Some(reach * d.thickness),
        ray_distance: Some(reach * d.ray),
        margin: (size as u32 / 32).max(2),
        ..Settings::default()
    };
    let cancel = || job.cancelled();
    let watch = Watch { progress: &|_| {}, cancel: &cancel };
    let meshes = Meshes { low: &low, high: high.as_ref(), cage: None };
    match mesh_bake::bake(meshes, &[kind], &settings, &watch) {
        Ok(mut maps) => Ok(maps.maps.remove(0).data),
        Err(MeshBakeError::Cancelled) => Err(BufferError::Cancelled),
        Err(e) => Err(fail(e)),
    }
}

/// What a mesh map node's `mesh` parameter names.
pub enum Named {
    /// A map baked before, which the node reads as it is.
    Map,
    /// A mesh to bake from, with its name for people.
    Mesh(String, Box<SourceMesh>),
}

/// Reads what the `mesh` parameter text `text` names (`path`: where it points): the
/// example crate when empty, a mesh embedded in the graph, or a file.
pub fn named(text: &str, path: &std::path::Path) -> Result<Named, MeshBakeError> {
    if is_map(text) {
        return Ok(Named::Map);
    }
    match text.strip_prefix(EMBEDDED_PREFIX) {
        _ if text.is_empty() => Ok(Named::Mesh("crate (example)".into(), Box::new(example::crate_mesh()))),
        Some(data) => {
            // Text that is not base64 gives no bytes, which then fail to parse and say so.
            let bytes = embedded_bytes(data).unwrap_or_default();
            mesh_bake::source::parse("the embedded mesh", &bytes, None, None)
                .map(|m| Named::Mesh("embedded mesh".into(), Box::new(m)))
        }
        None => {
            let name = path.file_name().map_or(text.to_string(), |n| n.to_string_lossy().into_owned());
            mesh_bake::load(path).map(|m| Named::Mesh(name, Box::new(m)))
        }
    }
}

/// Whether the mesh parameter names a baked map (a PNG file, or an embedded one) rather
/// than a mesh.
fn is_map(text: &str) -> bool {
    match text.strip_prefix(EMBEDDED_PREFIX) {
        Some(data) => embedded_bytes(data).is_ok_and(|b| b.starts_with(b"\x89PNG")),
        None => text.to_ascii_lowercase().ends_with(".png"),
    }
}

/// A map baked before, as RGB in [0, 1] resampled to `size` (nearest texel: maps are data).
fn read_map(text: &str, path: &std::path::Path, size: usize) -> Result<Vec<f32>, BufferError> {
    let picture = read_image(text, path).map_err(|e| BufferError::read("map", text, path, e))?.into_rgb32f();
    let (w, h) = (picture.width() as usize, picture.height() as usize);
    let data = picture.into_raw();
    let mut out = vec![0.0; size * size * 3];
    out.par_chunks_mut(size * 3).enumerate().for_each(|(y, row)| {
        let sy = (y * h / size).min(h - 1);
        for (x, texel) in row.chunks_exact_mut(3).enumerate() {
            let sx = (x * w / size).min(w - 1);
            texel.copy_from_slice(&data[(sy * w + sx) * 3..(sy * w + sx) * 3 + 3]);
        }
    });
    Ok(out)
}
