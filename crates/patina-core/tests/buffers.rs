//! Buffer nodes: the mechanism (sampling, caching, errors, thread independence) and the
//! stated properties of reaction-diffusion, quilting, blur, Sobel and the weathering nodes.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use patina_core::buffer::{BufferCache, BufferEnv, BufferImage, PrepareError};
use patina_core::compile::{compile, Program};
use patina_core::file::from_str;
use patina_core::nodes::quilt::{quilt, Example, Quilting};
use patina_core::nodes::reaction_diffusion::GrayScott;
use patina_core::value::Batch;

/// Compiles `text` and computes its buffers through `cache` (relative paths from `graphs/`).
fn prepared(text: &str, cache: &BufferCache) -> Result<Program, PrepareError> {
    let mut p = compile(&from_str(text, "test").unwrap()).unwrap();
    let dir = common::root().join("graphs");
    p.prepare_buffers(&BufferEnv::new(cache).with_base_dir(Some(&dir)), None)?;
    Ok(p)
}

fn image<'p>(p: &'p Program, id: &str) -> &'p BufferImage {
    p.buffers[p.index[id]].as_deref().unwrap_or_else(|| panic!("`{id}` has an image"))
}

#[test]
fn gray_scott_step_matches_a_hand_computed_step() {
    // A 4 x 4 periodic grid, A = 1 everywhere, B = 1 at (1, 1) only; F = 0.05, k = 0.06.
    let n = 4;
    let a = vec![1.0; 16];
    let mut b = vec![0.0; 16];
    b[n + 1] = 1.0;
    let (feed, kill) = (vec![0.05; 16], vec![0.06; 16]);
    let (mut na, mut nb) = (vec![0.0; 16], vec![0.0; 16]);
    GrayScott { da: 1.0, db: 0.5, dt: 1.0 }.step(n, &a, &b, &feed, &kill, &mut na, &mut nb);
    // At (1, 1): lap(a) = 0 and lap(b) = -1, so
    //   a' = 1 + (1 * 0 - 1 * 1 * 1 + 0.05 * (1 - 1)) = 0,
    //   b' = 1 + (0.5 * -1 + 1 * 1 * 1 - (0.05 + 0.06) * 1) = 1.39.
    // At its side neighbour (2, 1): lap(b) = 0.2, so b' = 0.5 * 0.2 = 0.1 and a' = 1.
    // At its corner neighbour (2, 2): lap(b) = 0.05, so b' = 0.025.
    // At (3, 3), two texels away on both axes: nothing has arrived.
    let close = |x: f32, y: f32| (x - y).abs() < 1e-6;
    assert!(close(na[n + 1], 0.0), "a' at the seed: {}", na[n + 1]);
    assert!(close(nb[n + 1], 1.39), "b' at the seed: {}", nb[n + 1]);
    assert!(close(nb[n + 2], 0.1) && close(na[n + 2], 1.0), "side: {} {}", nb[n + 2], na[n + 2]);
    assert!(close(nb[2 * n + 2], 0.025), "corner: {}", nb[2 * n + 2]);
    assert!(close(nb[3 * n + 3], 0.0) && close(na[3 * n + 3], 1.0));
    // Periodic: the seed's left neighbour wraps nowhere here, but (0, 1)'s left is (3, 1).
    let mut edge = vec![0.0; 16];
    edge[n] = 1.0; // (0, 1)
    GrayScott { da: 1.0, db: 0.5, dt: 1.0 }.step(n, &a, &edge, &feed, &kill, &mut na, &mut nb);
    assert!(close(nb[n + 3], 0.1), "wrapped neighbour: {}", nb[n + 3]);
}

const RD: &str = r#"(version: 1, nodes: {
    "rd": (type: "reaction_diffusion", params: {"preset": "spots", "resolution": 64, "iterations": 800, "seed": SEED}),
    "out": (type: "output", inputs: {"height": "rd.b"}),
})"#;

#[test]
fn reaction_diffusion_is_deterministic_per_seed_and_makes_a_pattern() {
    let run = |seed: u32| {
        let p = prepared(&RD.replace("SEED", &seed.to_string()), &BufferCache::new()).unwrap();
        image(&p, "rd").clone()
    };
    let (first, again, other) = (run(1), run(1), run(2));
    assert_eq!(first, again, "same seed, same bits");
    assert_ne!(first, other, "another seed, another pattern");
    let b = first.plane(0);
    let (lo, hi) = patina_core::kernels::image::range(b);
    assert!(hi - lo > 0.2, "B varies: [{lo}, {hi}]");
    assert!(b.iter().chain(first.plane(1)).all(|x| x.is_finite() && (-0.01..=1.5).contains(x)));
}

