//! Patina: procedural textures as node graphs, evaluated on the CPU (this crate's
//! evaluator) and, from the same declarations, on the GPU.
//!
//! The pipeline: a [`graph::Graph`] (read from RON by [`file`]) is validated and compiled
//! by [`compile`] into a [`compile::Program`], which [`eval`] runs over batches of points
//! and [`bake`] rasterises into PNG images. The node library is [`nodes`]. See
//! `ARCHITECTURE.md` for the map and the invariants.

// Structure-of-arrays kernels index several lane arrays with one loop counter.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod bake;
pub mod compile;
pub mod eval;
pub mod file;
pub mod graph;
pub mod kernels;
pub mod node;
pub mod nodes;
pub mod value;
