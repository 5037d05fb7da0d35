//! Gradient noise in 2D and 3D (Perlin 1985/2002 on a hashed lattice).

use crate::eval::Eval;
use crate::kernels::gradient::{gradient2_batch, gradient3_batch, LatticeParams};
use crate::kernels::hash::seed_hash;
use crate::kernels::Smoothing;
use crate::node::{choice, float, int, scalar_out, seed, NodeDef, Options, OutputDef, ParamDef};
use crate::value::{scale_lanes, Scratch, Value, ValueType, CHUNK_LANES};

/// Parameters every lattice noise node shares.
pub const LATTICE_PARAMS: &[ParamDef] = &[
    float("frequency", "Lattice cells per unit.", 8.0, 0.001, 1.0e4).soft(0.5, 64.0).log(),
    choice(
        "smoothing",
        "Interpolation polynomial: cubic (C1), quintic (C2) or septic (C3).",
        "quintic",
        Smoothing::NAMES,
    ),
    seed(),
    int(
        "period",
        "Repeat the lattice every this many cells (0: never). For a seamless bake over the \
         unit square, use a whole frequency and set the period to it.",
        0,
        0,
        65536,
    ),
];

/// Outputs every lattice noise node shares.
pub const NOISE_OUTPUTS: &[OutputDef] =
    &[scalar_out("value", "The noise, signed, roughly in [-1, 1]."), scalar_out("unsigned", "`0.5 + 0.5 * value`.")];

/// Reads [`LATTICE_PARAMS`] from a call.
pub fn lattice_params(call: &Eval<'_>) -> (f32, LatticeParams) {
    let p = LatticeParams {
        seed: seed_hash(call.seed("seed")),
        period: call.int("period"),
        smoothing: call.option::<Smoothing>("smoothing"),
    };
    (call.float("frequency"), p)
}

/// Writes `value` from the signed noise, then `unsigned`, when anybody reads it.
pub fn finish_noise(call: &mut Eval<'_>, noise: Vec<f32>) {
    call.out_to_fill(0).channel_mut(0).copy_from_slice(&noise);
    if call.wants(1) {
        unsigned(call);
    }
}

/// Fills output 0 with `kernel` of `frequency * p` (its first `axes` coordinates), a
/// chunk of lanes at a time through scratch on the stack (no allocation), straight into
/// the output; then `unsigned`, when anybody reads it.
fn lattice_noise(call: &mut Eval<'_>, axes: usize, kernel: impl Fn(&Scratch, usize, &mut [f32])) {
    let f = call.float("frequency");
    let n = call.len();
    let batch = call.batch();
    let mut q: Scratch = [[0.0f32; CHUNK_LANES]; 3];
    let value = call.out_to_fill(0).channel_mut(0);
    for start in (0..n).step_by(CHUNK_LANES) {
        let lanes = start..(start + CHUNK_LANES).min(n);
        let m = lanes.len();
        scale_lanes(&batch.p, lanes.clone(), f, axes, &mut q);
        kernel(&q, m, &mut value[lanes]);
    }
    if call.wants(1) {
        unsigned(call);
    }
}

/// `unsigned = 0.5 + 0.5 * value`, from output 0 into output 1.
fn unsigned(call: &mut Eval<'_>) {
    // Moved out while output 1 is written (a value of no lanes allocates nothing).
    let value = std::mem::replace(call.out_to_fill(0), Value::zeros(ValueType::Scalar, 0));
    for (o, v) in call.out_to_fill(1).channel_mut(0).iter_mut().zip(value.channel(0)) {
        *o = 0.5 + 0.5 * v;
    }
    *call.out_to_fill(0) = value;
}

/// 2D gradient noise.
pub static GRADIENT_NOISE_2D: NodeDef = NodeDef {
    id: "gradient_noise_2d",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Gradient noise 2D",
    category: crate::node::Category::Noise,
    doc: "Perlin gradient noise of `frequency * p.xy`: random gradients (8 directions) at \
          hashed lattice corners, dotted with the offsets, blended with the chosen \
          smoothing polynomial. Zero at lattice points.",
    params: LATTICE_PARAMS,
    inputs: &[],
    outputs: NOISE_OUTPUTS,
    wgsl: include_str!("../../../../shaders/nodes/gradient_noise_2d.wgsl"),
    eval: |call| {
        let (_, p) = lattice_params(call);
        lattice_noise(call, 2, |q, m, out| gradient2_batch(&q[0][..m], &q[1][..m], out, &p));
    },
};

/// 3D gradient noise.
pub static GRADIENT_NOISE_3D: NodeDef = NodeDef {
    id: "gradient_noise_3d",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Gradient noise 3D",
    category: crate::node::Category::Noise,
    doc: "Perlin gradient noise of `frequency * p`: Perlin's 12 edge gradients at hashed \
          lattice corners, blended with the chosen smoothing polynomial. Zero at lattice points.",
    params: LATTICE_PARAMS,
    inputs: &[],
    outputs: NOISE_OUTPUTS,
    wgsl: include_str!("../../../../shaders/nodes/gradient_noise_3d.wgsl"),
    eval: |call| {
        let (_, p) = lattice_params(call);
        lattice_noise(call, 3, |q, m, out| gradient3_batch(&q[0][..m], &q[1][..m], &q[2][..m], out, &p));
    },
};
