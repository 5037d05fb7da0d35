//! What several commands share: error kinds and their exit codes, loading and preparing
//! a graph, progress bars, the batch options of `bake` and `export`, value parsers.

use crate::cli::Session;
use anyhow::{Context as _, Result};
use patina::compile::{self, Diagnostic, Program};
use patina::file;
use patina::json::quote as json_string;
use patina::node::ParamKind;
use patina::subgraph::Context;
use std::path::{Path, PathBuf};

/// An error whose message is already complete, with its own `error:` or `warning:` on
/// each line: printed as it is.
#[derive(Debug)]
pub struct Reported(String);

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Reported {}

/// Diagnostics as lines of an error message: `error: FILE: node `x`: ...`.
pub fn reported(path: &Path, diags: &[Diagnostic]) -> anyhow::Error {
    let lines: Vec<String> = diags.iter().map(|d| located(path, d)).collect();
    Reported(lines.join("\n")).into()
}

/// One diagnostic with its file: `error: FILE: node `x`: message`.
pub fn located(path: &Path, d: &Diagnostic) -> String {
    let level = d.severity.name();
    match &d.node {
        Some(n) => format!("{level}: {}: node `{n}`: {}", path.display(), d.message),
        None => format!("{level}: {}: {}", path.display(), d.message),
    }
}

/// A usage error (exit 2), said like clap's.
#[derive(Debug)]
pub struct Usage(String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "error: {}", self.0)
    }
}

impl std::error::Error for Usage {}

/// A [`Usage`] error saying `message`.
pub fn usage(message: &str) -> anyhow::Error {
    Usage(message.to_string()).into()
}

/// Whether `e` is a write to a pipe whose reader has gone.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe))
}

/// Loads and compiles a graph, turning diagnostics into one error message.
pub fn load_program(session: &Session, path: &Path) -> Result<Program> {
    load_in(path, &session.context(path))
}

/// Loads the graph file at `path` and compiles it in `cx`: its warnings printed, its
/// errors one message.
fn load_in(path: &Path, cx: &Context) -> Result<Program> {
    let graph = file::load(path)?;
    let program = compile::compile_in(&graph, cx).map_err(|diags| reported(path, &diags))?;
    for w in &program.warnings {
        eprintln!("{}", located(path, w));
    }
    Ok(program)
}

/// Loads and compiles the graph at `path` with one of its presets (`--values`), if any.
pub fn load_valued(session: &Session, path: &Path, values: Option<&str>) -> Result<Program> {
    load_in(path, &Context { values, ..session.context(path) })
}

/// What buffer nodes are sized for and how much memory they may take.
#[derive(Clone, Copy, Debug)]
pub struct Sizing {
    /// The side relative resolutions follow: the bake's larger side.
    pub output: u32,
    /// The most bytes their images may take.
    pub max_memory: u64,
}

impl Sizing {
    /// For an output `output` texels a side, without a memory limit.
    pub fn unbounded(output: u32) -> Sizing {
        Sizing { output, max_memory: u64::MAX }
    }

    fn env(self, cache: &patina::buffer::BufferCache) -> patina::buffer::BufferEnv<'_> {
        patina::buffer::BufferEnv::new(cache)
            .with_output_size(self.output)
            .with_max_memory(self.max_memory)
            .reading_wired_outputs_only()
    }
}

/// Refuses, before any work, a graph (with the batch's preset and overrides) whose buffer
/// images would not fit in memory, or whose bake of `size` (`normal`: with a normal map) is
/// predicted to take longer than `--max-time`.
pub fn check_cost(
    session: &Session,
    graph: &Path,
    batch: &BatchArgs,
    sizing: Sizing,
    size: (u32, u32),
    normal: bool,
) -> Result<()> {
    let program = load_with(session, graph, batch)?;
    let footprint = program.buffer_footprint(sizing.output, Some(program.output));
    footprint.check(sizing.max_memory).map_err(|e| anyhow::anyhow!("{}: {e} (--max-memory)", graph.display()))?;
    let estimate = patina::cost::time::estimate(&program, size.0, size.1, normal);
    let limit = batch.max_time.unwrap_or(patina::cost::time::DEFAULT_MAX_SECONDS);
    patina::cost::time::check_time(estimate, size, rayon::current_num_threads(), limit)
        .map_err(|e| anyhow::anyhow!("{}: {e}", graph.display()))
}

