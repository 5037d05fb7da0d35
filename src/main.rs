//! The `patina` command line: bake, check, sample, list nodes.
//!
//! Exit codes scripts can trust: 0 success, 1 an invalid graph or an I/O error (one clear
//! message on stderr), 2 bad usage (clap's own code).

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use patina::bake::{self, BitDepth, Channel};
use patina::bake_stream;
use patina::compile::{self, Program, Severity};
use patina::json::quote as json_string;
use patina::node::ParamKind;
use patina::value::Batch;
use patina::wgsl::{self, ParamSource, Root};
use patina::{file, nodes};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `println!` that returns the write's error instead of panicking, so that a reader who
/// goes away (`patina nodes | head -1`) ends the command quietly (see [`main`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        writeln!(std::io::stdout().lock(), $($arg)*)?
    };
}

mod export_command;

/// An error whose message is already complete, with its own `error:` or `warning:` on
/// each line: printed as it is.
#[derive(Debug)]
struct Reported(String);

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Reported {}

/// Diagnostics as lines of an error message: `error: FILE: node `x`: ...`.
fn reported(path: &Path, diags: &[compile::Diagnostic]) -> anyhow::Error {
    let lines: Vec<String> = diags.iter().map(|d| located(path, d)).collect();
    Reported(lines.join("\n")).into()
}

/// One diagnostic with its file: `error: FILE: node `x`: message`.
fn located(path: &Path, d: &compile::Diagnostic) -> String {
    let level = d.severity.name();
    match &d.node {
        Some(n) => format!("{level}: {}: node `{n}`: {}", path.display(), d.message),
        None => format!("{level}: {}: {}", path.display(), d.message),
    }
}
#[derive(Parser)]
#[command(name = "patina", version, about = "Procedural texture graphs: bake, check and inspect them.")]
struct Cli {
    /// Without a command, the editor opens.
    #[command(subcommand)]
    command: Option<Command>,
    /// A folder of subgraphs that `Library("name")` references find (`name.ron`), before
    /// the library shipped with Patina; may be given several times.
    #[arg(long = "library", global = true, value_name = "DIR")]
    library: Vec<PathBuf>,
}

/// The subgraph library of this run (`--library` folders, then the shipped one).
static LIBRARY: std::sync::OnceLock<patina::subgraph::Library> = std::sync::OnceLock::new();

fn library() -> &'static patina::subgraph::Library {
    LIBRARY.get_or_init(patina::subgraph::Library::default)
}

/// Where the subgraphs of the graph file at `path` resolve.
fn context(path: &Path) -> patina::subgraph::Context<'_> {
    patina::subgraph::Context { dir: path.parent(), library: library(), outer: &[], overrides: &[] }
}

#[derive(Subcommand)]
enum Command {
    /// Open the editor (the default when no command is given).
    Edit {
        /// The graph file to open; the example wood graph if omitted.
        graph: Option<PathBuf>,
    },
    /// Bake a graph to PNG or EXR, one file per channel.
    Bake(BakeArgs),
    /// Bake a graph for an engine or a glTF viewer with an export preset: packed channels
    /// (ORM, mask maps), each file's format and bits, the normal convention, a .gltf scene.
    Export(export_command::ExportArgs),
    /// Validate a graph file and print its diagnostics; exit 0 only when it is valid.
    Check {
        /// The graph file (.ron).
        graph: PathBuf,
    },
    /// Print the values of a node's outputs at one point (for debugging a graph).
    Sample {
        /// The graph file (.ron).
        graph: PathBuf,
        /// The point `x,y,z` (uv is taken as `x,y`, the normal as `0,0,1`).
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
        at: [f32; 3],
        /// The node to sample; the output node if omitted.
        #[arg(long)]
        node: Option<String>,
    },
    /// Print the graph's generated WGSL module (validated by naga).
    Wgsl {
        /// The graph file (.ron).
        graph: PathBuf,
        /// A self-contained module: parameter values written in, no buffer binding, ready
        /// to paste into another wgpu or Bevy shader and call `patina_material(ctx)`.
        #[arg(long)]
        standalone: bool,
    },
    /// List the node library with parameters, ports and docs.
    Nodes {
        /// Show only this node type.
        id: Option<String>,
    },
    /// List the subgraph library (shipped graphs and `--library` folders) with each
    /// graph's ports and exposed parameters.
    Library,
}

