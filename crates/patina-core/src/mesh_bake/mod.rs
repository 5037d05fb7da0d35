//! Mesh maps: what an asset's own shape says about each texel of its uv square, baked into
//! images a graph reads (the `mesh_map` node) and `patina bake-mesh` writes.
//!
//! From the mesh itself: ambient occlusion, curvature, position, world-space normals,
//! thickness and an id per material or part. From a high-poly mesh onto it: a
//! tangent-space normal map (MikkTSpace, as Blender, Unity and Unreal read it) and a height
//! map, by rays cast along the low mesh's normals from a distance (or from a cage).
//!
//! The phases, one module each: `source` reads OBJ and glTF files and checks them, `raster`
//! finds the triangle and barycentric coordinates under each texel centre, `scene` casts
//! single rays on a BVH (the `obvhs` crate) and `packet` 32 rays at a time, `tiles`
//! traces the maps of many short rays (occlusion, curvature) a tile of texels at a time in
//! packets of similar directions, `maps` computes each map at a texel, `transfer` the
//! high-to-low maps, `tangent` the tangent frames, `dilate` spreads the maps past the uv
//! islands' edges. Every texel's rays come from its own index, so the bytes are the same at
//! any thread count.

mod dilate;
pub mod example;
mod maps;
mod packet;
mod raster;
mod scene;
pub mod source;
mod tangent;
mod tiles;
mod transfer;

pub use source::{load, SourceMesh};

use crate::node::Options;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

crate::options! {
    /// The maps a mesh bake makes.
    pub enum MapKind {
        /// Ambient occlusion: 1 where the whole sky is seen, 0 where nearby surfaces hide it.
        Ao = "ao",
        /// Convexity: 0.5 on flat surfaces, above on convex edges, below in creases.
        Curvature = "curvature",
        /// Position in the mesh's bounding box, each axis from 0 to 1.
        Position = "position",
        /// The surface normal in the mesh's own axes, as colour (`0.5 + 0.5 n`).
        WorldNormal = "world_normal",
        /// Thickness: how far rays travel through the mesh inwards, 0 thin to 1 thick.
        Thickness = "thickness",
        /// A flat colour per material (or per part).
        Id = "id",
        /// The high-poly mesh's normals in the low mesh's tangent space (MikkTSpace).
        Normal = "normal",
        /// The high-poly mesh's height over the low one, 0.5 on it.
        Height = "height",
    }
}

impl MapKind {
    /// Values per texel: 1 for grey maps, 3 for colours and vectors.
    pub fn components(self) -> usize {
        match self {
            MapKind::Ao | MapKind::Curvature | MapKind::Thickness | MapKind::Height => 1,
            _ => 3,
        }
    }

    /// Whether this map needs a high-poly mesh.
    pub fn needs_high(self) -> bool {
        matches!(self, MapKind::Normal | MapKind::Height)
    }
}

crate::options! {
    /// What the id map gives its own colour.
    pub enum IdBy {
        /// Each material (OBJ `usemtl`, a glTF primitive's material).
        Material = "material",
        /// Each part (OBJ `o` or `g`, a glTF mesh).
        Part = "part",
    }
}

/// How a mesh bake is made. Distances are in the mesh's units; `None` takes a share of the
/// low mesh's bounding-box diagonal (`DEFAULT_*`).
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The maps' side in texels.
    pub size: usize,
    /// Rays per texel for occlusion, curvature and thickness.
    pub rays: u32,
    /// How far an occluder counts, for ambient occlusion.
    pub ao_distance: Option<f32>,
    /// The radius curvature is measured over (the width of the edge bands).
    pub curvature_radius: Option<f32>,
    /// The longest distance through the mesh, for thickness.
    pub thickness_distance: Option<f32>,
    /// How far outside (and inside) the low mesh the high one is looked for.
    pub ray_distance: Option<f32>,
    /// Texels the maps spread past the uv islands' edges.
    pub margin: u32,
    /// What the id map colours.
    pub id_by: IdBy,
    /// The most memory the bake may take, in bytes.
    pub max_memory: u64,
}

/// The shares of the bounding-box diagonal that distances default to.
pub const DEFAULT_AO_DISTANCE: f32 = 0.2;
/// See [`DEFAULT_AO_DISTANCE`].
pub const DEFAULT_CURVATURE_RADIUS: f32 = 0.015;
/// See [`DEFAULT_AO_DISTANCE`].
pub const DEFAULT_THICKNESS_DISTANCE: f32 = 0.5;
/// See [`DEFAULT_AO_DISTANCE`].
pub const DEFAULT_RAY_DISTANCE: f32 = 0.02;
/// The largest side a mesh map may have.
pub const MAX_SIZE: usize = 16384;
/// The most rays per texel.
pub const MAX_RAYS: u32 = 4096;

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            size: 1024,
            rays: 64,
            ao_distance: None,
            curvature_radius: None,
            thickness_distance: None,
            ray_distance: None,
            margin: 16,
            id_by: IdBy::Material,
            max_memory: crate::bake::MEMORY_LIMIT,
        }
    }
}