#[test]
fn buffers_do_not_depend_on_the_thread_count() {
    let compute = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            common::example_graphs()
                .into_iter()
                .map(|(name, path)| {
                    let graph = patina_core::file::load(&path).unwrap();
                    let mut p = compile(&graph).unwrap();
                    let cache = BufferCache::new();
                    let env = BufferEnv::new(&cache).with_base_dir(path.parent()).with_limits(128, 300);
                    p.prepare_buffers(&env, None).unwrap();
                    (name, p.buffers)
                })
                .collect::<Vec<_>>()
        })
    };
    let (one, four) = (compute(1), compute(4));
    let mut checked = 0;
    for ((name, a), (_, b)) in one.iter().zip(&four) {
        assert_eq!(a, b, "{name}: buffers differ between 1 and 4 threads");
        checked += a.iter().flatten().count();
    }
    assert!(checked >= 8, "the example graphs hold buffer nodes ({checked} images)");
}

#[test]
fn sampling_is_exact_at_texel_centres_bilinear_between_and_wraps() {
    let p = prepared(
        r#"(version: 1, nodes: {
            "noise": (type: "gradient_noise_2d", params: {"frequency": 4.0, "period": 4}),
            "c": (type: "cache", params: {"resolution": 16}, inputs: {"source": "noise"}),
            "out": (type: "output", inputs: {"height": "c"}),
        })"#,
        &BufferCache::new(),
    )
    .unwrap();
    let img = image(&p, "c");
    let centre = |i: usize| (i as f32 + 0.5) / 16.0;
    let at = |x: f32, y: f32| p.eval_node(p.index["c"], &Batch::flat(vec![x], vec![y]))[0].channel(0)[0];
    for (i, j) in [(0, 0), (3, 7), (15, 15), (8, 1)] {
        assert_eq!(at(centre(i), centre(j)), img.plane(0)[j * 16 + i], "texel ({i}, {j})");
    }
    let mid = at(1.0 / 16.0, centre(2));
    let want = 0.5 * (img.plane(0)[2 * 16] + img.plane(0)[2 * 16 + 1]);
    assert!((mid - want).abs() < 1e-6, "halfway between two texels: {mid} vs {want}");
    // Across the edge: halfway between the last texel and the first (wrapping), and a whole
    // period away gives the same value.
    let seam = at(0.0, centre(5));
    let want = 0.5 * (img.plane(0)[5 * 16 + 15] + img.plane(0)[5 * 16]);
    assert!((seam - want).abs() < 1e-6, "wraps: {seam} vs {want}");
    assert!((at(centre(4) + 3.0, centre(9) - 2.0) - img.plane(0)[9 * 16 + 4]).abs() < 1e-5);
}

const CACHED: &str = r#"(version: 1, nodes: {
    "noise": (type: "gradient_noise_2d", params: {"frequency": NOISE, "period": 8}),
    "blur": (type: "blur", params: {"resolution": 64, "radius": RADIUS}, inputs: {"source": "noise"}),
    "tiles": (type: "checker", params: {"scale": TILES}),
    "out": (type: "output", inputs: {"height": "blur", "base_color": "tiles"}),
})"#;

#[test]
fn caches_recompute_on_upstream_changes_and_only_then() {
    let cache = BufferCache::new();
    let run = |noise: f32, radius: f32, tiles: f32| {
        let text = CACHED
            .replace("NOISE", &format!("{noise:?}"))
            .replace("RADIUS", &format!("{radius:?}"))
            .replace("TILES", &format!("{tiles:?}"));
        let p = prepared(&text, &cache).unwrap();
        (cache.computed(), image(&p, "blur").clone())
    };
    let (n, first) = run(8.0, 0.02, 4.0);
    assert_eq!(n, 1);
    let (n, same) = run(8.0, 0.02, 6.0);
    assert_eq!(n, 1, "an edit outside the blur's upstream recomputes nothing");
    assert_eq!(same, first);
    let (n, changed) = run(16.0, 0.02, 6.0);
    assert_eq!(n, 2, "an upstream edit recomputes");
    assert_ne!(changed, first);
    let (n, _) = run(16.0, 0.05, 6.0);
    assert_eq!(n, 3, "the node's own parameter recomputes");
    let (n, back) = run(8.0, 0.02, 4.0);
    assert_eq!(n, 3, "going back finds the first image");
    assert_eq!(back, first);
}

