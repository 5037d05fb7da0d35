//! The example mesh: a wooden crate built from boxes (a core, an edge frame, planks with
//! gaps between them), unwrapped face by face at one texel density. It has what mesh maps
//! are for: convex edges, creases where planks meet the frame, grooves, three materials.
//! `graphs/meshes/crate.obj` is this mesh written out (a test keeps them the same), and a
//! `mesh_map` node with no mesh reads it.

use super::SourceMesh;
use crate::mesh::{Mesh, ObjScene};
use glam::{Vec2, Vec3};

/// A box: centre, half sizes along x, y, z, its material, and which faces are drawn (the
/// ones against another box are left out).
struct Block {
    centre: Vec3,
    half: Vec3,
    material: u32,
    faces: [bool; 6],
}

/// One quad to unwrap: its corners (counter-clockwise from outside), normal, size, material.
struct Quad {
    corners: [Vec3; 4],
    normal: Vec3,
    size: Vec2,
    material: u32,
}

const MATERIALS: [&str; 3] = ["core", "frame", "planks"];

/// The crate, about one unit across, z up.
pub fn crate_mesh() -> SourceMesh {
    let quads: Vec<Quad> = blocks().iter().flat_map(block_quads).collect();
    let places = pack(&quads);
    let names: Vec<String> = MATERIALS.iter().map(|m| m.to_string()).collect();
    let scene = ObjScene { has_uvs: true, parts: names.clone(), materials: names, ..ObjScene::default() };
    let mut out = SourceMesh { path: "the built-in crate".into(), scene };
    for (q, (origin, scale)) in quads.iter().zip(places) {
        let base = out.mesh.positions.len() as u32;
        let uv = [Vec2::ZERO, Vec2::new(q.size.x, 0.0), q.size, Vec2::new(0.0, q.size.y)];
        for (c, t) in q.corners.iter().zip(uv) {
            out.mesh.positions.push(c.to_array());
            out.mesh.normals.push(q.normal.to_array());
            // Rows grow downwards: the quad's up is the island's top.
            let t = origin + Vec2::new(t.x, q.size.y - t.y) * scale;
            out.mesh.uvs.push(t.to_array());
        }
        out.mesh.indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
        out.triangle_materials.extend([q.material; 2]);
        out.triangle_parts.extend([q.material; 2]);
    }
    out
}

/// The boxes: a core, twelve edge beams, three planks a side.
fn blocks() -> Vec<Block> {
    let (beam, inner, core) = (0.06, 0.37, 0.42);
    let mut blocks = vec![Block { centre: Vec3::ZERO, half: Vec3::splat(core), material: 0, faces: [true; 6] }];
    let at = inner + beam;
    for axis in 0..3 {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        // Beams along x run the full length; along y and z they stop against them.
        let length = if axis == 0 { at + beam + 0.01 } else { inner };
        for (sa, sb) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let mut centre = Vec3::ZERO;
            centre[a] = sa * at;
            centre[b] = sb * at;
            let mut half = Vec3::splat(beam);
            half[axis] = length;
            let mut faces = [true; 6];
            if axis != 0 {
                faces[axis * 2] = false;
                faces[axis * 2 + 1] = false;
            }
            blocks.push(Block { centre, half, material: 1, faces });
        }
    }
    for face in 0..6 {
        blocks.extend(planks(face, core, inner));
    }
    blocks
}

