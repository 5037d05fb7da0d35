//! `patina bake-mesh`: the maps an asset's shape gives (occlusion, curvature, position,
//! normals, thickness, ids; normal and height from a high-poly mesh) baked into its uv
//! layout, as PNG or EXR files with a JSON manifest.

use crate::cli::common::{file_digest, parse_bytes, rows_bar, usage};
use anyhow::{Context as _, Result};
use patina::bake::{write_pixels, BitDepth, Format, Pixels};
use patina::json::quote as json_string;
use patina::mesh_bake::{self, IdBy, MapKind, Meshes, Settings, SourceMesh, Watch};
use patina::node::Options;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The mesh whose uv layout the maps follow (.obj, .gltf, .glb).
    mesh: PathBuf,
    /// A detailed mesh over the same shape, for the normal and height maps.
    #[arg(long, value_name = "HIGH")]
    high: Option<PathBuf>,
    /// The low mesh with its vertices pushed out past the high one (same triangles): rays
    /// start on it instead of at --ray-distance along the normals.
    #[arg(long, value_name = "CAGE", requires = "high")]
    cage: Option<PathBuf>,
    /// The maps, separated by commas: ao, curvature, position, world_normal, thickness, id,
    /// normal, height (the last two need --high); `all` is every map the meshes allow.
    #[arg(long, value_delimiter = ',', required = true, value_name = "LIST")]
    maps: Vec<String>,
    /// The folder to write the maps in (made if missing): MESH_ao.png, MESH_normal.png, ...
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// Side of the maps in texels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(16..=16384))]
    size: u32,
    /// Rays per texel for ao, curvature and thickness (more is smoother and slower).
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=4096))]
    rays: u32,
    /// How far an occluder counts for ao, in the mesh's units (default: a fifth of its
    /// bounding box's diagonal).
    #[arg(long, value_name = "DISTANCE")]
    ao_distance: Option<f32>,
    /// The radius curvature is measured over: the width of the edge bands (default: 1.5% of
    /// the diagonal).
    #[arg(long, value_name = "DISTANCE")]
    curvature_radius: Option<f32>,
    /// The thickness that reads as 1 (default: half the diagonal).
    #[arg(long, value_name = "DISTANCE")]
    thickness_distance: Option<f32>,
    /// How far outside and inside the low mesh the high one is looked for (default: 2% of
    /// the diagonal).
    #[arg(long, value_name = "DISTANCE")]
    ray_distance: Option<f32>,
    /// Texels the maps spread past the uv islands' edges, so mip levels do not bleed.
    #[arg(long, default_value_t = 16)]
    margin: u32,
    /// What the id map colours: material or part.
    #[arg(long, default_value = "material", value_parser = parse_id_by)]
    id_by: IdBy,
    /// png or exr.
    #[arg(long, default_value = "png", value_parser = ["png", "exr"])]
    format: String,
    /// Bits per component: 8 or 16 for PNG; 16 (half) or 32 for EXR.
    #[arg(long, default_value = "8", value_parser = crate::cli::bake::parse_bits)]
    bits: u8,
    /// Print a JSON manifest on stdout: the meshes, settings, what was found and every file
    /// (path, map, format, bits, bytes, SHA-256).
    #[arg(long)]
    json: bool,
    /// The most memory the bake may take (`800MB`, `12GB`); a bigger one is refused before
    /// any work. Default: 80 % of the memory free now.
    #[arg(long, value_parser = parse_bytes, value_name = "BYTES")]
    max_memory: Option<u64>,
}

fn parse_id_by(s: &str) -> Result<IdBy, String> {
    IdBy::ALL.iter().copied().find(|k| k.name() == s).ok_or_else(|| format!("`{s}` is not material or part"))
}