#[test]
fn a_missing_example_image_is_an_error_on_the_node() {
    let text = r#"(version: 1, nodes: {
        "q": (type: "quilt", params: {"example": "images/no_such.png", "resolution": 32}),
        "ok": (type: "blur", params: {"resolution": 16}, inputs: {"source": "q"}),
        "rd": (type: "cache", params: {"resolution": 16}),
        "out": (type: "output", inputs: {"base_color": "ok"}),
    })"#;
    let mut p = compile(&from_str(text, "missing").unwrap()).unwrap();
    let cache = BufferCache::new();
    let dir = common::root().join("graphs");
    match p.prepare_buffers(&BufferEnv::new(&cache).with_base_dir(Some(&dir)), None) {
        Err(PrepareError::Failed(d)) => {
            assert_eq!(d.len(), 1, "{d:?}");
            assert_eq!(d[0].node.as_deref(), Some("q"));
            assert!(d[0].message.contains("images/no_such.png"), "{}", d[0].message);
            assert!(d[0].message.contains("cannot read example image"), "{}", d[0].message);
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    assert!(p.buffers[p.index["q"]].is_none() && p.buffers[p.index["ok"]].is_none());
    assert!(p.buffers[p.index["rd"]].is_some(), "unrelated buffers are still computed");
    // And the graph still evaluates (the failed node reads as zero).
    let v = p.eval_output(&Batch::flat(vec![0.5], vec![0.5]));
    assert_eq!(v[0].lane(0)[..3], [0.0, 0.0, 0.0]);
}

/// Every pixel of `out` is one of `example`'s.
fn check_only_example_pixels(example: &Example, out: &[[f32; 3]]) {
    let known: std::collections::HashSet<[u32; 3]> = example.pixels.iter().map(|p| p.map(f32::to_bits)).collect();
    let foreign = out.iter().filter(|p| !known.contains(&p.map(f32::to_bits))).count();
    assert_eq!(foreign, 0, "{foreign} output pixels are not example pixels");
}

/// Mean squared difference between horizontally adjacent pixels across column `x` and
/// `x + 1` (wrapping), over all rows.
fn column_step(img: &[[f32; 3]], size: usize, x: usize) -> f32 {
    let mut sum = 0.0;
    for y in 0..size {
        let (a, b) = (img[y * size + x], img[y * size + (x + 1) % size]);
        sum += (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f32>();
    }
    sum / size as f32
}

#[test]
fn quilting_copies_example_pixels_and_tiles_when_asked() {
    let examples = [Example::builtin(), Example::load(&common::root().join("graphs/images/cells.png")).unwrap()];
    for example in &examples {
        let size = 96;
        let q = Quilting { size, patch: 20, overlap: 6, seed: 4, tileable: true, tolerance: 0.1 };
        let out = quilt(example, &q, &|_| {}, &|| false).unwrap();
        assert_eq!(out.len(), size * size);
        check_only_example_pixels(example, &out);
        // The wrap-around seam is no worse than the seams inside: the mean step across
        // it is within the range of steps across interior columns.
        let interior: Vec<f32> = (0..size - 1).map(|x| column_step(&out, size, x)).collect();
        let worst = interior.iter().copied().fold(0.0, f32::max);
        let wrap = column_step(&out, size, size - 1);
        assert!(wrap <= worst, "wrap seam {wrap} vs worst interior {worst}");
        let again = quilt(example, &q, &|_| {}, &|| false).unwrap();
        assert_eq!(out, again, "deterministic");
        let other = quilt(example, &Quilting { seed: 5, ..q }, &|_| {}, &|| false).unwrap();
        assert_ne!(out, other, "the seed matters");
    }
}

#[test]
fn quilting_without_tiling_still_copies_and_differs_from_a_plain_tiling() {
    let example = Example::builtin();
    let size = 100;
    let q = Quilting { size, patch: 16, overlap: 4, seed: 1, tileable: false, tolerance: 0.1 };
    let out = quilt(&example, &q, &|_| {}, &|| false).unwrap();
    check_only_example_pixels(&example, &out);
    let tiled = (0..size * size).map(|k| example.pixels[(k / size % 64) * 64 + k % size % 64]);
    assert!(out.iter().zip(tiled).any(|(a, b)| *a != b), "not a repeat of the example");
}

#[test]
fn blur_keeps_the_mean_and_smooths() {
    let p = prepared(
        r#"(version: 1, nodes: {
            "noise": (type: "gradient_noise_2d", params: {"frequency": 16.0, "period": 16}),
            "sharp": (type: "cache", params: {"resolution": 64}, inputs: {"source": "noise"}),
            "soft": (type: "blur", params: {"resolution": 64, "radius": 0.03}, inputs: {"source": "noise"}),
            "out": (type: "output", inputs: {"height": "soft", "roughness": "sharp"}),
        })"#,
        &BufferCache::new(),
    )
    .unwrap();
    let (sharp, soft) = (image(&p, "sharp").plane(0), image(&p, "soft").plane(0));
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!((mean(sharp) - mean(soft)).abs() < 1e-4, "{} vs {}", mean(sharp), mean(soft));
    let var = |v: &[f32]| v.iter().map(|x| (x - mean(v)).powi(2)).sum::<f32>() / v.len() as f32;
    assert!(var(soft) < 0.5 * var(sharp), "blurred variance {} vs {}", var(soft), var(sharp));
}

