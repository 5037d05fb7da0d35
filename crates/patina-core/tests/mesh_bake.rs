//! Mesh maps against what they must be: a cube's occlusion and curvature on its faces,
//! edges and corners, a sphere's position and normals, a high sphere onto a low one, slopes
//! in tangent space, the files read and the bad ones refused with their reasons.
// Test code: a panic is a failed test, so its helpers may unwrap.
#![allow(clippy::unwrap_used)]

mod common;

use glam::Vec3;
use patina_core::mesh::{Mesh, Shape};
use patina_core::mesh_bake::{self, bake, example, MapKind, MeshBakeError, Meshes, Settings, SourceMesh, Watch};

/// A cube of side 1 centred on the origin, each face its own cell of a 3 x 2 uv atlas, seen
/// from outside, or from inside (a room) when `inside`.
fn cube(inside: bool) -> SourceMesh {
    let mut mesh = Mesh::default();
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (-Vec3::X, -Vec3::Y, Vec3::Z),
        (Vec3::Y, -Vec3::X, Vec3::Z),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, -Vec3::X, Vec3::Y),
    ];
    for (k, (n, u, v)) in faces.into_iter().enumerate() {
        let base = mesh.positions.len() as u32;
        let cell = glam::Vec2::new((k % 3) as f32 / 3.0, (k / 3) as f32 / 2.0);
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = n * 0.5 + u * (0.5 * su) + v * (0.5 * sv);
            mesh.positions.push(p.to_array());
            mesh.normals.push((if inside { -n } else { n }).to_array());
            let t = cell + glam::Vec2::new((su + 1.0) / 6.0, (1.0 - sv) / 4.0);
            mesh.uvs.push(t.to_array());
        }
        let quad = if inside { [0, 2, 1, 0, 3, 2] } else { [0, 1, 2, 0, 2, 3] };
        mesh.indices.extend(quad.map(|i| base + i));
    }
    SourceMesh::from_mesh("cube", mesh)
}

fn settings(size: usize, rays: u32) -> Settings {
    Settings { size, rays, margin: 0, ..Settings::default() }
}

fn bake_one(low: &SourceMesh, kind: MapKind, s: &Settings) -> Vec<f32> {
    let maps = bake(Meshes { low, high: None, cage: None }, &[kind], s, &Watch::none()).unwrap();
    maps.maps.into_iter().next().unwrap().data
}

/// The mean of a grey map over the texels of face cell `face` (3 x 2 atlas of a `size`
/// map) whose cell coordinates (0 to 1) `pick` accepts.
fn face_mean(map: &[f32], size: usize, face: usize, pick: impl Fn(f32, f32) -> bool) -> f32 {
    let (cw, ch) = (size / 3, size / 2);
    let (x0, y0) = ((face % 3) * cw, (face / 3) * ch);
    let (mut sum, mut n) = (0.0, 0);
    for y in 0..ch {
        for x in 0..cw {
            let (u, v) = ((x as f32 + 0.5) / cw as f32, (y as f32 + 0.5) / ch as f32);
            if pick(u, v) {
                sum += map[(y0 + y) * size + x0 + x];
                n += 1;
            }
        }
    }
    assert!(n > 0);
    sum / n as f32
}

const EDGE: f32 = 0.02;
fn centre(u: f32, v: f32) -> bool {
    (u - 0.5).abs() < 0.2 && (v - 0.5).abs() < 0.2
}
fn edge_middle(u: f32, v: f32) -> bool {
    u < EDGE && (v - 0.5).abs() < 0.25
}
fn corner(u: f32, v: f32) -> bool {
    u < EDGE && v < EDGE
}

#[test]
fn a_cubes_curvature_is_flat_on_faces_convex_on_edges_and_more_at_corners() {
    let s = Settings { curvature_radius: Some(0.2), ..settings(192, 128) };
    let map = bake_one(&cube(false), MapKind::Curvature, &s);
    for face in 0..6 {
        let flat = face_mean(&map, 192, face, centre);
        assert!((flat - 0.5).abs() < 1e-4, "face {face} centre {flat}");
        let edge = face_mean(&map, 192, face, edge_middle);
        assert!((edge - 0.75).abs() < 0.03, "face {face} edge {edge}");
        let corner = face_mean(&map, 192, face, corner);
        assert!((corner - 0.875).abs() < 0.05, "face {face} corner {corner}");
    }
    // Inside a room the same places are creases: below flat.
    let room = bake_one(&cube(true), MapKind::Curvature, &s);
    let crease = face_mean(&room, 192, 0, edge_middle);
    assert!((crease - 0.25).abs() < 0.03, "crease {crease}");
}

