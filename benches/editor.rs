//! The editor's frame while panning a 300-node graph (`graphs/stress/library_300.ron`) at
//! 1440 x 900, on this machine's adapter (lavapipe without a GPU):
//! `XDG_RUNTIME_DIR=/tmp/xdg cargo bench --bench editor`.
//!
//! A frame is what eframe does for one repaint: the editor's UI (egui's layout and our
//! canvas), the tessellation into triangles, and egui's render pass drawn and waited for.
//! Each phase is timed on its own, with the triangle count, so that a change shows where it
//! went. The previews come first (from the editor's worker), so every node shows its
//! thumbnail as a user would see it. Two views: the whole graph framed (as it opens), and
//! 100 %; then the 3D view shown in the side panel and orbited (its own draw included).
//! Before those, how long a parameter edit takes to every preview redrawn.
//! `PATINA_BENCH_FRAMES=N` sets the number of frames; `PATINA_BENCH_SHAPES=1` also draws
//! each kind of shape alone (text, rectangles, images, ...), to see where a frame goes.
//!
//! The "egui frame" (UI and tessellation) is what the editor's status bar shows; the render
//! is the adapter's (on lavapipe, the CPU's) and overlaps the next frame's UI.

use egui::{Pos2, Rect, Vec2};
use patina::editor::Editor;
use std::time::{Duration, Instant};

const SIZE: Vec2 = Vec2::new(1440.0, 900.0);

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A frame's phases in milliseconds, and its triangles.
struct Timing {
    ui: f64,
    tessellate: f64,
    render: f64,
    jobs: usize,
    triangles: usize,
}

/// The egui renderer and a target of the window's size.
struct Target {
    state: eframe::egui_wgpu::RenderState,
    view: wgpu::TextureView,
}

impl Target {
    fn new() -> Target {
        let state = egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            eframe::egui_wgpu::RendererOptions::default(),
        );
        let texture = state.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("window"),
            size: wgpu::Extent3d { width: SIZE.x as u32, height: SIZE.y as u32, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: state.target_format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Target { state, view }
    }

    /// Uploads `delta`'s textures (the thumbnails, the font atlas) before a frame.
    fn textures(&self, delta: &egui::TexturesDelta) {
        let mut renderer = self.state.renderer.write();
        for (id, images) in &delta.set {
            for image in images {
                renderer.update_texture(&self.state.device, &self.state.queue, *id, image);
            }
        }
        for id in &delta.free {
            renderer.free_texture(id);
        }
    }

    /// egui's render pass over `jobs`, submitted and waited for.
    fn draw(&self, jobs: &[egui::ClippedPrimitive]) {
        let (device, queue) = (&self.state.device, &self.state.queue);
        let screen = eframe::egui_wgpu::ScreenDescriptor {
            size_in_pixels: [SIZE.x as u32, SIZE.y as u32],
            pixels_per_point: 1.0,
        };
        let mut renderer = self.state.renderer.write();
        let mut encoder = device.create_command_encoder(&Default::default());
        let user = renderer.update_buffers(device, queue, &mut encoder, jobs, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &self.view,
                        resolve_target: None,
                        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear()), store: wgpu::StoreOp::Store },
                        depth_slice: None,
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            renderer.render(&mut pass, jobs, &screen);
        }
        queue.submit(user.into_iter().chain([encoder.finish()]));
        device.poll(wgpu::PollType::wait_indefinitely()).expect("the adapter finishes the frame");
    }
}

/// The application's clear colour, the canvas's.
fn clear() -> wgpu::Color {
    let [r, g, b, a] = patina::editor::canvas::BACKGROUND.to_normalized_gamma_f32().map(f64::from);
    wgpu::Color { r, g, b, a }
}

fn input(time: f64) -> egui::RawInput {
    egui::RawInput { screen_rect: Some(Rect::from_min_size(Pos2::ZERO, SIZE)), time: Some(time), ..Default::default() }
}

/// One frame: UI, tessellation and render, each timed.
fn frame(ctx: &egui::Context, editor: &mut Editor, target: &Target, time: f64) -> Timing {
    let t = Instant::now();
    let output = ctx.run_ui(input(time), |ui| editor.ui(ui));
    let ui = t.elapsed().as_secs_f64() * 1e3;
    target.textures(&output.textures_delta);
    let t = Instant::now();
    let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
    let tessellate = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    target.draw(&jobs);
    let render = t.elapsed().as_secs_f64() * 1e3;
    Timing { ui, tessellate, render, jobs: jobs.len(), triangles: triangles(&jobs) }
}