#[derive(clap::Args)]
struct BakeArgs {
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
    /// alpha, or all.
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

/// What `patina bake` and `patina export` share: seeds, overrides and the manifest.
#[derive(clap::Args)]
struct BatchArgs {
    /// Added to every node's seed: the same graph with another pattern.
    #[arg(long, default_value_t = 0, conflicts_with = "seeds")]
    seed: u32,
    /// One bake per seed from A to B included (`3..7`); put `{seed}` in the output name.
    #[arg(long, value_parser = parse_seeds, value_name = "A..B")]
    seeds: Option<(u32, u32)>,
    /// Sets a parameter for this bake: `NODE.PARAM=VALUE`, checked like the file's values;
    /// `wall/mortar.scale=3` reaches inside a subgraph instance, `wall.rows=12` sets an
    /// instance's exposed parameter. May be given several times.
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    set: Vec<patina::subgraph::Override>,
    /// Print a JSON manifest on stdout: every bake's graph, seed, overrides, files (path,
    /// what each holds, format, bits, bytes, SHA-256) and time. Progress stays on stderr.
    #[arg(long)]
    json: bool,
}

impl BatchArgs {
    /// The seeds to bake, in order.
    fn seeds(&self) -> Vec<u32> {
        match self.seeds {
            Some((a, b)) => (a..=b).collect(),
            None => vec![self.seed],
        }
    }

