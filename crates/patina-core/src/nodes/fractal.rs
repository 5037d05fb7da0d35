//! Fractal sums of noise: fractional Brownian motion (fBm), turbulence and ridged,
//! `t(p) = sum_k a_k n(R_k p / lambda_k)`.

use super::gradient_noise::LATTICE_PARAMS;
use crate::eval::Eval;
use crate::kernels::gradient::{gradient2_batch, gradient3_batch, lattice_plane, plane3_k, LatticeParams};
use crate::kernels::hash::seed_hash;
use crate::kernels::perlin2002::perlin2002;
use crate::kernels::value_noise::value3;
use crate::kernels::Smoothing;
use crate::node::{
    choice, float, int, scalar_out, InputDef, InputDefault, InputType, NodeDef, Options, ParamDef, Sampling, Taps,
};
use crate::value::{Batch, Scratch, Value, ValueType, CHUNK_LANES};

/// Octaves of a shorter wavelength are left out (in WGSL too: `fractal.wgsl`).
pub const MIN_WAVELENGTH: f32 = 1.0e-6;

/// How octaves are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combine {
    /// fBm: `a_k n`.
    Sum,
    /// Turbulence (Ebert 1998): `a_k |n|`.
    Abs,
    /// Ridged: `a_k (1 - |n|)^2`, sharp crests where the noise crosses zero.
    Ridged,
}

crate::options! {
    /// The noise summed when no `source` is wired in.
    pub enum Basis {
        /// Gradient noise of `p`.
        Gradient3d = "gradient_3d",
        /// Gradient noise of `p.xy`.
        Gradient2d = "gradient_2d",
        /// Value noise.
        Value = "value",
        /// Perlin's 2002 reference noise.
        Perlin2002 = "perlin_2002",
    }
}

/// The bases, by name.
pub const BASES: &[&str] = Basis::NAMES;

/// A fractal sum's settings, read from the node's parameters.
#[derive(Clone, Copy, Debug)]
pub struct Fractal {
    /// Number of octaves `o`.
    pub octaves: i32,
    /// `a_0`.
    pub amplitude: f32,
    /// `lambda_0`.
    pub wavelength: f32,
    /// `beta`: `lambda_k = lambda_0 beta^-k`.
    pub lacunarity: f32,
    /// `a_k = a_0 gain^k`; `gain = 1 / beta` gives the classic `a_k = a_0 beta^-k`.
    pub gain: f32,
    /// `theta` in degrees: `R_k = R_theta^k`, rotations about z.
    pub rotation: f32,
    /// The built-in noise.
    pub basis: Basis,
    /// Smoothing of the lattice bases.
    pub smoothing: Smoothing,
    /// Seed of octave 0; octave `k` uses `seed + k`.
    pub seed: u32,
    /// Lattice period of octave 0 (0: none); octave `k` uses `round(period beta^k)`.
    pub period: i32,
}

impl Fractal {
    /// Reads the settings from a node with [`FRACTAL_PARAMS`].
    pub fn from_call(call: &Eval<'_>) -> Fractal {
        Fractal {
            octaves: call.int("octaves"),
            amplitude: call.float("amplitude"),
            wavelength: call.float("wavelength"),
            lacunarity: call.float("lacunarity"),
            gain: call.float("gain"),
            rotation: call.float("rotation"),
            basis: call.option::<Basis>("basis"),
            smoothing: call.option::<Smoothing>("smoothing"),
            seed: call.seed("seed"),
            period: call.int("period"),
        }
    }

    /// The classic turbulence of wood and marble: gradient 3D, `a_0 = 1`, `beta = 2`.
    pub fn turbulence(octaves: i32, wavelength: f32, seed: u32) -> Fractal {
        Fractal {
            octaves,
            amplitude: 1.0,
            wavelength,
            lacunarity: 2.0,
            gain: 0.5,
            rotation: 0.0,
            basis: Basis::Gradient3d,
            smoothing: Smoothing::Quintic,
            seed,
            period: 0,
        }
    }

    /// Evaluates the sum over `batch`. `source`, when given, replaces the built-in basis:
    /// it is re-sampled at each octave's points.
    pub fn eval(&self, batch: &Batch, combine: Combine, source: Option<&Eval<'_>>) -> Vec<f32> {
        let mut acc = vec![0.0f32; batch.len()];
        self.eval_into(batch, combine, source, &mut acc);
        acc
    }

