//! The 3D preview on a real adapter (lavapipe in CI): one mapping per mesh against
//! snapshots, displacement and alpha visibly at work, parameter edits without pipeline
//! builds, and a failed build keeping the last good picture.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

#[path = "../../patina-core/tests/common/mod.rs"]
mod common;

use patina_core::compile::compile;
use patina_gpu::mesh::Shape;
use patina_gpu::preview3d::{read_back, render_offscreen, AlphaMode, Mapping, Preview3d, Settings};

const SIZE: (u32, u32) = (200, 150);

fn gpu() -> Option<patina_gpu::Gpu> {
    match patina_gpu::Gpu::new() {
        Ok(g) => Some(g),
        Err(e) => {
            assert!(std::env::var_os("CI").is_none(), "CI must have a GPU adapter (lavapipe): {e}");
            eprintln!("skipping 3D preview test: {e}");
            None
        }
    }
}

fn program(name: &str) -> patina_core::compile::Program {
    common::program(&common::root().join(format!("graphs/{name}.ron")))
}

/// Fraction of pixels that are not the background.
fn coverage(rgba: &[u8], background: [u8; 3]) -> f32 {
    let px = rgba.chunks(4).filter(|p| p[..3].iter().zip(background).any(|(a, b)| a.abs_diff(b) > 3)).count();
    px as f32 / (rgba.len() / 4) as f32
}

/// The picture matches `tests/snapshots/<name>.png` (to 3 levels on 99.5% of pixels), or
/// writes it with `UPDATE_SNAPSHOTS=1`; one that does not match is written under
/// `target/test-output/` to look at.
fn check_snapshot(name: &str, rgba: &[u8]) {
    let path = common::root().join(format!("tests/snapshots/{name}.png"));
    let image = image::RgbaImage::from_raw(SIZE.0, SIZE.1, rgba.to_vec()).unwrap();
    if common::blessing() {
        image.save(&path).unwrap();
        return;
    }
    let expected =
        image::open(&path).unwrap_or_else(|_| panic!("{name}: no snapshot; run with UPDATE_SNAPSHOTS=1")).to_rgba8();
    let off = expected
        .as_raw()
        .chunks(4)
        .zip(rgba.chunks(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 3))
        .count();
    if (off as f32) >= 0.005 * (SIZE.0 * SIZE.1) as f32 {
        let made = common::output_path(&format!("{name}.png"));
        image.save(&made).unwrap();
        panic!("{name}: {off} pixels differ from the snapshot; look at {}", made.display());
    }
}

/// The marble graph drawn once: the graph, its settings, the preview and its picture.
fn marble_preview(gpu: &patina_gpu::Gpu) -> (patina_core::graph::Graph, Settings, Preview3d, Vec<u8>) {
    let path = common::root().join("graphs/marble.ron");
    let graph = patina_core::file::load(&path).unwrap();
    let settings = Settings { detail: 48, ..Default::default() };
    let mut preview = Preview3d::new();
    preview.update(gpu.device(), gpu.queue(), &compile(&graph).unwrap(), &settings, SIZE).unwrap();
    let picture = read_back(gpu, &preview, SIZE).unwrap();
    (graph, settings, preview, picture)
}

#[test]
fn one_mapping_per_mesh_matches_its_snapshot() {
    let Some(gpu) = gpu() else { return };
    let wood = program("wood");
    let cases = [
        (Shape::Plane, Mapping::MeshUv),
        (Shape::Sphere, Mapping::Spherical),
        (Shape::Cube, Mapping::Triplanar),
        (Shape::Cylinder, Mapping::Cylindrical),
        (Shape::Torus, Mapping::Solid),
    ];
    for (shape, mapping) in cases {
        let settings = Settings { shape, mapping, detail: 64, ..Default::default() };
        let rgba = render_offscreen(&gpu, &wood, &settings, SIZE).unwrap();
        let bg = settings.background.map(|c| (patina_core::bake::srgb_encode(c) * 255.0).round() as u8);
        assert!(coverage(&rgba, bg) > 0.03, "{}: the mesh is not visible", shape.name());
        check_snapshot(&format!("preview_{}_{}", shape.name(), mapping.name().replace([' ', '-'], "_")), &rgba);
    }
}

