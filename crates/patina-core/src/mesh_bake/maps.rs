//! Each map at one texel: the surface point under it, then occlusion, curvature and
//! thickness by rays, position, normal and id read off the mesh.

use super::packet::Packets;
use super::raster::Texel;
use super::scene::Scene;
use super::tiles::{Traced, TracedMaps};
use super::transfer::Transfer;
use super::{Distances, MapKind, Settings, SourceMesh};
use crate::kernels::hash::{finalize, to_unit};
use crate::mesh::Mesh;
use glam::Vec3;
use std::f32::consts::TAU;

/// What every texel's computation reads.
pub struct Context<'a> {
    /// The mesh the maps follow.
    pub low: &'a SourceMesh,
    /// Its BVH for packets of rays, for ambient occlusion and curvature.
    pub packets: Option<&'a Packets>,
    /// Its BVH for single rays, for thickness.
    pub scene: Option<&'a Scene>,
    /// The bake's settings.
    pub settings: &'a Settings,
    /// The distances in use.
    pub distances: Distances,
    /// The low mesh's bounding box.
    pub bounds: (Vec3, Vec3),
    /// How far ray origins are lifted off the surface, so a ray never meets its own
    /// triangle ([`lift`] of the bounds).
    pub lift: f32,
    /// The high mesh, for normal and height.
    pub transfer: Option<Transfer<'a>>,
    /// The turns of the sample sequence's second coordinate ([`turns`]).
    pub turns: Vec<[f32; 2]>,
}

/// The low mesh's surface under a texel.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    /// The point.
    pub p: Vec3,
    /// The interpolated vertex normal, unit.
    pub n: Vec3,
    /// The triangle's own normal, unit, on the side of `n`.
    pub ng: Vec3,
    /// The triangle.
    pub triangle: u32,
    /// Where in it.
    pub bary: [f32; 3],
}

impl Surface {
    /// The point of triangle `t` of `mesh` at `bary`.
    pub fn of(mesh: &Mesh, t: u32, bary: [f32; 3]) -> Surface {
        let [a, b, c] = corner_indices(mesh, t).map(|i| Vec3::from(mesh.positions[i]));
        let p = a * bary[0] + b * bary[1] + c * bary[2];
        let face = (b - a).cross(c - a);
        let n = interpolate(&mesh.normals, mesh, t, bary).normalize_or(face.normalize_or(Vec3::Z));
        let ng = face.normalize_or(n);
        let ng = if ng.dot(n) < 0.0 { -ng } else { ng };
        Surface { p, n, ng, triangle: t, bary }
    }
}

/// The vertex indices of triangle `t`.
pub fn corner_indices(mesh: &Mesh, t: u32) -> [usize; 3] {
    let k = t as usize * 3;
    [mesh.indices[k] as usize, mesh.indices[k + 1] as usize, mesh.indices[k + 2] as usize]
}

/// A per-vertex attribute of `mesh` (`values`: its positions or normals) at `bary` in
/// triangle `t`.
pub fn interpolate(values: &[[f32; 3]], mesh: &Mesh, t: u32, bary: [f32; 3]) -> Vec3 {
    let [a, b, c] = corner_indices(mesh, t).map(|i| Vec3::from(values[i]));
    a * bary[0] + b * bary[1] + c * bary[2]
}