/// [`check_cost`] for each graph of `jobs`, once each: every job's buffers and time are
/// counted before the first is baked.
pub fn check_jobs_cost(
    session: &Session,
    jobs: &[Job<'_>],
    batch: &BatchArgs,
    sizing: Sizing,
    size: (u32, u32),
    normal: bool,
) -> Result<()> {
    let mut graphs: Vec<&Path> = jobs.iter().map(|j| j.graph).collect();
    graphs.dedup();
    graphs.into_iter().try_for_each(|graph| check_cost(session, graph, batch, sizing, size, normal))
}

/// Loads and compiles `graph` with the batch's preset (`--values`) and overrides (`--set`).
fn load_with(session: &Session, graph: &Path, batch: &BatchArgs) -> Result<Program> {
    load_in(graph, &Context { overrides: &batch.set, values: batch.values.as_deref(), ..session.context(graph) })
}

/// Computes the buffer nodes upstream of node `root` (reaction-diffusion, quilting...),
/// sized for `sizing`, with a progress bar; relative paths are read from the graph
/// file's folder.
pub fn prepare_buffers(
    program: &mut Program,
    path: &Path,
    root: usize,
    sizing: Sizing,
    gpu: Option<&patina::gpu::Gpu>,
) -> Result<()> {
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
    let env = patina::buffer::BufferEnv { progress: &progress, ..sizing.env(&cache) }
        .with_base_dir(path.parent())
        .with_gpu(gpu.map(|g| g as &dyn patina::buffer::BufferAccelerator));
    let result = program.prepare_buffers(&env, Some(root));
    bar.finish_and_clear();
    match result {
        Ok(()) => Ok(()),
        Err(patina::buffer::PrepareError::Failed(diags)) => Err(reported(path, &diags)),
        Err(patina::buffer::PrepareError::Memory(e)) => Err(anyhow::anyhow!("{}: {e} (--max-memory)", path.display())),
        Err(e) => Err(anyhow::anyhow!("{}: {e}", path.display())),
    }
}

/// Starts the GPU (wgpu on Vulkan: a hardware adapter or Mesa's lavapipe) and says on
/// stderr which adapter is `doing` the work.
pub fn start_gpu(doing: &str) -> Result<patina::gpu::Gpu> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa's Vulkan drivers complain on every start without one (headless
        // machines, CI). Still single-threaded here, so setting it is sound.
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let gpu = patina::gpu::Gpu::new()?;
    eprintln!("{doing} on {}", gpu.adapter);
    Ok(gpu)
}

/// Loads and compiles `graph` with the batch's preset and overrides at `seed`, and computes its buffer
/// nodes (on `gpu` where they have a compute twin): ready to bake.
pub fn prepared_program(
    session: &Session,
    graph: &Path,
    batch: &BatchArgs,
    seed: u32,
    sizing: Sizing,
    gpu: Option<&patina::gpu::Gpu>,
) -> Result<Program> {
    let mut program = load_with(session, graph, batch)?;
    program.seed_offset = seed;
    let output = program.output;
    // With --gpu, nodes with a compute-shader twin (reaction-diffusion) run there too.
    prepare_buffers(&mut program, graph, output, sizing, gpu)?;
    Ok(program)
}

/// A progress bar for `total` rows of a bake of `graph` (or of a mesh's maps).
pub fn rows_bar(graph: &Path, total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} rows ({eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(format!("baking {}", graph.display()));
    bar
}

/// The size and SHA-256 (hex) of the file at `path`, read back after writing.
pub fn file_digest(path: &Path) -> Result<(usize, String)> {
    use sha2::Digest;
    let bytes = std::fs::read(path).with_context(|| format!("reading back {}", path.display()))?;
    Ok((bytes.len(), sha2::Sha256::digest(&bytes).iter().map(|x| format!("{x:02x}")).collect()))
}

/// What `patina bake` and `patina export` share: seeds, overrides and the manifest.
#[derive(clap::Args)]
pub struct BatchArgs {
    /// Added to every node's seed: the same graph with another pattern.
    #[arg(long, default_value_t = 0, conflicts_with = "seeds")]
    pub seed: u32,
    /// One bake per seed from A to B included (`3..7`); put `{seed}` in the output name.
    #[arg(long, value_parser = parse_seeds, value_name = "A..B")]
    pub seeds: Option<(u32, u32)>,
    /// Sets a parameter for this bake: `NODE.PARAM=VALUE`, checked like the file's values;
    /// `wall/mortar.scale=3` reaches inside a subgraph instance, `wall.rows=12` sets an
    /// instance's exposed parameter. May be given several times.
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    pub set: Vec<patina::subgraph::Override>,
    /// Bakes the graph with one of its presets (`patina library` lists them): its values
    /// for the graph's exposed parameters, applied before `--set`.
    #[arg(long, value_name = "PRESET")]
    pub values: Option<String>,
    /// Print a JSON manifest on stdout: every bake's graph, seed, overrides, files (path,
    /// what each holds, format, bits, bytes, SHA-256) and time. Progress stays on stderr.
    #[arg(long)]
    pub json: bool,
    /// The most memory buffer nodes may take (`800MB`, `12GB`); a graph that needs more
    /// is refused before any work. Default: 80 % of the memory free now.
    #[arg(long, value_parser = parse_bytes, value_name = "BYTES")]
    pub max_memory: Option<u64>,
    /// Does only this machine's share of the batch: its jobs (every graph at every seed,
    /// graph after graph, numbered from 1) K, K + N, K + 2N... of N shares. The N shares
    /// together do every job once; `patina manifest merge` joins their `--json` manifests.
    #[arg(long, value_parser = parse_shard, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// The longest a graph's bake may be predicted to take (`90s`, `10m`, `2h`); a graph
    /// predicted to take longer (`patina check --size N` prints the prediction) is refused
    /// before any work, naming the node that costs most. Default: 10 minutes.
    #[arg(long, value_parser = patina::cost::time::parse_duration, value_name = "DURATION")]
    pub max_time: Option<f64>,
}

/// One share of a batch: `--shard K/N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which share, from 1.
    pub k: usize,
    /// How many shares.
    pub n: usize,
}