#[test]
fn a_cubes_occlusion_is_open_outside_and_halved_in_a_rooms_creases() {
    let s = Settings { ao_distance: Some(0.25), ..settings(192, 128) };
    let outside = bake_one(&cube(false), MapKind::Ao, &s);
    assert!(outside.iter().all(|&a| a == 1.0), "nothing occludes a convex shape");
    let room = bake_one(&cube(true), MapKind::Ao, &s);
    for face in 0..6 {
        let open = face_mean(&room, 192, face, centre);
        assert_eq!(open, 1.0, "face {face}: the walls are further than the distance");
        // Half the cosine-weighted hemisphere looks into the wall beside a crease, three
        // quarters at a corner.
        let crease = face_mean(&room, 192, face, edge_middle);
        assert!((crease - 0.5).abs() < 0.03, "face {face} crease {crease}");
        let corner = face_mean(&room, 192, face, corner);
        assert!((corner - 0.25).abs() < 0.04, "face {face} corner {corner}");
    }
}

#[test]
fn a_spheres_position_and_world_normal_are_its_surface() {
    let sphere = SourceMesh::from_mesh("sphere", Shape::Sphere.mesh(128));
    let (lo, hi) = sphere.mesh.bounds();
    let s = settings(256, 1);
    let maps = bake(
        Meshes { low: &sphere, high: None, cage: None },
        &[MapKind::Position, MapKind::WorldNormal],
        &s,
        &Watch::none(),
    )
    .unwrap();
    let (pos, nor) = (&maps.maps[0].data, &maps.maps[1].data);
    let mut checked = 0;
    for t in 0..256 * 256 {
        let (stored, n) = (Vec3::from_slice(&pos[t * 3..]), Vec3::from_slice(&nor[t * 3..]) * 2.0 - 1.0);
        if stored == Vec3::ZERO {
            continue; // outside the uv layout
        }
        // The position map is the point in the bounding box; the surface lies within the
        // tessellation's chord of the sphere.
        let p = lo + stored * (hi - lo);
        assert!((p.length() - 1.0).abs() < 1e-3, "texel {t}: |p| = {}", p.length());
        // Vertex normals are the vertex positions, so the normal is the point's direction.
        assert!((n - p.normalize()).length() < 1e-5, "texel {t}: n {n} p {p}");
        checked += 1;
    }
    assert!(checked > 256 * 250, "{checked}");
}

#[test]
fn a_high_sphere_onto_a_low_one_gives_a_smooth_normal_map() {
    let low = SourceMesh::from_mesh("low", Shape::Sphere.mesh(24));
    let high = SourceMesh::from_mesh("high", Shape::Sphere.mesh(256));
    let s = Settings { ray_distance: Some(0.1), ..settings(128, 1) };
    let maps = bake(
        Meshes { low: &low, high: Some(&high), cage: None },
        &[MapKind::Normal, MapKind::Height],
        &s,
        &Watch::none(),
    )
    .unwrap();
    let (normal, height) = (&maps.maps[0].data, &maps.maps[1].data);
    assert_eq!(maps.report.missed, Some(0.0));
    let at = |x: usize, y: usize| Vec3::from_slice(&normal[(y * 128 + x) * 3..]);
    for y in 8..120 {
        for x in 0..128 {
            let n = at(x, y) * 2.0 - 1.0;
            assert!(n.z > 0.99, "({x}, {y}): {n}");
            if x > 0 {
                // No seams or noise: neighbours differ by the slow bend between vertices.
                assert!((at(x, y) - at(x - 1, y)).length() < 0.02, "({x}, {y})");
            }
            // The low sphere's flat triangles lie inside the round one.
            assert!(height[y * 128 + x] >= 0.5, "({x}, {y}): {}", height[y * 128 + x]);
        }
    }
}

#[test]
fn slopes_read_in_tangent_space_as_blender_reads_them() {
    // A unit square facing +z, u along +x and the image's up along +y (OBJ's and Blender's v).
    let quad = |z: &dyn Fn(f32, f32) -> f32| {
        let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let mut mesh = Mesh {
            positions: corners.map(|(x, y)| [x, y, z(x, y)]).to_vec(),
            normals: vec![[0.0, 0.0, 1.0]; 4],
            uvs: corners.map(|(x, y)| [x, 1.0 - y]).to_vec(),
            indices: vec![0, 1, 2, 0, 2, 3],
        };
        mesh.compute_normals();
        SourceMesh::from_mesh("quad", mesh)
    };
    let low = quad(&|_, _| 0.0);
    let s = Settings { ray_distance: Some(0.5), ..settings(16, 1) };
    let normal_of = |high: &SourceMesh| {
        let maps =
            bake(Meshes { low: &low, high: Some(high), cage: None }, &[MapKind::Normal], &s, &Watch::none()).unwrap();
        Vec3::from_slice(&maps.maps[0].data[(8 * 16 + 8) * 3..]) * 2.0 - 1.0
    };
    // Rising along +u the surface faces -u: red below the middle.
    let n = normal_of(&quad(&|x, _| 0.2 * x));
    assert!((n - Vec3::new(-0.2, 0.0, 1.0).normalize()).length() < 1e-4, "{n}");
    // Rising towards the top of the image it faces down: green below the middle (OpenGL).
    let n = normal_of(&quad(&|_, y| 0.2 * y));
    assert!((n - Vec3::new(0.0, -0.2, 1.0).normalize()).length() < 1e-4, "{n}");
}