impl Context<'_> {
    /// Writes every map of `kinds` at `texel` into `out` (their components one after the
    /// other), those traced a tile at a time read from `traced`; true when the high mesh
    /// was looked for and not found.
    pub fn texel(&self, texel: &Texel, kinds: &[MapKind], traced: &TracedMaps, out: &mut [f32]) -> bool {
        let s = Surface::of(&self.low.mesh, texel.triangle, texel.bary);
        let found = self.transfer.as_ref().map(|t| t.find(&s));
        let mut at = 0;
        for (k, kind) in kinds.iter().enumerate() {
            let seed = seed(texel.pixel, k);
            let v = match kind {
                MapKind::Ao => [traced.value(Traced::Ao, texel.pixel); 3],
                MapKind::Curvature => [traced.value(Traced::Curvature, texel.pixel); 3],
                MapKind::Thickness => [self.thickness(&s, seed); 3],
                MapKind::Position => self.position(s.p),
                MapKind::WorldNormal => (s.n * 0.5 + 0.5).to_array(),
                MapKind::Id => id_colour(self.low.id(s.triangle as usize, self.settings.id_by)),
                MapKind::Normal => match (&self.transfer, found.flatten()) {
                    (Some(t), Some(f)) => t.tangent_normal(&s, f.normal),
                    _ => [0.5, 0.5, 1.0],
                },
                MapKind::Height => match (&self.transfer, found.flatten()) {
                    (Some(t), Some(f)) => [0.5 + 0.5 * (f.offset / t.distance).clamp(-1.0, 1.0); 3],
                    _ => [0.5; 3],
                },
            };
            let c = kind.components();
            out[at..at + c].copy_from_slice(&v[..c]);
            at += c;
        }
        matches!(found, Some(None))
    }

    /// The rays `kind` casts at `s` (see [`Traced`]), appended to `out` as origin and
    /// direction.
    ///
    /// Ambient occlusion: cosine-weighted rays over the normal's hemisphere.
    ///
    /// Curvature: rays in opposite pairs, each pair's ray into the mesh first (they start
    /// just under the surface), then their opposites out of it (just over).
    pub fn rays(&self, kind: Traced, s: &Surface, seed: u32, out: &mut Vec<(Vec3, Vec3)>) {
        match kind {
            Traced::Ao => {
                let origin = s.p + s.ng * self.lift;
                let (samples, about) = (Samples::of(seed, &self.turns), Hemisphere::about(s.n));
                out.extend((0..self.settings.rays).map(|k| (origin, above(about.cosine(samples.at(k)), s.ng))));
            }
            Traced::Curvature => {
                let pairs = self.settings.rays.div_ceil(2);
                let samples = Samples::of(seed, &self.turns);
                let into = |k| {
                    let d = sphere_direction(samples.at(k));
                    if d.dot(s.n) < 0.0 {
                        d
                    } else {
                        -d
                    }
                };
                let (under, over) = (s.p - s.ng * self.lift, s.p + s.ng * self.lift);
                out.extend((0..pairs).map(|k| (under, into(k))));
                out.extend((0..pairs).map(|k| (over, -into(k))));
            }
        }
    }

    /// How far `kind`'s rays look.
    pub fn reach(&self, kind: Traced) -> f32 {
        match kind {
            Traced::Ao => self.distances.ao,
            Traced::Curvature => self.distances.curvature,
        }
    }

    /// `kind`'s value at a texel from what its rays found, in the order [`Context::rays`]
    /// cast them: for occlusion 1 where a ray was stopped (else 0), for curvature each
    /// ray's distance to its hit (infinity without one).
    ///
    /// Ambient occlusion: the share of rays that nothing stops within the distance (1
    /// open, 0 enclosed).
    ///
    /// Curvature (convexity): one minus the share of a ball around the point that lies
    /// inside the mesh (Pottmann et al. 2007, "Principal curvature estimation via integral
    /// invariants"): 0.5 on a flat face, 0.75 on a right-angled convex edge, 0.875 at a
    /// cube's corner, 0.25 in a right-angled crease. Each ray crosses the surface at most
    /// once within the radius: a ray into the mesh is inside up to its hit, a ray out of
    /// it is inside after its hit, and each part counts by the volume it sweeps (the cube
    /// of its length). Rays come in opposite pairs, so a flat face reads exactly 0.5.
    pub fn fold(&self, kind: Traced, found: &[f32]) -> f32 {
        match kind {
            Traced::Ao => {
                let hits = found.iter().filter(|&&h| h > 0.0).count();
                1.0 - hits as f32 / found.len() as f32
            }
            Traced::Curvature => {
                let r = self.distances.curvature;
                let pairs = found.len() / 2;
                let mut inside = 0.0;
                for (i, &t) in found.iter().enumerate() {
                    // The share of the ray's length before its hit (all of it without one).
                    let swept = (t.min(r) / r).powi(3);
                    inside += if i < pairs { swept } else { 1.0 - swept };
                }
                1.0 - inside / (2 * pairs) as f32
            }
        }
    }

    /// Thickness: the mean distance cosine-weighted rays into the mesh travel before they
    /// leave it, over the longest distance counted (1 where they all go that far). One ray
    /// at a time: crossing the mesh they spread apart, and packets would wait for the last.
    fn thickness(&self, s: &Surface, seed: u32) -> f32 {
        let Some(scene) = self.scene else { return 0.0 };
        let (rays, far) = (self.settings.rays, self.distances.thickness);
        let origin = s.p - s.ng * self.lift;
        let (samples, about) = (Samples::of(seed, &self.turns), Hemisphere::about(-s.n));
        let total: f32 = (0..rays)
            .map(|k| {
                let d = above(about.cosine(samples.at(k)), -s.ng);
                scene.closest(origin, d, 0.0, far).map_or(far, |h| h.t)
            })
            .sum();
        total / (rays as f32 * far)
    }

    /// The point in the bounding box, each axis from 0 to 1.
    fn position(&self, p: Vec3) -> [f32; 3] {
        let (lo, hi) = self.bounds;
        let extent = hi - lo;
        let axis = |v: f32, lo: f32, e: f32| if e > 0.0 { ((v - lo) / e).clamp(0.0, 1.0) } else { 0.5 };
        [axis(p.x, lo.x, extent.x), axis(p.y, lo.y, extent.y), axis(p.z, lo.z, extent.z)]
    }
}

