//! `patina wgsl`: the graph's generated WGSL module, validated by naga.

use crate::cli::common::{load_program, reported};
use crate::cli::Session;
use anyhow::Result;
use patina::compile::Diagnostic;
use patina::wgsl::{self, ParamSource, Root};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The graph file (.ron).
    graph: PathBuf,
    /// A self-contained module: parameter values written in, no buffer binding, ready
    /// to paste into another wgpu or Bevy shader and call `patina_material(ctx)`.
    #[arg(long)]
    standalone: bool,
}

/// Prints the module on stdout.
pub fn exec(args: Args, session: &Session) -> Result<()> {
    let path = args.graph.as_path();
    let program = load_program(session, path)?;
    let params = if args.standalone { ParamSource::Inline } else { ParamSource::Buffer };
    let fail = |diags: Vec<Diagnostic>| reported(path, &diags);
    let module = wgsl::generate(&program, Root::Material, params).map_err(fail)?;
    module.validate().map_err(fail)?;
    write!(std::io::stdout().lock(), "{}", module.source)?;
    Ok(())
}