#[test]
fn sobel_slopes_match_the_analytic_derivative() {
    use std::f32::consts::TAU;
    let size = 128;
    let h: Vec<f32> =
        (0..size * size).map(|k| ((k % size) as f32 + 0.5) / size as f32).map(|u| (TAU * u).sin()).collect();
    let (dx, dy) = patina_core::kernels::image::sobel(&h, size, true);
    for x in [0, 17, 64, 127] {
        let u = (x as f32 + 0.5) / size as f32;
        let want = TAU * (TAU * u).cos();
        assert!((dx[5 * size + x] - want).abs() < 0.01 * TAU, "dh/du at {x}: {} vs {want}", dx[5 * size + x]);
        assert!(dy[5 * size + x].abs() < 1e-4);
    }
}

#[test]
fn streaks_run_down_from_their_source_and_fade() {
    let p = prepared(
        r#"(version: 1, nodes: {
            "squares": (type: "checker", params: {"scale": 2.0}),
            "drips": (type: "streaks", params: {"resolution": 128, "length": 0.2, "spread": 0.1, "density": 0.2, "width": 0.0}, inputs: {"source": "squares.mask"}),
            "out": (type: "output", inputs: {"height": "drips"}),
        })"#,
        &BufferCache::new(),
    )
    .unwrap();
    let m = image(&p, "drips").plane(0);
    // The checker's mask is 1 in the squares (x > 0.5, y < 0.5) and (x < 0.5, y > 0.5), so
    // drips from the top-right square run into the bottom-right one (v grows downwards).
    let band = |y0: f32, y1: f32| {
        let rows = ((y0 * 128.0) as usize)..((y1 * 128.0) as usize);
        let n = rows.len() * 48;
        rows.flat_map(|y| (72..120).map(move |x| m[y * 128 + x])).sum::<f32>() / n as f32
    };
    let (near, far, above) = (band(0.5, 0.58), band(0.75, 1.0), band(0.02, 0.48));
    assert!(near > 0.05, "just below the source: {near}");
    assert!(far < 1e-3, "beyond the drips' length: {far}");
    assert!(above > near, "inside the source itself: {above} vs {near}");
    assert!(band(0.5, 0.55) > band(0.62, 0.7), "streaks fade as they run");
}

