//! Value noise: random values at lattice points, smoothly interpolated.

use super::gradient_noise::{finish_noise, lattice_params, LATTICE_PARAMS, NOISE_OUTPUTS};
use crate::kernels::value_noise::value3;
use crate::node::NodeDef;

/// The value noise node.
pub static VALUE_NOISE: NodeDef = NodeDef {
    id: "value_noise",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Value noise",
    category: crate::node::Category::Noise,
    doc: "3D value noise of `frequency * p`: a hashed random value in [-1, 1] at each \
          lattice corner, blended with the chosen smoothing polynomial. Blockier than \
          gradient noise; its extrema sit on the lattice.",
    params: LATTICE_PARAMS,
    inputs: &[],
    outputs: NOISE_OUTPUTS,
    wgsl: include_str!("../../../../shaders/nodes/value_noise.wgsl"),
    eval: |call| {
        let (f, p) = lattice_params(call);
        let b = call.batch();
        let noise = (0..call.len()).map(|i| value3(b.p[0][i] * f, b.p[1][i] * f, b.p[2][i] * f, &p)).collect();
        finish_noise(call, noise);
    },
};
