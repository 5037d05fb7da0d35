//! `patina check`: a graph's diagnostics and what one pixel of it costs; exits 0 only
//! when the graph is valid.

use crate::cli::Session;
use anyhow::Result;
use patina::compile::{self, Severity};
use patina::file;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The graph file (.ron).
    graph: PathBuf,
    /// The output size to predict a bake's time and count buffer nodes' memory and texels
    /// at (relative resolutions follow it).
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=65536))]
    size: u32,
}

/// Prints every diagnostic; exit code 1 when one is an error.
pub fn exec(args: Args, session: &Session) -> Result<ExitCode> {
    let path = args.graph.as_path();
    let graph = file::load(path)?;
    let (result, costs) = compile::compile_costed(&graph, &session.context(path));
    let (mut diags, program) = match result {
        Ok(p) => (p.warnings.clone(), Some(p)),
        Err(d) => (d, None),
    };
    diags.extend(compile::check_presets_in(&graph, &session.context(path)));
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
        "{}: ok ({} nodes{}, {} warning(s), {} kernel evaluations per pixel)",
        path.display(),
        graph.nodes.len(),
        match graph.presets.len() {
            0 => String::new(),
            n => format!(", {n} preset(s) that compile"),
        },
        diags.len(),
        patina::cost::format_cost(cost)
    );
    if let Some(program) = program {
        print_time(&program, args.size)?;
        if program.has_buffers() {
            print_footprint(&program, args.size)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// What a bake of every channel at `size` is predicted to take, and where most of it goes.
fn print_time(program: &patina::compile::Program, size: u32) -> Result<()> {
    use patina::cost::time::{duration, estimate};
    let e = estimate(program, size, size, true);
    let threads = rayon::current_num_threads();
    let c = &e.costliest;
    outln!(
        "a bake at {size} px, every channel: about {} on one thread, {} on {threads} (predicted); most of it {} `{}` ({})",
        duration(e.seconds),
        duration(e.on(threads)),
        c.what(),
        c.node,
        c.kind
    );
    Ok(())
}

/// The buffer nodes' sizes, texels and memory at an output of `size`, largest first.
fn print_footprint(program: &patina::compile::Program, size: u32) -> Result<()> {
    let footprint = program.buffer_footprint(size, Some(program.output));
    let mb = |n: u64| patina::buffer::bytes(n);
    outln!(
        "buffers at {size} px: {} node(s), {:.1} M texels, {} kept, {} at the peak",
        footprint.nodes.len(),
        footprint.texels() as f64 / 1e6,
        mb(footprint.kept()),
        mb(footprint.peak())
    );
    let mut nodes = footprint.nodes.clone();
    nodes.sort_by_key(|n| std::cmp::Reverse(n.kept + n.working));
    for n in nodes {
        outln!(
            "  {:<20} {:<18} {:>5} x {:<5} {:>7} (+{} while computing)",
            n.id,
            n.kind,
            n.side,
            n.side,
            mb(n.kept),
            mb(n.working)
        );
    }
    Ok(())
}
