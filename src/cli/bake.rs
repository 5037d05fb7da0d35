//! `patina bake`: graphs to PNG or EXR files, one per channel, at any seed, with a JSON
//! manifest scripts can read.

use crate::cli::common::{check_jobs_cost, file_digest, prepared_program, rows_bar, start_gpu, usage, BatchArgs};
use crate::cli::Session;
use anyhow::{bail, Result};
use patina::bake::{self, BitDepth, Channel};
use patina::bake_stream;
use patina::json::quote as json_string;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The graph files (.ron): several bake one after the other.
    #[arg(required = true)]
    graph: Vec<PathBuf>,
    /// The PNG to write (with `--channel all`, one file per channel beside it: OUT_height.png, ...).
    /// `{graph}`, `{seed}` and `{channel}` in it are replaced by the graph file's name, the
    /// seed and the channel (needed to tell apart several graphs or seeds).
    #[arg(short, long, value_parser = parse_output)]
    output: PathBuf,
    /// Square size in pixels (default 1024).
    #[arg(long, conflicts_with_all = ["width", "height"])]
    size: Option<u64>,
    /// Width in pixels (with --height).
    #[arg(long, requires = "height")]
    width: Option<u64>,
    /// Height in pixels (with --width).
    #[arg(long, requires = "width")]
    height: Option<u64>,
    /// Which material channel to write: base_color, height, normal, roughness, metallic,
    /// alpha, occlusion, or all.
    #[arg(long, value_parser = parse_channels, default_value = "base_color")]
    channel: Channels,
    /// Bits per component: 8 or 16 for PNG; an EXR is half floats (16, also for the default
    /// 8) or full floats (32).
    #[arg(long, default_value = "8", value_parser = parse_bits)]
    bits: u8,
    #[command(flatten)]
    batch: BatchArgs,
    /// The normal map's convention: opengl (+Y up the image: glTF, Blender, Godot, Unity)
    /// or directx (+Y down: Unreal).
    #[arg(long, default_value = "opengl", value_parser = ["opengl", "directx"])]
    normal: String,
    /// Render on the GPU (wgpu, Vulkan) instead of the CPU; fails if no adapter is found.
    #[arg(long)]
    gpu: bool,
}

/// `--channel`: a material channel by its name, or `all`.
#[derive(Clone, Debug)]
struct Channels(Vec<Channel>);

fn parse_channels(s: &str) -> Result<Channels, String> {
    if s == "all" {
        return Ok(Channels(Channel::ALL.to_vec()));
    }
    Channel::from_name(s).map(|c| Channels(vec![c])).ok_or_else(|| {
        let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
        format!("`{s}` is not a channel; the channels are {}, or all", names.join(", "))
    })
}

/// The output file: the format follows the extension.
fn parse_output(s: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(s);
    match (bake::Format::of(&path), path.extension().and_then(|e| e.to_str())) {
        (Some(_), _) => Ok(path),
        (None, Some(e)) => Err(format!("`.{e}` is not a format Patina writes; the formats are: png, exr")),
        (None, None) => Err("the file needs an extension naming its format; the formats are: png, exr".into()),
    }
}

/// `--bits`: 8, 16 or 32.
pub fn parse_bits(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        "32" => Ok(32),
        _ => Err(format!("`{s}` bits: PNGs are 8 or 16 bits per component, EXRs 16 (half) or 32 (float)")),
    }
}

/// The bit depth `--bits` asks for, for the output's format.
pub fn bit_depth(bits: u8) -> BitDepth {
    match bits {
        16 => BitDepth::Sixteen,
        32 => BitDepth::ThirtyTwo,
        _ => BitDepth::Eight,
    }
}

/// One graph baked at one seed: what the manifest says of it.
struct Baked {
    /// Its number in the whole batch (see `BatchArgs::jobs`).
    job: usize,
    graph: PathBuf,
    seed: u32,
    files: Vec<(PathBuf, Channel)>,
    seconds: f64,
}

/// Bakes every graph at every seed, then says what it wrote (and prints the manifest).
pub fn exec(args: Args, session: &Session) -> Result<()> {
    let (width, height) = match (args.size, args.width, args.height) {
        (Some(s), _, _) => (s, s),
        (None, Some(w), Some(h)) => (w, h),
        _ => (1024, 1024),
    };
    let bits = bit_depth(args.bits);
    if bits == BitDepth::ThirtyTwo && bake::Format::of(&args.output) == Some(bake::Format::Png) {
        return Err(usage("a PNG holds 8 or 16 bits per component: write an .exr for 32-bit floats"));
    }
    // PNGs baked on the CPU stream in bands of rows: only whole images count against the
    // bake's memory limit (buffer nodes are counted on their own, below).
    match streams(args.gpu, &args.output) {
        true => bake::check_sides(width, height, &args.channel.0, bits)?,
        false => bake::check_size(width, height, &args.channel.0, bits)?,
    }
    let seeds = args.batch.seeds();
    let pattern = args.output.to_string_lossy().into_owned();
    if seeds.len() > 1 && !pattern.contains("{seed}") {
        return Err(usage("several seeds would write to one file: put `{seed}` in the output name"));
    }
    if args.graph.len() > 1 && !pattern.contains("{graph}") {
        return Err(usage("several graphs would write to one file: put `{graph}` in the output name"));
    }
    // Every graph's buffers and time are counted before the first is baked: a bake that
    // cannot finish writes nothing.
    let size = (width as u32, height as u32);
    let sizing = args.batch.sizing(size.0, size.1);
    let jobs = args.batch.jobs(&args.graph);
    let normal = args.channel.0.contains(&Channel::Normal);
    check_jobs_cost(session, &jobs, &args.batch, sizing, size, normal)?;
    let gpu = if args.gpu { Some(start_gpu("baking")?) } else { None };
    let mut done = Vec::new();
    for job in jobs {
        let baked = bake_one(&args, session, job.graph, job.seed, (width as u32, height as u32), gpu.as_ref())?;
        done.push(Baked { job: job.number, ..baked });
    }
    for b in &done {
        for (path, channel) in &b.files {
            let depth = bit_depth(args.bits).describe(bake::Format::of(path).unwrap_or(bake::Format::Png));
            eprintln!("wrote {} ({} x {}, {}, {depth})", path.display(), width, height, channel.name());
        }
    }
    if args.batch.json {
        outln!("{}", manifest(&done, &args, (width, height))?);
    }
    Ok(())
}

