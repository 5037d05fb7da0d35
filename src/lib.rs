//! Patina, the application: the `patina` command line (`src/main.rs`) and the node
//! editor ([`editor`]), over the engine crates.
//!
//! The engine is `patina-core` (graph model, files, node library, compiler, CPU evaluator,
//! buffers, bakes, WGSL generation) and `patina-gpu` (wgpu device, GPU bakes, 3D preview).
//! Their modules are re-exported here under their usual names (`patina::compile`,
//! `patina::gpu`), so a program that wants the editor's view of Patina has one path; one
//! that only evaluates graphs or generates WGSL depends on `patina-core` alone and links
//! no GUI.
//!
//! ```
//! let graph = patina::file::from_str(patina::editor::DEFAULT_GRAPH, "wood.ron").unwrap();
//! assert!(patina::compile::compile(&graph).is_ok());
//! ```

pub mod editor;

pub use patina_core::{
    bake, bake_stream, buffer, compile, cost, eval, export, file, gltf, graph, grouping, json, kernels, materialx,
    mesh_bake, node, nodes, subgraph, value, wgsl,
};
/// The GPU crate: the device ([`gpu::Gpu`]), the 3D preview and meshes.
pub use patina_gpu as gpu;
pub use patina_gpu::{mesh, preview3d};