/// The maps `--maps` names, in order, each once.
fn parse_maps(list: &[String], high: bool) -> Result<Vec<MapKind>> {
    let mut kinds = Vec::new();
    for name in list.iter().map(|s| s.trim()) {
        let add: Vec<MapKind> = match name {
            "all" => MapKind::ALL.iter().copied().filter(|k| high || !k.needs_high()).collect(),
            _ => match MapKind::ALL.iter().find(|k| k.name() == name) {
                Some(k) => vec![*k],
                None => return Err(usage(&format!("`{name}` is not a map: {}, or all", MapKind::NAMES.join(", ")))),
            },
        };
        for k in add {
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    Ok(kinds)
}

/// Reads the meshes, bakes, writes one file per map, says what it wrote and found.
pub fn exec(args: Args) -> Result<()> {
    let kinds = parse_maps(&args.maps, args.high.is_some())?;
    let (format, bits) = format_and_bits(&args)?;
    let low = mesh_bake::load(&args.mesh)?;
    let high = args.high.as_deref().map(mesh_bake::load).transpose()?;
    let cage = args.cage.as_deref().map(mesh_bake::load).transpose()?;
    let settings = settings(&args);
    let meshes = Meshes { low: &low, high: high.as_ref(), cage: cage.as_ref() };
    let start = std::time::Instant::now();
    let rows = u64::from(args.size);
    let bar = rows_bar(&args.mesh, rows);
    let progress = |f: f32| bar.set_position((f * rows as f32).round() as u64);
    let maps = mesh_bake::bake(meshes, &kinds, &settings, &Watch { progress: &progress, cancel: &|| false })?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    for w in &maps.report.warnings {
        eprintln!("warning: {w}");
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("making the output folder {}", args.output.display()))?;
    let mut files = Vec::new();
    for map in &maps.maps {
        let path = args.output.join(format!("{}_{}.{}", stem(&args.mesh), map.kind.name(), format.name()));
        let side = maps.size as u32;
        let pixels = Pixels { data: &map.data, comps: map.kind.components(), width: side, height: side };
        write_pixels(pixels, format, bits, &path)?;
        eprintln!("wrote {} ({side} x {side}, {})", path.display(), map.kind.name());
        files.push((path, map.kind));
    }
    if args.json {
        outln!("{}", manifest(&args, &low, &maps, &files, (format, bits), seconds)?);
    }
    Ok(())
}

/// The output format and its bits, refusing pairs a file cannot hold.
fn format_and_bits(args: &Args) -> Result<(Format, BitDepth)> {
    let format = if args.format == "exr" { Format::Exr } else { Format::Png };
    let bits = crate::cli::bake::bit_depth(args.bits);
    if format == Format::Png && bits == BitDepth::ThirtyTwo {
        return Err(usage("a PNG holds 8 or 16 bits: use --format exr for 32-bit floats"));
    }
    Ok((format, bits))
}

/// The core's settings from the arguments.
fn settings(args: &Args) -> Settings {
    Settings {
        size: args.size as usize,
        rays: args.rays,
        ao_distance: args.ao_distance,
        curvature_radius: args.curvature_radius,
        thickness_distance: args.thickness_distance,
        ray_distance: args.ray_distance,
        margin: args.margin,
        id_by: args.id_by,
        max_memory: args.max_memory.or_else(patina::buffer::default_memory_limit).unwrap_or(u64::MAX),
    }
}

/// A file's name without its extension.
fn stem(path: &Path) -> String {
    path.file_stem().map_or("mesh".into(), |s| s.to_string_lossy().into_owned())
}

/// The `--json` manifest.
fn manifest(
    args: &Args,
    low: &SourceMesh,
    maps: &mesh_bake::MeshMaps,
    files: &[(PathBuf, MapKind)],
    (format, bits): (Format, BitDepth),
    seconds: f64,
) -> Result<String> {
    let path = |p: &Option<PathBuf>| p.as_ref().map_or("null".into(), |p| json_string(&p.display().to_string()));
    let mut entries = Vec::new();
    for (file, kind) in files {
        let (bytes, hash) = file_digest(file)?;
        entries.push(format!(
            r#"{{"path": {}, "map": "{}", "format": "{}", "bits": {}, "bytes": {bytes}, "sha256": "{hash}"}}"#,
            json_string(&file.display().to_string()),
            kind.name(),
            format.name(),
            bits.stored(format),
        ));
    }
    let r = &maps.report;
    let d = r.distances;
    let warnings: Vec<String> = r.warnings.iter().map(|w| json_string(w)).collect();
    Ok(format!(
        concat!(
            r#"{{"patina": "{}", "mesh": {}, "high": {}, "cage": {}, "size": {}, "rays": {}, "triangles": {}, "#,
            r#""distances": {{"ao": {}, "curvature": {}, "thickness": {}, "ray": {}}}, "#,
            r#""covered": {:.6}, "overlapping": {:.6}, "non_manifold": {:.6}, "missed": {}, "#,
            r#""warnings": [{}], "files": [{}], "seconds": {:.3}}}"#
        ),
        env!("CARGO_PKG_VERSION"),
        json_string(&low.path),
        path(&args.high),
        path(&args.cage),
        maps.size,
        args.rays,
        r.triangles,
        d.ao,
        d.curvature,
        d.thickness,
        d.ray,
        r.covered,
        r.overlapping,
        r.non_manifold,
        r.missed.map_or("null".into(), |m| format!("{m:.6}")),
        warnings.join(", "),
        entries.join(", "),
        seconds
    ))
}
