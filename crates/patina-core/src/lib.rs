//! Patina's engine: procedural textures as node graphs, evaluated on the CPU (this
//! crate's evaluator) and, from the same declarations, compiled to WGSL for the GPU
//! (`patina-gpu` runs it). This crate depends on no GPU API and no UI toolkit.
//!
//! The pipeline: a [`graph::Graph`] (read from RON by [`file`]) is validated and compiled
//! by [`compile`] into a [`ir::Program`], which [`eval`] runs over batches of points
//! and [`bake`] rasterises into PNG images. The node library is [`nodes`]. See
//! `ARCHITECTURE.md` for the map and the invariants.
//!
//! ```
//! use patina_core::value::Batch;
//!
//! let text = r#"(
//!     version: 1,
//!     nodes: {
//!         "cells": (type: "checker", params: {"scale": 2.0}),
//!         "out": (type: "output", inputs: {"height": "cells.mask"}),
//!     },
//! )"#;
//! let graph = patina_core::file::from_str(text, "example.ron")?;
//! let program = patina_core::compile::compile(&graph).expect("a valid graph");
//! // Two points: in the first square, and one square to the right.
//! let batch = Batch::points(vec![0.25, 0.75], vec![0.25, 0.25], vec![0.0, 0.0]);
//! let height = &program.eval_output(&batch)[1];
//! assert_eq!(height.channel(0), &[0.0, 1.0]);
//! # Ok::<(), patina_core::file::LoadError>(())
//! ```

// Structure-of-arrays kernels index several lane arrays with one loop counter.
#![allow(clippy::needless_range_loop)]

pub mod atomic;
pub mod bake;
pub mod bake_stream;
pub mod buffer;
pub mod compile;
pub mod cost;
pub mod diagnostic;
pub mod eval;
pub mod export;
pub mod file;
pub mod gltf;
pub mod graph;
pub mod grouping;
pub mod ir;
pub mod json;
pub mod kernels;
pub mod materialx;
pub mod mesh;
pub mod mesh_bake;
pub mod node;
pub mod nodes;
pub mod param;
pub mod subgraph;
pub mod value;
pub mod wgsl;
