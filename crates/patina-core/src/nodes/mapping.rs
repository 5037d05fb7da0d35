//! Mappings and projections: where on a surface a flat texture lands.
//! Both nodes re-sample a field input at texture coordinates `(u, v)` computed from the
//! surface point, as `p = (u, v, 0)` (what a flat bake evaluates), `uv = (u, v)`.

use crate::kernels::gradient::{gradient3, LatticeParams};
use crate::kernels::hash::seed_hash;
use crate::kernels::trig::atan2;
use crate::kernels::Smoothing;
use crate::node::{
    choice, float, seed, Discontinuity, InputDef, InputDefault, InputType, NodeDef, Options, OutputDef, OutputType,
    Sampling, Taps,
};
use crate::value::{Batch, Value};

/// 1 / 2pi as an f32 (the WGSL twin writes the same literal).
const INV_TAU: f32 = 0.15915494;
// 1 / pi as an f32: 0.31830987 in the WGSL twin.
use std::f32::consts::FRAC_1_PI;

crate::options! {
    /// The mapping modes.
    pub enum Mode {
        /// The mesh's own uv.
        MeshUv = "mesh_uv",
        /// Around the z axis, v along it.
        Cylindrical = "cylindrical",
        /// Longitude and latitude around the origin.
        Spherical = "spherical",
        /// Projected onto a plane.
        Planar = "planar",
        /// The point itself: no mapping.
        Solid = "solid",
    }
}

/// The mapping modes, by name.
pub const MODES: &[&str] = Mode::NAMES;

crate::options! {
    /// The planes a planar projection can use.
    pub enum Axis {
        /// u = x, v = y.
        Xy = "xy",
        /// u = x, v = z.
        Xz = "xz",
        /// u = y, v = z.
        Yz = "yz",
    }
}

/// The planes, by name.
pub const AXES: &[&str] = Axis::NAMES;

/// `(u, v)` of point `p` with surface coordinates `uv` under mapping `mode`:
/// cylindrical `u = atan2(y, x) / 2pi + 1/2`, `v = z / h`; spherical the same `u` and
/// `v = asin(z / |p|) / pi + 1/2`; planar `u = a / l`, `v = b / l` for the plane's two axes.
/// The angles are our own [`atan2`] (its WGSL twin computes the same bits), so the
/// seam at `u = 0 | 1` falls on the same side on the CPU and the GPU.
pub fn map_uv(mode: Mode, axis: Axis, h: f32, l: f32, p: [f32; 3], uv: [f32; 2]) -> [f32; 2] {
    let around = atan2(p[1], p[0]) * INV_TAU + 0.5;
    match mode {
        Mode::Cylindrical => [around, p[2] / h],
        // asin(z / |p|) as atan2(z, |p.xy|): the same angle, well conditioned near the
        // poles and defined at the origin.
        Mode::Spherical => [around, atan2(p[2], (p[0] * p[0] + p[1] * p[1]).sqrt()) * FRAC_1_PI + 0.5],
        Mode::Planar => match axis {
            Axis::Xz => [p[0] / l, p[2] / l],
            Axis::Yz => [p[1] / l, p[2] / l],
            Axis::Xy => [p[0] / l, p[1] / l],
        },
        Mode::MeshUv | Mode::Solid => uv,
    }
}

/// A batch at texture coordinates `(u, v)`: `p = (u, v, 0)`, `uv = (u, v)`, normals kept.
fn at_uv(batch: &Batch, u: Vec<f32>, v: Vec<f32>) -> Batch {
    let n = u.len();
    Batch { p: [u.clone(), v.clone(), vec![0.0; n]], n: batch.n.clone(), uv: [u, v] }
}

const SOURCE: InputDef = InputDef {
    name: "source",
    doc: "The texture to place, evaluated at the mapped coordinates.",
    ty: InputType::Any,
    sampling: Sampling::Field(Taps::Fixed(1)),
    default: InputDefault::Required(0.0),
};

const SOURCE_3: InputDef = InputDef {
    name: "source",
    doc: "The texture to project, evaluated in the three planes.",
    ty: InputType::Any,
    sampling: Sampling::Field(Taps::Fixed(3)),
    default: InputDefault::Required(0.0),
};

const SAME_OUT: &[OutputDef] =
    &[OutputDef { name: "value", doc: "The mapped texture.", ty: OutputType::Widest(&["source"]) }];

