//! Meshes for the 3D preview and glTF export: the built-in shapes, each with normals and texture
//! coordinates and a detail setting fine enough for displacement, and OBJ files.

use glam::Vec3;
use std::f32::consts::{PI, TAU};

/// Why an OBJ file does not parse.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ObjError {
    /// A line that does not parse (1-based).
    #[error("OBJ line {line}: {problem}")]
    Line {
        /// The line, from 1.
        line: usize,
        /// What is wrong with it.
        problem: ObjProblem,
    },
    /// A file without one face.
    #[error("the OBJ file has no faces")]
    NoFaces,
}

/// What is wrong with one line of an OBJ file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ObjProblem {
    /// A coordinate that is not a number.
    #[error("{0}")]
    Number(std::num::ParseFloatError),
    /// Too few coordinates, or one that is not finite.
    #[error("expected numbers")]
    ExpectedNumbers,
    /// A face corner's index that is not an integer.
    #[error("`{0}` is not an index")]
    NotAnIndex(String),
    /// A face corner's index past the vertices read so far.
    #[error("index {0} is out of range")]
    IndexOutOfRange(String),
    /// A face corner without its vertex index.
    #[error("a face corner needs a vertex")]
    NoVertex,
    /// A face of one or two corners.
    #[error("a face needs at least 3 corners")]
    FewCorners,
}

/// An indexed triangle mesh. Object space: z is up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates.
    pub uvs: Vec<[f32; 2]>,
    /// Triangles, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

/// The built-in shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A unit square in the xy plane, facing +z.
    Plane,
    /// A unit sphere.
    Sphere,
    /// A cube of side 1.6, each face with its own uv square.
    Cube,
    /// A cylinder of radius 0.8 and height 1.6 around z, without caps.
    Cylinder,
    /// A torus of radii 0.7 and 0.3 around z.
    Torus,
}

impl Shape {
    /// Every shape, in menu order.
    pub const ALL: [Shape; 5] = [Shape::Plane, Shape::Sphere, Shape::Cube, Shape::Cylinder, Shape::Torus];

    /// Whether the surface is closed, so that only its outside can be seen (the plane and
    /// the open cylinder show their back faces too).
    pub fn closed(self) -> bool {
        matches!(self, Shape::Sphere | Shape::Cube | Shape::Torus)
    }

    /// Whether some view shows one part of the surface behind another (the torus, the
    /// open cylinder's inside). A convex closed shape seen from outside with its back
    /// faces culled, or a flat one, never does: drawing it needs no depth test.
    pub fn covers_itself(self) -> bool {
        matches!(self, Shape::Cylinder | Shape::Torus)
    }

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Plane => "plane",
            Shape::Sphere => "sphere",
            Shape::Cube => "cube",
            Shape::Cylinder => "cylinder",
            Shape::Torus => "torus",
        }
    }

    /// The shape tessellated with about `detail` segments around (at least 3).
    pub fn mesh(self, detail: u32) -> Mesh {
        let d = detail.max(3);
        match self {
            Shape::Plane => grid(d, d, |u, v| ([u - 0.5, v - 0.5, 0.0], [0.0, 0.0, 1.0])),
            Shape::Sphere => grid(d, d / 2 + 1, |u, v| {
                let (theta, phi) = (u * TAU, (v - 0.5) * PI);
                // cos(pi / 2) is -4e-8 in f32: clamp so that the poles are single points.
                let ring = phi.cos().max(0.0);
                let n = [ring * theta.cos(), ring * theta.sin(), phi.sin()];
                (n, n)
            }),
            Shape::Cylinder => grid(d, d / 2 + 1, |u, v| {
                let theta = u * TAU;
                ([0.8 * theta.cos(), 0.8 * theta.sin(), 1.6 * (v - 0.5)], [theta.cos(), theta.sin(), 0.0])
            }),
            Shape::Torus => grid(d, (d / 2).max(3), |u, v| {
                let (a, b) = (u * TAU, v * TAU);
                let n = [b.cos() * a.cos(), b.cos() * a.sin(), b.sin()];
                ([(0.7 + 0.3 * b.cos()) * a.cos(), (0.7 + 0.3 * b.cos()) * a.sin(), 0.3 * b.sin()], n)
            }),
            Shape::Cube => {
                let mut mesh = Mesh::default();
                let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
                    ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
                    ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
                    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
                    ([-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
                    ([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                    ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                ];
                for (n, t, b) in faces {
                    let face = grid(d / 2 + 1, d / 2 + 1, |u, v| {
                        let (s, r) = (1.6 * (u - 0.5), 1.6 * (v - 0.5));
                        (
                            [
                                0.8 * n[0] + s * t[0] + r * b[0],
                                0.8 * n[1] + s * t[1] + r * b[1],
                                0.8 * n[2] + s * t[2] + r * b[2],
                            ],
                            n,
                        )
                    });
                    mesh.append(&face);
                }
                mesh
            }
        }
    }
}

impl Mesh {
    /// Adds `other`'s triangles to this mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.uvs.extend_from_slice(&other.uvs);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Parses a Wavefront OBJ file (`v`, `vt`, `vn`, `f` with any polygon size, negative
    /// indices). Missing normals are computed from the faces; missing uvs are zero. OBJ's `v`
    /// grows upwards and an image's rows downwards: `vt u v` becomes `(u, 1 - v)`, so a
    /// texture lies on the mesh as it does in Blender and in glTF.
    pub fn from_obj(text: &str) -> Result<Mesh, ObjError> {
        ObjScene::parse(text).map(|scene| scene.mesh)
    }
    /// Area-weighted vertex normals from the triangles.
    pub fn compute_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from(self.positions[i as usize]));
            // The cross product's length is twice the triangle's area: area-weighted.
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc.into_iter().map(|n| unit(n.to_array())).collect();
    }

    /// The smallest and largest coordinates of the positions, axis by axis.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let points = || self.positions.iter().map(|p| Vec3::from(*p));
        (points().fold(Vec3::splat(f32::MAX), Vec3::min), points().fold(Vec3::splat(f32::MIN), Vec3::max))
    }

    /// Scales and centres the mesh into the unit sphere (for user meshes of any size).
    pub fn fit_unit(&mut self) {
        let (lo, hi) = self.bounds();
        let c = 0.5 * (lo + hi);
        let r = self.positions.iter().map(|p| Vec3::from(*p).distance(c)).fold(0.0f32, f32::max).max(1e-6);
        for p in &mut self.positions {
            *p = ((Vec3::from(*p) - c) / r).to_array();
        }
    }
}

