//! The `patina` command line: bake, export, check, sample, list nodes. Each command is a
//! module of [`cli`]; this file parses the arguments, dispatches, and turns errors into
//! messages and exit codes.
//!
//! Exit codes scripts can trust: 0 success, 1 an invalid graph or an I/O error (one clear
//! message on stderr), 2 bad usage (clap's own code).

mod cli;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use cli::common::{is_broken_pipe, Reported, Usage};
use cli::Session;
use patina::subgraph::Library;
use std::path::PathBuf;
use std::process::ExitCode;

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

#[derive(Subcommand)]
enum Command {
    /// Open the editor (the default when no command is given).
    Edit {
        /// The graph file to open; the example wood graph if omitted.
        graph: Option<PathBuf>,
    },
    /// Bake a graph to PNG or EXR, one file per channel.
    Bake(cli::bake::Args),
    /// Bake a graph for an engine or a glTF viewer with an export preset: packed channels
    /// (ORM, mask maps), each file's format and bits, the normal convention, a .gltf scene.
    Export(cli::export::Args),
    /// Bake maps from a mesh into its uv layout: ambient occlusion, curvature, position,
    /// normals, thickness, ids, and normal and height maps from a high-poly mesh.
    BakeMesh(cli::bake_mesh::Args),
    /// Draw graphs on a lit sphere (or another mesh) with the 3D preview's renderer, to PNG.
    Render(cli::render::Args),
    /// Validate a graph file and print its diagnostics; exit 0 only when it is valid.
    Check(cli::check::Args),
    /// Print the values of a node's outputs at one point (for debugging a graph).
    Sample(cli::sample::Args),
    /// Print the graph's generated WGSL module (validated by naga).
    Wgsl(cli::wgsl::Args),
    /// List the node library with parameters, ports and docs.
    Nodes(cli::nodes::Args),
    /// List the subgraph library (shipped graphs and `--library` folders) with each
    /// graph's ports and exposed parameters.
    Library,
    /// Work with `--json` manifests: `merge` joins the manifests of a batch's shares.
    #[command(subcommand)]
    Manifest(cli::manifest::Command),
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
            eprintln!("error: {}", message(&e));
            ExitCode::from(1)
        }
    }
}

/// `e` and its causes, each once: a cause its message already quotes (`cannot read
/// wood.ron: No such file or directory`) is not said again.
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}

fn run(cli: Cli) -> Result<ExitCode> {
    for dir in &cli.library {
        if !dir.is_dir() {
            bail!("--library {}: not a folder", dir.display());
        }
    }
    let session = Session { library: Library { dirs: cli.library } };
    let Some(command) = cli.command else {
        patina::editor::run(None).map_err(|e| anyhow::anyhow!("the editor failed: {e}"))?;
        return Ok(ExitCode::SUCCESS);
    };
    match command {
        Command::Edit { graph } => {
            patina::editor::run(graph).map_err(|e| anyhow::anyhow!("the editor failed: {e}"))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bake(args) => cli::bake::exec(args, &session).map(|()| ExitCode::SUCCESS),
        Command::Export(args) => cli::export::exec(args, &session).map(|()| ExitCode::SUCCESS),
        Command::BakeMesh(args) => cli::bake_mesh::exec(args).map(|()| ExitCode::SUCCESS),
        Command::Render(args) => cli::render::exec(args, &session).map(|()| ExitCode::SUCCESS),
        Command::Check(args) => cli::check::exec(args, &session),
        Command::Sample(args) => cli::sample::exec(args, &session).map(|()| ExitCode::SUCCESS),
        Command::Wgsl(args) => cli::wgsl::exec(args, &session).map(|()| ExitCode::SUCCESS),
        Command::Nodes(args) => cli::nodes::exec(args).map(|()| ExitCode::SUCCESS),
        Command::Library => cli::library::exec(&session).map(|()| ExitCode::SUCCESS),
        Command::Manifest(command) => cli::manifest::exec(command).map(|()| ExitCode::SUCCESS),
    }
}
