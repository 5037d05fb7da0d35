//! The second shelf's stated properties: bricks and their random values tile, distances
//! are exact and the same at every resolution, flood fill finds every brick, the tile
//! sampler's drop-out and coverage do what they say, HSV round-trips.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use patina_core::buffer::BufferEnv;
use patina_core::compile::{compile, Program};
use patina_core::file::from_str;
use patina_core::value::Batch;

fn program(text: &str) -> Program {
    let mut p = compile(&from_str(text, "test").unwrap()).unwrap_or_else(|d| panic!("{d:?}"));
    p.prepare_buffers(&BufferEnv::new(common::cache()), None).unwrap();
    p
}

/// Output `output` of node `n` at points `(x, y)`.
fn at(p: &Program, output: usize, points: &[(f32, f32)]) -> Vec<f32> {
    let batch = Batch::points(
        points.iter().map(|q| q.0).collect(),
        points.iter().map(|q| q.1).collect(),
        vec![0.0; points.len()],
    );
    p.eval_node(p.index["n"], &batch)[output].channel(0).to_vec()
}

fn one_node(node: &str) -> String {
    format!(r#"(version: 2, nodes: {{"n": {node}, "out": (type: "output", inputs: {{"height": "n"}})}})"#)
}

#[test]
fn bricks_and_their_random_values_tile_over_the_unit_square() {
    let p = program(&one_node(r#"(type: "bricks", params: {"rows": 6.0, "columns": 3.0, "seed": 2})"#));
    let points: Vec<(f32, f32)> = (0..40).map(|k| (0.013 + k as f32 * 0.0241, 0.017 + k as f32 * 0.0237)).collect();
    let shifted: Vec<(f32, f32)> = points.iter().map(|(x, y)| (x + 1.0, y + 2.0)).collect();
    for output in 0..5 {
        let (a, b) = (at(&p, output, &points), at(&p, output, &shifted));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-4, "output {output}: {x} vs {y} one tile away");
        }
    }
}

/// A disc of radius 0.2 at the centre, as a mask for the buffer nodes.
const DISC: &str = r#""disc": (type: "shape", params: {"size": 0.2, "softness": 0.0}),"#;

#[test]
fn distance_is_exact_and_the_same_at_every_resolution() {
    let graph = |res: u32| {
        format!(
            r#"(version: 2, nodes: {{ {DISC}
                "n": (type: "distance", params: {{"resolution": {res}, "max_distance": 0.25, "tileable": false}}, inputs: {{"mask": "disc"}}),
                "out": (type: "output", inputs: {{"height": "n"}}),
            }})"#
        )
    };
    let points: Vec<(f32, f32)> =
        (0..60).map(|k| (0.05 + (k % 10) as f32 * 0.09, 0.05 + (k / 10) as f32 * 0.15)).collect();
    let fine = at(&program(&graph(512)), 0, &points);
    let coarse = at(&program(&graph(128)), 0, &points);
    for (k, (f, c)) in fine.iter().zip(&coarse).enumerate() {
        let (x, y) = points[k];
        let exact = (((x - 0.5).powi(2) + (y - 0.5).powi(2)).sqrt() - 0.2).max(0.0) / 0.25;
        assert!((f - exact.min(1.0)).abs() < 0.02, "at ({x}, {y}): {f} vs exact {exact}");
        assert!((f - c).abs() < 0.04, "at ({x}, {y}): 512 gives {f}, 128 gives {c}");
    }
}

#[test]
fn flood_fill_gives_every_brick_its_own_value() {
    let p = program(
        r#"(version: 2, nodes: {
            "b": (type: "bricks", params: {"rows": 4.0, "columns": 4.0, "offset": 0.0, "mortar": 0.01}),
            "n": (type: "flood_fill", params: {"resolution": 256}, inputs: {"mask": "b.mask"}),
            "out": (type: "output", inputs: {"height": "n"}),
        })"#,
    );
    // The centre of each of the 16 bricks.
    let centres: Vec<(f32, f32)> =
        (0..16).map(|k| ((k % 4) as f32 * 0.25 + 0.125, (k / 4) as f32 * 0.25 + 0.125)).collect();
    let values = at(&p, 0, &centres);
    let mut distinct: Vec<u32> = values.iter().map(|v| v.to_bits()).collect();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 16, "{values:?}");
    assert!(values.iter().all(|v| *v > 0.0));
    // Each brick is a quarter of the texture wide (less its mortar).
    let sizes = at(&p, 3, &centres);
    assert!(sizes.iter().all(|s| (s - 0.23).abs() < 0.02), "{sizes:?}");
    // The mortar between them is outside every shape.
    assert_eq!(at(&p, 0, &[(0.25, 0.125)])[0], 0.0);
}

#[test]
fn tile_sampler_drop_out_and_coverage() {
    let tiles = |params: &str| program(&one_node(&format!(r#"(type: "tile_sampler", params: {{{params}}})"#)));
    let points: Vec<(f32, f32)> = (0..50).map(|k| (0.01 + k as f32 * 0.0197, 0.03 + k as f32 * 0.0191)).collect();
    let dropped = tiles(r#""drop": 1.0"#);
    assert!(at(&dropped, 3, &points).iter().all(|m| *m == 0.0), "every instance dropped leaves nothing");
    let full = tiles(r#""instance": "square", "size": 1.0, "softness": 0.0"#);
    assert!(at(&full, 3, &points).iter().all(|m| *m == 1.0), "squares the size of their cells cover everything");
    // Scaled down by half, discs cover about pi/16 of the square.
    let discs = tiles(r#""instance": "disc", "size": 0.5, "softness": 0.0, "columns": 4.0, "rows": 4.0"#);
    let grid: Vec<(f32, f32)> =
        (0..4096).map(|k| ((k % 64) as f32 / 64.0 + 0.0078, (k / 64) as f32 / 64.0 + 0.0078)).collect();
    let covered = at(&discs, 3, &grid).iter().filter(|m| **m > 0.5).count() as f32 / grid.len() as f32;
    assert!((covered - std::f32::consts::PI / 16.0).abs() < 0.02, "covered {covered}");
}

#[test]
fn hsv_round_trips_and_a_whole_turn_changes_nothing() {
    use patina_core::nodes::hsv::{hsv_to_rgb, rgb_to_hsv};
    for k in 0..500 {
        let c = [(k * 37 % 101) as f32 / 100.0, (k * 53 % 97) as f32 / 96.0, (k * 71 % 89) as f32 / 88.0];
        let [h, s, v] = rgb_to_hsv(c[0], c[1], c[2]);
        for turn in [0.0, 1.0] {
            let back = hsv_to_rgb(h + turn, s, v);
            for i in 0..3 {
                assert!((back[i] - c[i]).abs() < 1e-5, "{c:?} -> {back:?}");
            }
        }
    }
}
