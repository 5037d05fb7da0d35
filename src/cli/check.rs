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
}

/// Prints every diagnostic; exit code 1 when one is an error.
pub fn exec(args: Args, session: &Session) -> Result<ExitCode> {
    let path = args.graph.as_path();
    let graph = file::load(path)?;
    let (result, costs) = compile::compile_costed(&graph, &session.context(path));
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