/// How far ray origins are lifted off a mesh with bounding box `bounds`: a ten-thousandth
/// of its diagonal.
pub fn lift((lo, hi): (Vec3, Vec3)) -> f32 {
    1e-4 * (hi - lo).length().max(1e-6)
}

/// The seed of the rays of the `k`-th map of a bake at texel `pixel`.
pub fn seed(pixel: u32, k: usize) -> u32 {
    finalize(pixel ^ finalize(k as u32 + 0x9e37_79b9))
}

/// The R2 sequence's steps (Roberts 2018, "The unreasonable effectiveness of
/// quasirandom sequences"): the `k`-th point is `k` times them, shifted.
const R2: [f32; 2] = [0.754_877_7, 0.569_840_3];

/// The cosine and sine of the first `rays` turns of the R2 sequence's second coordinate
/// (`2 pi fract(k R2[1])`), which [`Samples`] rotates by each texel's own shift: a bake's
/// rays need no sine or cosine of their own.
pub fn turns(rays: u32) -> Vec<[f32; 2]> {
    (0..rays)
        .map(|k| {
            let (sin, cos) = (TAU * fract(R2[1] * k as f32)).sin_cos();
            [cos, sin]
        })
        .collect()
}

/// A texel's sample points: the R2 sequence, shifted by the texel's own hash so
/// neighbouring texels' noise does not line up. The first coordinate is a point of the
/// unit interval, the second an angle (as its cosine and sine).
#[derive(Clone, Copy, Debug)]
pub struct Samples<'a> {
    shift: f32,
    spin: [f32; 2],
    turns: &'a [[f32; 2]],
}

/// One sample point: `u` in the unit interval and an angle.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// The point in the unit interval.
    pub u: f32,
    /// The angle's cosine.
    pub cos: f32,
    /// The angle's sine.
    pub sin: f32,
}

impl<'a> Samples<'a> {
    /// The sample points of the texel whose rays' seed is `seed` (`turns` as [`turns`]
    /// makes them).
    pub fn of(seed: u32, turns: &'a [[f32; 2]]) -> Samples<'a> {
        let (sin, cos) = (TAU * to_unit(finalize(seed ^ 0x68e3_1da4))).sin_cos();
        Samples { shift: to_unit(finalize(seed)), spin: [cos, sin], turns }
    }

    /// The `k`-th point.
    pub fn at(self, k: u32) -> Sample {
        let [c, s] = self.turns[k as usize];
        let [cs, ss] = self.spin;
        Sample { u: fract(self.shift + R2[0] * k as f32), cos: cs * c - ss * s, sin: ss * c + cs * s }
    }
}

/// The fractional part of `x`, for `0 <= x < 2^31`: `f32::fract` without its call to
/// `truncf` (x86-64's baseline has no rounding instruction).
fn fract(x: f32) -> f32 {
    x - (x as i32) as f32
}

/// A hemisphere's frame: the tangents across unit `n`, and `n`.
struct Hemisphere {
    t: Vec3,
    b: Vec3,
    n: Vec3,
}

impl Hemisphere {
    fn about(n: Vec3) -> Hemisphere {
        let (t, b) = n.any_orthonormal_pair();
        Hemisphere { t, b, n }
    }

    /// A cosine-weighted direction over the hemisphere from sample point `p`.
    fn cosine(&self, p: Sample) -> Vec3 {
        let r = p.u.sqrt();
        self.t * (r * p.cos) + self.b * (r * p.sin) + self.n * (1.0 - p.u).max(0.0).sqrt()
    }
}

/// A direction spread evenly over the sphere.
fn sphere_direction(p: Sample) -> Vec3 {
    let z = 1.0 - 2.0 * p.u;
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * p.cos, r * p.sin, z)
}

/// `d` kept above the plane of normal `ng`: where smooth normals lean away from a face, a
/// ray below its plane would meet the face itself.
fn above(d: Vec3, ng: Vec3) -> Vec3 {
    let h = d.dot(ng);
    if h > 1e-3 {
        return d;
    }
    (d + ng * (1e-3 - h)).normalize_or(ng)
}

/// The id map's colour for id `i`: hues spread by the golden ratio, so neighbouring ids
/// differ and any count stays distinct (sRGB-encoded).
pub fn id_colour(i: u32) -> [f32; 3] {
    crate::kernels::hsv::hsv_to_rgb((i as f32 * 0.618_034 + 0.1).fract(), 0.65, 0.95)
}