/// The distances a bake used, resolved from [`Settings`] and the mesh's size.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Distances {
    /// Ambient occlusion's reach.
    pub ao: f32,
    /// Curvature's radius.
    pub curvature: f32,
    /// Thickness's longest distance.
    pub thickness: f32,
    /// The high mesh's search distance.
    pub ray: f32,
}

/// What a bake found worth telling, beside its maps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Triangles of the low mesh.
    pub triangles: usize,
    /// Share of the image's texels inside some uv triangle.
    pub covered: f32,
    /// Share of covered texels under more than one triangle (overlapping or mirrored uvs).
    pub overlapping: f32,
    /// Share of covered texels on triangles at a non-manifold edge (one that three or more
    /// triangles share).
    pub non_manifold: f32,
    /// Share of the high mesh's rays that found no surface (when there is one).
    pub missed: Option<f32>,
    /// The distances used.
    pub distances: Distances,
    /// Warnings for people, each naming its file.
    pub warnings: Vec<String>,
}

/// One baked map: `size * size * kind.components()` values, interleaved, rows from v = 0.
/// Values are linear in [0, 1] except the id map's, which are sRGB-encoded colours.
#[derive(Clone, Debug, PartialEq)]
pub struct BakedMap {
    /// Which map.
    pub kind: MapKind,
    /// Its values.
    pub data: Vec<f32>,
}

/// A bake's maps, in the order asked for, and its report.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshMaps {
    /// The maps' side.
    pub size: usize,
    /// The maps.
    pub maps: Vec<BakedMap>,
    /// What was found.
    pub report: Report,
}

/// Why a mesh bake cannot be made; each message names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshBakeError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file that is not a mesh Patina reads, or a broken one.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A map that needs a high-poly mesh, asked for without one.
    #[error("the {} map is baked from a high-poly mesh onto the low one: give one with --high", .0.name())]
    NeedsHigh(MapKind),
    /// A size or ray count out of range.
    #[error("{0}")]
    Settings(String),
    /// More memory than allowed, counted before any work.
    #[error(
        "{path}: baking {triangles} triangles at {size} x {size} needs about {needed} MB, over the limit of {limit} MB"
    )]
    Memory {
        /// The low mesh.
        path: String,
        /// Triangles of both meshes.
        triangles: usize,
        /// The maps' side.
        size: usize,
        /// Megabytes needed.
        needed: u64,
        /// Megabytes allowed.
        limit: u64,
    },
    /// A high mesh that the low mesh's rays mostly miss.
    #[error(
        "{high}: {share:.0}% of the rays from {low} find no surface within {distance}; \
         the meshes do not overlap there (a larger --ray-distance, or a cage, reaches further)"
    )]
    HighMissed {
        /// The high mesh.
        high: String,
        /// The low mesh.
        low: String,
        /// Percent of rays that hit nothing.
        share: f32,
        /// The search distance used.
        distance: f32,
    },
    /// The caller cancelled the bake.
    #[error("cancelled")]
    Cancelled,
}

/// The meshes of a bake: the low one whose uvs the maps follow, an optional high one the
/// normal and height maps come from, an optional cage (the low mesh pushed out) rays start on.
#[derive(Clone, Copy, Debug)]
pub struct Meshes<'a> {
    /// The mesh whose uvs the maps follow.
    pub low: &'a SourceMesh,
    /// The detailed mesh, for `normal` and `height`.
    pub high: Option<&'a SourceMesh>,
    /// The cage: the low mesh's triangles with other positions.
    pub cage: Option<&'a SourceMesh>,
}

/// Calls `progress` with the share done (from any thread); a `true` from `cancel` stops.
pub struct Watch<'a> {
    /// The share of texels done, 0 to 1.
    pub progress: &'a (dyn Fn(f32) + Sync),
    /// Whether to stop.
    pub cancel: &'a (dyn Fn() -> bool + Sync),
}

impl Watch<'_> {
    /// A watch that shows nothing and never cancels.
    pub fn none() -> Watch<'static> {
        Watch { progress: &|_| {}, cancel: &|| false }
    }
}

