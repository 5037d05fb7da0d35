//! The library: the graphs shipped with Patina (`graphs/library/*.ron`, built in) and the
//! user's folders of graphs, where [`GraphRef::Library`](crate::graph::GraphRef) names
//! are looked up.

use crate::file::LoadError;
use crate::graph::{is_valid_id, Graph};
use crate::subgraph::SubgraphError;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The library shipped with Patina: `graphs/library/*.ron`, built in.
static BUILTIN: &[(&str, &str)] = &[
    ("asphalt", include_str!("../../../../graphs/library/asphalt.ron")),
    ("bark", include_str!("../../../../graphs/library/bark.ron")),
    ("brick_wall", include_str!("../../../../graphs/library/brick_wall.ron")),
    ("brushed_aluminium", include_str!("../../../../graphs/library/brushed_aluminium.ron")),
    ("cobblestone", include_str!("../../../../graphs/library/cobblestone.ron")),
    ("concrete", include_str!("../../../../graphs/library/concrete.ron")),
    ("corrugated_iron", include_str!("../../../../graphs/library/corrugated_iron.ron")),
    ("cracked_mud", include_str!("../../../../graphs/library/cracked_mud.ron")),
    ("cracks", include_str!("../../../../graphs/library/cracks.ron")),
    ("diamond_plate", include_str!("../../../../graphs/library/diamond_plate.ron")),
    ("dirt_in_cavities", include_str!("../../../../graphs/library/dirt_in_cavities.ron")),
    ("drips", include_str!("../../../../graphs/library/drips.ron")),
    ("flagstone", include_str!("../../../../graphs/library/flagstone.ron")),
    ("glazed_tiles", include_str!("../../../../graphs/library/glazed_tiles.ron")),
    ("gravel", include_str!("../../../../graphs/library/gravel.ron")),
    ("grunge_scuffs", include_str!("../../../../graphs/library/grunge_scuffs.ron")),
    ("grunge_spots", include_str!("../../../../graphs/library/grunge_spots.ron")),
    ("grunge_streaks", include_str!("../../../../graphs/library/grunge_streaks.ron")),
    ("height_blend", include_str!("../../../../graphs/library/height_blend.ron")),
    ("herringbone_parquet", include_str!("../../../../graphs/library/herringbone_parquet.ron")),
    ("hexagon_tiles", include_str!("../../../../graphs/library/hexagon_tiles.ron")),
    ("leather", include_str!("../../../../graphs/library/leather.ron")),
    ("marble_slabs", include_str!("../../../../graphs/library/marble_slabs.ron")),
    ("mossy_ground", include_str!("../../../../graphs/library/mossy_ground.ron")),
    ("noise_to_stone", include_str!("../../../../graphs/library/noise_to_stone.ron")),
    ("non_uniform_blur", include_str!("../../../../graphs/library/non_uniform_blur.ron")),
    ("painted_metal", include_str!("../../../../graphs/library/painted_metal.ron")),
    ("red_brick", include_str!("../../../../graphs/library/red_brick.ron")),
    ("rust_layer", include_str!("../../../../graphs/library/rust_layer.ron")),
    ("rusted_steel", include_str!("../../../../graphs/library/rusted_steel.ron")),
    ("sand_ripples", include_str!("../../../../graphs/library/sand_ripples.ron")),
    ("sci_fi_panels", include_str!("../../../../graphs/library/sci_fi_panels.ron")),
    ("scratches", include_str!("../../../../graphs/library/scratches.ron")),
    ("slate_roof", include_str!("../../../../graphs/library/slate_roof.ron")),
    ("splatter", include_str!("../../../../graphs/library/splatter.ron")),
    ("stripes", include_str!("../../../../graphs/library/stripes.ron")),
    ("terracotta_roof", include_str!("../../../../graphs/library/terracotta_roof.ron")),
    ("tile_random_color", include_str!("../../../../graphs/library/tile_random_color.ron")),
    ("tiled_floor", include_str!("../../../../graphs/library/tiled_floor.ron")),
    ("weave", include_str!("../../../../graphs/library/weave.ron")),
    ("wood_planks", include_str!("../../../../graphs/library/wood_planks.ron")),
    ("worn_edges", include_str!("../../../../graphs/library/worn_edges.ron")),
    ("woven_fabric", include_str!("../../../../graphs/library/woven_fabric.ron")),
];

/// Where [`GraphRef::Library`] names are looked up: the user's folders first (in order),
/// then the library shipped with Patina.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Library {
    /// Folders of `<name>.ron` graphs.
    pub dirs: Vec<PathBuf>,
}