#[test]
fn weathering_masks_follow_the_height() {
    // Height: a raised plateau in the middle of each cell of a 4 x 4 grid (a checker's
    // mask blurred): cavities between, edges around the plateaus.
    let p = prepared(
        r#"(version: 1, nodes: {
            "tiles": (type: "checker", params: {"scale": 4.0}),
            "height": (type: "blur", params: {"resolution": 128, "radius": 0.01}, inputs: {"source": "tiles.mask"}),
            "dirt": (type: "dirt", params: {"resolution": 128, "radius": 0.03}, inputs: {"height": "height"}),
            "wear": (type: "edge_wear", params: {"resolution": 128, "radius": 0.03, "breakup": 0.0, "amount": 0.5}, inputs: {"height": "height"}),
            "rust": (type: "rust", params: {"resolution": 128, "radius": 0.03, "breakup": 0.0, "coverage": 0.5}, inputs: {"height": "height"}),
            "moss": (type: "moss", params: {"resolution": 128, "radius": 0.03, "breakup": 0.0, "facing": 0.0}, inputs: {"height": "height"}),
            "facing": (type: "moss", params: {"resolution": 128, "radius": 0.03, "breakup": 0.0, "growth": 0.0}, inputs: {"height": "height"}),
            "out": (type: "output", inputs: {"height": "dirt", "roughness": "wear", "metallic": "rust", "alpha": "moss", "base_color": "facing"}),
        })"#,
        &BufferCache::new(),
    )
    .unwrap();
    let h = image(&p, "height").plane(0);
    for id in ["dirt", "wear", "rust", "moss"] {
        let m = image(&p, id).plane(0);
        assert!(m.iter().all(|x| (0.0..=1.0).contains(x)), "{id} in [0, 1]");
        // Correlation with height: cavity masks are on the low side, edge wear on the high.
        let (mut low, mut high, mut nl, mut nh) = (0.0, 0.0, 0, 0);
        for (x, hv) in m.iter().zip(h) {
            if *hv < 0.5 {
                low += x;
                nl += 1;
            } else {
                high += x;
                nh += 1;
            }
        }
        let (low, high) = (low / nl as f32, high / nh as f32);
        if id == "wear" {
            assert!(high > low, "{id}: edges are high ({high} vs {low})");
        } else {
            assert!(low > high, "{id}: cavities are low ({low} vs {high})");
        }
    }
    // Moss driven by facing alone grows where the surface faces up the texture (height
    // falling as v grows), not where it faces down.
    let (_, dv) = patina_core::kernels::image::sobel(h, 128, true);
    let m = image(&p, "facing").plane(0);
    let mean_where = |keep: &dyn Fn(f32) -> bool| {
        let picked: Vec<f32> = m.iter().zip(&dv).filter(|(_, d)| keep(**d)).map(|(x, _)| *x).collect();
        picked.iter().sum::<f32>() / picked.len().max(1) as f32
    };
    let (up, down) = (mean_where(&|d| d < -0.5), mean_where(&|d| d > 0.5));
    assert!(up > 0.5 && down < 0.1, "facing up {up}, facing down {down}");
}