/// Bakes `kinds` from `meshes` at `settings`: checks everything first (sizes, memory, the
/// meshes), then rasterises the low mesh's uvs, casts the rays texel by texel on all
/// threads, and dilates each map past its islands.
pub fn bake(
    meshes: Meshes<'_>,
    kinds: &[MapKind],
    settings: &Settings,
    watch: &Watch<'_>,
) -> Result<MeshMaps, MeshBakeError> {
    check_settings(meshes, kinds, settings)?;
    let low = meshes.low;
    let size = settings.size;
    let coverage = raster::Coverage::of(&low.mesh, size);
    let mut report = coverage.report(low);
    let distances = distances(low, settings);
    report.distances = distances;
    let packets = (tiles::count(kinds) > 0).then(|| packet::Packets::new(&low.mesh));
    let low_scene = kinds.contains(&MapKind::Thickness).then(|| scene::Scene::new(&low.mesh));
    let high = meshes.high.filter(|_| kinds.iter().any(|k| k.needs_high()));
    let high_scene = high.map(|h| (h, scene::Scene::new(&h.mesh)));
    let frames = kinds.contains(&MapKind::Normal).then(|| tangent::Frames::of(&low.mesh));
    let bounds = low.mesh.bounds();
    let context = maps::Context {
        low,
        packets: packets.as_ref(),
        scene: low_scene.as_ref(),
        settings,
        distances,
        bounds,
        lift: maps::lift(bounds),
        turns: maps::turns(settings.rays),
        transfer: high_scene.as_ref().map(|(high, scene)| transfer::Transfer {
            high,
            scene,
            cage: meshes.cage,
            frames: frames.as_ref(),
            distance: distances.ray,
            low,
        }),
    };
    // The traced maps first, then the rest texel by texel: each phase has its share of the
    // progress bar by its rough cost.
    let traced_share = traced_share(kinds);
    let progress = |p: f32| (watch.progress)(p * traced_share);
    let traced = tiles::trace(&coverage, kinds, &context, &Watch { progress: &progress, cancel: watch.cancel })?;
    let progress = |p: f32| (watch.progress)(traced_share + p * (1.0 - traced_share));
    let texel_watch = Watch { progress: &progress, cancel: watch.cancel };
    let mut baked = texel_values(&coverage, kinds, &context, &traced, &texel_watch)?;
    if let Some(t) = &context.transfer {
        report.missed = Some(baked.misses as f32 / coverage.covered().max(1) as f32);
        check_misses(meshes, t.distance, &mut report)?;
    }
    let maps = kinds
        .iter()
        .zip(baked.planes.drain(..))
        .map(|(&kind, values)| {
            let data = dilate::dilate(&coverage, values, kind.components(), settings.margin);
            BakedMap { kind, data }
        })
        .collect();
    Ok(MeshMaps { size, maps, report })
}

/// The share of a bake of `kinds` that tracing its occlusion and curvature takes: about
/// even with the others that cast rays, nearly all of it beside those that do not.
fn traced_share(kinds: &[MapKind]) -> f32 {
    let traced = tiles::count(kinds) as f32;
    let others = kinds.iter().filter(|k| matches!(k, MapKind::Thickness) || k.needs_high()).count() as f32;
    traced / (traced + others + 0.05)
}

/// What a texel outside every island holds when no margin reaches it.
fn empty_value(kind: MapKind) -> [f32; 3] {
    match kind {
        MapKind::Ao => [1.0; 3],
        MapKind::Normal => [0.5, 0.5, 1.0],
        MapKind::Curvature | MapKind::Height => [0.5; 3],
        _ => [0.0; 3],
    }
}

/// Refuses what cannot be baked before any work: sizes, ray counts, missing meshes, a
/// cage that is not the low mesh's, and memory.
fn check_settings(meshes: Meshes<'_>, kinds: &[MapKind], settings: &Settings) -> Result<(), MeshBakeError> {
    if settings.size == 0 || settings.size > MAX_SIZE {
        return Err(MeshBakeError::Settings(format!(
            "a map is 1 to {MAX_SIZE} texels on a side, not {}",
            settings.size
        )));
    }
    if settings.rays == 0 || settings.rays > MAX_RAYS {
        return Err(MeshBakeError::Settings(format!("rays per texel are 1 to {MAX_RAYS}, not {}", settings.rays)));
    }
    for d in [settings.ao_distance, settings.curvature_radius, settings.thickness_distance, settings.ray_distance] {
        if let Some(d) = d.filter(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(MeshBakeError::Settings(format!("distances are positive numbers, not {d}")));
        }
    }
    if let Some(kind) = kinds.iter().find(|k| k.needs_high() && meshes.high.is_none()) {
        return Err(MeshBakeError::NeedsHigh(*kind));
    }
    meshes.low.check_bakeable()?;
    if let Some(high) = meshes.high {
        high.check_triangles()?;
    }
    if let Some(cage) = meshes.cage {
        cage.check_cage_of(meshes.low)?;
    }
    let needed = memory_needed(meshes, kinds, settings.size);
    if needed > settings.max_memory {
        let triangles = meshes.low.triangles() + meshes.high.map_or(0, |h| h.triangles());
        let mb = |b: u64| b.div_ceil(1 << 20);
        return Err(MeshBakeError::Memory {
            path: meshes.low.path.clone(),
            triangles,
            size: settings.size,
            needed: mb(needed),
            limit: mb(settings.max_memory),
        });
    }
    Ok(())
}