/// The three planks on side `face` (`2 axis + (0 for +, 1 for -)`), standing 0.03 proud of
/// the core, with gaps of 0.03 between them.
fn planks(face: usize, core: f32, inner: f32) -> Vec<Block> {
    let (axis, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
    // Planks run along the first other axis, stacked along the second.
    let (run, stack) = face_axes(axis);
    let (gap, depth) = (0.03, 0.03);
    let width = (2.0 * inner - 2.0 * gap) / 3.0;
    (0..3)
        .map(|k| {
            let mut centre = Vec3::ZERO;
            centre[axis] = sign * (core + depth * 0.5);
            centre[stack] = -inner + width * 0.5 + k as f32 * (width + gap);
            let mut half = Vec3::ZERO;
            half[axis] = depth * 0.5;
            half[run] = inner;
            half[stack] = width * 0.5;
            let mut faces = [true; 6];
            // The back lies on the core; the ends against the frame.
            faces[axis * 2 + usize::from(sign > 0.0)] = false;
            faces[run * 2] = false;
            faces[run * 2 + 1] = false;
            Block { centre, half, material: 2, faces }
        })
        .collect()
}

/// The other two axes of a face across `axis`: along its width, then up it (z on the
/// sides).
fn face_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// A block's drawn faces as quads.
fn block_quads(b: &Block) -> Vec<Quad> {
    let mut quads = Vec::new();
    for axis in 0..3 {
        for (k, sign) in [1.0f32, -1.0].into_iter().enumerate() {
            if !b.faces[axis * 2 + k] {
                continue;
            }
            let mut normal = Vec3::ZERO;
            normal[axis] = sign;
            // u and v axes of the face, so that u x v = normal.
            let (ua, va) = face_axes(axis);
            let mut u = Vec3::ZERO;
            u[ua] = 1.0;
            let mut v = Vec3::ZERO;
            v[va] = 1.0;
            if u.cross(v).dot(normal) < 0.0 {
                u = -u;
            }
            let (hu, hv) = (b.half[ua], b.half[va]);
            let c = b.centre + normal * b.half[axis];
            let corners = [c - u * hu - v * hv, c + u * hu - v * hv, c + u * hu + v * hv, c - u * hu + v * hv];
            quads.push(Quad { corners, normal, size: Vec2::new(2.0 * hu, 2.0 * hv), material: b.material });
        }
    }
    quads
}

/// Each quad's island corner and scale in the unit square: rows of islands, tallest first,
/// at the largest common scale that fits with a gap of 1/128 around each.
fn pack(quads: &[Quad]) -> Vec<(Vec2, f32)> {
    let mut order: Vec<usize> = (0..quads.len()).collect();
    order.sort_by(|&a, &b| quads[b].size.y.total_cmp(&quads[a].size.y).then(a.cmp(&b)));
    let gap = 1.0 / 128.0;
    let fits = |scale: f32| shelves(quads, &order, scale, gap).is_some();
    let (mut lo, mut hi) = (0.01f32, 4.0f32);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let places = shelves(quads, &order, lo, gap).unwrap_or_default();
    let mut out = vec![(Vec2::ZERO, lo); quads.len()];
    for (&i, p) in order.iter().zip(places) {
        out[i] = (p, lo);
    }
    out
}

/// Shelf packing at `scale`: each quad's corner in `order`, or `None` if they overflow.
fn shelves(quads: &[Quad], order: &[usize], scale: f32, gap: f32) -> Option<Vec<Vec2>> {
    let (mut x, mut y, mut row) = (gap, gap, 0.0f32);
    let mut out = Vec::with_capacity(order.len());
    for &i in order {
        let s = quads[i].size * scale;
        if x + s.x + gap > 1.0 {
            (x, y, row) = (gap, y + row + gap, 0.0);
        }
        if x + s.x + gap > 1.0 || y + s.y + gap > 1.0 {
            return None;
        }
        out.push(Vec2::new(x, y));
        x += s.x + gap;
        row = row.max(s.y);
    }
    Some(out)
}

/// `mesh` as an OBJ file: one `o` and `usemtl` per material, uvs with v upwards (as OBJ has
/// them), normals per face corner.
pub fn to_obj(mesh: &SourceMesh, header: &str) -> String {
    use std::fmt::Write;
    let m: &Mesh = &mesh.mesh;
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    for p in &m.positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in &m.uvs {
        let _ = writeln!(s, "vt {} {}", t[0], 1.0 - t[1]);
    }
    for n in &m.normals {
        let _ = writeln!(s, "vn {} {} {}", n[0], n[1], n[2]);
    }
    let mut current = u32::MAX;
    for (t, tri) in m.indices.chunks_exact(3).enumerate() {
        let material = mesh.triangle_materials[t];
        if material != current {
            current = material;
            let name = &mesh.materials[material as usize];
            let _ = writeln!(s, "o {name}\nusemtl {name}");
        }
        let [a, b, c] = [tri[0] + 1, tri[1] + 1, tri[2] + 1];
        let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
    }
    s
}
