//! The `patina` commands, one module each (cargo's `commands/<name>.rs`): each holds its
//! clap `Args` and an `exec` that runs it in the [`Session`] of this run; what several
//! commands share lives in [`common`].

/// `println!` that returns the write's error instead of panicking, so that a reader who
/// goes away (`patina nodes | head -1`) ends the command quietly (see [`main`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        writeln!(std::io::stdout().lock(), $($arg)*)?
    };
}

pub mod bake;
pub mod bake_mesh;
pub mod check;
pub mod common;
pub mod export;
pub mod library;
pub mod manifest;
pub mod nodes;
pub mod render;
pub mod sample;
pub mod wgsl;

use patina::subgraph::{Context, Library};
use std::path::Path;

/// What every command of one run shares: the subgraph library (the `--library` folders,
/// then the graphs shipped with Patina).
pub struct Session {
    /// Where `Library("name")` references resolve.
    pub library: Library,
}

impl Session {
    /// Where the subgraphs of the graph file at `path` resolve.
    pub fn context<'a>(&'a self, path: &'a Path) -> Context<'a> {
        Context { dir: path.parent(), library: &self.library, ..Context::default() }
    }
}
