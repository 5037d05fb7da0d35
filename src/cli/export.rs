//! `patina export`: bakes graphs with an export preset (packed channels, formats, the
//! normal convention, a glTF scene, a MaterialX material) into a folder; `--list-presets` lists the presets.

use crate::cli::common::{check_jobs_cost, file_digest, prepared_program, rows_bar, usage, BatchArgs};
use crate::cli::Session;
use anyhow::{Context, Result};
use patina::bake;
use patina::export::{self, ExportRequest, Preset, Presets, Written};
use patina::gltf::GltfMesh;
use patina::json::quote as json_string;
use patina::materialx::{Mode as MaterialXMode, Shader};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The graph files (.ron): several export one after the other.
    #[arg(required_unless_present = "list_presets")]
    graph: Vec<PathBuf>,
    /// The preset: separate, gltf, unreal, unity_hdrp, godot, bevy, or one of the user's
    /// (see --list-presets).
    #[arg(long, required_unless_present = "list_presets")]
    preset: Option<String>,
    /// The folder the files go to (created if missing). `{graph}` and `{seed}` in it are
    /// replaced, like in the preset's file names.
    #[arg(short, long, required_unless_present = "list_presets")]
    output: Option<PathBuf>,
    /// Square size in pixels (default 1024).
    #[arg(long, default_value_t = 1024)]
    size: u64,
    #[command(flatten)]
    batch: BatchArgs,
    /// The mesh of a glTF preset's scene.
    #[arg(long, default_value = "plane", value_parser = ["plane", "sphere"])]
    mesh: String,
    /// The surface shader of a MaterialX preset's material (`--preset materialx`):
    /// gltf_pbr, standard_surface or open_pbr_surface.
    #[arg(long, default_value = "gltf_pbr", value_parser = parse_shader)]
    shader: Shader,
    /// How a MaterialX preset's material holds the graph: hybrid (the nodes with a
    /// faithful MaterialX counterpart translated, editable in any MaterialX tool, the
    /// rest baked beside it as 16-bit PNG images), baked (every channel a baked map) or
    /// procedural (MaterialX nodes only, noise approximated; refused for a graph with a
    /// node that has no counterpart). docs/materialx.md lists every node.
    #[arg(long, default_value = "hybrid", value_parser = parse_materialx_mode)]
    materialx: MaterialXMode,
    /// A folder of the user's presets (`NAME.ron`), besides `presets` in Patina's settings
    /// folder; may be given several times.
    #[arg(long = "presets", value_name = "DIR")]
    presets: Vec<PathBuf>,
    /// List the presets with the files each writes, and stop.
    #[arg(long)]
    list_presets: bool,
}

/// One graph exported at one seed.
struct Exported {
    /// Its number in the whole batch (see `BatchArgs::jobs`).
    job: usize,
    graph: PathBuf,
    seed: u32,
    files: Vec<Written>,
    seconds: f64,
}

/// Exports every graph at every seed with the preset (or lists the presets).
pub fn exec(args: Args, session: &Session) -> Result<()> {
    let mut dirs: Vec<PathBuf> = export::user_dir().into_iter().collect();
    for dir in &args.presets {
        if !dir.is_dir() {
            return Err(usage(&format!("--presets {}: not a folder", dir.display())));
        }
        dirs.push(dir.clone());
    }
    let presets = Presets::load(&dirs)?;
    if args.list_presets {
        return list(&presets);
    }
    let (Some(name), Some(out)) = (&args.preset, &args.output) else {
        return Err(usage("--preset and --output are needed to export"));
    };
    let preset = presets.get(name).map_err(|e| usage(&e.to_string()))?;
    if args.shader != Shader::GltfPbr && preset.materialx.is_none() {
        return Err(usage(&format!("--shader: preset `{name}` writes no MaterialX material")));
    }
    if args.materialx != MaterialXMode::default() && preset.materialx.is_none() {
        return Err(usage(&format!("--materialx: preset `{name}` writes no MaterialX material")));
    }
    bake::check_size(args.size, args.size, &preset.channels(), bake::BitDepth::Sixteen)?;
    let seeds = args.batch.seeds();
    check_names_apart(preset, out, args.graph.len(), seeds.len())?;
    // Every graph's buffers and time are counted before the first is exported (presets
    // hold normal maps).
    let size = (args.size as u32, args.size as u32);
    let sizing = args.batch.sizing(size.0, size.1);
    let jobs = args.batch.jobs(&args.graph);
    check_jobs_cost(session, &jobs, &args.batch, sizing, size, true)?;
    let mut done = Vec::new();
    for job in jobs {
        let exported = export_one(&args, session, preset, job.graph, job.seed, out)?;
        done.push(Exported { job: job.number, ..exported });
    }
    for e in &done {
        for f in &e.files {
            eprintln!("wrote {} ({})", f.path.display(), f.holds);
        }
    }
    if args.batch.json {
        outln!("{}", manifest(&done, &args, preset)?);
    }
    Ok(())
}