/// An OBJ file's mesh with what the mesh bakers read beside it: each triangle's part (`o`
/// or `g`) and material (`usemtl`), and whether the file gives texture coordinates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjScene {
    /// The triangles.
    pub mesh: Mesh,
    /// Whether every face corner names a texture coordinate.
    pub has_uvs: bool,
    /// Each triangle's part, an index into `parts`.
    pub triangle_parts: Vec<u32>,
    /// Each triangle's material, an index into `materials`.
    pub triangle_materials: Vec<u32>,
    /// The parts' names, in the order they first hold a face.
    pub parts: Vec<String>,
    /// The materials' names, in the order they first hold a face.
    pub materials: Vec<String>,
}

/// The vertices an OBJ file has listed so far.
#[derive(Default)]
struct ObjLists {
    v: Vec<[f32; 3]>,
    vt: Vec<[f32; 2]>,
    vn: Vec<[f32; 3]>,
}

impl ObjScene {
    /// Parses a Wavefront OBJ file as [`Mesh::from_obj`] does, keeping parts and materials.
    pub fn parse(text: &str) -> Result<ObjScene, ObjError> {
        let mut lists = ObjLists::default();
        let mut scene = ObjScene { has_uvs: true, ..ObjScene::default() };
        let mut have_normals = true;
        let mut seen = std::collections::HashMap::new();
        let (mut part, mut material) = ("default".to_string(), "default".to_string());
        for (k, line) in text.lines().enumerate() {
            let err = |problem: ObjProblem| ObjError::Line { line: k + 1, problem };
            let mut parts = line.split_whitespace();
            match parts.next() {
                Some("v") => {
                    let p = obj_floats(parts, 3).map_err(err)?;
                    lists.v.push([p[0], p[1], *p.get(2).unwrap_or(&0.0)]);
                }
                Some("vt") => {
                    let t = obj_floats(parts, 2).map_err(err)?;
                    lists.vt.push([t[0], 1.0 - t[1]]);
                }
                Some("vn") => {
                    let n = obj_floats(parts, 3).map_err(err)?;
                    lists.vn.push([n[0], n[1], *n.get(2).unwrap_or(&1.0)]);
                }
                Some(key @ ("o" | "g" | "usemtl")) => {
                    let name = parts.collect::<Vec<_>>().join(" ");
                    let name = if name.is_empty() { "default".to_string() } else { name };
                    *(if key == "usemtl" { &mut material } else { &mut part }) = name;
                }
                Some("f") => {
                    let mut corners = Vec::new();
                    for c in parts {
                        let key = obj_corner(c, &lists).map_err(err)?;
                        have_normals &= key.2.is_some();
                        scene.has_uvs &= key.1.is_some();
                        let mesh = &mut scene.mesh;
                        let next = mesh.positions.len() as u32;
                        let id = *seen.entry(key).or_insert_with(|| {
                            mesh.positions.push(lists.v[key.0]);
                            mesh.uvs.push(key.1.map_or([0.0, 0.0], |t| lists.vt[t]));
                            mesh.normals.push(key.2.map_or([0.0, 0.0, 1.0], |n| unit(lists.vn[n])));
                            next
                        });
                        corners.push(id);
                    }
                    if corners.len() < 3 {
                        return Err(err(ObjProblem::FewCorners));
                    }
                    let (p, m) = (index_of(&mut scene.parts, &part), index_of(&mut scene.materials, &material));
                    for i in 1..corners.len() - 1 {
                        scene.mesh.indices.extend_from_slice(&[corners[0], corners[i], corners[i + 1]]);
                        scene.triangle_parts.push(p);
                        scene.triangle_materials.push(m);
                    }
                }
                _ => {}
            }
        }
        if scene.mesh.indices.is_empty() {
            return Err(ObjError::NoFaces);
        }
        if !have_normals {
            scene.mesh.compute_normals();
        }
        Ok(scene)
    }
}

