//! How big a buffer node's image is, and what the images of a program cost in memory,
//! counted before any of them is computed.
//!
//! A buffer node's `resolution` is relative by default: a factor of the size of what it
//! feeds (the bake's larger side, the editor's preview), so a graph baked at 8192 computes
//! its bevels at 8192. A file may still give an absolute number of texels.

use crate::ir::{CompiledNode, ParamVal, Program};

/// The smallest side a buffer node's image may have.
pub const MIN_RESOLUTION: u32 = 16;
/// The largest side a buffer node's image may have.
pub const MAX_RESOLUTION: u32 = 16384;
/// The relative factors offered, as powers of two: from 1/16 to 2 times the output.
pub const FACTORS: std::ops::RangeInclusive<i8> = -4..=1;

/// The size of a buffer node's image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Resolution {
    /// The size of what the node feeds times `2^k` (written `"x1"`, `"x2"`, `"x1/4"`).
    Relative(i8),
    /// This many texels a side, whatever is baked (written as the number).
    Absolute(u32),
}

impl Resolution {
    /// The output's own size: what most buffer nodes default to.
    pub const OUTPUT: Resolution = Resolution::Relative(0);

    /// The side in texels when the output is `output` texels a side (its larger side for
    /// a non-square one), within [`MIN_RESOLUTION`] and [`MAX_RESOLUTION`].
    pub fn side(self, output: u32) -> u32 {
        let side = match self {
            Resolution::Relative(k) if k >= 0 => output.saturating_mul(1 << k.min(8)),
            Resolution::Relative(k) => output >> (-k).min(31),
            Resolution::Absolute(n) => n,
        };
        side.clamp(MIN_RESOLUTION, MAX_RESOLUTION)
    }

    /// Reads a file's text: `"x1"`, `"x2"`, `"x1/2"` ... `"x1/16"`.
    pub fn parse(text: &str) -> Option<Resolution> {
        let k = match text.trim() {
            "x2" => 1,
            "x1" => 0,
            "x1/2" => -1,
            "x1/4" => -2,
            "x1/8" => -3,
            "x1/16" => -4,
            _ => return None,
        };
        Some(Resolution::Relative(k))
    }

    /// Every relative factor, largest first, as written in files.
    pub fn factors() -> impl Iterator<Item = Resolution> {
        FACTORS.rev().map(Resolution::Relative)
    }
}

impl std::fmt::Display for Resolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Resolution::Relative(k) if k >= 0 => write!(f, "x{}", 1u32 << k),
            Resolution::Relative(k) => write!(f, "x1/{}", 1u32 << -k),
            Resolution::Absolute(n) => write!(f, "{n}"),
        }
    }
}

/// The side of node `node`'s image when its output is `output` texels a side, capped at
/// `cap`: its `resolution` parameter (256 texels for a node without one).
pub fn node_side(node: &CompiledNode, output: u32, cap: u32) -> usize {
    let side = match node.param("resolution") {
        Some(ParamVal::Resolution(r)) => r.side(output),
        _ => 256,
    };
    side.min(cap.max(1)) as usize
}

/// Planes of scratch memory a buffer node is counted for while it computes, besides its
/// rasterised inputs and its image: what the distance transform, the flood fill's labels
/// and the blurs need at most.
const SCRATCH_PLANES: u64 = 3;

/// What one buffer node's image costs.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeFootprint {
    /// The node's index in the program.
    pub node: usize,
    /// Its id (in the graph, or inside a subgraph instance).
    pub id: String,
    /// Its type.
    pub kind: &'static str,
    /// The side of its image, in texels.
    pub side: usize,
    /// Bytes its image keeps until the bake ends.
    pub kept: u64,
    /// Bytes it needs on top of that while it computes (its rasterised inputs, scratch).
    pub working: u64,
}

impl NodeFootprint {
    /// Texels of its image.
    pub fn texels(&self) -> u64 {
        (self.side * self.side) as u64
    }
}

/// What a program's buffer images cost in memory at one output size, in the order they
/// are computed: each is kept while the later ones compute.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Footprint {
    /// The output side the relative sizes follow.
    pub output: u32,
    /// Every buffer node computed, in order.
    pub nodes: Vec<NodeFootprint>,
}