    /// [`Fractal::eval`] into `acc` (one value per lane). The built-in basis works a chunk
    /// of lanes at a time in stack scratch: no allocation.
    pub fn eval_into(&self, batch: &Batch, combine: Combine, source: Option<&Eval<'_>>, acc: &mut [f32]) {
        let n = batch.len();
        let mut q: Scratch = [[0.0f32; CHUNK_LANES]; 3];
        let mut noise = [0.0f32; CHUNK_LANES];
        for start in (0..n).step_by(CHUNK_LANES) {
            let lanes = start..(start + CHUNK_LANES).min(n);
            let m = lanes.len();
            let acc = &mut acc[lanes.clone()];
            acc.fill(0.0);
            let p = [&batch.p[0][lanes.clone()], &batch.p[1][lanes.clone()], &batch.p[2][lanes.clone()]];
            if source.is_none() && self.basis == Basis::Gradient3d && lattice_plane(p[2]) == Some(0) {
                // A flat bake: every octave's points lie on the lattice plane z = 0.
                for (k, octave) in self.octaves().enumerate() {
                    let lp = LatticeParams {
                        seed: seed_hash(self.seed.wrapping_add(k as u32)),
                        period: octave.period,
                        smoothing: self.smoothing,
                    };
                    plane_octave(combine, [p[0], p[1]], &octave, &lp, acc);
                }
                continue;
            }
            for (k, octave) in self.octaves().enumerate() {
                octave_points(p, octave.rotation, 1.0 / octave.wavelength, &mut q);
                let q = [&q[0][..m], &q[1][..m], &q[2][..m]];
                match source {
                    Some(call) => {
                        let points = [q[0].to_vec(), q[1].to_vec(), q[2].to_vec()];
                        let v = call.sample("source", &batch.lanes_at(lanes.clone(), points));
                        noise[..m].copy_from_slice(v.channel(0));
                    }
                    None => {
                        let lp = LatticeParams {
                            seed: seed_hash(self.seed.wrapping_add(k as u32)),
                            period: octave.period,
                            smoothing: self.smoothing,
                        };
                        basis(self.basis, q, &mut noise[..m], &lp);
                    }
                }
                accumulate(combine, octave.amplitude, &noise[..m], acc);
            }
        }
    }

    /// The octaves summed, in order: each one's amplitude, wavelength, rotation `(cos,
    /// sin)` and lattice period. Octaves finer than a millionth of a unit are far below
    /// any pixel and past f32's resolution of the point (their lattice coordinates
    /// overflow): none.
    fn octaves(&self) -> impl Iterator<Item = Octave> + '_ {
        let (st, ct) = self.rotation.to_radians().sin_cos();
        let first = Octave { amplitude: self.amplitude, wavelength: self.wavelength, rotation: (1.0, 0.0), period: 0 };
        let mut period = self.period as f32;
        // Incrementally: R_k = R_{k-1} R_theta, lambda_k = lambda_{k-1} / beta.
        std::iter::successors(Some(first), move |o| {
            let (c, s) = o.rotation;
            Some(Octave {
                amplitude: o.amplitude * self.gain,
                wavelength: o.wavelength / self.lacunarity,
                rotation: (c * ct - s * st, s * ct + c * st),
                period: 0,
            })
        })
        .take(self.octaves.max(0) as usize)
        .take_while(|o| o.wavelength >= MIN_WAVELENGTH)
        .map(move |mut o| {
            // Half away from zero, written so that WGSL (whose `round` is half to even) agrees.
            o.period = (period + 0.5).floor() as i32;
            period *= self.lacunarity;
            o
        })
    }
}

/// One octave of a fractal sum.
struct Octave {
    amplitude: f32,
    wavelength: f32,
    rotation: (f32, f32),
    period: i32,
}

/// `q = R p / lambda` for the lanes of `p` (`inv` is `1 / lambda`, `rotation` the `(cos,
/// sin)` of the turn about z).
fn octave_points(p: [&[f32]; 3], rotation: (f32, f32), inv: f32, q: &mut Scratch) {
    #[inline(always)]
    fn each(p: [&[f32]; 3], rotation: (f32, f32), inv: f32, q: &mut Scratch) {
        let (c, s) = rotation;
        let [qx, qy, qz] = q;
        let points = p[0].iter().zip(p[1]).zip(p[2]);
        for ((((px, py), pz), qx), (qy, qz)) in points.zip(qx.iter_mut()).zip(qy.iter_mut().zip(qz.iter_mut())) {
            (*qx, *qy) = turned((c, s), inv, *px, *py);
            *qz = pz * inv;
        }
    }
    crate::kernels::simd_call!(each(p: [&[f32]; 3], rotation: (f32, f32), inv: f32, q: &mut Scratch))
}

