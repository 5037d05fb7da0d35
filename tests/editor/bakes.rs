//! Bakes and previews: the bake dialog, buffer nodes, sleeping when idle, costs, GPU thumbnails, cancellation.

use crate::*;

/// A saved copy of the wood graph in a fresh folder `patina-NAME-PID`, opened in the
/// editor with the bake dialog open and its size set to `size`.
fn bake_dialog_on_saved_wood(name: &str, size: f64) -> (std::path::PathBuf, Harness<'static, Editor>) {
    let dir = std::env::temp_dir().join(format!("patina-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let graph_path = dir.join("wood.ron");
    std::fs::write(&graph_path, patina::editor::DEFAULT_GRAPH).expect("a temporary graph");
    let mut h = harness(Editor::open_or_empty(&graph_path), false);
    steps(&mut h, 3);
    h.get_by_label("File").click();
    steps(&mut h, 2);
    h.get_by_label("Bake…").click();
    steps(&mut h, 2);
    h.get_by_role(egui::accesskit::Role::SpinButton).set_value_accesskit(size);
    steps(&mut h, 2);
    (dir, h)
}

/// Steps until the bake dialog says what it wrote (or gives up after two minutes).
fn wait_for_bake(h: &mut Harness<'static, Editor>) {
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    while std::time::Instant::now() < deadline {
        h.step();
        if h.query_by_label_contains("Wrote").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(h.query_by_label_contains("Wrote").is_some(), "the bake did not finish: {:?}", h.state().bake_message());
}

#[test]
fn the_bake_dialog_bakes_off_the_ui_thread_with_the_same_code_as_the_cli() {
    isolate();
    // A saved graph: the dialog's folder is the graph's own.
    let (dir, mut h) = bake_dialog_on_saved_wood("bake-dialog", 40.0);
    assert!(h.query_by_role(egui::accesskit::Role::TextInput).is_some());
    assert_eq!(h.state().bake_folder(), dir.display().to_string());
    // A folder that does not exist: said in red before any work, and offered to create.
    let out = dir.join("textures/wood");
    h.get_by_role(egui::accesskit::Role::TextInput).focus();
    h.step();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.get_by_role(egui::accesskit::Role::TextInput).type_text(out.to_str().unwrap());
    steps(&mut h, 2);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("does not exist").is_some(), "{:?}", h.state().bake_message());
    assert!(!out.exists());
    h.get_by_label("Create the folder and bake").click();
    wait_for_bake(&mut h);
    let png = image::open(out.join("wood.png")).unwrap();
    assert_eq!((png.width(), png.height()), (40, 40));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bake_dialog_says_the_buffers_size_and_refuses_one_over_the_memory_limit() {
    isolate();
    let dir = std::env::temp_dir().join(format!("patina-bake-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let graph_path = dir.join("disc.ron");
    std::fs::write(
        &graph_path,
        r#"(version: 2, nodes: {
            "disc": (type: "shape", params: {"softness": 0.0}),
            "bevel": (type: "bevel", inputs: {"mask": "disc"}),
            "out": (type: "output", inputs: {"height": "bevel"}),
        })"#,
    )
    .unwrap();
    let mut h = harness(Editor::open_or_empty(&graph_path), false);
    // 100 MB: a 2048 bevel fits (16 MB kept, 84 MB at the peak), a 4096 one does not.
    h.state_mut().bake_memory_limit = Some(100_000_000);
    steps(&mut h, 3);
    h.get_by_label("File").click();
    steps(&mut h, 2);
    h.get_by_label("Bake…").click();
    steps(&mut h, 2);
    h.get_by_role(egui::accesskit::Role::SpinButton).set_value_accesskit(2048.0);
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("computed at 2048 px, 84 MB of memory").is_some());
    // The predicted time, as `patina check --size 2048` says it, counted again at 4096.
    let threads = rayon::current_num_threads();
    let program = patina::compile::compile(&patina::file::load(&graph_path).unwrap()).unwrap();
    for size in [2048, 4096] {
        if size == 4096 {
            h.get_by_role(egui::accesskit::Role::SpinButton).set_value_accesskit(4096.0);
            steps(&mut h, 2);
        }
        let seconds = patina::cost::time::estimate(&program, size, size, false).on(threads);
        let time = format!(
            "about {} on {threads} thread(s) (predicted); most of it computing the image of `bevel`",
            patina::cost::time::duration(seconds)
        );
        assert!(h.query_by_label_contains(&time).is_some(), "at {size}: {time}");
    }
    assert!(h.query_by_label_contains("too large: the buffer nodes need 336 MB").is_some());
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    steps(&mut h, 2);
    let said = h.state().bake_message().to_string();
    assert!(said.starts_with("Not baked: the buffer nodes need 336 MB"), "{said}");
    assert!(said.contains("`bevel` (bevel, 4096 x 4096 texels"), "{said}");
    assert!(!dir.join("disc.png").exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bake_dialog_exports_with_a_preset() {
    isolate();
    let (dir, mut h) = bake_dialog_on_saved_wood("bake-preset", 24.0);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Preset").click();
    steps(&mut h, 2);
    h.get_by_label("gltf").click();
    steps(&mut h, 2);
    // The preset's files are listed instead of the channels.
    assert!(h.query_by_label_contains("wood_orm.png  [occlusion, roughness, metallic]").is_some());
    assert!(h.query_by_label("base_color").is_none());
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    wait_for_bake(&mut h);
    let orm = image::open(dir.join("wood_orm.png")).unwrap();
    assert_eq!((orm.width(), orm.height()), (24, 24));
    assert!(dir.join("wood.gltf").is_file() && dir.join("wood.bin").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bake_dialog_exports_a_materialx_material_with_the_chosen_shader() {
    isolate();
    let (dir, mut h) = bake_dialog_on_saved_wood("bake-materialx", 16.0);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Preset").click();
    steps(&mut h, 2);
    h.get_by_label("materialx").click();
    steps(&mut h, 2);
    assert!(h.query_by_label_contains("wood.mtlx  (a MaterialX material using them)").is_some());
    h.get_by_label("open_pbr_surface").click();
    steps(&mut h, 2);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Bake").click();
    wait_for_bake(&mut h);
    let text = std::fs::read_to_string(dir.join("wood.mtlx")).unwrap();
    assert!(text.contains("<open_pbr_surface name=\"SR_wood\""), "{text}");
    assert!(dir.join("wood_normal.png").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn buffer_nodes_compute_off_the_ui_thread_with_progress_and_errors_on_the_node() {
    isolate();
    let text = r#"(version: 1, nodes: {
        "rd": (type: "reaction_diffusion", params: {"preset": "spots", "resolution": 128, "iterations": 30000}),
        "tiles": (type: "checker", params: {"scale": 4.0}),
        "out": (type: "output", inputs: {"height": "rd.b", "base_color": "tiles"}),
    })"#;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs");
    let graph = patina::file::from_str(text, "rd").unwrap();
    let mut h = harness(Editor::new(graph, Some(dir.join("untitled.ron"))), false);
    h.state_mut().show_timings = false;
    // Frames keep coming while the simulation runs, and the status bar says what runs.
    step_until(&mut h, "progress on the reaction-diffusion", |e| {
        e.buffer_progress().is_some_and(|(node, f)| node == "rd" && *f > 0.0)
    });
    h.get_by_label_contains("computing `rd`");
    step_until(&mut h, "the reaction-diffusion to finish", Editor::previews_ready);
    assert!(h.state().buffer_progress().is_none());
    assert_eq!(h.state().buffer_cache().computed(), 1);

    // Editing a node outside its upstream recomputes nothing.
    h.state_mut()
        .graph
        .nodes
        .get_mut("tiles")
        .unwrap()
        .params
        .insert("scale".into(), patina::graph::ParamValue::Float(6.0));
    step_until(&mut h, "the previews after an unrelated edit", Editor::previews_ready);
    assert_eq!(h.state().buffer_cache().computed(), 1, "the simulation was not rerun");

    // A quilt whose example image is missing: the error is on the node, the rest still renders.
    let mut quilt = edit::new_node(patina::nodes::find("quilt").unwrap());
    quilt.params.insert("example".into(), patina::graph::ParamValue::Text("images/missing.png".into()));
    h.state_mut().graph.nodes.insert("synth".into(), quilt);
    step_until(&mut h, "the quilt's error", |e| e.buffer_errors.iter().any(|d| d.node.as_deref() == Some("synth")));
    let message = &h.state().buffer_errors[0].message;
    assert!(message.contains("images/missing.png"), "{message}");
    step_until(&mut h, "previews with the failed node", Editor::previews_ready);
}

/// What the last frame asked for: `None` if no repaint at all, else the delay and causes.
fn repaint_request(h: &Harness<'static, Editor>) -> Option<String> {
    let delay = h.output().viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay);
    match delay {
        None | Some(Duration::MAX) => None,
        Some(d) => Some(format!("in {d:?}, because of {:?}", h.ctx.repaint_causes())),
    }
}

/// Steps until a frame requests no repaint (the worker's last results wake it a frame or
/// two after they arrive), then checks that the next frames stay asleep too.
fn check_settles_and_sleeps(h: &mut Harness<'static, Editor>, what: &str) {
    let mut settled = false;
    for _ in 0..600 {
        h.step();
        if repaint_request(h).is_none() {
            settled = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(settled, "{what}: never stops repainting: {:?}", repaint_request(h));
    for _ in 0..20 {
        std::thread::sleep(Duration::from_millis(20));
        h.step();
        assert_eq!(repaint_request(h), None, "{what}: a settled editor asks for a repaint");
    }
}

#[test]
fn a_settled_editor_sleeps_with_either_preview_tab() {
    isolate();
    // The 2D tab: thumbnails and the preview arrive, then nothing is redrawn without input.
    let mut h = harness(Editor::with_default_graph(), false);
    step_until(&mut h, "the first previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "2D");
    // An edit wakes it, its results arrive, and it sleeps again.
    let rings = h.state_mut().graph.nodes.get_mut("rings").unwrap();
    rings.params.insert("frequency".into(), patina::graph::ParamValue::Float(12.0));
    h.step();
    step_until(&mut h, "the edit's previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "2D after an edit");

    // The 3D tab, drawn by the editor's own wgpu renderer into the harness's frames.
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    patina::editor::view3d::install(&render_state);
    let mut editor = Editor::with_default_graph();
    editor.view3d = Some(patina::editor::view3d::View3d::default());
    editor.show_3d = true;
    let mut h = Harness::builder()
        .with_size(Vec2::new(1400.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .with_render_every_step(true)
        .build_ui_state(|ui, e: &mut Editor| e.ui(ui), editor);
    step_until(&mut h, "the first previews", Editor::previews_ready);
    check_settles_and_sleeps(&mut h, "3D");
}

#[test]
fn an_expensive_graph_shows_its_cost_on_the_node_and_in_the_status_bar() {
    isolate();
    // Five 8-octave fBm, each summing the one before it: the fourth passes the limit.
    let mut text = String::from(r#"(version: 1, nodes: { "f1": (type: "fbm", params: {"octaves": 8}),"#);
    for k in 2..=5 {
        text += &format!(r#""f{k}": (type: "fbm", params: {{"octaves": 8}}, inputs: {{"source": "f{}"}}),"#, k - 1);
    }
    text += r#""out": (type: "output", inputs: {"height": "f5"}) })"#;
    let graph = patina::file::from_str(&text, "nested").unwrap();
    let mut h = harness(Editor::new(graph, None), false);
    h.state_mut().show_timings = false;
    steps(&mut h, 3);
    let error = h.state().diagnostics.iter().find(|d| d.node.as_deref() == Some("f4")).expect("an error on f4");
    assert!(error.message.contains("4,681 kernel evaluations"), "{}", error.message);
    // Select the node: the status bar says what one pixel of it costs.
    h.state_mut().canvas.selection = BTreeSet::from(["f3".to_string()]);
    steps(&mut h, 2);
    assert!(h.query_by_label("`f3`: 585 evaluations per pixel").is_some(), "the status bar shows no cost");
}

#[test]
fn editor_thumbnails_on_the_gpu_match_the_cpu_ones() {
    isolate();
    use patina::editor::render::{render_node, Device, Renderer};
    if gpu().is_none() {
        return;
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/warped_fbm.ron");
    let graph = patina::file::load(&path).unwrap();
    let program = patina::compile::compile(&graph).unwrap();
    let mut renderer = Renderer::on(Device::Gpu);
    let generation = renderer.request(&graph, None, 32, None);
    let mut got = std::collections::BTreeMap::new();
    let start = std::time::Instant::now();
    while got.len() < program.nodes.len() {
        assert!(start.elapsed().as_secs() < 120, "thumbnails did not arrive");
        for r in renderer.poll() {
            if let (Some(id), true) = (r.node, r.generation == generation) {
                got.insert(id, r.rgba);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    // The GPU path itself (the renderer falls back to the CPU on a GPU failure).
    let mut pipelines = std::collections::HashMap::new();
    for (i, node) in program.nodes.iter().enumerate() {
        let cpu = render_node(&program, i, 32, &|| false).unwrap();
        let direct = patina::editor::render::render_node_gpu(gpu().unwrap(), &mut pipelines, &program, i, 32)
            .unwrap_or_else(|| panic!("the GPU thumbnail of `{}` failed", node.id));
        for (what, img) in [("renderer", &got[&node.id]), ("direct", &direct)] {
            let worst = cpu.iter().zip(img).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
            assert!(worst <= 1, "{what} thumbnail of `{}` differs by {worst} levels", node.id);
        }
    }
    // A parameter edit reuses every pipeline: same sources, new parameter buffer only.
    let built = pipelines.len();
    let mut edited = graph.clone();
    edited.nodes.get_mut("fbm").unwrap().params.insert("wavelength".into(), patina::graph::ParamValue::Float(0.17));
    let edited = patina::compile::compile(&edited).unwrap();
    let i = edited.index["fbm"];
    let after = patina::editor::render::render_node_gpu(gpu().unwrap(), &mut pipelines, &edited, i, 32).unwrap();
    assert_eq!(pipelines.len(), built, "a parameter edit built a new pipeline");
    assert_ne!(after, render_node(&program, i, 32, &|| false).unwrap(), "the edit shows");
}

#[test]
fn bakes_and_previews_ask_to_cancel_before_every_batch() {
    isolate();
    use patina::bake::{bake, Channel};
    use std::sync::atomic::{AtomicUsize, Ordering};
    // A cancellation check per batch of points (at most 1024 of them in a bake, 256 in a
    // preview), not per band of rows, so that whatever a graph costs, a newer edit stops
    // the preview within one batch.
    let text = r#"(version: 1, nodes: {
        "f1": (type: "fbm", params: {"octaves": 8}),
        "f2": (type: "fbm", params: {"octaves": 8}, inputs: {"source": "f1"}),
        "out": (type: "output", inputs: {"height": "f2"}),
    })"#;
    let p = patina::compile::compile(&patina::file::from_str(text, "two").unwrap()).unwrap();
    let calls = AtomicUsize::new(0);
    let count = || {
        calls.fetch_add(1, Ordering::Relaxed);
        false
    };
    // 2500 pixels a row: three batches per row.
    bake(&p, 2500, 5, &[Channel::Height], &|_, _| {}, &count).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 5 * 3);
    calls.store(0, Ordering::Relaxed);
    let image = patina::editor::render::render_node(&p, p.index["f2"], 300, &count).unwrap();
    assert_eq!(image.len(), 300 * 300 * 4);
    assert_eq!(calls.load(Ordering::Relaxed), 300 * 2);
    // And once it says stop, nothing comes back.
    let stop = AtomicUsize::new(0);
    let after_ten = || stop.fetch_add(1, Ordering::Relaxed) >= 10;
    assert!(bake(&p, 600, 64, &[Channel::Height], &|_, _| {}, &after_ten).is_err());
    assert!(patina::editor::render::render_node(&p, 0, 300, &after_ten).is_none());
}