impl Footprint {
    /// The buffer nodes of `program` (those upstream of `wanted`), with their sizes for an
    /// output `output` texels a side, capped at `cap`.
    pub fn of(program: &Program, wanted: &[bool], output: u32, cap: u32) -> Footprint {
        let nodes = program
            .nodes
            .iter()
            .enumerate()
            .filter(|(i, n)| n.def.buffer.is_some() && wanted[*i])
            .map(|(i, n)| {
                let side = node_side(n, output, cap);
                let plane = (side * side * 4) as u64;
                let outputs: usize = n.output_types.iter().map(|t| t.channels()).sum();
                let inputs: usize = n
                    .def
                    .inputs
                    .iter()
                    .zip(&n.input_types)
                    .filter(|(d, _)| d.sampling.is_field())
                    .map(|(_, t)| t.channels())
                    .sum();
                NodeFootprint {
                    node: i,
                    id: n.id.clone(),
                    kind: n.def.id,
                    side,
                    kept: plane * outputs as u64,
                    working: plane * (inputs as u64 + SCRATCH_PLANES),
                }
            })
            .collect();
        Footprint { output, nodes }
    }

    /// Bytes of the images once all are computed.
    pub fn kept(&self) -> u64 {
        self.nodes.iter().map(|n| n.kept).sum()
    }

    /// The most bytes held at once: the images computed so far, plus the one computing
    /// with its scratch.
    pub fn peak(&self) -> u64 {
        let mut before = 0;
        let mut peak = 0;
        for n in &self.nodes {
            peak = peak.max(before + n.kept + n.working);
            before += n.kept;
        }
        peak
    }

    /// Texels of all the images: the work of computing them grows with this.
    pub fn texels(&self) -> u64 {
        self.nodes.iter().map(NodeFootprint::texels).sum()
    }

    /// The node that costs the most.
    pub fn largest(&self) -> Option<&NodeFootprint> {
        self.nodes.iter().max_by_key(|n| n.kept + n.working)
    }

    /// `Ok` if the peak fits in `limit` bytes, else why not and what to change.
    pub fn check(&self, limit: u64) -> Result<(), MemoryError> {
        let need = self.peak();
        match self.largest() {
            Some(n) if need > limit => Err(MemoryError {
                need,
                limit,
                output: self.output,
                node: n.id.clone(),
                kind: n.kind,
                side: n.side,
                node_bytes: n.kept + n.working,
            }),
            _ => Ok(()),
        }
    }
}

/// A program whose buffer images would not fit in the memory allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the buffer nodes need {} at an output of {output} px, more than the {} allowed; the largest \
     is `{node}` ({kind}, {side} x {side} texels, {}): give it a smaller resolution (\"x1/2\" or \
     \"x1/4\" of the output), bake smaller, or allow more memory",
    bytes(*.need), bytes(*.limit), bytes(*.node_bytes)
)]
pub struct MemoryError {
    /// Bytes needed at the peak.
    pub need: u64,
    /// Bytes allowed.
    pub limit: u64,
    /// The output side the sizes follow.
    pub output: u32,
    /// The node that needs the most.
    pub node: String,
    /// Its type.
    pub kind: &'static str,
    /// Its image's side.
    pub side: usize,
    /// What it needs.
    pub node_bytes: u64,
}

/// `n` bytes for people: `812 MB`, `3.4 GB` (powers of 1000).
pub fn bytes(n: u64) -> String {
    match n {
        n if n >= 1_000_000_000 => format!("{:.1} GB", n as f64 / 1e9),
        n if n >= 1_000_000 => format!("{} MB", (n as f64 / 1e6).round()),
        n => format!("{} kB", (n as f64 / 1e3).ceil()),
    }
}

/// Most of the memory this machine has free now (80 % of what Linux calls available), or
/// `None` where that cannot be read: the default limit of a bake.
pub fn default_memory_limit() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024 / 5 * 4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_sizes_follow_the_output_and_stay_in_range() {
        assert_eq!(Resolution::OUTPUT.side(8192), 8192);
        assert_eq!(Resolution::Relative(-2).side(8192), 2048);
        assert_eq!(Resolution::Relative(1).side(16384), MAX_RESOLUTION);
        assert_eq!(Resolution::Relative(-4).side(64), MIN_RESOLUTION);
        assert_eq!(Resolution::Absolute(512).side(8192), 512);
        for r in Resolution::factors() {
            assert_eq!(Resolution::parse(&r.to_string()), Some(r));
        }
        assert_eq!(Resolution::parse("x3"), None);
    }
}
