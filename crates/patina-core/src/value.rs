//! Values flowing along wires, and the batches of points they are computed at.
//!
//! Everything here is structure-of-arrays: a [`Batch`] holds a few hundred evaluation
//! contexts as separate coordinate arrays and a [`Value`] holds one array per channel, so
//! node kernels are plain loops over `f32` slices that the compiler vectorises.

use serde::{Deserialize, Serialize};

/// The most lanes one batch carries (bakes and previews make batches of up to this many).
/// Big enough to amortise the evaluator's per-node work, small enough that a node's
/// values stay in L2 cache.
pub const MAX_LANES: usize = 1024;

/// Lanes per chunk of the kernels that work in stack scratch ([`Scratch`]): a batch is
/// taken a chunk at a time, so that deep chains of field inputs (each level a frame with
/// its scratch) stay well within a thread's stack.
pub const CHUNK_LANES: usize = 256;

/// Lanes of scratch on the stack, one array per axis, for kernels that work a chunk of at
/// most [`CHUNK_LANES`] lanes at a time without allocating.
pub type Scratch = [[f32; CHUNK_LANES]; 3];

/// Writes `scale * p` (the first `axes` coordinates of `p`, lanes `lanes`) to `q`.
pub fn scale_lanes(p: &[Vec<f32>; 3], lanes: std::ops::Range<usize>, scale: f32, axes: usize, q: &mut Scratch) {
    /// One axis (`simd_call` returns from the function it is in).
    fn axis(p: &[f32], scale: f32, q: &mut [f32]) {
        #[inline(always)]
        fn each(p: &[f32], scale: f32, q: &mut [f32]) {
            for (o, v) in q.iter_mut().zip(p) {
                *o = v * scale;
            }
        }
        crate::kernels::simd_call!(each(p: &[f32], scale: f32, q: &mut [f32]))
    }
    let m = lanes.len();
    for (a, q) in q.iter_mut().enumerate().take(axes) {
        axis(&p[a][lanes.clone()], scale, &mut q[..m]);
    }
}

/// The type of a port: what one lane of a wire carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ValueType {
    /// One `f32`.
    Scalar,
    /// A point or direction `(x, y, z)`.
    Vec3,
    /// Linear RGBA colour.
    Color,
}

impl ValueType {
    /// How many `f32` channels a lane of this type has.
    pub fn channels(self) -> usize {
        match self {
            ValueType::Scalar => 1,
            ValueType::Vec3 => 3,
            ValueType::Color => 4,
        }
    }

    /// The stable lower-case name used in diagnostics and docs.
    pub fn name(self) -> &'static str {
        match self {
            ValueType::Scalar => "scalar",
            ValueType::Vec3 => "vec3",
            ValueType::Color => "color",
        }
    }

    /// Whether a wire of type `self` may feed an input of type `to`.
    ///
    /// The implicit conversions (documented in `docs/graph-format.md`):
    /// scalar -> vec3 and scalar -> colour splat the value (colour alpha 1);
    /// vec3 <-> colour reinterpret `xyz` as `rgb` (alpha 1, alpha dropped);
    /// colour -> scalar takes the Rec. 709 luminance.
    /// vec3 -> scalar is refused: there is no single obvious choice, use `split`.
    pub fn converts_to(self, to: ValueType) -> bool {
        !(self == ValueType::Vec3 && to == ValueType::Scalar)
    }
}

/// Rec. 709 luminance weights, used by the colour -> scalar conversion.
pub const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// One value per lane, channel-major: channel `c` of lane `i` is `data[c * len + i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Value {
    ty: ValueType,
    len: usize,
    data: Vec<f32>,
}

impl Value {
    /// A value of type `ty` for `len` lanes, all channels zero.
    pub fn zeros(ty: ValueType, len: usize) -> Value {
        Value { ty, len, data: vec![0.0; ty.channels() * len] }
    }

    /// A value with every lane equal to `lane` (whose length must match `ty`'s channels).
    pub fn splat(ty: ValueType, len: usize, lane: &[f32]) -> Value {
        debug_assert_eq!(lane.len(), ty.channels());
        let mut v = Value::zeros(ty, len);
        for (c, &x) in lane.iter().enumerate() {
            v.channel_mut(c).fill(x);
        }
        v
    }

    /// Sets every channel of every lane to zero.
    pub fn clear(&mut self) {
        self.data.fill(0.0);
    }

    /// The port type this value carries.
    pub fn ty(&self) -> ValueType {
        self.ty
    }

    /// Number of lanes.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the value has no lanes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The lanes of channel `c`.
    pub fn channel(&self, c: usize) -> &[f32] {
        &self.data[c * self.len..(c + 1) * self.len]
    }

    /// The lanes of channel `c`, writable.
    pub fn channel_mut(&mut self, c: usize) -> &mut [f32] {
        &mut self.data[c * self.len..(c + 1) * self.len]
    }

    /// All channels at once, writable (for kernels that write several outputs in one loop).
    pub fn channels_mut(&mut self) -> Vec<&mut [f32]> {
        self.data.chunks_mut(self.len.max(1)).take(self.ty.channels()).collect()
    }