    /// The overrides as JSON string literals.
    fn overrides_json(&self) -> Vec<String> {
        self.set.iter().map(|o| json_string(&o.to_string())).collect()
    }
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

fn parse_bits(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        "32" => Ok(32),
        _ => Err(format!("`{s}` bits: PNGs are 8 or 16 bits per component, EXRs 16 (half) or 32 (float)")),
    }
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

/// The bit depth `--bits` asks for, for the output's format.
fn bit_depth(bits: u8) -> BitDepth {
    match bits {
        16 => BitDepth::Sixteen,
        32 => BitDepth::ThirtyTwo,
        _ => BitDepth::Eight,
    }
}

fn parse_seeds(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}` is not a range of seeds: write A..B (3..7)"))?;
    let a: u32 = a.trim().parse().map_err(|_| format!("`{a}` is not a seed (a whole number)"))?;
    let b: u32 = b.trim().parse().map_err(|_| format!("`{b}` is not a seed (a whole number)"))?;
    if b < a {
        return Err(format!("{a}..{b} is empty: the second seed is the last one baked"));
    }
    if b - a >= 10_000 {
        return Err(format!("{a}..{b} is {} bakes; at most 10000 in one call", b as u64 - a as u64 + 1));
    }
    Ok((a, b))
}

fn parse_point(s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, found `{s}`"));
    }
    let mut p = [0.0; 3];
    for (o, t) in p.iter_mut().zip(parts) {
        *o = t.trim().parse::<f32>().map_err(|e| format!("`{t}`: {e}"))?;
        if !o.is_finite() {
            return Err(format!("`{t}` is not a finite number"));
        }
    }
    Ok(p)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        // The reader of our output went away (`| head`): nothing is wrong.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) if e.is::<Reported>() => {
            eprintln!("{e}");
            ExitCode::from(1)
        }
        Err(e) if e.is::<Usage>() => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Whether `e` is a write to a pipe whose reader has gone.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe))
}

fn run(cli: Cli) -> Result<ExitCode> {
    for dir in &cli.library {
        if !dir.is_dir() {
            bail!("--library {}: not a folder", dir.display());
        }
    }
    let _ = LIBRARY.set(patina::subgraph::Library { dirs: cli.library.clone() });
    let Some(command) = cli.command else {
        patina::editor::run(None).map_err(|e| anyhow::anyhow!("the editor failed: {e}"))?;
        return Ok(ExitCode::SUCCESS);
    };
    match command {
        Command::Edit { graph } => {
            patina::editor::run(graph).map_err(|e| anyhow::anyhow!("the editor failed: {e}"))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bake(args) => bake_command(args).map(|()| ExitCode::SUCCESS),
        Command::Export(args) => export_command::run(args).map(|()| ExitCode::SUCCESS),
        Command::Check { graph } => check_command(&graph),
        Command::Sample { graph, at, node } => sample_command(&graph, at, node.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Wgsl { graph, standalone } => wgsl_command(&graph, standalone).map(|()| ExitCode::SUCCESS),
        Command::Nodes { id } => nodes_command(id.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Library => library_command().map(|()| ExitCode::SUCCESS),
    }
}

/// Loads and compiles a graph, turning diagnostics into one error message.
fn load_program(path: &Path) -> Result<Program> {
    let graph = file::load(path)?;
    match compile::compile_in(&graph, &context(path)) {
        Ok(p) => {
            for w in &p.warnings {
                eprintln!("{}", located(path, w));
            }
            Ok(p)
        }
        Err(diags) => Err(reported(path, &diags)),
    }
}

/// Computes the buffer nodes upstream of node `root` (reaction-diffusion, quilting...),
/// with a progress bar; relative paths are read from the graph file's folder.
fn prepare_buffers(program: &mut Program, path: &Path, root: usize, gpu: Option<&patina::gpu::Gpu>) -> Result<()> {
    if !program.has_buffers() {
        return Ok(());
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}%")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let progress = |node: &str, fraction: f32| {
        bar.set_message(format!("computing `{node}`"));
        bar.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    };
    let cache = patina::buffer::BufferCache::new();
    let env = patina::buffer::BufferEnv { progress: &progress, ..patina::buffer::BufferEnv::new(&cache) }
        .with_base_dir(path.parent())
        .with_gpu(gpu.map(|g| g as &dyn patina::buffer::BufferAccelerator));
    let result = program.prepare_buffers(&env, Some(root));
    bar.finish_and_clear();
    match result {
        Ok(()) => Ok(()),
        Err(patina::buffer::PrepareError::Failed(diags)) => Err(reported(path, &diags)),
        Err(e) => Err(anyhow::anyhow!("{}: {e}", path.display())),
    }
}

/// One graph baked at one seed: what the manifest says of it.
struct Baked {
    graph: PathBuf,
    seed: u32,
    files: Vec<(PathBuf, Channel)>,
    seconds: f64,
}

fn bake_command(args: BakeArgs) -> Result<()> {
    let (width, height) = match (args.size, args.width, args.height) {
        (Some(s), _, _) => (s, s),
        (None, Some(w), Some(h)) => (w, h),
        _ => (1024, 1024),
    };
    let bits = bit_depth(args.bits);
    if bits == BitDepth::ThirtyTwo && bake::Format::of(&args.output) == Some(bake::Format::Png) {
        return Err(usage("a PNG holds 8 or 16 bits per component: write an .exr for 32-bit floats"));
    }
    bake::check_size(width, height, &args.channel.0, bits)?;
    let seeds = args.batch.seeds();
    let pattern = args.output.to_string_lossy().into_owned();
    if seeds.len() > 1 && !pattern.contains("{seed}") {
        return Err(usage("several seeds would write to one file: put `{seed}` in the output name"));
    }
    if args.graph.len() > 1 && !pattern.contains("{graph}") {
        return Err(usage("several graphs would write to one file: put `{graph}` in the output name"));
    }
    let gpu = if args.gpu { Some(start_gpu()?) } else { None };
    let mut done = Vec::new();
    for graph in &args.graph {
        for &seed in &seeds {
            done.push(bake_one(&args, graph, seed, (width as u32, height as u32), gpu.as_ref())?);
        }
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

/// A usage error (exit 2), said like clap's.
#[derive(Debug)]
struct Usage(String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "error: {}", self.0)
    }
}

impl std::error::Error for Usage {}

fn usage(message: &str) -> anyhow::Error {
    Usage(message.to_string()).into()
}

fn start_gpu() -> Result<patina::gpu::Gpu> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa's Vulkan drivers complain on every start without one (headless
        // machines, CI). Still single-threaded here, so setting it is sound.
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let gpu = patina::gpu::Gpu::new()?;
    eprintln!("baking on {}", gpu.adapter);
    Ok(gpu)
}

/// Loads and compiles `graph` with the overrides `set` at `seed`, and computes its buffer
/// nodes (on `gpu` where they have a compute twin): ready to bake.
fn prepared_program(
    graph: &Path,
    set: &[patina::subgraph::Override],
    seed: u32,
    gpu: Option<&patina::gpu::Gpu>,
) -> Result<Program> {
    let model = file::load(graph)?;
    let cx = patina::subgraph::Context { overrides: set, ..context(graph) };
    let mut program = match compile::compile_in(&model, &cx) {
        Ok(p) => p,
        Err(diags) => return Err(reported(graph, &diags)),
    };
    for w in &program.warnings {
        eprintln!("{}", located(graph, w));
    }
    program.seed_offset = seed;
    let output = program.output;
    // With --gpu, nodes with a compute-shader twin (reaction-diffusion) run there too.
    prepare_buffers(&mut program, graph, output, gpu)?;
    Ok(program)
}

/// A progress bar for `total` rows of a bake of `graph`.
fn rows_bar(graph: &Path, total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows ({eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(format!("baking {}", graph.display()));
    bar
}

/// Bakes `graph` at `seed` with the overrides to the files the output pattern names.
fn bake_one(
    args: &BakeArgs,
    graph: &Path,
    seed: u32,
    size: (u32, u32),
    gpu: Option<&patina::gpu::Gpu>,
) -> Result<Baked> {
    let start = std::time::Instant::now();
    let program = prepared_program(graph, &args.batch.set, seed, gpu)?;
    let name = graph.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let out = args.output.to_string_lossy().replace("{graph}", &name).replace("{seed}", &seed.to_string());
    let bits = bit_depth(args.bits);
    let request =
        bake::BakeRequest { width: size.0, height: size.1, channels: args.channel.0.clone(), bits, out: out.into() };
    if let Some(dir) = request.out.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        bail!("{}: the output folder {} does not exist", graph.display(), dir.display());
    }
    let paths = bake::file_paths(&request.channels, &request.out);
    let pngs = paths.iter().all(|p| bake::Format::of(p) != Some(bake::Format::Exr));
    if gpu.is_none() && pngs {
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
    Ok(Baked { graph: graph.to_path_buf(), seed, files, seconds: start.elapsed().as_secs_f64() })
}

/// The `--json` manifest.
fn manifest(done: &[Baked], args: &BakeArgs, size: (u64, u64)) -> Result<String> {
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
            r#"{{"graph": {}, "seed": {}, "width": {}, "height": {}, "overrides": [{}], "files": [{}], "seconds": {:.3}}}"#,
            json_string(&b.graph.display().to_string()),
            b.seed,
            size.0,
            size.1,
            overrides.join(", "),
            files.join(", "),
            b.seconds
        ));
    }
    Ok(format!(r#"{{"patina": "{}", "bakes": [{}]}}"#, env!("CARGO_PKG_VERSION"), bakes.join(", ")))
}

/// The size and SHA-256 (hex) of the file at `path`, read back after writing.
fn file_digest(path: &Path) -> Result<(usize, String)> {
    use sha2::Digest;
    let bytes = std::fs::read(path).with_context(|| format!("reading back {}", path.display()))?;
    Ok((bytes.len(), sha2::Sha256::digest(&bytes).iter().map(|x| format!("{x:02x}")).collect()))
}

fn wgsl_command(path: &Path, standalone: bool) -> Result<()> {
    let program = load_program(path)?;
    let params = if standalone { ParamSource::Inline } else { ParamSource::Buffer };
    let fail = |diags: Vec<patina::compile::Diagnostic>| reported(path, &diags);
    let module = wgsl::generate(&program, Root::Material, params).map_err(fail)?;
    module.validate().map_err(fail)?;
    write!(std::io::stdout().lock(), "{}", module.source)?;
    Ok(())
}

fn check_command(path: &Path) -> Result<ExitCode> {
    let graph = file::load(path)?;
    let (result, costs) = compile::compile_costed(&graph, &context(path));
    let diags = match result {
        Ok(p) => p.warnings,
        Err(d) => d,
    };
    for d in &diags {
        outln!("{}: {d}", path.display());
    }
    let errors = diags.iter().filter(|d| d.severity == Severity::Error).count();
    if errors > 0 {
        eprintln!("{}: {errors} error(s)", path.display());
        return Ok(ExitCode::from(1));
    }
    // What one pixel of the material costs: the most expensive node reached from the output.
    // A subgraph file on its own previews through an output named `output`.
    let output = graph.nodes.iter().find(|(_, n)| n.kind == compile::OUTPUT_KIND).map(|(id, _)| id.as_str());
    let cost = costs.get(output.unwrap_or(compile::OUTPUT_KIND)).copied().unwrap_or(0.0);
    outln!(
        "{}: ok ({} nodes, {} warning(s), {} kernel evaluations per pixel)",
        path.display(),
        graph.nodes.len(),
        diags.len(),
        patina::cost::format_cost(cost)
    );
    Ok(ExitCode::SUCCESS)
}

fn sample_command(path: &Path, at: [f32; 3], node: Option<&str>) -> Result<()> {
    let mut program = load_program(path)?;
    let index = match node {
        None => program.output,
        Some(id) => *program.index.get(id).with_context(|| format!("{} has no node `{id}`", path.display()))?,
    };
    prepare_buffers(&mut program, path, index, None)?;
    let compiled = &program.nodes[index];
    let batch = Batch::points(vec![at[0]], vec![at[1]], vec![at[2]]);
    let values = program.eval_node(index, &batch);
    for (def, value) in compiled.def.outputs.iter().zip(&values) {
        let lane: Vec<String> = value.lane(0).iter().map(|v| format!("{v}")).collect();
        outln!("{}.{} ({}) = [{}]", compiled.id, def.name, value.ty().name(), lane.join(", "));
    }
    Ok(())
}

fn library_command() -> Result<()> {
    let cx = patina::subgraph::Context { dir: None, library: library(), outer: &[], overrides: &[] };
    for entry in library().entries() {
        let origin = entry.file.as_ref().map_or("shipped".to_string(), |f| f.display().to_string());
        outln!("{} ({origin})", entry.name);
        outln!("    {}", entry.doc);
        let node = patina::graph::Node {
            kind: patina::subgraph::SUBGRAPH_KIND.into(),
            graph: Some(patina::graph::GraphRef::Library(entry.name.clone())),
            ..Default::default()
        };
        match patina::subgraph::interface(&node, &patina::graph::Graph::default(), &cx) {
            Ok(i) => {
                for p in &i.inputs {
                    let ty = p.ty.map_or("any", |t| t.name());
                    outln!("    input  {} ({ty}): {}", p.name, p.doc);
                }
                for p in &i.params {
                    outln!("    param  {}: {}. {}", p.name, describe_kind(&p.kind), p.doc);
                }
                for p in &i.outputs {
                    outln!("    output {}", p.name);
                }
            }
            Err(e) => outln!("    error: {e}"),
        }
    }
    Ok(())
}

/// A parameter's kind, default and range as `patina nodes` prints them.
fn describe_kind(kind: &ParamKind) -> String {
    match kind {
        ParamKind::Float { default, min, max } => format!("float {default} in [{min}, {max}]"),
        ParamKind::Int { default, min, max } => format!("int {default} in [{min}, {max}]"),
        ParamKind::Bool { default } => format!("bool {default}"),
        ParamKind::Enum { default, options } => format!("\"{default}\" of {}", options.join("|")),
        ParamKind::Color { default } => format!("colour {default:?}"),
        ParamKind::Vec3 { default, min, max } => format!("vec3 {default:?} in [{min}, {max}]"),
        ParamKind::Rotation { default } => format!("rotation {default:?} (degrees X, Y, Z)"),
        ParamKind::Ramp { default } => format!("ramp of {} stops", default.len()),
        ParamKind::Path { extensions } => format!("path to a {} file (empty: built-in)", extensions.join("|")),
        ParamKind::Text => "text".to_string(),
    }
}

fn nodes_command(only: Option<&str>) -> Result<()> {
    if let Some(id) = only {
        if nodes::find(id).is_none() {
            bail!("no node type `{id}` (run `patina nodes` for the list)");
        }
    }
    for def in nodes::REGISTRY.iter().filter(|d| only.is_none_or(|id| d.id == id)) {
        outln!("{} ({}, {})\n    {}", def.id, def.label, def.category, def.doc);
        for p in def.params {
            let kind = describe_kind(&p.kind);
            outln!("    param  {}: {kind}. {}", p.name, p.doc);
        }
        for i in def.inputs {
            let ty = match i.ty {
                patina::node::InputType::Fixed(t) => t.name(),
                patina::node::InputType::Any => "any",
            };
            let field = if i.sampling.is_field() { ", field" } else { "" };
            outln!("    input  {} ({ty}{field}): {}", i.name, i.doc);
        }
        for o in def.outputs {
            outln!("    output {}: {}", o.name, o.doc);
        }
        outln!();
    }
    Ok(())
}
