//! Gradient noise in 2D and 3D (Perlin 1985/2002 on a hashed lattice).

use crate::eval::Eval;
use crate::kernels::gradient::{gradient2_batch, gradient3_batch, LatticeParams};
use crate::kernels::hash::seed_hash;
use crate::kernels::Smoothing;
use crate::node::{choice, float, int, scalar_out, seed, NodeDef, Options, OutputDef, ParamDef};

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

/// Writes `value` and `unsigned` from the signed noise in output 0.
pub fn finish_noise(call: &mut Eval<'_>, noise: Vec<f32>) {
    for (o, n) in call.out(1).channel_mut(0).iter_mut().zip(&noise) {
        *o = 0.5 + 0.5 * n;
    }
    call.out(0).channel_mut(0).copy_from_slice(&noise);
}

fn scaled(v: &[f32], f: f32) -> Vec<f32> {
    v.iter().map(|x| x * f).collect()
}

/// 2D gradient noise.
pub static GRADIENT_NOISE_2D: NodeDef = NodeDef {
    id: "gradient_noise_2d",
    discontinuity: None,
    buffer: None,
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
        let (f, p) = lattice_params(call);
        let b = call.batch();
        let mut noise = vec![0.0; call.len()];
        gradient2_batch(&scaled(&b.p[0], f), &scaled(&b.p[1], f), &mut noise, &p);
        finish_noise(call, noise);
    },
};

/// 3D gradient noise.
pub static GRADIENT_NOISE_3D: NodeDef = NodeDef {
    id: "gradient_noise_3d",
    discontinuity: None,
    buffer: None,
    label: "Gradient noise 3D",
    category: crate::node::Category::Noise,
    doc: "Perlin gradient noise of `frequency * p`: Perlin's 12 edge gradients at hashed \
          lattice corners, blended with the chosen smoothing polynomial. Zero at lattice points.",
    params: LATTICE_PARAMS,
    inputs: &[],
    outputs: NOISE_OUTPUTS,
    wgsl: include_str!("../../../../shaders/nodes/gradient_noise_3d.wgsl"),
    eval: |call| {
        let (f, p) = lattice_params(call);
        let b = call.batch();
        let mut noise = vec![0.0; call.len()];
        gradient3_batch(&scaled(&b.p[0], f), &scaled(&b.p[1], f), &scaled(&b.p[2], f), &mut noise, &p);
        finish_noise(call, noise);
    },
};