#[test]
fn displacement_moves_the_silhouette_and_cutout_alpha_removes_pixels() {
    let Some(gpu) = gpu() else { return };
    let p = program("voronoi");
    let flat = Settings { shape: Shape::Sphere, detail: 96, ..Default::default() };
    let bumpy = Settings { displacement: 0.25, ..flat.clone() };
    let bg = flat.background.map(|c| (patina_core::bake::srgb_encode(c) * 255.0).round() as u8);
    let a = coverage(&render_offscreen(&gpu, &p, &flat, SIZE).unwrap(), bg);
    let b = coverage(&render_offscreen(&gpu, &p, &bumpy, SIZE).unwrap(), bg);
    assert!(b > a * 1.05, "displacement along the normal grows the silhouette ({a} -> {b})");

    // Alpha from a checker: cut-out removes half the squares.
    let text = r#"(version: 1, nodes: {"c": (type: "checker", params: {"scale": 6.0}), "out": (type: "output", inputs: {"base_color": "c", "alpha": "c.mask"})})"#;
    let p = compile(&patina_core::file::from_str(text, "alpha").unwrap()).unwrap();
    let plane = Settings { shape: Shape::Plane, pitch: 1.2, distance: 2.0, ..Default::default() };
    let opaque = coverage(&render_offscreen(&gpu, &p, &plane, SIZE).unwrap(), bg);
    let cut = coverage(
        &render_offscreen(&gpu, &p, &Settings { alpha: AlphaMode::Cutout, ..plane.clone() }, SIZE).unwrap(),
        bg,
    );
    assert!(cut < opaque * 0.7 && cut > opaque * 0.3, "cut-out keeps about half: {opaque} -> {cut}");
}

#[test]
fn parameter_edits_build_no_pipeline_and_a_failed_build_keeps_the_last_picture() {
    let Some(gpu) = gpu() else { return };
    let (mut graph, settings, mut preview, before) = marble_preview(&gpu);
    graph
        .nodes
        .get_mut("marble")
        .unwrap()
        .params
        .insert("frequency".into(), patina_core::graph::ParamValue::Float(7.0));
    preview.update(gpu.device(), gpu.queue(), &compile(&graph).unwrap(), &settings, SIZE).unwrap();
    let after = read_back(&gpu, &preview, SIZE).unwrap();
    assert_eq!(preview.pipelines_built, 1, "a parameter edit rebuilt the pipeline");
    assert_ne!(before, after, "the edit shows");

    // A structural change whose shader fails: the error comes back, the old picture stays.
    static BROKEN: patina_core::node::NodeDef =
        patina_core::node::NodeDef { wgsl: "return $out(vec3<f32>(1.0));", ..patina_core::nodes::constant::VALUE };
    let text = r#"(version: 1, nodes: {"v": (type: "value"), "out": (type: "output", inputs: {"height": "v"})})"#;
    let mut broken = compile(&patina_core::file::from_str(text, "broken").unwrap()).unwrap();
    let v = broken.index["v"];
    broken.nodes[v].def = &BROKEN;
    let err = preview.update(gpu.device(), gpu.queue(), &broken, &settings, SIZE).unwrap_err();
    assert!(err.to_string().contains("`v`"), "the error names the node: {err}");
    assert_eq!(read_back(&gpu, &preview, SIZE).unwrap(), after, "the last good picture is kept");
}