/// One octave of 3D gradient noise for points on the plane `z = 0` (whose octave points
/// stay on the lattice plane `z = 0`), summed into `acc` in one pass: [`octave_points`],
/// [`gradient3_batch`] (its plane case) and [`accumulate`] with the same operations in the
/// same order, so the same values, without the lanes' round trips through memory.
fn plane_octave(combine: Combine, p: [&[f32]; 2], octave: &Octave, lp: &LatticeParams, acc: &mut [f32]) {
    #[inline(always)]
    fn each<const K: u8, const C: u8, const TILE: bool>(
        p: [&[f32]; 2],
        o: &Octave,
        lp: &LatticeParams,
        acc: &mut [f32],
    ) {
        let (inv, a) = (1.0 / o.wavelength, o.amplitude);
        // The z hash term of the plane z = 0: wrap(0) * PRIME_Z ^ seed.
        let (hz, period) = (lp.seed, if TILE { lp.period } else { 0 });
        let n = acc.len();
        let (px, py) = (&p[0][..n], &p[1][..n]);
        for i in 0..n {
            let (qx, qy) = turned(o.rotation, inv, px[i], py[i]);
            acc[i] += term::<C>(a, plane3_k(K, qx, qy, hz, period));
        }
    }
    #[inline(always)]
    fn by_combine<const K: u8>(combine: Combine, p: [&[f32]; 2], o: &Octave, lp: &LatticeParams, acc: &mut [f32]) {
        match (combine, lp.period > 0) {
            (Combine::Sum, false) => each::<K, 0, false>(p, o, lp, acc),
            (Combine::Abs, false) => each::<K, 1, false>(p, o, lp, acc),
            (Combine::Ridged, false) => each::<K, 2, false>(p, o, lp, acc),
            (Combine::Sum, true) => each::<K, 0, true>(p, o, lp, acc),
            (Combine::Abs, true) => each::<K, 1, true>(p, o, lp, acc),
            (Combine::Ridged, true) => each::<K, 2, true>(p, o, lp, acc),
        }
    }
    #[inline(always)]
    fn dispatch(combine: Combine, p: [&[f32]; 2], o: &Octave, lp: &LatticeParams, acc: &mut [f32]) {
        match lp.smoothing {
            Smoothing::Cubic => by_combine::<0>(combine, p, o, lp, acc),
            Smoothing::Quintic => by_combine::<1>(combine, p, o, lp, acc),
            Smoothing::Septic => by_combine::<2>(combine, p, o, lp, acc),
        }
    }
    crate::kernels::simd_call!(dispatch(combine: Combine, p: [&[f32]; 2], octave: &Octave, lp: &LatticeParams, acc: &mut [f32]))
}

/// An octave's point `R p / lambda` in the plane (`(c, s)` the turn's cosine and sine,
/// `inv` is `1 / lambda`).
#[inline(always)]
fn turned((c, s): (f32, f32), inv: f32, px: f32, py: f32) -> (f32, f32) {
    ((c * px - s * py) * inv, (s * px + c * py) * inv)
}

/// An octave's term `a * combine(v)`, the combination by number ([`Combine`]'s order:
/// sum, abs, ridged), resolved at compile time.
#[inline(always)]
fn term<const C: u8>(a: f32, v: f32) -> f32 {
    match C {
        0 => a * v,
        1 => a * v.abs(),
        _ => {
            let r = 1.0 - v.abs();
            a * (r * r)
        }
    }
}

/// `acc += a * combine(noise)`, lane by lane.
fn accumulate(combine: Combine, a: f32, noise: &[f32], acc: &mut [f32]) {
    #[inline(always)]
    fn each(combine: Combine, a: f32, noise: &[f32], acc: &mut [f32]) {
        match combine {
            Combine::Sum => acc.iter_mut().zip(noise).for_each(|(t, &v)| *t += term::<0>(a, v)),
            Combine::Abs => acc.iter_mut().zip(noise).for_each(|(t, &v)| *t += term::<1>(a, v)),
            Combine::Ridged => acc.iter_mut().zip(noise).for_each(|(t, &v)| *t += term::<2>(a, v)),
        }
    }
    crate::kernels::simd_call!(each(combine: Combine, a: f32, noise: &[f32], acc: &mut [f32]))
}

fn basis(basis: Basis, q: [&[f32]; 3], out: &mut [f32], lp: &LatticeParams) {
    match basis {
        Basis::Gradient2d => gradient2_batch(q[0], q[1], out, lp),
        Basis::Value => {
            for (i, o) in out.iter_mut().enumerate() {
                *o = value3(q[0][i], q[1][i], q[2][i], lp);
            }
        }
        Basis::Perlin2002 => {
            let off = super::perlin_2002::seed_offset(lp.seed);
            for (i, o) in out.iter_mut().enumerate() {
                *o = perlin2002(q[0][i], q[1][i], q[2][i], off);
            }
        }
        Basis::Gradient3d => gradient3_batch(q[0], q[1], q[2], out, lp),
    }
}

