//! Patina: procedural textures as node graphs, evaluated on the CPU (this crate's
//! evaluator) and, from the same declarations, on the GPU.
//!
//! The pipeline: a [`graph::Graph`] (read from RON by [`file`]) is validated and compiled
//! by [`compile`] into a [`compile::Program`], which [`eval`] runs over batches of points
//! and [`bake`] rasterises into PNG images. The node library is [`nodes`]. See
//! `ARCHITECTURE.md` for the map and the invariants.
//!
//! ```
//! use patina::value::Batch;
//!
//! let text = r#"(
//!     version: 1,
//!     nodes: {
//!         "cells": (type: "checker", params: {"scale": 2.0}),
//!         "out": (type: "output", inputs: {"height": "cells.mask"}),
//!     },
//! )"#;
//! let graph = patina::file::from_str(text, "example.ron")?;
//! let program = patina::compile::compile(&graph).expect("a valid graph");
//! // Two points: in the first square, and one square to the right.
//! let batch = Batch::points(vec![0.25, 0.75], vec![0.25, 0.25], vec![0.0, 0.0]);
//! let height = &program.eval_output(&batch)[1];
//! assert_eq!(height.channel(0), &[0.0, 1.0]);
//! # Ok::<(), patina::file::LoadError>(())
//! ```

// Structure-of-arrays kernels index several lane arrays with one loop counter.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod bake;
pub mod buffer;
pub mod compile;
pub mod cost;
pub mod editor;
pub mod eval;
pub mod file;
pub mod gpu;
pub mod graph;
pub mod kernels;
pub mod mesh;
pub mod node;
pub mod nodes;
pub mod preview3d;
pub mod value;
pub mod wgsl;