#[test]
fn a_user_obj_mesh_is_shown() {
    let Some(gpu) = gpu() else { return };
    let dir = std::env::temp_dir().join(format!("patina-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tetra.obj");
    std::fs::write(&path, "v 0 0 3\nv 3 0 -1\nv -2 2 -1\nv -2 -2 -1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n").unwrap();
    let user = patina_gpu::mesh::load_mesh(&path).unwrap();
    assert!(
        user.mesh.positions.iter().all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= 1.0 + 1e-5),
        "fitted"
    );
    let settings = Settings { user_mesh: Some(user), mapping: Mapping::Solid, ..Default::default() };
    let rgba = render_offscreen(&gpu, &program("marble"), &settings, SIZE).unwrap();
    let bg = settings.background.map(|c| (patina_core::bake::srgb_encode(c) * 255.0).round() as u8);
    assert!(coverage(&rgba, bg) > 0.05, "the tetrahedron is visible");
    let err = patina_gpu::mesh::load_mesh(&dir.join("missing.obj")).unwrap_err().to_string();
    assert!(err.contains("cannot read"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_structural_edit_builds_off_the_critical_path_while_the_old_picture_stays() {
    let Some(gpu) = gpu() else { return };
    let (mut graph, settings, mut preview, old) = marble_preview(&gpu);
    // Rewire: structure changes, so the WGSL does.
    graph
        .nodes
        .get_mut("out")
        .unwrap()
        .inputs
        .insert("base_color".into(), patina_core::graph::Source::port("marble", "veins"));
    let new = compile(&graph).unwrap();
    let first = preview.update_with(gpu.device(), gpu.queue(), &new, &settings, SIZE, false).unwrap();
    if !first {
        assert_eq!(read_back(&gpu, &preview, SIZE).unwrap(), old, "the old picture stays while building");
    }
    let start = std::time::Instant::now();
    while !preview.update_with(gpu.device(), gpu.queue(), &new, &settings, SIZE, false).unwrap() {
        assert!(start.elapsed().as_secs() < 120, "the build never finished");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert_ne!(read_back(&gpu, &preview, SIZE).unwrap(), old, "the new structure shows once built");
    assert_eq!(preview.pipelines_built, 2);
}

#[test]
fn buffer_images_reach_both_shader_stages() {
    let Some(gpu) = gpu() else { return };
    // The same checker straight, and through a cache (a buffer the GPU reads from the
    // atlas), with height displacing the vertices: the pictures agree; without the
    // cached image (nothing computed yet) the mesh is black and flat.
    let graph = |source: &str| {
        format!(
            r#"(version: 1, nodes: {{
                "c": (type: "checker", params: {{"scale": 4.0}}),
                "frozen": (type: "cache", params: {{"resolution": 256}}, inputs: {{"source": "c"}}),
                "out": (type: "output", inputs: {{"base_color": "{source}", "height": "{source}"}}),
            }})"#
        )
    };
    let straight = compile(&patina_core::file::from_str(&graph("c"), "straight").unwrap()).unwrap();
    let mut cached = compile(&patina_core::file::from_str(&graph("frozen"), "cached").unwrap()).unwrap();
    let settings = Settings { shape: Shape::Sphere, detail: 64, displacement: 0.1, ..Default::default() };
    let empty = render_offscreen(&gpu, &cached, &settings, SIZE).unwrap();
    cached
        .prepare_buffers(&patina_core::buffer::BufferEnv::new(&patina_core::buffer::BufferCache::new()), None)
        .unwrap();
    let (a, b) = (
        render_offscreen(&gpu, &straight, &settings, SIZE).unwrap(),
        render_offscreen(&gpu, &cached, &settings, SIZE).unwrap(),
    );
    let differing = |x: &[u8], y: &[u8]| {
        x.chunks(4).zip(y.chunks(4)).filter(|(p, q)| p.iter().zip(q.iter()).any(|(u, v)| u.abs_diff(*v) > 24)).count()
    };
    let n = (SIZE.0 * SIZE.1) as usize;
    // Bilinear reads soften the squares' edges by a texel: only a thin set of pixels moves.
    assert!(differing(&a, &b) < n / 20, "cached vs straight: {} of {n} pixels differ", differing(&a, &b));
    assert!(differing(&empty, &b) > n / 10, "the images make a difference");
    let bg = settings.background.map(|c| (patina_core::bake::srgb_encode(c) * 255.0).round() as u8);
    assert!(coverage(&b, bg) > coverage(&empty, bg), "displacement reads the buffer in the vertex stage");
}

/// The share of pixels of `a` and `b` that differ by more than `levels` in some channel.
fn share_differing(a: &[u8], b: &[u8], levels: u8) -> f32 {
    let n =
        a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > levels)).count();
    n as f32 / (a.len() / 4) as f32
}