/// Parameters of the three fractal nodes.
pub const FRACTAL_PARAMS: &[ParamDef] = &[
    int("octaves", "Number of noise layers `o`.", 6, 1, 16),
    float("amplitude", "Amplitude of the first octave `a_0`.", 0.5, 0.0, 100.0).soft(0.0, 2.0),
    float("wavelength", "Wavelength of the first octave `lambda_0` (1 / frequency).", 0.25, 1.0e-4, 1.0e4)
        .soft(0.01, 2.0)
        .log(),
    float("lacunarity", "`beta`: each octave's wavelength is the previous one divided by it.", 2.0, 1.0, 8.0)
        .soft(1.5, 3.0),
    float(
        "gain",
        "Each octave's amplitude is the previous one times it: lower is smoother, higher rougher \
         (`1 / lacunarity` gives the classic fBm, Musgrave's `H = 1`).",
        0.5,
        0.0,
        1.0,
    ),
    float(
        "rotation",
        "`theta` in degrees: octave k is rotated by k theta about z, which breaks grid alignment.",
        0.0,
        -180.0,
        180.0,
    ),
    choice("basis", "The noise summed when `source` is not connected.", "gradient_3d", BASES),
    LATTICE_PARAMS[1],
    LATTICE_PARAMS[2],
    int(
        "period",
        "Lattice period of the first octave (0: none); octave k repeats every round(period beta^k) cells. \
         For a seamless bake of the unit square use period = 1 / wavelength, a whole beta and no rotation.",
        0,
        0,
        65536,
    ),
];

const SOURCE: &[InputDef] = &[InputDef {
    name: "source",
    doc: "Optional noise to sum instead of the built-in basis, re-sampled at each octave's point.",
    ty: InputType::Fixed(ValueType::Scalar),
    sampling: Sampling::Field(Taps::Param("octaves")),
    default: InputDefault::Builtin,
}];

fn eval_with(call: &mut Eval<'_>, combine: Combine) {
    let f = Fractal::from_call(call);
    // The output's buffer (reused from the last batch, every lane rewritten) taken out
    // while the call is read.
    let mut acc = std::mem::replace(call.out_to_fill(0), Value::zeros(ValueType::Scalar, 0));
    let source = call.is_connected("source").then_some(&*call);
    f.eval_into(call.batch(), combine, source, acc.channel_mut(0));
    call.set_out(0, acc);
}

/// Fractional Brownian motion.
pub static FBM: NodeDef = NodeDef {
    id: "fbm",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "fBm",
    category: crate::node::Category::Fractal,
    doc: "Fractional Brownian motion: `sum_k a_k n(R_k p / lambda_k)` with `a_k = a_0 gain^k`, \
          `lambda_k = lambda_0 beta^-k`, `R_k` a rotation by `k theta` about z, and octave k \
          seeded `seed + k`. Signed.",
    params: FRACTAL_PARAMS,
    inputs: SOURCE,
    outputs: &[scalar_out("value", "The sum.")],
    wgsl: concat!("const combine = 0u;\n", include_str!("../../../../shaders/nodes/fractal.wgsl")),
    eval: |call| eval_with(call, Combine::Sum),
};

/// Turbulence.
pub static TURBULENCE: NodeDef = NodeDef {
    id: "turbulence",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Turbulence",
    category: crate::node::Category::Fractal,
    doc: "Turbulence (Ebert 1998): the fBm sum over `|n|`, `sum_k a_k |n(R_k p / lambda_k)|`. \
          Non-negative, with creases where the noise crosses zero.",
    params: FRACTAL_PARAMS,
    inputs: SOURCE,
    outputs: &[scalar_out("value", "The sum.")],
    wgsl: concat!("const combine = 1u;\n", include_str!("../../../../shaders/nodes/fractal.wgsl")),
    eval: |call| eval_with(call, Combine::Abs),
};

/// Ridged fractal.
pub static RIDGED: NodeDef = NodeDef {
    id: "ridged",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Ridged",
    category: crate::node::Category::Fractal,
    doc: "Ridged fractal: `sum_k a_k (1 - |n(R_k p / lambda_k)|)^2`, sharp crests where \
          turbulence has creases (mountain ridges, veins).",
    params: FRACTAL_PARAMS,
    inputs: SOURCE,
    outputs: &[scalar_out("value", "The sum.")],
    wgsl: concat!("const combine = 2u;\n", include_str!("../../../../shaders/nodes/fractal.wgsl")),
    eval: |call| eval_with(call, Combine::Ridged),
};