#[test]
fn bakes_are_the_same_bytes_on_one_thread_and_on_several() {
    let crate_mesh = example::crate_mesh();
    let kinds = [MapKind::Ao, MapKind::Curvature, MapKind::Thickness, MapKind::Id];
    let s = Settings { margin: 4, ..settings(96, 16) };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| bake(Meshes { low: &crate_mesh, high: None, cage: None }, &kinds, &s, &Watch::none()).unwrap())
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn the_margin_spreads_each_island_into_the_space_around_it() {
    let crate_mesh = example::crate_mesh();
    let bare = bake_one(&crate_mesh, MapKind::Position, &settings(64, 1));
    let spread = bake_one(&crate_mesh, MapKind::Position, &Settings { margin: 4, ..settings(64, 1) });
    // Texels between the islands, empty without a margin, take their nearest island
    // texel's value with one.
    let empty = (0..64 * 64).filter(|&t| bare[t * 3..t * 3 + 3] == [0.0; 3]).count();
    let still = (0..64 * 64).filter(|&t| spread[t * 3..t * 3 + 3] == [0.0; 3]).count();
    assert!(empty > 0 && still < empty, "{empty} {still}");
    for t in 0..64 * 64 {
        if bare[t * 3..t * 3 + 3] != [0.0; 3] {
            assert_eq!(bare[t * 3..t * 3 + 3], spread[t * 3..t * 3 + 3], "covered texels keep their value");
        }
    }
}

#[test]
fn the_example_crate_is_the_generators_and_reads_back() {
    let made = example::to_obj(
        &example::crate_mesh(),
        "The example crate: written by patina_core::mesh_bake::example (tests/mesh_bake.rs).",
    );
    let path = common::root().join("graphs/meshes/crate.obj");
    if common::blessing() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &made).unwrap();
    }
    let file = std::fs::read_to_string(&path).expect("graphs/meshes/crate.obj; UPDATE_SNAPSHOTS=1 writes it");
    assert!(file == made, "graphs/meshes/crate.obj is not the generator's crate: rerun with UPDATE_SNAPSHOTS=1");
    let read = mesh_bake::load(&path).unwrap();
    assert_eq!(read.triangles(), example::crate_mesh().triangles());
    assert_eq!(read.materials, ["core", "frame", "planks"]);
    let report = bake(Meshes { low: &read, high: None, cage: None }, &[MapKind::Id], &settings(256, 1), &Watch::none())
        .unwrap()
        .report;
    assert_eq!(report.overlapping, 0.0, "its islands do not overlap");
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
}

#[test]
fn gltf_files_read_with_their_transforms_and_buffers() {
    let dir = tempdir();
    patina_core::gltf::write(&dir, "ball", patina_core::gltf::GltfMesh::Sphere, &Default::default()).unwrap();
    let ball = mesh_bake::load(&dir.join("ball.gltf")).unwrap();
    assert_eq!(ball.triangles(), Shape::Sphere.mesh(64).indices.len() / 3);
    assert!(ball.has_uvs);
    assert!(ball.mesh.positions.iter().all(|p| (Vec3::from(*p).length() - 1.0).abs() < 1e-5));
}

