//! Reaction-diffusion (Turk 1991), the Gray-Scott model, as a buffer node.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::node::{
    choice, float, int, resolution, scalar_field_in, scalar_out, seed, InputDef, InputDefault, InputType, NodeDef,
    Sampling, Taps,
};
use crate::value::ValueType;

/// The bound of the concentrations (`RD_BOUND` is `4.0` in `reaction_diffusion_step.wgsl` too).
const RD_BOUND: f32 = 4.0;
use rayon::prelude::*;

/// Named `(feed, kill)` pairs for diffusion rates 1 and 0.5 and the 3x3 Laplacian below.
pub const PRESETS: &[(&str, f32, f32)] = &[
    ("spots", 0.03, 0.062),
    ("stripes", 0.078, 0.061),
    ("labyrinth", 0.037, 0.06),
    ("coral", 0.0545, 0.062),
    ("mitosis", 0.0367, 0.0649),
];

/// The rates of one Gray-Scott simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrayScott {
    /// Diffusion rate of A.
    pub da: f32,
    /// Diffusion rate of B.
    pub db: f32,
    /// Time step.
    pub dt: f32,
}

impl GrayScott {
    /// One explicit Euler step on a periodic `size x size` grid:
    /// `a' = a + dt (Da lap(a) - a b^2 + F (1 - a))`,
    /// `b' = b + dt (Db lap(b) + a b^2 - (F + k) b)`, where `lap` is the 3x3 stencil with
    /// weight -1 at the centre, 0.2 at the four sides and 0.05 at the four corners, and
    /// `F`, `k` are per texel.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        size: usize,
        a: &[f32],
        b: &[f32],
        feed: &[f32],
        kill: &[f32],
        next_a: &mut [f32],
        next_b: &mut [f32],
    ) {
        let n = size;
        let model = *self;
        next_a.par_chunks_mut(n).zip(next_b.par_chunks_mut(n)).enumerate().for_each(|(y, (out_a, out_b))| {
            let up = (y + n - 1) % n;
            let down = (y + 1) % n;
            let rows = Rows {
                au: &a[up * n..(up + 1) * n],
                ac: &a[y * n..(y + 1) * n],
                ad: &a[down * n..(down + 1) * n],
                bu: &b[up * n..(up + 1) * n],
                bc: &b[y * n..(y + 1) * n],
                bd: &b[down * n..(down + 1) * n],
                feed: &feed[y * n..(y + 1) * n],
                kill: &kill[y * n..(y + 1) * n],
            };
            step_row_dispatch(&rows, out_a, out_b, &model);
        });
    }
}

/// The three rows of A and B around one row, and its feed and kill rates.
struct Rows<'a> {
    au: &'a [f32],
    ac: &'a [f32],
    ad: &'a [f32],
    bu: &'a [f32],
    bc: &'a [f32],
    bd: &'a [f32],
    feed: &'a [f32],
    kill: &'a [f32],
}

