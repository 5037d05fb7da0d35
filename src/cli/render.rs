//! `patina render`: graphs drawn on a lit mesh by the 3D preview's renderer (the GPU, or
//! Mesa's lavapipe on a machine without one) and written as PNGs: thumbnails, a gallery
//! of materials, a look at a preset without opening the editor.

use crate::cli::common::{load_valued, prepare_buffers, start_gpu, usage, Sizing};
use crate::cli::Session;
use anyhow::{Context as _, Result};
use patina::mesh::Shape;
use patina::preview3d::{render_offscreen, Settings};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The graph files (.ron).
    #[arg(required = true)]
    graph: Vec<PathBuf>,
    /// The PNG to write; with several graphs, `{graph}` in it is replaced by each graph's
    /// file name (without `.ron`).
    #[arg(short, long)]
    output: PathBuf,
    /// Side of the picture, in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(16..=4096))]
    size: u32,
    /// The mesh: plane, sphere, cube, cylinder or torus.
    #[arg(long, default_value = "sphere", value_parser = parse_shape)]
    mesh: Shape,
    /// Renders the graph with one of its presets (`patina library` lists them).
    #[arg(long, value_name = "PRESET")]
    values: Option<String>,
    /// The side buffer nodes (bevels, occlusion, blurs) compute at, as for a bake of this
    /// size.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(16..=8192))]
    texture: u32,
}

fn parse_shape(s: &str) -> Result<Shape, String> {
    Shape::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
        let names: Vec<&str> = Shape::ALL.iter().map(|m| m.name()).collect();
        format!("`{s}` is not a mesh: {}", names.join(", "))
    })
}

/// Renders every graph, then says what it wrote.
pub fn exec(args: Args, session: &Session) -> Result<()> {
    let pattern = args.output.to_string_lossy().into_owned();
    if args.graph.len() > 1 && !pattern.contains("{graph}") {
        return Err(usage("several graphs would write to one file: put `{graph}` in the output name"));
    }
    // Every graph is checked before the GPU starts: a typo costs no device.
    let mut programs = Vec::new();
    for graph in &args.graph {
        programs.push(load_valued(session, graph, args.values.as_deref())?);
    }
    let gpu = start_gpu("rendering")?;
    let settings = Settings { shape: args.mesh, ..Settings::default() };
    for (graph, mut program) in args.graph.iter().zip(programs) {
        let output = program.output;
        prepare_buffers(&mut program, graph, output, Sizing::unbounded(args.texture), None)?;
        let rgba = render_offscreen(&gpu, &program, &settings, (args.size, args.size))
            .with_context(|| format!("rendering {}", graph.display()))?;
        let out = output_path(&pattern, graph);
        image::save_buffer(&out, &rgba, args.size, args.size, image::ColorType::Rgba8)
            .with_context(|| format!("writing {}", out.display()))?;
        outln!(
            "wrote {} ({} x {}, {} on a {})",
            out.display(),
            args.size,
            args.size,
            graph.display(),
            args.mesh.name()
        );
    }
    Ok(())
}

/// The output name for `graph`: `{graph}` replaced by its file stem.
fn output_path(pattern: &str, graph: &Path) -> PathBuf {
    let stem = graph.file_stem().map_or("graph".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(pattern.replace("{graph}", &stem))
}