/// A graph the library offers.
#[derive(Clone, Debug, PartialEq)]
pub struct LibraryEntry {
    /// The name a `Library(..)` reference uses.
    pub name: String,
    /// The graph's `doc`.
    pub doc: String,
    /// The graph's `tags`, which the add-node menu's search finds it by.
    pub tags: Vec<String>,
    /// Its file, or `None` for a graph shipped with Patina.
    pub file: Option<PathBuf>,
}

impl LibraryEntry {
    /// Its doc and tags, for a tooltip.
    pub fn description(&self) -> String {
        match self.tags.is_empty() {
            true => self.doc.clone(),
            false => format!("{}\ntags: {}", self.doc, self.tags.join(", ")),
        }
    }
}

static NO_FOLDERS: Library = Library { dirs: Vec::new() };

/// A shipped graph by name, parsed (or why not).
type Shipped = (&'static str, Result<Arc<Graph>, Arc<LoadError>>);

/// The shipped graphs, parsed once.
fn shipped() -> &'static [Shipped] {
    static PARSED: std::sync::OnceLock<Vec<Shipped>> = std::sync::OnceLock::new();
    PARSED.get_or_init(|| {
        BUILTIN
            .iter()
            .map(|(name, text)| {
                let origin = format!("library/{name}.ron");
                (*name, crate::file::from_str(text, &origin).map(Arc::new).map_err(Arc::new))
            })
            .collect()
    })
}

impl Library {
    /// The shipped library alone.
    pub fn builtin() -> &'static Library {
        &NO_FOLDERS
    }

    /// Every graph on offer, by name (a user's graph hides a shipped one of the same name).
    pub fn entries(&self) -> Vec<LibraryEntry> {
        let mut found: BTreeMap<String, LibraryEntry> = BTreeMap::new();
        for (name, graph) in shipped() {
            let (doc, tags) = graph.as_ref().map(|g| (g.doc.clone(), g.tags.clone())).unwrap_or_default();
            found.insert(name.to_string(), LibraryEntry { name: name.to_string(), doc, tags, file: None });
        }
        for dir in self.dirs.iter().rev() {
            let Ok(read) = std::fs::read_dir(dir) else { continue };
            let mut files: Vec<PathBuf> = read.flatten().map(|e| e.path()).collect();
            files.sort();
            for path in files.into_iter().filter(|p| p.extension().is_some_and(|e| e == "ron")) {
                let Some(name) = path.file_stem().map(|s| s.to_string_lossy().into_owned()) else { continue };
                if !is_valid_id(&name) {
                    continue;
                }
                let (doc, tags) = crate::file::load(&path).map(|g| (g.doc, g.tags)).unwrap_or_default();
                found.insert(name.clone(), LibraryEntry { name, doc, tags, file: Some(path) });
            }
        }
        found.into_values().collect()
    }

    /// The graph called `name`, with the folder its own file references are relative to.
    pub(crate) fn load(&self, name: &str) -> Result<(Arc<Graph>, Option<PathBuf>, String), SubgraphError> {
        for dir in &self.dirs {
            let path = dir.join(format!("{name}.ron"));
            if path.is_file() {
                let graph = crate::file::load(&path).map_err(|e| SubgraphError::Load(Arc::new(e)))?;
                return Ok((Arc::new(graph), Some(dir.clone()), path.display().to_string()));
            }
        }
        match shipped().iter().find(|(n, _)| *n == name) {
            Some((_, graph)) => {
                let graph = graph.clone().map_err(SubgraphError::Load)?;
                Ok((graph, None, format!("library/{name}.ron")))
            }
            None => {
                let known: Vec<String> = self.entries().into_iter().map(|e| e.name).collect();
                Err(SubgraphError::NotInLibrary { name: name.to_string(), known: nearest(name, &known) })
            }
        }
    }
}

/// What to say of the library's names when `name` is not one: the names within two edits
/// of it (`did you mean `brick_wall`?`), else all of them.
fn nearest(name: &str, known: &[String]) -> String {
    let close: Vec<String> = known.iter().filter(|k| edits(name, k) <= 2).map(|k| format!("`{k}`")).collect();
    if close.is_empty() {
        format!("the library has: {}", known.join(", "))
    } else {
        format!("did you mean {}? `patina library` lists them all", close.join(" or "))
    }
}

/// The Levenshtein distance between `a` and `b`, by characters.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1).min(row[j] + 1).min(diagonal + usize::from(ca != *cb));
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}
