//! Reading and writing graph files (RON), with a version field and explicit migrations.
//!
//! The format is documented for people in `docs/graph-format.md`. Loading is two-pass, as
//! LESSONS.md recommends: peek at `version`, then deserialise the schema of that version.

use crate::graph::{Exposed, Graph, Layout, Node, NodeId, Position, Preset};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The version this build writes. Older versions load through [`migrate`].
pub const CURRENT_VERSION: u32 = 2;

/// Why a graph file could not be read. Line and column are 1-based.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read at all.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The text is not a valid graph file.
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// The file name, or `<text>` for a string.
        origin: String,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong there.
        message: String,
    },
    /// The file was written by a newer Patina.
    #[error("{origin}: graph file version {found} is newer than this Patina understands (up to {CURRENT_VERSION})")]
    TooNew {
        /// The file name.
        origin: String,
        /// The version the file says.
        found: u32,
    },
}

#[derive(Deserialize)]
#[serde(rename = "Graph")]
struct VersionOnly {
    version: u32,
}

/// The on-disk shape of version 1: nodes, and a layout of node positions only.
#[derive(Deserialize)]
#[serde(rename = "Graph", deny_unknown_fields)]
struct FileV1 {
    #[allow(dead_code)]
    version: u32,
    nodes: BTreeMap<NodeId, Node>,
    #[serde(default)]
    layout: BTreeMap<NodeId, Position>,
}

/// The on-disk shape of version 2: a graph's sections after the version (an interface
/// for use as a subgraph, embedded subgraphs, a layout with frames and comments).
#[derive(Serialize, Deserialize)]
#[serde(rename = "Graph", deny_unknown_fields)]
struct FileV2 {
    version: u32,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    doc: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    tags: Vec<String>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    params: BTreeMap<String, Exposed>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    presets: BTreeMap<String, Preset>,
    nodes: BTreeMap<NodeId, Node>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    subgraphs: BTreeMap<String, Graph>,
    #[serde(default, skip_serializing_if = "Layout::is_empty")]
    layout: Layout,
}

/// Parses graph text. `origin` names the text in error messages (usually its path).
///
/// ```
/// let err = patina_core::file::from_str("(version: 1, nodes: {\n  \"a\": (type: 3)})", "g.ron").unwrap_err();
/// assert!(err.to_string().starts_with("g.ron:2:"), "{err}");
/// ```
pub fn from_str(text: &str, origin: &str) -> Result<Graph, LoadError> {
    let syntax = |e: ron::error::SpannedError| LoadError::Syntax {
        origin: origin.to_string(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    };
    let ron = options();
    let version = ron.from_str::<VersionOnly>(text).map_err(syntax)?.version;
    if version > CURRENT_VERSION {
        return Err(LoadError::TooNew { origin: origin.to_string(), found: version });
    }
    if version == 0 {
        return Err(LoadError::Syntax {
            origin: origin.to_string(),
            line: 1,
            column: 1,
            message: "version 0 does not exist: the first graph file version is 1".into(),
        });
    }
    if version == 1 {
        let file: FileV1 = ron.from_str(text).map_err(syntax)?;
        return Ok(migrate_v1(file));
    }
    let f: FileV2 = ron.from_str(text).map_err(syntax)?;
    Ok(Graph {
        doc: f.doc,
        tags: f.tags,
        params: f.params,
        presets: f.presets,
        nodes: f.nodes,
        subgraphs: f.subgraphs,
        layout: f.layout,
    })
}

/// Version 1 to 2: the layout's node positions move under `layout.nodes`. Each future
/// version adds one step like this; old files never break.
fn migrate_v1(file: FileV1) -> Graph {
    Graph { nodes: file.nodes, layout: Layout { nodes: file.layout, ..Layout::default() }, ..Graph::default() }
}

/// RON as graph files use it: optional values are written bare (`min: 1.0`, not `Some(1.0)`).
pub(crate) fn options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Reads a graph file.
pub fn load(path: &Path) -> Result<Graph, LoadError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| LoadError::Io { path: path.display().to_string(), source })?;
    from_str(&text, &path.display().to_string())
}

/// The text of a graph file: stable order (maps are sorted), one item per line, so that
/// saving the same graph twice gives the same bytes and diffs stay small.
pub fn to_string(graph: &Graph) -> String {
    let file = FileV2 {
        version: CURRENT_VERSION,
        doc: graph.doc.clone(),
        tags: graph.tags.clone(),
        params: graph.params.clone(),
        presets: graph.presets.clone(),
        nodes: graph.nodes.clone(),
        subgraphs: graph.subgraphs.clone(),
        layout: graph.layout.clone(),
    };
    let config = ron::ser::PrettyConfig::new()
        .indentor("    ".to_string())
        .struct_names(false)
        .separate_tuple_members(false)
        .enumerate_arrays(false)
        .compact_arrays(true);
    // Serialising plain maps, strings and numbers cannot fail.
    let mut text = options().to_string_pretty(&file, config).expect("graph serialises");
    text.push('\n');
    text
}

/// Writes a graph file atomically: a temporary file beside it, then a rename, so that a
/// crash never leaves a half-written graph.
pub fn save(graph: &Graph, path: &Path) -> std::io::Result<()> {
    write_atomic(path, to_string(graph).as_bytes())
}

/// Writes `bytes` as the file `path`, whole or not at all (see [`crate::atomic`]): readers
/// see the old file or the new one, never a part, and a killed process leaves nothing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::atomic::write(path, bytes)
}

/// Patina's settings folder (recent files, export presets): `$PATINA_CONFIG_DIR`, else
/// `$XDG_CONFIG_HOME/patina`, else `~/.config/patina`. Tests point the first at a folder
/// of their own, so they never touch the user's settings.
pub fn config_dir() -> Option<std::path::PathBuf> {
    use std::path::PathBuf;
    std::env::var_os("PATINA_CONFIG_DIR").map(PathBuf::from).or_else(|| {
        let config = std::env::var_os("XDG_CONFIG_HOME").map(PathBuf::from);
        config.or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config"))).map(|c| c.join("patina"))
    })
}
