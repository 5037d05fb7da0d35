//! `patina library`: the subgraph library (shipped graphs and `--library` folders), each
//! graph with its ports, exposed parameters, presets and tags.

use crate::cli::common::describe_kind;
use crate::cli::Session;
use anyhow::Result;
use patina::subgraph::Context;
use std::io::Write;

/// Prints every graph of the library with its interface.
pub fn exec(session: &Session) -> Result<()> {
    let cx = Context { library: &session.library, ..Context::default() };
    for entry in session.library.entries() {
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
                for (name, values) in &i.presets {
                    let set: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
                    outln!("    preset \"{name}\": {}", set.join(" "));
                }
                if !i.tags.is_empty() {
                    outln!("    tags   {}", i.tags.join(", "));
                }
            }
            Err(e) => outln!("    error: {e}"),
        }
    }
    Ok(())
}