#[test]
fn an_embedded_example_quilts_like_the_file_and_a_broken_one_is_an_error() {
    let dir = common::root().join("graphs");
    let bytes = std::fs::read(dir.join("images/marble.png")).unwrap();
    let graph = |example: &str| {
        format!(
            r#"(version: 1, nodes: {{
                "q": (type: "quilt", params: {{"example": "{example}", "resolution": 48, "patch": 12, "overlap": 3}}),
                "out": (type: "output", inputs: {{"base_color": "q"}}),
            }})"#
        )
    };
    let from_file = prepared(&graph("images/marble.png"), &BufferCache::new()).unwrap();
    let embedded_text = patina_core::buffer::embed(&bytes);
    let embedded = prepared(&graph(&embedded_text), &BufferCache::new()).unwrap();
    assert_eq!(image(&from_file, "q"), image(&embedded, "q"));
    // The embedded form survives a save and a load unchanged.
    let g = from_str(&graph(&embedded_text), "embedded").unwrap();
    let again = from_str(&patina_core::file::to_string(&g), "again").unwrap();
    assert_eq!(g, again);
    match prepared(&graph("data:image/png;base64,@@not base64@@"), &BufferCache::new()) {
        Err(PrepareError::Failed(d)) => {
            assert_eq!(d[0].node.as_deref(), Some("q"));
            assert!(d[0].message.contains("embedded example image"), "{}", d[0].message);
        }
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn pixel_synthesis_copies_example_pixels_and_tiles_when_asked() {
    use patina_core::nodes::pixel_synthesis::{synthesize, PixelSynthesis};
    let example = Example::load(&common::root().join("graphs/images/marble.png")).unwrap();
    let size = 64;
    let s = PixelSynthesis { size, radius: 2, random_candidates: 2, passes: 2, seed: 3, tileable: true };
    let out = synthesize(&example, &s, &|_| {}, &|| false).unwrap();
    check_only_example_pixels(&example, &out);
    let interior: Vec<f32> = (0..size - 1).map(|x| column_step(&out, size, x)).collect();
    let worst = interior.iter().copied().fold(0.0, f32::max);
    assert!(column_step(&out, size, size - 1) <= worst, "the wrap seam is like the others");
    assert_eq!(out, synthesize(&example, &s, &|_| {}, &|| false).unwrap(), "deterministic");
    assert_ne!(out, synthesize(&example, &PixelSynthesis { seed: 4, ..s }, &|_| {}, &|| false).unwrap());
    // Coherence: most horizontal neighbours continue each other's source, so the output is
    // smoother than the seeded noise it starts from.
    let noise =
        synthesize(&example, &PixelSynthesis { passes: 1, radius: 1, random_candidates: 0, ..s }, &|_| {}, &|| false)
            .unwrap();
    let mean = |img: &[[f32; 3]]| (0..size - 1).map(|x| column_step(img, size, x)).sum::<f32>() / (size - 1) as f32;
    let random: Vec<[f32; 3]> = (0..size * size).map(|k| example.pixels[(k * 7919) % example.pixels.len()]).collect();
    assert!(mean(&out) < 0.5 * mean(&random), "{} vs random {}", mean(&out), mean(&random));
    assert!(mean(&noise) < mean(&random));
}

#[test]
fn a_buffer_that_does_not_tile_clamps_at_its_edges() {
    let text = r#"(version: 1, nodes: {
        "ramp": (type: "position"),
        "c": (type: "cache", params: {"resolution": 16, "tileable": TILE}, inputs: {"source": "ramp.x"}),
        "out": (type: "output", inputs: {"height": "c"}),
    })"#;
    let at = |p: &Program, x: f32| p.eval_node(p.index["c"], &Batch::flat(vec![x], vec![0.5]))[0].channel(0)[0];
    let clamped = prepared(&text.replace("TILE", "false"), &BufferCache::new()).unwrap();
    let (first, last) = (0.5 / 16.0, 15.5 / 16.0);
    assert_eq!(at(&clamped, 0.999), last, "past the last centre: the last texel");
    assert_eq!(at(&clamped, 0.0), first, "before the first centre: the first texel");
    assert_eq!(at(&clamped, -3.0), first);
    let wrapped = prepared(&text.replace("TILE", "true"), &BufferCache::new()).unwrap();
    assert!((at(&wrapped, 0.0) - 0.5 * (first + last)).abs() < 1e-6, "wrapping blends the two edges");
}

/// A graph of one image node reading `file` (as `interpretation`) into the output's base
/// colour and height, compiled with its buffer computed, relative paths read from `dir`.
fn image_graph(dir: &std::path::Path, file: &str, interpretation: &str) -> Result<Program, PrepareError> {
    let text = format!(
        r#"(version: 1, nodes: {{
            "pic": (type: "image", params: {{"file": "{file}", "interpretation": "{interpretation}"}}),
            "out": (type: "output", inputs: {{"base_color": "pic", "height": "pic.value"}}),
        }})"#
    );
    let mut p = compile(&from_str(&text, "image").unwrap()).unwrap();
    let cache = BufferCache::new();
    p.prepare_buffers(&BufferEnv::new(&cache).with_base_dir(Some(dir)), None)?;
    Ok(p)
}