/// Bytes a bake takes at most: the meshes and their BVHs, the texel table, the maps (in
/// floats, then dilated copies).
pub fn memory_needed(meshes: Meshes<'_>, kinds: &[MapKind], size: usize) -> u64 {
    let mesh = |m: &SourceMesh| m.mesh.positions.len() as u64 * 36 + m.triangles() as u64 * 200;
    let texels = (size * size) as u64;
    let components: u64 = kinds.iter().map(|k| k.components() as u64).sum();
    let traced = tiles::count(kinds) as u64;
    mesh(meshes.low) + meshes.high.map_or(0, mesh) + texels * (4 + 24) + texels * (components * 2 + traced) * 4
}

/// The distances to use: those given, else [`default_distances`].
fn distances(low: &SourceMesh, settings: &Settings) -> Distances {
    let d = default_distances(low);
    Distances {
        ao: settings.ao_distance.unwrap_or(d.ao),
        curvature: settings.curvature_radius.unwrap_or(d.curvature),
        thickness: settings.thickness_distance.unwrap_or(d.thickness),
        ray: settings.ray_distance.unwrap_or(d.ray),
    }
}

/// The distances a bake of `low` takes when none are given: the `DEFAULT_*` shares of its
/// bounding box's diagonal.
pub fn default_distances(low: &SourceMesh) -> Distances {
    let (lo, hi) = low.mesh.bounds();
    let diagonal = (hi - lo).length().max(1e-6);
    Distances {
        ao: DEFAULT_AO_DISTANCE * diagonal,
        curvature: DEFAULT_CURVATURE_RADIUS * diagonal,
        thickness: DEFAULT_THICKNESS_DISTANCE * diagonal,
        ray: DEFAULT_RAY_DISTANCE * diagonal,
    }
}

/// A high mesh most rays miss is an error; some misses are a warning.
fn check_misses(meshes: Meshes<'_>, distance: f32, report: &mut Report) -> Result<(), MeshBakeError> {
    let share = 100.0 * report.missed.unwrap_or(0.0);
    let high = meshes.high.map_or(String::new(), |h| h.path.clone());
    if share > 50.0 {
        return Err(MeshBakeError::HighMissed { high, low: meshes.low.path.clone(), share, distance });
    }
    if share >= 0.05 {
        report.warnings.push(format!(
            "{high}: {share:.1}% of the low mesh's texels find no surface of it within {distance}; \
             they read flat (a larger --ray-distance or a cage reaches further)"
        ));
    }
    Ok(())
}

/// Every map's values at every covered texel (uncovered ones hold their empty value), and
/// how many texels' rays missed the high mesh.
struct TexelValues {
    planes: Vec<Vec<f32>>,
    misses: usize,
}

/// Computes every map at every covered texel, in parallel over rows: all maps' values of a
/// texel side by side, split into one plane per map at the end.
fn texel_values(
    coverage: &raster::Coverage,
    kinds: &[MapKind],
    context: &maps::Context<'_>,
    traced: &tiles::TracedMaps,
    watch: &Watch<'_>,
) -> Result<TexelValues, MeshBakeError> {
    let size = coverage.size;
    let stride: usize = kinds.iter().map(|k| k.components()).sum();
    let mut empty = Vec::with_capacity(stride);
    for k in kinds {
        empty.extend_from_slice(&empty_value(*k)[..k.components()]);
    }
    let mut all = vec![0.0f32; size * size * stride];
    let (done, misses, stop) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicBool::new(false));
    all.par_chunks_mut(size * stride).enumerate().for_each(|(y, row)| {
        if stop.load(Ordering::Relaxed) || (watch.cancel)() {
            stop.store(true, Ordering::Relaxed);
            return;
        }
        let mut missed = 0;
        for (x, out) in row.chunks_exact_mut(stride).enumerate() {
            match coverage.texel_at(y * size + x) {
                Some(texel) => missed += usize::from(context.texel(texel, kinds, traced, out)),
                None => out.copy_from_slice(&empty),
            }
        }
        misses.fetch_add(missed, Ordering::Relaxed);
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        (watch.progress)(d as f32 / size as f32);
    });
    if stop.load(Ordering::Relaxed) {
        return Err(MeshBakeError::Cancelled);
    }
    let mut planes = Vec::with_capacity(kinds.len());
    let mut offset = 0;
    for k in kinds {
        let c = k.components();
        planes.push(all.chunks_exact(stride).flat_map(|t| t[offset..offset + c].iter().copied()).collect());
        offset += c;
    }
    Ok(TexelValues { planes, misses: misses.load(Ordering::Relaxed) })
}