/// The first `n` numbers of a `v`, `vt` or `vn` line (at least two, all finite).
fn obj_floats(parts: std::str::SplitWhitespace, n: usize) -> Result<Vec<f32>, ObjProblem> {
    let xs: Vec<f32> = parts.take(n).map(|s| s.parse::<f32>()).collect::<Result<_, _>>().map_err(ObjProblem::Number)?;
    if xs.len() < n.min(2) || xs.iter().any(|x| !x.is_finite()) {
        return Err(ObjProblem::ExpectedNumbers);
    }
    Ok(xs)
}

/// A face corner `v/vt/vn` as indices into the lists read so far.
fn obj_corner(c: &str, lists: &ObjLists) -> Result<(usize, Option<usize>, Option<usize>), ObjProblem> {
    let mut ids = c.split('/');
    let index = |s: Option<&str>, len: usize| -> Result<Option<usize>, ObjProblem> {
        let Some(s) = s.filter(|s| !s.is_empty()) else { return Ok(None) };
        let i: i64 = s.parse().map_err(|_| ObjProblem::NotAnIndex(s.to_string()))?;
        let i = if i < 0 { len as i64 + i } else { i - 1 };
        if i < 0 || i as usize >= len {
            return Err(ObjProblem::IndexOutOfRange(s.to_string()));
        }
        Ok(Some(i as usize))
    };
    let v = index(ids.next(), lists.v.len())?.ok_or(ObjProblem::NoVertex)?;
    Ok((v, index(ids.next(), lists.vt.len())?, index(ids.next(), lists.vn.len())?))
}

/// The index of `name` in `names`, added at the end if it is new.
pub(crate) fn index_of(names: &mut Vec<String>, name: &str) -> u32 {
    match names.iter().position(|n| n == name) {
        Some(i) => i as u32,
        None => {
            names.push(name.to_string());
            names.len() as u32 - 1
        }
    }
}

/// A (u, v) grid of `nu x nv` quads; `f(u, v)` gives position and normal.
fn grid(nu: u32, nv: u32, f: impl Fn(f32, f32) -> ([f32; 3], [f32; 3])) -> Mesh {
    let mut mesh = Mesh::default();
    for j in 0..=nv {
        for i in 0..=nu {
            let (u, v) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let (p, n) = f(u, v);
            mesh.positions.push(p);
            mesh.normals.push(unit(n));
            mesh.uvs.push([u, v]);
        }
    }
    let row = nu + 1;
    for j in 0..nv {
        for i in 0..nu {
            let a = j * row + i;
            mesh.indices.extend_from_slice(&[a, a + 1, a + row + 1, a, a + row + 1, a + row]);
        }
    }
    mesh
}

/// `a` scaled to unit length, or +z for a zero (or non-finite) vector.
fn unit(a: [f32; 3]) -> [f32; 3] {
    Vec3::from(a).try_normalize().unwrap_or(Vec3::Z).to_array()
}
