//! Patina on the GPU, through wgpu: a headless device that runs the generated WGSL
//! ([`Gpu`]: GPU bakes, the conformance tests' point evaluation, and the compute-shader
//! twins of buffer nodes, lent to the core as a [`patina_core::buffer::BufferAccelerator`]),
//! the 3D preview renderer ([`preview3d`]) and its meshes ([`mesh`]). No UI toolkit.

mod device;
pub mod mesh;
pub mod preview3d;

pub use device::*;
