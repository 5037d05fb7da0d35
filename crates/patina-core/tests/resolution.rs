//! Buffer nodes at production sizes: their images follow the output's size, their edges
//! are placed between texels (a bevel of a disc matches its analytic profile at any size),
//! and a program whose images would not fit in memory is refused before any work.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

use patina_core::buffer::{BufferCache, BufferEnv, BufferImage, PrepareError, Resolution};
use patina_core::compile::{compile, Program};
use patina_core::file::from_str;

/// A hard-edged disc of radius 0.3 through `node` (with `params`) to the output's height.
fn disc(node: &str, params: &str) -> String {
    format!(
        r#"(version: 2, nodes: {{
            "disc": (type: "shape", params: {{"kind": "disc", "size": 0.3, "softness": 0.0}}),
            "buffer": (type: "{node}", params: {{{params}}}, inputs: {{"mask": "disc"}}),
            "out": (type: "output", inputs: {{"height": "buffer"}}),
        }})"#
    )
}

/// `text` compiled, its buffers computed for an output `output` texels a side.
fn prepared(text: &str, output: u32) -> Program {
    let mut p = compile(&from_str(text, "test").unwrap()).unwrap();
    let cache = BufferCache::new();
    p.prepare_buffers(&BufferEnv::new(&cache).with_output_size(output), None).unwrap();
    p
}

fn image<'p>(p: &'p Program, id: &str) -> &'p BufferImage {
    p.buffers[p.index[id]].as_deref().unwrap()
}

