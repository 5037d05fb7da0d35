//! The preview's meshes: well-formed, outward-facing, with usable uvs; OBJ files.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

use patina_gpu::mesh::{Mesh, Shape};

fn check_well_formed(name: &str, m: &Mesh) {
    assert_eq!(m.positions.len(), m.normals.len(), "{name}");
    assert_eq!(m.positions.len(), m.uvs.len(), "{name}");
    assert!(m.indices.len() % 3 == 0 && !m.indices.is_empty(), "{name}");
    assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()), "{name}: index out of range");
    for n in &m.normals {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-4, "{name}: normal of length {l}");
    }
    assert!(
        m.uvs.iter().all(|t| (0.0..=1.0).contains(&t[0]) && (0.0..=1.0).contains(&t[1])),
        "{name}: uv outside [0, 1]"
    );
    // Triangles wind counter-clockwise seen from outside: their face normal agrees with
    // the vertex normals (degenerate pole triangles excepted).
    let mut agree = 0;
    let mut total = 0;
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
        if (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() < 1e-9 {
            continue;
        }
        let vn = m.normals[t[0] as usize];
        total += 1;
        agree += (n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2] > 0.0) as usize;
    }
    assert_eq!(agree, total, "{name}: {} of {total} triangles face inwards", total - agree);
}

#[test]
fn every_shape_is_well_formed_at_several_details() {
    for shape in Shape::ALL {
        for detail in [3, 16, 96] {
            check_well_formed(&format!("{} at {detail}", shape.name()), &shape.mesh(detail));
        }
    }
    // Finer detail means more triangles (what displacement needs).
    assert!(Shape::Sphere.mesh(128).indices.len() > 10 * Shape::Sphere.mesh(16).indices.len());
}

#[test]
fn obj_files_load_with_quads_negative_indices_and_computed_normals() {
    let cube = "# a cube\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
                f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf -4 -8 -5 -1\n";
    let mut m = Mesh::from_obj(cube).unwrap();
    assert_eq!(m.indices.len(), 36);
    m.fit_unit();
    assert!(m.positions.iter().all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= 1.0 + 1e-5));
    for n in &m.normals {
        assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-4);
    }
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n";
    let m = Mesh::from_obj(tri).unwrap();
    // OBJ's v grows upwards, an image's rows downwards.
    assert_eq!(m.uvs[1], [1.0, 1.0]);
    assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
}

#[test]
fn bad_obj_files_say_where() {
    let e = Mesh::from_obj("v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("out of range"), "{e}");
    let e = Mesh::from_obj("v 0 0 zero\n").unwrap_err().to_string();
    assert!(e.contains("line 1"), "{e}");
    assert!(Mesh::from_obj("v 0 0 0\n").unwrap_err().to_string().contains("no faces"));
    let e = Mesh::from_obj("v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err().to_string();
    assert!(e.contains("at least 3"), "{e}");
}