/// Bakes `graph` at `seed` with the overrides to the files the output pattern names.
fn bake_one(
    args: &Args,
    session: &Session,
    graph: &Path,
    seed: u32,
    size: (u32, u32),
    gpu: Option<&patina::gpu::Gpu>,
) -> Result<Baked> {
    let start = std::time::Instant::now();
    let sizing = args.batch.sizing(size.0, size.1);
    let program = prepared_program(session, graph, &args.batch, seed, sizing, gpu)?;
    let name = graph.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let out = args.output.to_string_lossy().replace("{graph}", &name).replace("{seed}", &seed.to_string());
    let bits = bit_depth(args.bits);
    let request =
        bake::BakeRequest { width: size.0, height: size.1, channels: args.channel.0.clone(), bits, out: out.into() };
    if let Some(dir) = request.out.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        bail!("{}: the output folder {} does not exist", graph.display(), dir.display());
    }
    let paths = bake::file_paths(&request.channels, &request.out);
    if streams(gpu.is_some(), &request.out) {
        // PNGs are written as the bands finish, encoding beside the evaluation.
        let files = request.channels.iter().copied().zip(paths.iter().cloned()).collect();
        let png =
            bake_stream::PngBake { width: size.0, height: size.1, files, bits, directx: args.normal == "directx" };
        let bar = rows_bar(graph, size.1 as u64);
        bake_stream::bake_pngs(&program, &png, &|done, _| bar.set_position(done), &|| false)?;
        bar.finish_and_clear();
    } else {
        let mut images = if let Some(gpu) = gpu {
            gpu.bake(&program, request.width, request.height, &request.channels)?
        } else {
            let bar = rows_bar(graph, size.1 as u64);
            let images =
                bake::bake(&program, size.0, size.1, &request.channels, &|done, _| bar.set_position(done), &|| false)?;
            bar.finish_and_clear();
            images
        };
        if args.normal == "directx" {
            bake::to_directx(&mut images);
        }
        bake::write_files(&images, bits, &request.out)?;
    }
    let files = paths.into_iter().zip(request.channels.iter().copied()).collect();
    Ok(Baked { job: 0, graph: graph.to_path_buf(), seed, files, seconds: start.elapsed().as_secs_f64() })
}

/// Whether a bake to `out` streams its PNGs in bands of rows (on the CPU), or holds whole
/// images (EXR, or on the GPU).
fn streams(gpu: bool, out: &Path) -> bool {
    !gpu && bake::Format::of(out) != Some(bake::Format::Exr)
}

/// The `--json` manifest.
fn manifest(done: &[Baked], args: &Args, size: (u64, u64)) -> Result<String> {
    let overrides = args.batch.overrides_json();
    let mut bakes = Vec::new();
    for b in done {
        let mut files = Vec::new();
        for (path, channel) in &b.files {
            let (size, hash) = file_digest(path)?;
            let format = bake::Format::of(path).unwrap_or(bake::Format::Png);
            let bits = bit_depth(args.bits).stored(format);
            files.push(format!(
                r#"{{"path": {}, "channel": "{}", "format": "{}", "bits": {bits}, "bytes": {}, "sha256": "{hash}"}}"#,
                json_string(&path.display().to_string()),
                channel.name(),
                format.name(),
                size
            ));
        }
        bakes.push(format!(
            r#"{{"job": {}, "graph": {}, "seed": {}, "values": {}, "width": {}, "height": {}, "overrides": [{}], "files": [{}], "seconds": {:.3}}}"#,
            b.job,
            json_string(&b.graph.display().to_string()),
            b.seed,
            args.batch.values_json(),
            size.0,
            size.1,
            overrides.join(", "),
            files.join(", "),
            b.seconds
        ));
    }
    let batch = args.batch.batch_json(&args.graph);
    Ok(format!(r#"{{"patina": "{}", {batch}, "bakes": [{}]}}"#, env!("CARGO_PKG_VERSION"), bakes.join(", ")))
}
