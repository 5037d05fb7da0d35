//! Every example graph bakes to a real texture, and its pixels match its snapshot.
//!
//! Snapshots in `tests/golden/` hold a hash of each channel's 8-bit pixels at 64 x 64. A
//! graph that no longer matches writes its pictures under `target/test-output/` to look at;
//! after an intended change of look, rerun with `UPDATE_SNAPSHOTS=1` and review them.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::{example_graphs, program};
use patina_core::bake::{bake, quantize, write_png, BitDepth, Channel, Image};
use std::fmt::Write;

fn fnv1a(bytes: impl Iterator<Item = u8>) -> u64 {
    bytes.fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The texture is not flat: its 8-bit levels spread over a real range.
fn check_has_content(name: &str, image: &Image) {
    let levels: Vec<f32> = image.data.iter().map(|&v| quantize(v, 255.0)).collect();
    let mean = levels.iter().sum::<f32>() / levels.len() as f32;
    let var = levels.iter().map(|l| (l - mean) * (l - mean)).sum::<f32>() / levels.len() as f32;
    assert!(var.sqrt() > 8.0, "{name}: {} is nearly flat (std dev {} levels)", image.channel.name(), var.sqrt());
    assert!(image.data.iter().all(|v| v.is_finite()), "{name}: non-finite pixel");
}

/// The channel hashes equal the snapshot (or rewrite it when blessing).
fn check_snapshot(name: &str, images: &[Image]) {
    let mut text = String::new();
    for image in images {
        let hash = fnv1a(image.data.iter().map(|&v| quantize(v, 255.0) as u8));
        writeln!(text, "{} {hash:016x}", image.channel.name()).unwrap();
    }
    let path = common::root().join(format!("tests/golden/{name}.txt"));
    if common::blessing() {
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("{name}: no snapshot {}; run with UPDATE_SNAPSHOTS=1", path.display()));
    if expected != text {
        let written = write_pictures(name, images);
        panic!(
            "{name}: pixels changed (expected\n{expected}made\n{text}); look at {written}; \
             if intended, rerun with UPDATE_SNAPSHOTS=1"
        );
    }
}

/// Writes every channel of `images` as `target/test-output/<name>_<channel>.png`; says where.
fn write_pictures(name: &str, images: &[Image]) -> String {
    let first = common::output_path(&format!("{name}_{}.png", images[0].channel.name()));
    for image in images {
        let path = common::output_path(&format!("{name}_{}.png", image.channel.name()));
        write_png(image, BitDepth::Eight, &path).unwrap_or_else(|e| panic!("{e}"));
    }
    first.with_file_name(format!("{name}_*.png")).display().to_string()
}

#[test]
fn every_example_graph_bakes_to_a_texture_that_matches_its_snapshot() {
    for (name, path) in example_graphs() {
        let images = bake(&program(&path), 64, 64, &Channel::ALL, &|_, _| {}, &|| false).unwrap();
        check_has_content(&name, &images[0]);
        check_has_content(&name, &images[1]);
        check_snapshot(&name, &images);
    }
}