#[test]
fn the_baked_preview_looks_like_the_per_fragment_one_and_builds_one_pipeline_per_mapping() {
    use patina_gpu::preview3d::{bake_domain, baked_module, can_bake, render_baked_offscreen, Evaluation};
    let Some(gpu) = gpu() else { return };
    for mapping in Mapping::ALL {
        baked_module(mapping).validate().unwrap_or_else(|e| panic!("the baked module under {mapping:?}: {e:?}"));
    }
    let mut preview = Preview3d::new();
    for (k, (name, mapping)) in
        [("marble", Mapping::MeshUv), ("wood", Mapping::Spherical), ("marble", Mapping::Triplanar)]
            .into_iter()
            .enumerate()
    {
        // Flat normals on both sides: per fragment the normal comes from the view's
        // strength in object space, baked from the output node's over uv.
        let text = std::fs::read_to_string(common::root().join(format!("graphs/{name}.ron"))).unwrap();
        let flat = zero_strength(&text);
        let p = compile(&patina_core::file::from_str(&flat, name).unwrap()).unwrap();
        assert!(can_bake(&p, mapping));
        let settings = Settings { mapping, normal_strength: 0.0, ..Settings::default() };
        let exact = render_offscreen(&gpu, &p, &settings, SIZE).unwrap();
        let domain = bake_domain(mapping);
        let side = (512.0 * domain[2]) as u32;
        let maps = patina_core::bake::material_maps(&p, side, side, domain, &|| false).unwrap();
        let baked_settings = Settings { evaluation: Evaluation::Baked, ..settings.clone() };
        let baked = render_baked_offscreen(&gpu, &maps, &baked_settings, SIZE).unwrap();
        if let Some(dir) = std::env::var_os("PATINA_DUMP") {
            for (what, rgba) in [("exact", &exact), ("baked", &baked)] {
                let image = image::RgbaImage::from_raw(SIZE.0, SIZE.1, rgba.clone()).unwrap();
                image.save(std::path::Path::new(&dir).join(format!("{name}_{mapping:?}_{what}.png"))).unwrap();
            }
        }
        let off = share_differing(&exact, &baked, 12);
        assert!(off < 0.02, "{name} {mapping:?}: {:.1} % of pixels differ by more than 12 levels", off * 100.0);
        // Another mapping is another pipeline (the mapping is a constant of the baked
        // module); another graph is another upload, not another pipeline.
        for id in [1, 2] {
            preview.update_baked(gpu.device(), gpu.queue(), &maps, 10 * k + id, &baked_settings, SIZE, true).unwrap();
            assert_eq!(preview.pipelines_built, k + 1);
        }
    }
    assert!(!can_bake(&program("marble"), Mapping::Solid));
    let reads_normal = compile(
        &patina_core::file::from_str(
            r#"(version: 2, nodes: {"n": (type: "normal"), "out": (type: "output", inputs: {"base_color": "n"})})"#,
            "t",
        )
        .unwrap(),
    )
    .unwrap();
    assert!(!can_bake(&reads_normal, Mapping::MeshUv));
}