fn step_row_dispatch(rows: &Rows<'_>, out_a: &mut [f32], out_b: &mut [f32], model: &GrayScott) {
    crate::kernels::simd_call!(step_row(rows: &Rows<'_>, out_a: &mut [f32], out_b: &mut [f32], model: &GrayScott))
}

/// One row of [`GrayScott::step`]. The two edge texels wrap; the interior is written over
/// slices of equal length so that it vectorises, with the same operations in the same
/// order as the edges.
#[inline(always)]
fn step_row(r: &Rows<'_>, out_a: &mut [f32], out_b: &mut [f32], model: &GrayScott) {
    let n = r.ac.len();
    let GrayScott { da, db, dt } = *model;
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn cell(
        da: f32,
        db: f32,
        dt: f32,
        [al, ac, ar, aul, au, aur, adl, ad, adr]: [f32; 9],
        [bl, bc, br, bul, bu, bur, bdl, bd, bdr]: [f32; 9],
        f: f32,
        k: f32,
    ) -> (f32, f32) {
        let la = 0.2 * (al + ar + au + ad) + 0.05 * (aul + aur + adl + adr) - ac;
        let lb = 0.2 * (bl + br + bu + bd) + 0.05 * (bul + bur + bdl + bdr) - bc;
        let abb = ac * bc * bc;
        // Bounded far beyond what a stable run reaches, so that a large `dt` that makes the
        // explicit scheme diverge saturates instead of overflowing into NaN.
        let a = ac + dt * (da * la - abb + f * (1.0 - ac));
        let b = bc + dt * (db * lb + abb - (f + k) * bc);
        (a.clamp(-RD_BOUND, RD_BOUND), b.clamp(-RD_BOUND, RD_BOUND))
    }
    let around = |g: [&[f32]; 3], x: usize, l: usize, rr: usize| {
        [g[1][l], g[1][x], g[1][rr], g[0][l], g[0][x], g[0][rr], g[2][l], g[2][x], g[2][rr]]
    };
    let mut edge = |x: usize, l: usize, rr: usize| {
        let (na, nb) = cell(
            da,
            db,
            dt,
            around([r.au, r.ac, r.ad], x, l, rr),
            around([r.bu, r.bc, r.bd], x, l, rr),
            r.feed[x],
            r.kill[x],
        );
        out_a[x] = na;
        out_b[x] = nb;
    };
    if n < 3 {
        for x in 0..n {
            edge(x, (x + n - 1) % n, (x + 1) % n);
        }
        return;
    }
    edge(0, n - 1, 1);
    edge(n - 1, n - 2, 0);
    let m = n - 2;
    let (aul, au, aur) = (&r.au[..m], &r.au[1..m + 1], &r.au[2..m + 2]);
    let (al, ac, ar) = (&r.ac[..m], &r.ac[1..m + 1], &r.ac[2..m + 2]);
    let (adl, ad, adr) = (&r.ad[..m], &r.ad[1..m + 1], &r.ad[2..m + 2]);
    let (bul, bu, bur) = (&r.bu[..m], &r.bu[1..m + 1], &r.bu[2..m + 2]);
    let (bl, bc, br) = (&r.bc[..m], &r.bc[1..m + 1], &r.bc[2..m + 2]);
    let (bdl, bd, bdr) = (&r.bd[..m], &r.bd[1..m + 1], &r.bd[2..m + 2]);
    let (f, k) = (&r.feed[1..m + 1], &r.kill[1..m + 1]);
    let (oa, ob) = (&mut out_a[1..m + 1], &mut out_b[1..m + 1]);
    for i in 0..m {
        let (na, nb) = cell(
            da,
            db,
            dt,
            [al[i], ac[i], ar[i], aul[i], au[i], aur[i], adl[i], ad[i], adr[i]],
            [bl[i], bc[i], br[i], bul[i], bu[i], bur[i], bdl[i], bd[i], bdr[i]],
            f[i],
            k[i],
        );
        oa[i] = na;
        ob[i] = nb;
    }
}

/// The planes of A and B.
pub type Concentrations = (Vec<f32>, Vec<f32>);

/// `steps` steps of `model` on the CPU from `(a, b)`; `None` if `cancel` said so.
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    n: usize,
    model: &GrayScott,
    feed: &[f32],
    kill: &[f32],
    mut a: Vec<f32>,
    mut b: Vec<f32>,
    steps: u32,
    progress: &dyn Fn(f32),
    cancel: &dyn Fn() -> bool,
) -> Option<Concentrations> {
    let (mut next_a, mut next_b) = (vec![0.0; n * n], vec![0.0; n * n]);
    for i in 0..steps {
        model.step(n, &a, &b, feed, kill, &mut next_a, &mut next_b);
        std::mem::swap(&mut a, &mut next_a);
        std::mem::swap(&mut b, &mut next_b);
        if i % 64 == 63 {
            if cancel() {
                return None;
            }
            progress(i as f32 / steps as f32);
        }
    }
    Some((a, b))
}

/// The GPU twin of [`simulate`] (`shaders/nodes/reaction_diffusion_step.wgsl`). `Ok(None)`
/// if `cancel` said so.
#[allow(clippy::too_many_arguments)]
pub fn simulate_gpu(
    gpu: &dyn crate::buffer::BufferAccelerator,
    n: usize,
    model: &GrayScott,
    feed: &[f32],
    kill: &[f32],
    a: &[f32],
    b: &[f32],
    steps: u32,
    progress: &dyn Fn(f32),
    cancel: &dyn Fn() -> bool,
) -> Result<Option<Concentrations>, crate::buffer::AcceleratorError> {
    let words = [n as u32, model.da.to_bits(), model.db.to_bits(), model.dt.to_bits()];
    let state = vec![a.to_vec(), b.to_vec()];
    let stencil = crate::buffer::Stencil {
        source: GPU_STEP,
        entry: "patina_gray_scott_step",
        uniform: &words,
        fixed: &[feed, kill],
        size: n as u32,
        steps,
    };
    let out = gpu.iterate(&stencil, state, progress, cancel)?;
    Ok(out.map(|mut planes| {
        let b = planes.pop().unwrap_or_default();
        let a = planes.pop().unwrap_or_default();
        (a, b)
    }))
}

/// The compute-shader twin of [`GrayScott::step`].
pub const GPU_STEP: &str = include_str!("../../../../shaders/nodes/reaction_diffusion_step.wgsl");

/// The starting concentration of B: a few seeded square blobs (A is 1 everywhere).
pub fn initial_b(size: usize, seed: u32) -> Vec<f32> {
    let mut b = vec![0.0; size * size];
    // One chance of a blob per 16 x 16 texels: the pattern's scale is in texels (it is set
    // by the diffusion rates), so the seeding is too.
    let cell = 16;
    let cells = size.div_ceil(cell);
    let s = seed_hash(seed);
    for cy in 0..cells {
        for cx in 0..cells {
            let h = hash2(cx as i32, cy as i32, s);
            if to_unit(h) > 0.35 {
                continue;
            }
            let ox = cx * cell + (to_unit(rehash(h, 1)) * cell as f32) as usize;
            let oy = cy * cell + (to_unit(rehash(h, 2)) * cell as f32) as usize;
            for dy in 0..5 {
                for dx in 0..5 {
                    b[((oy + dy) % size) * size + (ox + dx) % size] = 1.0;
                }
            }
        }
    }
    b
}

/// The reaction-diffusion node.
pub static REACTION_DIFFUSION: NodeDef = NodeDef {
    id: "reaction_diffusion",
    discontinuity: None,
    buffer: Some(compute),
    // A step of the stencil per texel: about 1.5 ns, 0.22 evaluations (fitted to
    // `reaction_diffusion.ron`'s bake on this project's AVX2 machine).
    work: crate::node::Work::per(14.0, "iterations", 0.22),
    label: "Reaction-diffusion",
    category: crate::node::Category::Synthesis,
    doc: "Gray-Scott reaction-diffusion (Turk 1991): `da/dt = Da lap(a) - a b^2 + F (1 - a)`, \
          `db/dt = Db lap(b) + a b^2 - (F + k) b` on a periodic grid (tileable), explicit steps \
          of `dt`, from A = 1 and seeded blobs of B (or the `init` input). A preset picks F and k \
          (spots, stripes, labyrinth, coral, mitosis); `custom` uses the parameters; wiring \
          `feed` or `kill` varies them over the texture. Outputs the concentration of B and A.",
    params: &[
        resolution(Resolution::Absolute(256)),
        choice(
            "preset",
            "Named feed/kill pairs; `custom` uses `feed` and `kill`.",
            "coral",
            &["custom", "spots", "stripes", "labyrinth", "coral", "mitosis"],
        ),
        float("feed", "F: how fast A is fed (custom preset, or where `feed` is unwired).", 0.0545, 0.0, 0.12),
        float("kill", "k: how fast B is removed.", 0.062, 0.0, 0.08),
        float("da", "Diffusion rate of A.", 1.0, 0.0, 1.0),
        float("db", "Diffusion rate of B.", 0.5, 0.0, 1.0),
        float("dt", "Time step (above 1 the explicit scheme may overshoot into noise).", 1.0, 0.01, 1.5),
        int("iterations", "Number of steps.", 4000, 0, 100_000),
        seed(),
    ],
    inputs: &[
        scalar_field_in("feed", "F per point (overrides the preset where wired)."),
        scalar_field_in("kill", "k per point (overrides the preset where wired)."),
        InputDef {
            name: "init",
            doc: "Starting concentration of B (unwired: seeded blobs).",
            ty: InputType::Fixed(ValueType::Scalar),
            sampling: Sampling::Field(Taps::Fixed(1)),
            default: InputDefault::Constant(0.0),
        },
    ],
    outputs: &[scalar_out("b", "Concentration of B."), scalar_out("a", "Concentration of A.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let n = job.size();
    // Option 0 is `custom`; option k > 0 is `PRESETS[k - 1]` (the names match: tested).
    let preset = job.choice("preset").checked_sub(1).and_then(|k| PRESETS.get(k));
    let rate = |name: &str, preset_value: Option<f32>| -> Vec<f32> {
        match preset_value {
            Some(v) if !job.is_connected(name) => vec![v; n * n],
            _ => job.raster(name).channel(0).to_vec(),
        }
    };
    let feed = rate("feed", preset.map(|p| p.1));
    let kill = rate("kill", preset.map(|p| p.2));
    let a = vec![1.0f32; n * n];
    let b = if job.is_connected("init") {
        job.raster("init").channel(0).iter().map(|x| crate::kernels::clamp01(*x)).collect()
    } else {
        initial_b(n, job.seed("seed"))
    };
    let model = GrayScott { da: job.float("da"), db: job.float("db"), dt: job.float("dt") };
    let steps = job.iterations("iterations");
    let progress = |f: f32| job.progress(f);
    let cancel = || job.cancelled();
    let on_gpu =
        job.gpu().and_then(|gpu| simulate_gpu(gpu, n, &model, &feed, &kill, &a, &b, steps, &progress, &cancel).ok());
    let (a, b) = match on_gpu {
        Some(result) => result,
        None => simulate(n, &model, &feed, &kill, a, b, steps, &progress, &cancel),
    }
    .ok_or(BufferError::Cancelled)?;
    let mut image = BufferImage::new(n, 2);
    image.plane_mut(0).copy_from_slice(&b);
    image.plane_mut(1).copy_from_slice(&a);
    Ok(image)
}