    /// The channels of lane `i`, for debugging and the `sample` command.
    pub fn lane(&self, i: usize) -> Vec<f32> {
        (0..self.ty.channels()).map(|c| self.channel(c)[i]).collect()
    }

    /// This value converted to `to` under the rules of [`ValueType::converts_to`].
    /// A refused conversion (vec3 -> scalar) never reaches here: validation rejects it.
    pub fn convert(&self, to: ValueType) -> Value {
        if self.ty == to {
            return self.clone();
        }
        let n = self.len;
        let mut out = Value::zeros(to, n);
        match (self.ty, to) {
            (ValueType::Scalar, _) => {
                for c in 0..to.channels() {
                    out.channel_mut(c).copy_from_slice(self.channel(0));
                }
                if to == ValueType::Color {
                    out.channel_mut(3).fill(1.0);
                }
            }
            (ValueType::Vec3, ValueType::Color) => {
                for c in 0..3 {
                    out.channel_mut(c).copy_from_slice(self.channel(c));
                }
                out.channel_mut(3).fill(1.0);
            }
            (ValueType::Color, ValueType::Vec3) => {
                for c in 0..3 {
                    out.channel_mut(c).copy_from_slice(self.channel(c));
                }
            }
            (ValueType::Color, ValueType::Scalar) => {
                let (r, g, b) = (self.channel(0), self.channel(1), self.channel(2));
                for (i, o) in out.channel_mut(0).iter_mut().enumerate() {
                    *o = LUMINANCE[0] * r[i] + LUMINANCE[1] * g[i] + LUMINANCE[2] * b[i];
                }
            }
            // Vec3 -> Scalar is refused by validation; keep x so nothing panics.
            (ValueType::Vec3, ValueType::Scalar) => {
                out.channel_mut(0).copy_from_slice(self.channel(0));
            }
            (ValueType::Vec3, ValueType::Vec3) | (ValueType::Color, ValueType::Color) => {
                unreachable!("equal types return early")
            }
        }
        out
    }
}

/// A batch of evaluation contexts (SPEC section 6): the point `p`, the surface normal `n`
/// and the mesh `uv`, one entry per lane.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// `p.x`, `p.y`, `p.z` per lane.
    pub p: [Vec<f32>; 3],
    /// `n.x`, `n.y`, `n.z` per lane.
    pub n: [Vec<f32>; 3],
    /// `u`, `v` per lane.
    pub uv: [Vec<f32>; 2],
}

impl Batch {
    /// Central-difference slopes of `height` at this batch's points, `eps` apart: the
    /// batch is shifted four times (`+-eps` in x and y) and `height` evaluated at each
    /// (the normal-from-height node and the bake's normal channel).
    pub fn slopes(&self, eps: f32, mut height: impl FnMut(&Batch) -> Vec<f32>) -> (Vec<f32>, Vec<f32>) {
        let shifted = |axis: usize, d: f32| {
            let mut p = self.p.clone();
            p[axis].iter_mut().for_each(|x| *x += d);
            self.with_points(p)
        };
        let (xp, xm) = (height(&shifted(0, eps)), height(&shifted(0, -eps)));
        let (yp, ym) = (height(&shifted(1, eps)), height(&shifted(1, -eps)));
        let inv = 1.0 / (2.0 * eps);
        let dx = xp.iter().zip(&xm).map(|(a, b)| (a - b) * inv).collect();
        let dy = yp.iter().zip(&ym).map(|(a, b)| (a - b) * inv).collect();
        (dx, dy)
    }

    /// A flat-bake batch: `p = (u, v, 0)`, `n = (0, 0, 1)`.
    pub fn flat(u: Vec<f32>, v: Vec<f32>) -> Batch {
        let n = u.len();
        Batch { p: [u.clone(), v.clone(), vec![0.0; n]], n: [vec![0.0; n], vec![0.0; n], vec![1.0; n]], uv: [u, v] }
    }

    /// A batch of explicit points, with flat normals and `uv = (x, y)`.
    pub fn points(x: Vec<f32>, y: Vec<f32>, z: Vec<f32>) -> Batch {
        let n = x.len();
        Batch { uv: [x.clone(), y.clone()], p: [x, y, z], n: [vec![0.0; n], vec![0.0; n], vec![1.0; n]] }
    }

    /// Number of lanes.
    pub fn len(&self) -> usize {
        self.p[0].len()
    }

    /// Whether the batch has no lanes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same contexts at other points: how warps and transforms re-sample a field.
    pub fn with_points(&self, p: [Vec<f32>; 3]) -> Batch {
        Batch { p, n: self.n.clone(), uv: self.uv.clone() }
    }

    /// The contexts of `lanes` only, at other points `p` (one per lane of `lanes`).
    pub fn lanes_at(&self, lanes: std::ops::Range<usize>, p: [Vec<f32>; 3]) -> Batch {
        let part = |v: &Vec<f32>| v[lanes.clone()].to_vec();
        Batch {
            p,
            n: [part(&self.n[0]), part(&self.n[1]), part(&self.n[2])],
            uv: [part(&self.uv[0]), part(&self.uv[1])],
        }
    }
}
