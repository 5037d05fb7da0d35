//! The low mesh's uv layout rasterised: for each texel centre, the triangle under it and
//! where in that triangle it lies.

use super::{Report, SourceMesh};
use crate::mesh::Mesh;
use glam::Vec2;
use std::collections::HashMap;

/// A texel centre inside a uv triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texel {
    /// Its index in the image (`y * size + x`).
    pub pixel: u32,
    /// The triangle.
    pub triangle: u32,
    /// Its barycentric coordinates in the triangle (weights of the triangle's corners).
    pub bary: [f32; 3],
}

/// Which texel centres of a `size x size` map lie in which uv triangles.
pub struct Coverage {
    /// The side.
    pub size: usize,
    /// The covered texels, each once (the first triangle drawn over it).
    pub texels: Vec<Texel>,
    /// For each pixel, its entry in `texels`, or `NONE`.
    index: Vec<u32>,
    /// Covered texels a second triangle also covers.
    overlapped: usize,
}

const NONE: u32 = u32::MAX;

impl Coverage {
    /// Rasterises every triangle of `mesh` at the texel centres of a `size x size` map
    /// (texel `(x, y)` is at uv `((x + 0.5) / size, (y + 0.5) / size)`). An edge shared by
    /// two triangles gives each centre on it to one of them only (the top-left rule), so
    /// only real overlaps count as such.
    pub fn of(mesh: &Mesh, size: usize) -> Coverage {
        let mut c = Coverage { size, texels: Vec::new(), index: vec![NONE; size * size], overlapped: 0 };
        for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
            let uv = [tri[0], tri[1], tri[2]].map(|i| Vec2::from(mesh.uvs[i as usize]) * size as f32);
            c.triangle(t as u32, uv);
        }
        c
    }

    /// The covered texel at `pixel`, if any.
    pub fn texel_at(&self, pixel: usize) -> Option<&Texel> {
        self.texels.get(*self.index.get(pixel)? as usize)
    }

    /// How many texels are covered.
    pub fn covered(&self) -> usize {
        self.texels.len()
    }

    /// Draws one triangle given in texel units.
    fn triangle(&mut self, t: u32, [a, b, c]: [Vec2; 3]) {
        let area = (b - a).perp_dot(c - a);
        if area.is_nan() || area == 0.0 {
            return;
        }
        // Wind every triangle the same way round, so the rule below is one rule.
        let (p, flip) = if area > 0.0 { ([a, b, c], false) } else { ([a, c, b], true) };
        let area = area.abs();
        let lo = p[0].min(p[1]).min(p[2]);
        let hi = p[0].max(p[1]).max(p[2]);
        let n = self.size as f32;
        let x0 = (lo.x - 0.5).ceil().clamp(0.0, n) as usize;
        let x1 = ((hi.x - 0.5).floor() + 1.0).clamp(0.0, n) as usize;
        let y0 = (lo.y - 0.5).ceil().clamp(0.0, n) as usize;
        let y1 = ((hi.y - 0.5).floor() + 1.0).clamp(0.0, n) as usize;
        let edges = [(p[1], p[2]), (p[2], p[0]), (p[0], p[1])];
        let owns = edges.map(|(s, e)| top_left(s, e));
        for y in y0..y1 {
            for x in x0..x1 {
                let q = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w = edges.map(|(s, e)| (e - s).perp_dot(q - s));
                if !(0..3).all(|k| w[k] > 0.0 || (w[k] == 0.0 && owns[k])) {
                    continue;
                }
                let mut bary = w.map(|w| w / area);
                if flip {
                    bary.swap(1, 2);
                }
                self.put(y * self.size + x, t, bary);
            }
        }
    }

    /// Records that triangle `t` covers `pixel`, or counts an overlap.
    fn put(&mut self, pixel: usize, triangle: u32, bary: [f32; 3]) {
        if self.index[pixel] != NONE {
            self.overlapped += 1;
            return;
        }
        self.index[pixel] = self.texels.len() as u32;
        self.texels.push(Texel { pixel: pixel as u32, triangle, bary });
    }

    /// The report's shares (coverage, overlaps, non-manifold edges), with a warning for each
    /// problem that touches texels.
    pub fn report(&self, low: &SourceMesh) -> Report {
        let covered = self.texels.len();
        let share = |n: usize| n as f32 / covered.max(1) as f32;
        let bad = non_manifold_triangles(&low.mesh);
        let non_manifold = self.texels.iter().filter(|t| bad[t.triangle as usize]).count();
        let mut report = Report {
            triangles: low.triangles(),
            covered: covered as f32 / (self.size * self.size) as f32,
            overlapping: share(self.overlapped.min(covered)),
            non_manifold: share(non_manifold),
            ..Report::default()
        };
        let path = &low.path;
        if report.overlapping > 0.0 {
            report.warnings.push(format!(
                "{path}: uv triangles overlap on {:.1}% of the covered texels (mirrored or stacked islands); \
                 those texels show one of the surfaces only",
                100.0 * report.overlapping
            ));
        }
        if report.non_manifold > 0.0 {
            report.warnings.push(format!(
                "{path}: {:.1}% of the covered texels lie on triangles at non-manifold edges \
                 (edges three or more faces share); their occlusion and curvature may be wrong",
                100.0 * report.non_manifold
            ));
        }
        if covered == 0 {
            report.warnings.push(format!("{path}: no texel centre lies inside a uv triangle; the maps are empty"));
        }
        report
    }
}

/// Whether edge `s -> e` of a counter-clockwise triangle (in texel axes, y down) is a top
/// or left edge, which owns the centres exactly on it.
fn top_left(s: Vec2, e: Vec2) -> bool {
    let d = e - s;
    d.y < 0.0 || (d.y == 0.0 && d.x > 0.0)
}

/// For each triangle, whether one of its edges is shared by three or more triangles
/// (positions compared exactly, so uv seams and split normals do not count).
fn non_manifold_triangles(mesh: &Mesh) -> Vec<bool> {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            *ids.entry(p.map(f32::to_bits)).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    let edge = |a: u32, b: u32| (a.min(b), a.max(b));
    let corners = |t: &[u32]| [0, 1, 2].map(|k| welded[t[k] as usize]);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = corners(t);
        for e in [edge(a, b), edge(b, c), edge(c, a)] {
            *edges.entry(e).or_default() += 1;
        }
    }
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = corners(t);
            [edge(a, b), edge(b, c), edge(c, a)].iter().any(|e| edges[e] > 2)
        })
        .collect()
}