/// `text` with every `normal_strength` set to 0.
fn zero_strength(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("\"normal_strength\": ") {
        let after = &rest[i + 19..];
        let end = after.find([',', '}']).unwrap();
        out.push_str(&rest[..i + 19]);
        out.push_str("0.0");
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn baked_normals_show_the_relief() {
    use patina_gpu::preview3d::{bake_domain, render_baked_offscreen, Evaluation};
    let Some(gpu) = gpu() else { return };
    let text = std::fs::read_to_string(common::root().join("graphs/brick_wall.ron")).unwrap();
    let settings = Settings { evaluation: Evaluation::Baked, ..Settings::default() };
    let render = |text: &str| {
        let graph = patina_core::file::from_str(text, "t").unwrap();
        let cx = patina_core::subgraph::Context::default();
        let mut p = patina_core::compile::compile_in(&graph, &cx).unwrap();
        let cache = patina_core::buffer::BufferCache::new();
        p.prepare_buffers(&patina_core::buffer::BufferEnv::new(&cache), None).unwrap();
        let maps = patina_core::bake::material_maps(&p, 256, 256, bake_domain(settings.mapping), &|| false).unwrap();
        render_baked_offscreen(&gpu, &maps, &settings, SIZE).unwrap()
    };
    let (bumpy, flat) = (render(&text), render(&zero_strength(&text)));
    let off = share_differing(&bumpy, &flat, 12);
    assert!(off > 0.05, "the bricks' relief changes {:.1} % of the pixels", off * 100.0);
}

/// Closed shapes are drawn with their back faces culled (a software adapter would shade
/// them, then paint over them), and shapes that never cover themselves without the depth
/// test: the same picture as the same mesh drawn whole and depth tested.
#[test]
fn culling_back_faces_and_skipping_the_depth_test_change_no_pixel() {
    use patina_gpu::preview3d::{bake_domain, render_baked_offscreen, Evaluation, UserMesh};
    let Some(gpu) = gpu() else { return };
    let p = program("marble");
    let maps = patina_core::bake::material_maps(&p, 128, 128, bake_domain(Mapping::MeshUv), &|| false).unwrap();
    // A user's mesh is drawn whole and depth tested: the sphere, the cube and the plane
    // are drawn without the depth test, the torus with it.
    for shape in [Shape::Sphere, Shape::Cube, Shape::Torus, Shape::Plane] {
        assert_eq!(shape.closed(), shape != Shape::Plane);
        assert_eq!(shape.covers_itself(), shape == Shape::Torus);
        let settings = Settings { shape, detail: 32, evaluation: Evaluation::Baked, ..Settings::default() };
        let culled = render_baked_offscreen(&gpu, &maps, &settings, SIZE).unwrap();
        let user = UserMesh { name: "same".into(), mesh: std::sync::Arc::new(shape.mesh(32)) };
        let whole = Settings { user_mesh: Some(user), ..settings };
        let drawn_whole = render_baked_offscreen(&gpu, &maps, &whole, SIZE).unwrap();
        assert!(share_differing(&culled, &drawn_whole, 0) < 0.001, "{shape:?}");
        assert!(coverage(&culled, [0, 0, 0]) > 0.05);
    }
    assert!(!Shape::Cylinder.closed() && Shape::Cylinder.covers_itself());
}

/// Without displacement the drawn tessellation follows the outline's size on screen
/// (never above the chosen detail); with it, the chosen detail is drawn.
#[test]
fn the_drawn_detail_follows_the_outline_unless_displacing() {
    use patina_gpu::preview3d::drawn_detail;
    let s = Settings::default();
    assert_eq!(drawn_detail(&s, (1280, 800)), 64, "a 360-pixel sphere needs 60 segments");
    assert_eq!(drawn_detail(&s, (200, 150)), 32);
    assert_eq!(drawn_detail(&s, (4000, 2400)), 128, "never above the chosen detail");
    let near = Settings { distance: 1.3, ..s.clone() };
    assert_eq!(drawn_detail(&near, (4000, 2400)), 128);
    let displaced = Settings { displacement: 0.1, detail: 200, ..s.clone() };
    assert_eq!(drawn_detail(&displaced, (200, 150)), 200);
    let inside = Settings { distance: 0.5, detail: 40, ..s };
    assert_eq!(drawn_detail(&inside, (200, 150)), 40);
}

#[test]
fn per_fragment_mesh_uv_normals_show_the_relief() {
    // Mesh uv reads the graph at the surface's uv: the normal's taps must step in uv, or
    // all five read one texel and the surface shades flat.
    let Some(gpu) = gpu() else { return };
    let p = program("marble");
    let render = |strength: f32| {
        let settings = Settings { mapping: Mapping::MeshUv, normal_strength: strength, ..Settings::default() };
        render_offscreen(&gpu, &p, &settings, SIZE).unwrap()
    };
    let (bumpy, flat) = (render(1.0), render(0.0));
    let off = share_differing(&bumpy, &flat, 12);
    assert!(off > 0.05, "the marble's relief changes {:.1} % of the pixels", off * 100.0);
}