/// The mapping node.
pub static MAPPING: NodeDef = NodeDef {
    id: "mapping",
    discontinuity: Some(Discontinuity {
        why: "the seam where atan2 wraps (cylindrical and spherical), and the poles",
        // The cut along the negative x axis (a zero y of either sign), the poles and the
        // origin, the axes, and the diagonals where the arc tangent's reduction changes.
        on: &[
            [-1.0, 0.0, 0.3],
            [-0.25, 0.0, -1.0],
            [-2.0, -0.0, 2.0],
            [-0.5, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -0.5],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.25],
            [0.0, -1.5, 0.0],
            [1.0, 0.0, 0.5],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 1.0],
            [-1.0, -1.0, -1.0],
            [0.41421357, 1.0, 0.0],
            [2.4142137, -1.0, 0.0],
        ],
    }),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Mapping",
    category: crate::node::Category::Transform,
    doc: "Places a flat texture on a surface by inverse coordinates `(u, v) = f^-1(p)`: the \
          mesh's own uv, cylindrical `u = atan2(y, x) / 2pi + 1/2, v = z / h`, spherical \
          `v = asin(z / |p|) / pi + 1/2`, planar `u = a / l, v = b / l` (stretches on steep \
          slopes), or solid (the point itself, no mapping).",
    params: &[
        choice("mode", "How surface points map to texture coordinates.", "mesh_uv", MODES),
        float("height", "Cylinder height `h`: v = z / h.", 1.0, 0.001, 1.0e4).soft(0.1, 10.0).log(),
        choice("axis", "Planar: the plane projected onto.", "xy", AXES),
        float("scale", "Planar: world units `l` per texture repeat.", 1.0, 0.001, 1.0e4).soft(0.1, 10.0).log(),
    ],
    inputs: &[SOURCE],
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/mapping.wgsl"),
    eval: |call| {
        let mode = call.option::<Mode>("mode");
        let axis = call.option::<Axis>("axis");
        let (h, l) = (call.float("height"), call.float("scale"));
        let b = call.batch();
        if mode == Mode::Solid {
            let v = call.sample("source", b);
            call.set_out(0, v);
            return;
        }
        let (u, v): (Vec<f32>, Vec<f32>) = (0..b.len())
            .map(|i| {
                let m = map_uv(mode, axis, h, l, [b.p[0][i], b.p[1][i], b.p[2][i]], [b.uv[0][i], b.uv[1][i]]);
                (m[0], m[1])
            })
            .unzip();
        let v = call.sample("source", &at_uv(b, u, v));
        call.set_out(0, v);
    },
};

/// Tri-planar weights for unit normal `n`: `|n_a|^mu + noise` for the projections onto
/// the xy, xz and yz planes (`noise` is the seam-breaking term, >= 0), normalised to sum 1.
pub fn triplanar_weights(n: [f32; 3], mu: f32, noise: f32) -> [f32; 3] {
    // 0^mu is written out: WGSL's pow(0, mu) is exp2(mu log2 0), which is not defined.
    let w = |c: f32| if c == 0.0 { 0.0 } else { c.abs().powf(mu) } + noise;
    let (z, y, x) = (w(n[2]), w(n[1]), w(n[0]));
    let sum = z + y + x;
    if sum > 0.0 {
        [z / sum, y / sum, x / sum]
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The tri-planar node.
pub static TRIPLANAR: NodeDef = NodeDef {
    id: "triplanar",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Tri-planar",
    category: crate::node::Category::Transform,
    doc: "Tri-planar projection, no parameterisation needed: with `u = x / l, v = y / l, \
          w = z / l`, `c = (t(u, v) nz^mu + t(u, w) ny^mu + t(v, w) nx^mu) / (nz^mu + ny^mu + nx^mu)`. \
          `seam_noise` adds a gradient noise n(p) in [0, 1] to each weight, which breaks the \
          regular blend band (the weight becomes `nx^mu + n(p)`). In a flat bake the normal is \
          (0, 0, 1): just t(u, v).",
    params: &[
        float("blend", "Blend exponent `mu`: higher gives sharper transitions.", 4.0, 0.5, 64.0).soft(1.0, 16.0).log(),
        float("scale", "World units `l` per texture repeat.", 1.0, 0.001, 1.0e4).soft(0.1, 10.0).log(),
        float("seam_noise", "Amount of noise added to each weight.", 0.0, 0.0, 10.0).soft(0.0, 2.0),
        float("noise_frequency", "Frequency of that noise.", 4.0, 0.001, 1.0e4).soft(0.5, 32.0).log(),
        seed(),
    ],
    inputs: &[SOURCE_3],
    outputs: SAME_OUT,
    wgsl: include_str!("../../../../shaders/nodes/triplanar.wgsl"),
    eval: |call| {
        let (mu, l) = (call.float("blend"), call.float("scale"));
        let (amount, freq) = (call.float("seam_noise"), call.float("noise_frequency"));
        let lp = LatticeParams { seed: seed_hash(call.seed("seed")), period: 0, smoothing: Smoothing::Quintic };
        let b = call.batch();
        let n = b.len();
        let scaled = |c: usize| -> Vec<f32> { b.p[c].iter().map(|x| x / l).collect() };
        let (u, v, w) = (scaled(0), scaled(1), scaled(2));
        let t_uv = call.sample("source", &at_uv(b, u.clone(), v.clone()));
        let t_uw = call.sample("source", &at_uv(b, u, w.clone()));
        let t_vw = call.sample("source", &at_uv(b, v, w));
        let ty = t_uv.ty();
        let mut out = Value::zeros(ty, n);
        for i in 0..n {
            let noise = if amount > 0.0 {
                let g = gradient3(b.p[0][i] * freq, b.p[1][i] * freq, b.p[2][i] * freq, &lp);
                amount * (0.5 + 0.5 * g)
            } else {
                0.0
            };
            let [wz, wy, wx] = triplanar_weights([b.n[0][i], b.n[1][i], b.n[2][i]], mu, noise);
            for c in 0..ty.channels() {
                out.channel_mut(c)[i] = t_uv.channel(c)[i] * wz + t_uw.channel(c)[i] * wy + t_vw.channel(c)[i] * wx;
            }
        }
        call.set_out(0, out);
    },
};
