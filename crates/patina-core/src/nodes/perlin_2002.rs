//! Ken Perlin's reference improved noise (2002), permutation table and all.

use super::gradient_noise::{finish_noise, NOISE_OUTPUTS};
use crate::kernels::hash::{rehash, seed_hash};
use crate::kernels::perlin2002::perlin2002;
use crate::node::{float, seed, NodeDef};

/// The lattice shift a seed gives (seed 0 is Perlin's reference exactly).
pub fn seed_offset(seed: u32) -> [i32; 3] {
    if seed == 0 {
        return [0; 3];
    }
    let h = seed_hash(seed);
    [0, 1, 2].map(|a| (rehash(h, a) & 255) as i32)
}

/// The Perlin 2002 node.
pub static PERLIN_2002: NodeDef = NodeDef {
    id: "perlin_2002",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Perlin 2002 (reference)",
    category: crate::node::Category::Noise,
    doc: "Perlin's published improved noise of `frequency * p`, with his permutation \
          table and gradients, matching his Java reference to 1e-6. Repeats every 256 \
          cells. A non-zero seed shifts the lattice; seed 0 is the reference.",
    params: &[float("frequency", "Lattice cells per unit.", 8.0, 0.001, 1.0e4).soft(0.5, 64.0).log(), seed()],
    inputs: &[],
    outputs: NOISE_OUTPUTS,
    wgsl: include_str!("../../../../shaders/nodes/perlin_2002.wgsl"),
    eval: |call| {
        let f = call.float("frequency");
        let off = seed_offset(call.seed("seed"));
        let p = &call.batch().p;
        let noise = (0..call.len()).map(|i| perlin2002(p[0][i] * f, p[1][i] * f, p[2][i] * f, off)).collect();
        finish_noise(call, noise);
    },
};