/// `--shard 3/8`: share K of N, 1 <= K <= N.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("`{s}` is not a share of a batch: write K/N with 1 <= K <= N, such as 3/8");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok(Shard { k, n })
}

/// One bake of a batch: a graph at a seed, and its number in the whole batch (from 1).
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// Its number among all the batch's jobs.
    pub number: usize,
    /// The graph.
    pub graph: &'a Path,
    /// The seed.
    pub seed: u32,
}

impl BatchArgs {
    /// The jobs of the batch over `graphs` this run does: every graph at every seed, graph
    /// after graph, and of those only this shard's (`--shard`).
    pub fn jobs<'a>(&self, graphs: &'a [PathBuf]) -> Vec<Job<'a>> {
        let seeds = self.seeds();
        let all = graphs.iter().flat_map(|g| seeds.iter().map(move |&seed| (g.as_path(), seed)));
        let jobs = all.enumerate().map(|(i, (graph, seed))| Job { number: i + 1, graph, seed });
        match self.shard {
            Some(Shard { k, n }) => jobs.filter(|j| (j.number - 1) % n == k - 1).collect(),
            None => jobs.collect(),
        }
    }

    /// How many jobs the whole batch over `graphs` has, every shard's.
    pub fn job_count(&self, graphs: &[PathBuf]) -> usize {
        graphs.len() * self.seeds().len()
    }

    /// The manifest's fields that say which batch and share it is: `"jobs": 12, "shard":
    /// "2/4"` (`null` without `--shard`).
    pub fn batch_json(&self, graphs: &[PathBuf]) -> String {
        let shard = self.shard.map_or("null".to_string(), |s| format!(r#""{}/{}""#, s.k, s.n));
        format!(r#""jobs": {}, "shard": {shard}"#, self.job_count(graphs))
    }

    /// The seeds to bake, in order.
    pub fn seeds(&self) -> Vec<u32> {
        match self.seeds {
            Some((a, b)) => (a..=b).collect(),
            None => vec![self.seed],
        }
    }

    /// Buffer sizes for an output of `width x height`, bounded by `--max-memory`.
    pub fn sizing(&self, width: u32, height: u32) -> Sizing {
        let max_memory = self.max_memory.or_else(patina::buffer::default_memory_limit).unwrap_or(u64::MAX);
        Sizing { output: width.max(height), max_memory }
    }

    /// The preset as JSON: a string, or `null`.
    pub fn values_json(&self) -> String {
        self.values.as_deref().map_or("null".into(), json_string)
    }

    /// The overrides as JSON string literals.
    pub fn overrides_json(&self) -> Vec<String> {
        self.set.iter().map(|o| json_string(&o.to_string())).collect()
    }
}

/// `--max-memory 12GB`: a number of bytes with an optional `kB`, `MB`, `GB` or `TB`
/// (powers of 1000; `K`, `M`, `G`, `T` the same).
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let n: f64 = number.parse().map_err(|_| format!("`{s}` is not an amount of memory: write 800MB or 12GB"))?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        _ => return Err(format!("`{s}`: the unit is kB, MB, GB or TB")),
    };
    Ok((n * scale) as u64)
}

/// `--seeds A..B`: at most 10000 seeds, in order.
pub fn parse_seeds(s: &str) -> Result<(u32, u32), String> {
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

/// A parameter's kind, default and range as `patina nodes` prints them.
pub fn describe_kind(kind: &ParamKind) -> String {
    match kind {
        ParamKind::Float { default, min, max } => format!("float {default} in [{min}, {max}]"),
        ParamKind::Int { default, min, max } => format!("int {default} in [{min}, {max}]"),
        ParamKind::Bool { default } => format!("bool {default}"),
        ParamKind::Enum { default, options } => format!("\"{default}\" of {}", options.join("|")),
        ParamKind::Color { default } => format!("colour {default:?}"),
        ParamKind::Vec3 { default, min, max } => format!("vec3 {default:?} in [{min}, {max}]"),
        ParamKind::Rotation { default } => format!("rotation {default:?} (degrees X, Y, Z)"),
        ParamKind::Ramp { default } => format!("ramp of {} stops", default.len()),
        ParamKind::Path { extensions, empty } => format!("path to a {} file (empty: {empty})", extensions.join("|")),
        ParamKind::Text => "text".to_string(),
        ParamKind::Resolution { default } => format!(
            "resolution {default} (x2|x1|x1/2|x1/4|x1/8|x1/16 of the output, or {}-{} texels)",
            patina::buffer::MIN_RESOLUTION,
            patina::buffer::MAX_RESOLUTION
        ),
    }
}