/// The kind of a shape, for `PATINA_BENCH_SHAPES`.
fn kind(shape: &egui::Shape) -> &'static str {
    match shape {
        egui::Shape::Text(_) => "text",
        egui::Shape::Rect(_) => "rectangles",
        egui::Shape::Circle(_) => "circles",
        egui::Shape::Mesh(_) => "images",
        egui::Shape::Path(_) | egui::Shape::CubicBezier(_) => "wires and paths",
        _ => "other",
    }
}

/// Each kind of shape of one frame drawn alone: how many, their draw calls and triangles,
/// and the best of three renders.
fn shapes(ctx: &egui::Context, editor: &mut Editor, target: &Target, time: f64) {
    let output = ctx.run_ui(input(time), |ui| editor.ui(ui));
    target.textures(&output.textures_delta);
    for k in ["text", "rectangles", "circles", "images", "wires and paths", "other"] {
        let alone: Vec<_> = output.shapes.iter().filter(|c| kind(&c.shape) == k).cloned().collect();
        let count = alone.len();
        let jobs = ctx.tessellate(alone, output.pixels_per_point);
        let best = (0..3)
            .map(|_| {
                let t = Instant::now();
                target.draw(&jobs);
                t.elapsed().as_secs_f64() * 1e3
            })
            .fold(f64::INFINITY, f64::min);
        println!("    {k}: {count} shapes, {} draw calls, {} triangles, {best:.1} ms", jobs.len(), triangles(&jobs));
    }
}

fn triangles(jobs: &[egui::ClippedPrimitive]) -> usize {
    jobs.iter()
        .map(|j| match &j.primitive {
            egui::epaint::Primitive::Mesh(m) => m.indices.len() / 3,
            egui::epaint::Primitive::Callback(_) => 0,
        })
        .sum()
}

/// Pans `frames` frames at `zoom` (`None`: the whole graph framed, as it opens) and prints
/// the medians.
fn pan(ctx: &egui::Context, editor: &mut Editor, target: &Target, zoom: Option<f32>, start: Instant) {
    if let Some(zoom) = zoom {
        editor.canvas.transform = egui::emath::TSTransform::new(Vec2::new(-300.0, -200.0), zoom);
    }
    let time = || start.elapsed().as_secs_f64();
    for _ in 0..3 {
        frame(ctx, editor, target, time());
    }
    let frames = frames();
    let mut timings = Vec::new();
    for _ in 0..frames {
        // Panning as a middle-button drag does: the view moves, nothing else changes.
        editor.canvas.transform.translation += Vec2::new(2.0, 1.0);
        timings.push(frame(ctx, editor, target, time()));
    }
    let of = |f: fn(&Timing) -> f64| median(timings.iter().map(f).collect());
    let (ui, tessellate, render) = (of(|t| t.ui), of(|t| t.tessellate), of(|t| t.render));
    let (jobs, tris) = timings.last().map_or((0, 0), |t| (t.jobs, t.triangles));
    println!("  zoom {:.0} %, median of {frames} frames:", editor.canvas.transform.scaling * 100.0);
    println!("    ui {ui:.1} ms + tessellation {tessellate:.1} ms = egui frame {:.1} ms", ui + tessellate);
    println!("    render {render:.1} ms ({jobs} draw calls, {tris} triangles)");
    println!("    whole frame {:.1} ms", of(|t| t.ui + t.tessellate + t.render));
    if std::env::var_os("PATINA_BENCH_SHAPES").is_some() {
        shapes(ctx, editor, target, time());
    }
}