/// The mean and 99th percentile of `|image - exact|` over the texels where `keep` holds
/// for the exact value; `exact` takes the distance from the disc's centre.
fn errors(image: &BufferImage, plane: usize, exact: impl Fn(f32) -> f32, keep: impl Fn(f32) -> bool) -> (f32, f32) {
    let n = image.size;
    let mut e: Vec<f32> = (0..n * n)
        .filter_map(|i| {
            let (x, y) = (((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32);
            let want = exact(((x - 0.5).powi(2) + (y - 0.5).powi(2)).sqrt());
            keep(want).then(|| (image.plane(plane)[i] - want).abs())
        })
        .collect();
    e.sort_by(f32::total_cmp);
    let mean = e.iter().sum::<f32>() / e.len() as f32;
    (mean, e[e.len() * 99 / 100])
}

fn bevel_errors(size: u32) -> (f32, f32) {
    let p = prepared(&disc("bevel", r#""width": 0.02, "profile": "linear""#), size);
    let img = image(&p, "buffer");
    assert_eq!(img.size, size as usize, "the bevel is computed at the output's size");
    // On the slope: from the edge to `width` in.
    errors(img, 0, |r| ((0.3 - r) / 0.02).clamp(0.0, 1.0), |h| h > 0.0 && h < 1.0)
}

fn distance_errors(size: u32) -> (f32, f32) {
    let p = prepared(&disc("distance", r#""max_distance": 0.05"#), size);
    let img = image(&p, "buffer");
    // Outside, up to `max_distance` away; and inside, from the edge in.
    let outside = errors(img, 0, |r| ((r - 0.3) / 0.05).clamp(0.0, 1.0), |d| d > 0.0 && d < 1.0);
    let inside = errors(img, 1, |r| ((0.3 - r) / 0.05).clamp(0.0, 1.0), |d| d > 0.0 && d < 1.0);
    (outside.0.max(inside.0), outside.1.max(inside.1))
}

#[test]
fn a_disc_bevel_follows_its_analytic_profile_at_every_size() {
    for size in [1024, 4096] {
        let (mean, p99) = bevel_errors(size);
        eprintln!("bevel at {size}: mean {mean:.5}, p99 {p99:.5}");
        assert!(mean <= 0.005 && p99 <= 0.02, "bevel at {size}: mean {mean}, p99 {p99}");
    }
}

#[test]
fn a_disc_distance_follows_its_analytic_profile_at_every_size() {
    for size in [512, 1024, 2048] {
        let (mean, p99) = distance_errors(size);
        eprintln!("distance at {size}: mean {mean:.5}, p99 {p99:.5}");
        assert!(mean <= 0.005 && p99 <= 0.02, "distance at {size}: mean {mean}, p99 {p99}");
    }
}

/// The largest sizes, run by hand: `cargo test --release --test resolution -- --ignored`.
#[test]
#[ignore = "8192 texels a side: a minute and 2 GB"]
fn a_disc_bevel_is_exact_at_8192() {
    let (mean, p99) = bevel_errors(8192);
    eprintln!("bevel at 8192: mean {mean:.5}, p99 {p99:.5}");
    assert!(mean <= 0.005 && p99 <= 0.02, "bevel at 8192: mean {mean}, p99 {p99}");
}

#[test]
fn a_buffer_follows_the_output_size_with_the_same_layout() {
    let text = disc("bevel", r#""width": 0.05"#);
    let (small, large) = (prepared(&text, 256), prepared(&text, 1024));
    let (a, b) = (image(&small, "buffer"), image(&large, "buffer"));
    assert_eq!((a.size, b.size), (256, 1024));
    // The same picture: the large one averaged over 4 x 4 blocks is the small one.
    let (mut worst, mut total) = (0.0f32, 0.0f32);
    for y in 0..256 {
        for x in 0..256 {
            let block: f32 = (0..16).map(|k| b.data[(4 * y + k / 4) * 1024 + 4 * x + k % 4]).sum::<f32>() / 16.0;
            let d = (block - a.data[y * 256 + x]).abs();
            (worst, total) = (worst.max(d), total + d);
        }
    }
    // Only where the slope bends (its foot and its top) do a point and a block differ.
    assert!(worst < 0.1 && total / 65536.0 < 0.002, "layouts differ by {worst} at most, {total} in all");
    // More detail: the large one has four times as many distinct heights on its slope.
    let distinct = |img: &BufferImage| {
        let mut v: Vec<u32> = img.data.iter().filter(|h| **h > 0.0 && **h < 1.0).map(|h| h.to_bits()).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    assert!(distinct(b) > 3 * distinct(a), "{} vs {} heights", distinct(b), distinct(a));
}

#[test]
fn an_absolute_resolution_stays_whatever_the_output() {
    // What files written before relative sizes hold: a number of texels.
    let text = disc("bevel", r#""resolution": 300"#);
    for output in [64, 4096] {
        assert_eq!(image(&prepared(&text, output), "buffer").size, 300);
    }
    let half = disc("bevel", r#""resolution": "x1/4""#);
    assert_eq!(image(&prepared(&half, 1024), "buffer").size, 256);
    let p = compile(&from_str(&disc("bevel", ""), "test").unwrap()).unwrap();
    assert_eq!(
        p.nodes[p.index["buffer"]].param("resolution"),
        Some(&patina_core::compile::ParamVal::Resolution(Resolution::OUTPUT))
    );
}

#[test]
fn buffers_over_the_memory_limit_are_refused_before_any_work() {
    let text = disc("distance", "");
    let mut p = compile(&from_str(&text, "test").unwrap()).unwrap();
    let cache = BufferCache::new();
    // Two planes of 8192^2 floats kept, plus the mask and scratch: more than 1 GB.
    let env = BufferEnv::new(&cache).with_output_size(8192).with_max_memory(1_000_000_000);
    match p.prepare_buffers(&env, None) {
        Err(PrepareError::Memory(e)) => {
            let message = e.to_string();
            assert!(message.contains("`buffer` (distance, 8192 x 8192 texels"), "{message}");
            assert!(message.contains("smaller resolution"), "{message}");
            assert!(e.need > e.limit);
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(cache.computed(), 0, "nothing was computed");
    assert!(p.buffers.iter().all(Option::is_none));
}
