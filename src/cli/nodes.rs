//! `patina nodes`: the node library with parameters, ports and docs.

use crate::cli::common::describe_kind;
use anyhow::{bail, Result};
use patina::nodes;
use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// Show only this node type.
    id: Option<String>,
}

/// Prints every node type (or the one asked for).
pub fn exec(args: Args) -> Result<()> {
    let only = args.id.as_deref();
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