/// Shows the 3D view (baked maps on a software adapter, as the application does) and
/// orbits it: the preview's own draw and egui's pass, each frame.
fn orbit(ctx: &egui::Context, editor: &mut Editor, target: &Target, start: Instant) {
    use patina::editor::view3d;
    view3d::install(&target.state);
    let software = view3d::is_software(&target.state);
    let mut view = view3d::View3d { software, ..Default::default() };
    if software {
        view.settings.evaluation = patina::preview3d::Evaluation::Baked;
    }
    editor.view3d = Some(view);
    editor.show_3d = true;
    let time = || start.elapsed().as_secs_f64();
    let ready = |e: &Editor| {
        e.view3d.as_ref().is_some_and(|v| {
            v.baked.ready.lock().is_ok_and(|r| r.is_some()) && !v.building.load(std::sync::atomic::Ordering::Relaxed)
        })
    };
    while !ready(editor) {
        frame(ctx, editor, target, time());
        std::thread::sleep(Duration::from_millis(20));
        assert!(start.elapsed() < Duration::from_secs(600), "the 3D view never drew");
    }
    for _ in 0..3 {
        frame(ctx, editor, target, time());
    }
    let mut timings = Vec::new();
    for _ in 0..frames() {
        if let Some(v) = editor.view3d.as_mut() {
            v.settings.yaw += 0.05;
        }
        timings.push(frame(ctx, editor, target, time()));
    }
    let of = |f: fn(&Timing) -> f64| median(timings.iter().map(f).collect());
    println!(
        "  orbiting the 3D view ({}), median of {} frames:",
        if software { "baked" } else { "per fragment" },
        frames()
    );
    println!(
        "    egui frame {:.1} ms, render with the 3D view {:.1} ms",
        of(|t| t.ui + t.tessellate),
        of(|t| t.render)
    );
    println!("    whole frame {:.1} ms", of(|t| t.ui + t.tessellate + t.render));
}

/// A parameter edit to the new previews, as a user waits for it: the seed of the instance
/// the output shows changed (its thumbnail, the mix it feeds, the output's and the side
/// panel's previews redrawn), frames run as the worker wakes them, until every preview is
/// in. Five edits, each to a seed not seen before (no cache hit); their median and worst.
fn refresh(ctx: &egui::Context, editor: &mut Editor, target: &Target, start: Instant) {
    let time = || start.elapsed().as_secs_f64();
    let mut waits = Vec::new();
    for seed in 1000..1005 {
        let node = editor.graph.nodes.get_mut("brick_wall_0").expect("the stress graph's first instance");
        node.params.insert("seed".into(), patina::graph::ParamValue::Int(seed));
        let t = Instant::now();
        frame(ctx, editor, target, time());
        while !editor.previews_ready() {
            std::thread::sleep(Duration::from_millis(2));
            frame(ctx, editor, target, time());
            assert!(t.elapsed() < Duration::from_secs(120), "the previews never finished");
        }
        waits.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let worst = waits.iter().copied().fold(0.0, f64::max);
    println!("  a parameter edit to every preview redrawn: median {:.0} ms, worst {worst:.0} ms", median(waits));
}

/// Frames to time: `PATINA_BENCH_FRAMES`, else 30.
fn frames() -> usize {
    std::env::var("PATINA_BENCH_FRAMES").ok().and_then(|n| n.parse().ok()).unwrap_or(30)
}

fn main() {
    // Recent files and settings go to a folder of this run's own, never the user's.
    let config = std::env::temp_dir().join(format!("patina-editor-bench-{}", std::process::id()));
    std::fs::create_dir_all(&config).expect("a temporary folder");
    std::env::set_var("PATINA_CONFIG_DIR", &config);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/stress/library_300.ron");
    let mut editor = Editor::open_or_empty(&path);
    editor.show_timings = false;
    // As the application: the window is cleared to the canvas's colour, which is then not
    // painted again.
    editor.cleared_to_background = true;
    let ctx = egui::Context::default();
    let target = Target::new();
    let start = Instant::now();
    // Frames until every thumbnail is in (the worker computes them).
    while !editor.previews_ready() {
        frame(&ctx, &mut editor, &target, start.elapsed().as_secs_f64());
        std::thread::sleep(Duration::from_millis(20));
        assert!(start.elapsed() < Duration::from_secs(300), "the previews never finished");
    }
    let adapter = target.state.adapter.get_info().name;
    println!("editor, 300 nodes panning in a {} x {} window ({adapter}):", SIZE.x, SIZE.y);
    println!("  every preview of the opened graph: {:.1} s", start.elapsed().as_secs_f64());
    refresh(&ctx, &mut editor, &target, start);
    pan(&ctx, &mut editor, &target, None, start);
    pan(&ctx, &mut editor, &target, Some(1.0), start);
    orbit(&ctx, &mut editor, &target, start);
    let _ = std::fs::remove_dir_all(&config);
}