#[test]
fn an_image_node_baked_at_the_image_size_gives_its_pixels_back() {
    use patina_core::bake::{bake, quantize, Channel};
    let dir = std::env::temp_dir().join(format!("patina-image-node-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // An 8-bit RGB picture, read as colour: sRGB decoded, baked back to sRGB.
    let rgb =
        image::RgbImage::from_fn(32, 32, |x, y| image::Rgb([(x * 8) as u8, (y * 8) as u8, ((x * y) % 251) as u8]));
    rgb.save(dir.join("photo.png")).unwrap();
    let p = image_graph(&dir, "photo.png", "color").unwrap();
    let baked = bake(&p, 32, 32, &[Channel::BaseColor], &|_, _| {}, &|| false).unwrap();
    let worst = rgb
        .as_raw()
        .iter()
        .zip(&baked[0].data)
        .map(|(a, b)| (*a as f32 - quantize(*b, 255.0)).abs())
        .fold(0.0, f32::max);
    assert!(worst <= 1.0, "the picture comes back {worst} levels off");
    // A 16-bit grey height map, read as data: the values themselves.
    let grey = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(32, 32, |x, y| {
        image::Luma([(x * 2000 + y * 17) as u16])
    });
    grey.save(dir.join("height.png")).unwrap();
    let p = image_graph(&dir, "height.png", "data").unwrap();
    let baked = bake(&p, 32, 32, &[Channel::Height], &|_, _| {}, &|| false).unwrap();
    for (k, (want, got)) in grey.as_raw().iter().zip(&baked[0].data).enumerate() {
        assert!((*want as f32 / 65535.0 - got).abs() < 1e-6, "texel {k}: {want} vs {got}");
    }
    // Problems are errors on the node, naming the file.
    std::fs::write(dir.join("broken.png"), b"not a picture").unwrap();
    for (file, needle) in [("missing.png", "missing.png"), ("broken.png", "broken.png")] {
        let Err(PrepareError::Failed(d)) = image_graph(&dir, file, "color") else { panic!("{file} read") };
        assert_eq!(d[0].node.as_deref(), Some("pic"));
        assert!(d[0].message.contains(needle), "{}", d[0].message);
    }
    image::GrayImage::new(16385, 1).save(dir.join("wide.png")).unwrap();
    let Err(PrepareError::Failed(d)) = image_graph(&dir, "wide.png", "data") else { panic!("a 16385 px image read") };
    assert!(d[0].message.contains("16385 x 1"), "{}", d[0].message);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_image_node_keeps_its_picture_as_the_file_stores_it() {
    let dir = std::env::temp_dir().join(format!("patina-image-stored-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mask = image::GrayImage::from_fn(256, 256, |x, y| image::Luma([((x ^ y) & 0xff) as u8]));
    mask.save(dir.join("mask.png")).unwrap();
    let p = image_graph(&dir, "mask.png", "data").unwrap();
    let held = image(&p, "pic").bytes();
    // One byte a texel, plus its two level tables: within twice the decoded size.
    assert!(held <= 2 * 256 * 256, "a 64 KiB grey picture is held in {held} bytes");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A disc's distance, baked reading `a` and `b` of its outputs (added).
fn distance_bake(a: &str, b: &str) -> (Vec<f32>, Program) {
    use patina_core::bake::{bake, Channel};
    let text = format!(
        r#"(version: 2, nodes: {{
            "disc": (type: "shape", params: {{"size": 0.5}}),
            "d": (type: "distance", params: {{"resolution": 64, "max_distance": 0.2}}, inputs: {{"mask": "disc"}}),
            "sum": (type: "math", inputs: {{"a": "{a}", "b": "{b}"}}),
            "out": (type: "output", inputs: {{"height": "sum"}}),
        }})"#
    );
    let mut p = compile(&from_str(&text, "distance").unwrap()).unwrap();
    let cache = BufferCache::new();
    p.prepare_buffers(&BufferEnv::new(&cache).reading_wired_outputs_only(), None).unwrap();
    let baked = bake(&p, 64, 64, &[Channel::Height], &|_, _| {}, &|| false).unwrap();
    (baked[0].data.clone(), p)
}

#[test]
fn a_bake_computes_only_the_buffer_outputs_wires_read() {
    let (value, p) = distance_bake("d.value", "d.value");
    let (inside, q) = distance_bake("d.inside", "d.inside");
    let (_, r) = distance_bake("d.value", "d.inside");
    // The output nobody reads is left zero; the one read is what computing both gives.
    let full = image(&r, "d");
    assert!(image(&p, "d").plane(1).iter().all(|&v| v == 0.0), "`inside` was computed for a bake of `value`");
    assert!(image(&q, "d").plane(0).iter().all(|&v| v == 0.0), "`value` was computed for a bake of `inside`");
    assert_eq!(image(&p, "d").plane(0), full.plane(0));
    assert_eq!(image(&q, "d").plane(1), full.plane(1));
    assert!(value.iter().any(|&v| v > 0.0) && inside.iter().any(|&v| v > 0.0));
}