/// Several graphs or seeds need `{graph}` or `{seed}` in the folder or in every name.
fn check_names_apart(preset: &Preset, out: &Path, graphs: usize, seeds: usize) -> Result<()> {
    let dir = out.to_string_lossy();
    let apart = |key: &str| dir.contains(key) || preset.files.iter().all(|f| f.name.contains(key));
    if graphs > 1 && !apart("{graph}") {
        return Err(usage("several graphs would write to the same files: put `{graph}` in the folder"));
    }
    if seeds > 1 && !apart("{seed}") {
        return Err(usage("several seeds would write to the same files: put `{seed}` in the folder"));
    }
    Ok(())
}

fn export_one(
    args: &Args,
    session: &Session,
    preset: &Preset,
    graph: &Path,
    seed: u32,
    out: &Path,
) -> Result<Exported> {
    let start = std::time::Instant::now();
    let sizing = args.batch.sizing(args.size as u32, args.size as u32);
    let program = prepared_program(session, graph, &args.batch, seed, sizing, None)?;
    let name = graph.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = PathBuf::from(out.to_string_lossy().replace("{graph}", &name).replace("{seed}", &seed.to_string()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    let size = args.size as u32;
    let mesh = GltfMesh::from_name(&args.mesh).unwrap_or_default();
    let (shader, materialx) = (args.shader, args.materialx);
    // Read once more for its exposed parameters (the program has them applied): the file
    // loaded a moment ago, so a failure here leaves the interface empty.
    let exposed = patina::file::load(graph).map(|g| g.params).unwrap_or_default();
    let request = ExportRequest { width: size, height: size, graph: name, seed, dir, mesh, shader, materialx, exposed };
    let bar = rows_bar(graph, size as u64);
    let files = export::export(&program, preset, &request, &|done, _| bar.set_position(done), &|| false);
    bar.finish_and_clear();
    Ok(Exported { job: 0, graph: graph.to_path_buf(), seed, files: files?, seconds: start.elapsed().as_secs_f64() })
}

fn list(presets: &Presets) -> Result<()> {
    for p in &presets.all {
        let origin = p.origin.as_ref().map_or("shipped".to_string(), |o| o.display().to_string());
        outln!("{} ({origin})", p.name);
        outln!("    {}", p.doc);
        let normal = match p.normal {
            export::NormalConvention::OpenGl => "OpenGL (+Y up)",
            export::NormalConvention::DirectX => "DirectX (+Y down)",
        };
        outln!("    normal maps: {normal}");
        for f in &p.files {
            let bits = f.bits.describe(f.format);
            let space = match f.color_space {
                export::ColorSpace::Srgb => "sRGB",
                export::ColorSpace::Linear => "linear",
            };
            let colour = if f.sources_text.iter().any(|s| s.starts_with("base_color")) { space } else { "data" };
            outln!("    {}  [{}]  {bits}, {colour}", f.name, f.sources_text.join(", "));
        }
        if p.gltf.is_some() {
            outln!("    {{graph}}.gltf + {{graph}}.bin  glTF scene using the files above");
        }
        if p.materialx.is_some() {
            outln!("    {{graph}}.mtlx  MaterialX material using the files above (--shader)");
        }
    }
    Ok(())
}

/// The `--json` manifest.
fn manifest(done: &[Exported], args: &Args, preset: &Preset) -> Result<String> {
    let overrides = args.batch.overrides_json();
    let mut exports = Vec::new();
    for e in done {
        let mut files = Vec::new();
        for f in &e.files {
            let (bytes, hash) = file_digest(&f.path)?;
            files.push(format!(
                r#"{{"path": {}, "holds": {}, "format": "{}", "bits": {}, "bytes": {bytes}, "sha256": "{hash}"}}"#,
                json_string(&f.path.display().to_string()),
                json_string(&f.holds),
                f.format,
                f.bits
            ));
        }
        exports.push(format!(
            r#"{{"job": {}, "graph": {}, "preset": {}, "seed": {}, "values": {}, "width": {}, "height": {}, "overrides": [{}], "files": [{}], "seconds": {:.3}}}"#,
            e.job,
            json_string(&e.graph.display().to_string()),
            json_string(&preset.name),
            e.seed,
            args.batch.values_json(),
            args.size,
            args.size,
            overrides.join(", "),
            files.join(", "),
            e.seconds
        ));
    }
    let batch = args.batch.batch_json(&args.graph);
    Ok(format!(r#"{{"patina": "{}", {batch}, "exports": [{}]}}"#, env!("CARGO_PKG_VERSION"), exports.join(", ")))
}

/// `--shader open_pbr_surface`: one of the MaterialX shaders.
fn parse_materialx_mode(s: &str) -> Result<MaterialXMode, String> {
    MaterialXMode::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = MaterialXMode::ALL.iter().map(|m| m.name()).collect();
        format!("`{s}` is not a MaterialX mode: {}", names.join(", "))
    })
}

fn parse_shader(s: &str) -> Result<Shader, String> {
    Shader::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Shader::ALL.iter().map(|s| s.name()).collect();
        format!("`{s}` is not a MaterialX shader: {}", names.join(", "))
    })
}