fn tempdir() -> std::path::PathBuf {
    let dir =
        std::env::temp_dir().join(format!("patina-mesh-bake-{}-{:?}", std::process::id(), std::thread::current().id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn message(e: MeshBakeError) -> String {
    e.to_string()
}

#[test]
fn bad_meshes_are_refused_with_the_file_and_the_reason() {
    let dir = tempdir();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let no_uvs = mesh_bake::load(&write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).unwrap();
    let e = message(
        bake(Meshes { low: &no_uvs, high: None, cage: None }, &[MapKind::Ao], &settings(16, 1), &Watch::none())
            .unwrap_err(),
    );
    assert!(e.contains("flat.obj") && e.contains("no texture coordinates"), "{e}");
    let e = message(mesh_bake::load(&write("empty.obj", "v 0 0 0\n")).unwrap_err());
    assert!(e.contains("empty.obj") && e.contains("no faces"), "{e}");
    let e = message(mesh_bake::load(&write("nan.obj", "v 0 nan 0\n")).unwrap_err());
    assert!(e.contains("nan.obj") && e.contains("line 1"), "{e}");
    let e = message(mesh_bake::load(&dir.join("missing.obj")).unwrap_err());
    assert!(e.contains("missing.obj"), "{e}");
    let e = message(mesh_bake::load(&write("mesh.fbx", "")).unwrap_err());
    assert!(e.contains(".obj, .gltf and .glb"), "{e}");
    let e = message(mesh_bake::load(&write("broken.gltf", "{ not json")).unwrap_err());
    assert!(e.contains("broken.gltf") && e.contains("not a glTF"), "{e}");

    let mut nan = cube(false);
    nan.mesh.positions[3][1] = f32::NAN;
    let e = message(
        bake(Meshes { low: &nan, high: None, cage: None }, &[MapKind::Ao], &settings(16, 1), &Watch::none())
            .unwrap_err(),
    );
    assert!(e.contains("cube") && e.contains("vertex 4") && e.contains("not a number"), "{e}");
    let mut nan_high = cube(false);
    nan_high.path = "high.obj".into();
    nan_high.mesh.positions[2][0] = f32::NAN;
    let meshes = Meshes { low: &cube(false), high: Some(&nan_high), cage: None };
    let e = message(bake(meshes, &[MapKind::Normal], &settings(16, 1), &Watch::none()).unwrap_err());
    assert!(e.contains("high.obj") && e.contains("vertex 3") && e.contains("not a number"), "{e}");

    let c = cube(false);
    let e = message(
        bake(Meshes { low: &c, high: None, cage: None }, &[MapKind::Normal], &settings(16, 1), &Watch::none())
            .unwrap_err(),
    );
    assert!(e.contains("--high"), "{e}");
    let tiny = Settings { max_memory: 1 << 20, ..settings(4096, 1) };
    let e =
        message(bake(Meshes { low: &c, high: None, cage: None }, &[MapKind::Ao], &tiny, &Watch::none()).unwrap_err());
    assert!(e.contains("cube") && e.contains("over the limit of 1 MB"), "{e}");
}

#[test]
fn a_high_mesh_the_rays_miss_is_refused_with_the_share() {
    let low = SourceMesh::from_mesh("low.obj", Shape::Sphere.mesh(16));
    let mut far = Shape::Sphere.mesh(32);
    far.positions.iter_mut().for_each(|p| p[0] += 5.0);
    let high = SourceMesh::from_mesh("high.obj", far);
    let e =
        bake(Meshes { low: &low, high: Some(&high), cage: None }, &[MapKind::Normal], &settings(32, 1), &Watch::none())
            .unwrap_err()
            .to_string();
    assert!(e.contains("high.obj") && e.contains("100% of the rays from low.obj"), "{e}");
}

#[test]
fn overlapping_uvs_and_non_manifold_edges_are_warned_with_their_share() {
    // The built-in cube gives every face the whole uv square: six layers.
    let stacked = SourceMesh::from_mesh("stacked.obj", Shape::Cube.mesh(4));
    let r = bake(Meshes { low: &stacked, high: None, cage: None }, &[MapKind::Id], &settings(32, 1), &Watch::none())
        .unwrap()
        .report;
    assert!((r.overlapping - 5.0 / 6.0).abs() < 0.02 || r.overlapping >= 0.8, "{}", r.overlapping);
    assert!(r.warnings.iter().any(|w| w.contains("stacked.obj") && w.contains("overlap")), "{:?}", r.warnings);
    // Three triangles on one edge (a fin), each with its own corners in its own third of
    // the uv square.
    let corners = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let mut mesh = Mesh::default();
    for (k, tip) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]].into_iter().enumerate() {
        let u0 = k as f32 / 3.0;
        for (p, uv) in [corners[0], corners[1], tip].into_iter().zip([[u0, 0.0], [u0, 1.0], [u0 + 0.33, 0.0]]) {
            mesh.positions.push(p);
            mesh.normals.push([0.0, 0.0, 1.0]);
            mesh.uvs.push(uv);
        }
        mesh.indices.extend([0, 1, 2].map(|i| (k * 3 + i) as u32));
    }
    let fin = SourceMesh::from_mesh("fin.obj", mesh);
    let r = bake(Meshes { low: &fin, high: None, cage: None }, &[MapKind::Id], &settings(32, 1), &Watch::none())
        .unwrap()
        .report;
    assert_eq!(r.non_manifold, 1.0);
    assert!(r.warnings.iter().any(|w| w.contains("fin.obj") && w.contains("non-manifold")), "{:?}", r.warnings);
}
