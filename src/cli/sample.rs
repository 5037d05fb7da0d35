//! `patina sample`: the values of a node's outputs at one point, for debugging a graph.

use crate::cli::common::{load_program, prepare_buffers, Sizing};
use crate::cli::Session;
use anyhow::{Context as _, Result};
use patina::value::Batch;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The graph file (.ron).
    graph: PathBuf,
    /// The point `x,y,z` (uv is taken as `x,y`, the normal as `0,0,1`).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    at: [f32; 3],
    /// The node to sample; the output node if omitted.
    #[arg(long)]
    node: Option<String>,
    /// The output size buffer nodes with a relative resolution are computed for.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=16384))]
    size: u32,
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

/// Prints each output of the node at the point, one line each.
pub fn exec(args: Args, session: &Session) -> Result<()> {
    let (path, at) = (args.graph.as_path(), args.at);
    let mut program = load_program(session, path)?;
    let index = match args.node.as_deref() {
        None => program.output,
        Some(id) => *program.index.get(id).with_context(|| format!("{} has no node `{id}`", path.display()))?,
    };
    prepare_buffers(&mut program, path, index, Sizing::unbounded(args.size), None)?;
    let compiled = &program.nodes[index];
    let batch = Batch::points(vec![at[0]], vec![at[1]], vec![at[2]]);
    let values = program.eval_node(index, &batch);
    for (def, value) in compiled.def.outputs.iter().zip(&values) {
        let lane: Vec<String> = value.lane(0).iter().map(|v| format!("{v}")).collect();
        outln!("{}.{} ({}) = [{}]", compiled.id, def.name, value.ty().name(), lane.join(", "));
    }
    Ok(())
}
