//! Properties of the node kernels that the lecture and the references state.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]
// 3.14 is the reference implementation's published test input, not an approximation of pi.
#![allow(clippy::approx_constant)]
#![allow(clippy::needless_range_loop)]

mod common;

use common::{eval_single, f, i, t, Rng};
use patina_core::graph::ParamValue;
use patina_core::kernels::gradient::{gradient3, LatticeParams};
use patina_core::kernels::hash::{hash2, seed_hash};
use patina_core::kernels::perlin2002::{perlin2002, PERMUTATION};
use patina_core::kernels::voronoi::{
    cells2, cells2_batch, cells3, cells3_batch, feature_offset, CellLanes, CellParams, Cells, Metric,
};
use patina_core::kernels::Smoothing;
use patina_core::node::Options;

const NOISES: &[&str] = &["gradient_noise_2d", "gradient_noise_3d", "perlin_2002"];

fn noise(kind: &str, smoothing: &str, seed: i64, points: &[[f32; 3]]) -> Vec<f32> {
    let mut params = vec![("frequency", f(1.0)), ("seed", i(seed))];
    if kind != "perlin_2002" {
        params.push(("smoothing", t(smoothing)));
    }
    eval_single(kind, &params, points)[0].channel(0).to_vec()
}

#[test]
fn gradient_noise_is_zero_at_lattice_points() {
    let lattice: Vec<[f32; 3]> =
        (-3..4).flat_map(|x| (-3..4).flat_map(move |y| (-2..3).map(move |z| [x as f32, y as f32, z as f32]))).collect();
    for kind in NOISES {
        for smoothing in Smoothing::NAMES {
            for seed in [0, 1, 77] {
                for (p, n) in lattice.iter().zip(noise(kind, smoothing, seed, &lattice)) {
                    assert_eq!(n, 0.0, "{kind} {smoothing} seed {seed} at {p:?}");
                }
            }
        }
    }
}

#[test]
fn gradient_noise_is_bounded() {
    // n is a convex combination of corner terms g . d with |g| <= sqrt(2) and |d| <= sqrt(dim),
    // so |n| <= sqrt(2 dim); in practice Perlin noise stays near [-1, 1].
    let points = Rng(1).points(20_000, -50.0, 50.0);
    for (kind, bound) in
        [("gradient_noise_2d", 2.0f32), ("gradient_noise_3d", 6.0f32.sqrt()), ("perlin_2002", 6.0f32.sqrt())]
    {
        for smoothing in Smoothing::NAMES {
            let values = noise(kind, smoothing, 3, &points);
            let max = values.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            assert!(max <= bound, "{kind} {smoothing}: |n| reached {max} > {bound}");
            assert!(max > 0.5 && max < 1.2, "{kind} {smoothing}: max |n| = {max}, not a Perlin-like range");
            let mean = values.iter().sum::<f32>() / values.len() as f32;
            assert!(mean.abs() < 0.02, "{kind} {smoothing}: mean {mean} should be near 0");
        }
    }
}

/// Derivatives 0..=8 at `s = 0` of the degree-8 polynomial through samples `(s_j, v_j)`.
/// Inside one lattice cell, noise along a line is a polynomial of degree (smoothing + 1) <= 8,
/// so this recovers the one-sided derivatives at a cell border exactly, up to f32 rounding.
fn derivatives_at_zero(s: &[f64], v: &[f64]) -> Vec<f64> {
    let n = s.len();
    let mut a: Vec<Vec<f64>> = (0..n).map(|j| (0..n).map(|k| s[j].powi(k as i32)).chain([v[j]]).collect()).collect();
    for col in 0..n {
        let piv = (col..n).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs())).unwrap();
        a.swap(col, piv);
        for row in 0..n {
            if row != col {
                let factor = a[row][col] / a[col][col];
                for k in col..=n {
                    a[row][k] -= factor * a[col][k];
                }
            }
        }
    }
    let mut fact = 1.0;
    (0..n)
        .map(|k| {
            if k > 0 {
                fact *= k as f64;
            }
            a[k][n] / a[k][k] * fact
        })
        .collect()
}

#[test]
fn smoothing_polynomials_have_the_continuity_the_lecture_claims() {
    // cubic is C1, quintic C2, septic C3: derivatives up to that order match across a cell
    // border, and the next one jumps.
    let nodes: Vec<f64> = (0..9).map(|j| 0.05 + 0.9 * j as f64 / 8.0).collect();
    for (smoothing, order) in [("cubic", 1usize), ("quintic", 2), ("septic", 3)] {
        let mut largest_next_jump = 0.0f64;
        for line in 0..12 {
            let (y, z) = (0.31 + 0.17 * line as f32, 0.73 + 0.29 * line as f32);
            let border = 5.0f64;
            let sample = |offsets: &[f64]| -> Vec<f64> {
                let pts: Vec<[f32; 3]> = offsets.iter().map(|s| [(border + s) as f32, y, z]).collect();
                noise("gradient_noise_3d", smoothing, 4, &pts).into_iter().map(f64::from).collect()
            };
            let left: Vec<f64> = nodes.iter().map(|s| s - 1.0).collect();
            let dl = derivatives_at_zero(&left, &sample(&left));
            let dr = derivatives_at_zero(&nodes, &sample(&nodes));
            for k in 0..=order {
                let jump = (dl[k] - dr[k]).abs();
                let tol = 2e-3 * 10f64.powi(k as i32);
                assert!(jump < tol, "{smoothing}: derivative {k} jumps by {jump} across x = 5 (line {line})");
            }
            largest_next_jump = largest_next_jump.max((dl[order + 1] - dr[order + 1]).abs());
        }
        assert!(largest_next_jump > 1.0, "{smoothing}: derivative {} never jumps ({largest_next_jump})", order + 1);
    }
}

/// Ken Perlin's reference ImprovedNoise, in f64, written from the published Java code.
fn perlin_reference(x: f64, y: f64, z: f64) -> f64 {
    let p = |i: i32| PERMUTATION[(i & 255) as usize] as i32;
    let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let lerp = |t: f64, a: f64, b: f64| a + t * (b - a);
    let grad = |hash: i32, x: f64, y: f64, z: f64| {
        let h = hash & 15;
        let u = if h < 8 { x } else { y };
        let v = if h < 4 {
            y
        } else if h == 12 || h == 14 {
            x
        } else {
            z
        };
        (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
    };
    let (xi, yi, zi) = (x.floor() as i32 & 255, y.floor() as i32 & 255, z.floor() as i32 & 255);
    let (x, y, z) = (x - x.floor(), y - y.floor(), z - z.floor());
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = p(xi) + yi;
    let (aa, ab) = (p(a) + zi, p(a + 1) + zi);
    let b = p(xi + 1) + yi;
    let (ba, bb) = (p(b) + zi, p(b + 1) + zi);
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(p(aa), x, y, z), grad(p(ba), x - 1.0, y, z)),
            lerp(u, grad(p(ab), x, y - 1.0, z), grad(p(bb), x - 1.0, y - 1.0, z)),
        ),
        lerp(
            v,
            lerp(u, grad(p(aa + 1), x, y, z - 1.0), grad(p(ba + 1), x - 1.0, y, z - 1.0)),
            lerp(u, grad(p(ab + 1), x, y - 1.0, z - 1.0), grad(p(bb + 1), x - 1.0, y - 1.0, z - 1.0)),
        ),
    )
}

#[test]
fn perlin_2002_matches_the_published_reference() {
    let mut seen = [false; 256];
    for &v in &PERMUTATION {
        assert!(!seen[v as usize], "{v} appears twice in the permutation");
        seen[v as usize] = true;
    }
    // The value the reference implementation prints (also the Rosetta Code task's answer).
    let published = 0.136_919_958_784_000_12f64;
    assert!((perlin_reference(3.14, 42.0, 7.0) - published).abs() < 1e-15);
    assert!((perlin2002(3.14, 42.0, 7.0, [0; 3]) as f64 - published).abs() < 1e-6);
    // And through the node, at many points.
    let points = Rng(7).points(5000, -20.0, 20.0);
    let values = eval_single("perlin_2002", &[("frequency", f(1.0))], &points)[0].channel(0).to_vec();
    for (p, v) in points.iter().zip(values) {
        let r = perlin_reference(p[0] as f64, p[1] as f64, p[2] as f64);
        assert!((v as f64 - r).abs() < 1e-6, "at {p:?}: {v} vs reference {r}");
    }
}

fn fractal_params(seed: i64) -> Vec<(&'static str, ParamValue)> {
    vec![
        ("octaves", i(5)),
        ("amplitude", f(0.7)),
        ("wavelength", f(0.3)),
        ("lacunarity", f(2.1)),
        ("gain", f(0.45)),
        ("rotation", f(20.0)),
        ("basis", t("gradient_3d")),
        ("smoothing", t("quintic")),
        ("seed", i(seed)),
    ]
}

#[test]
fn fbm_turbulence_and_ridged_equal_the_hand_written_sum() {
    let points = Rng(3).points(2000, -2.0, 2.0);
    // And on the plane z = 0, as a flat bake evaluates them (a batch of its own: the sum
    // there takes each octave's plane in one pass).
    let flat: Vec<[f32; 3]> = points.iter().map(|p| [p[0], p[1], 0.0]).collect();
    for (kind, combine) in [("fbm", 0), ("turbulence", 1), ("ridged", 2)] {
        for points in [&points, &flat] {
            let values = eval_single(kind, &fractal_params(9), points)[0].channel(0).to_vec();
            for (p, v) in points.iter().zip(values) {
                let mut sum = 0.0f64;
                for k in 0..5 {
                    let a = 0.7 * 0.45f64.powi(k);
                    let lambda = 0.3 * 2.1f64.powi(-k);
                    let th = (20.0f64 * k as f64).to_radians();
                    let q = [
                        (th.cos() * p[0] as f64 - th.sin() * p[1] as f64) / lambda,
                        (th.sin() * p[0] as f64 + th.cos() * p[1] as f64) / lambda,
                        p[2] as f64 / lambda,
                    ];
                    let lp = LatticeParams { seed: seed_hash(9 + k as u32), period: 0, smoothing: Smoothing::Quintic };
                    let n = gradient3(q[0] as f32, q[1] as f32, q[2] as f32, &lp) as f64;
                    sum += a * match combine {
                        0 => n,
                        1 => n.abs(),
                        _ => (1.0 - n.abs()).powi(2),
                    };
                }
                assert!((v as f64 - sum).abs() < 2e-4, "{kind} at {p:?}: {v} vs {sum}");
            }
        }
    }
}

/// F1 and F2 by brute force over the 9 x 9 cells around the point.
fn brute_force_cells(x: f32, y: f32, seed: u32, jitter: f32, metric: Metric) -> (f32, f32) {
    let (cx, cy) = (x.floor() as i32, y.floor() as i32);
    let mut d: Vec<f32> = Vec::new();
    for j in cy - 4..=cy + 4 {
        for i in cx - 4..=cx + 4 {
            let h = hash2(i, j, seed);
            let fx = i as f32 + feature_offset(h, 0, jitter);
            let fy = j as f32 + feature_offset(h, 1, jitter);
            d.push(metric.distance(fx - x, fy - y, 0.0));
        }
    }
    d.sort_by(f32::total_cmp);
    (d[0], d[1])
}

/// What a batch search finds for `n` points, lane by lane.
fn batch_cells(n: usize, search: impl FnOnce(&mut CellLanes)) -> Vec<Cells> {
    let (mut f1, mut f2, mut cell) = (vec![0.0; n], vec![0.0; n], vec![0; n]);
    search(&mut CellLanes { f1: &mut f1, f2: &mut f2, cell: &mut cell });
    (0..n).map(|k| Cells { f1: f1[k], f2: f2[k], cell: cell[k] }).collect()
}

#[test]
fn voronoi_matches_brute_force_and_f1_is_at_most_f2() {
    let points = Rng(11).points(4000, -30.0, 30.0);
    for metric in [Metric::Euclidean, Metric::Manhattan, Metric::Chebyshev] {
        for jitter in [0.0, 0.5, 1.0] {
            let params = CellParams { seed: seed_hash(5), period: 0, jitter, metric, need_f2: true, need_cell: true };
            for p in &points {
                let c = cells2(p[0], p[1], &params);
                let (f1, f2) = brute_force_cells(p[0], p[1], params.seed, jitter, metric);
                assert!(c.f1 <= c.f2, "F1 {} > F2 {} at {p:?}", c.f1, c.f2);
                assert!((c.f1 - f1).abs() < 1e-5, "{metric:?} jitter {jitter} at {p:?}: F1 {} vs {f1}", c.f1);
                if jitter <= 0.5 && metric != Metric::Manhattan {
                    assert!((c.f2 - f2).abs() < 1e-5, "{metric:?} jitter {jitter} at {p:?}: F2 {} vs {f2}", c.f2);
                }
            }
        }
    }
    // The batch kernel the node uses gives the same bits as the point-wise search.
    for period in [0, 5] {
        for metric in [Metric::Euclidean, Metric::Manhattan, Metric::Chebyshev] {
            for (jitter, need_f2, need_cell) in
                [(1.0, false, true), (1.0, false, false), (1.0, true, true), (0.3, true, false)]
            {
                let params = CellParams { seed: seed_hash(2), period, jitter, metric, need_f2, need_cell };
                // F2 and the cell are only searched for, and only read, when they are needed.
                let f2 = |c: &Cells| if need_f2 { c.f2.to_bits() } else { 0 };
                let cell = |c: &Cells| if need_cell { c.cell } else { 0 };
                // Scattered points, then rows of an image at two scales (blocks of lanes
                // in one cell, across two, and across the tiling period's seam).
                let rows =
                    (0..24).flat_map(|r| (0..160).map(move |c| [c as f32 * 0.07 - 6.0, r as f32 * 0.31 - 4.0, 0.0]));
                let rows = rows
                    .chain((0..8).flat_map(|r| (0..96).map(move |c| [c as f32 * 0.004 + 4.9, r as f32 * 0.6, 0.0])));
                let (x, y): (Vec<f32>, Vec<f32>) = points.iter().copied().chain(rows).map(|p| (p[0], p[1])).unzip();
                let batch = batch_cells(x.len(), |out| cells2_batch(&x, &y, &params, out));
                for (k, b) in batch.iter().enumerate() {
                    let one = cells2(x[k], y[k], &params);
                    assert_eq!(
                        (b.f1.to_bits(), f2(b), cell(b)),
                        (one.f1.to_bits(), f2(&one), cell(&one)),
                        "{metric:?} period {period} at ({}, {})",
                        x[k],
                        y[k]
                    );
                }
                // 3D: the same, with a third coordinate (and an odd-sized batch: a short
                // last block).
                let z: Vec<f32> = x.iter().zip(&y).map(|(a, b)| (a - b) * 0.7).collect();
                let n = x.len() - 3;
                let batch3 = batch_cells(n, |out| cells3_batch(&x[..n], &y[..n], &z[..n], &params, out));
                for (k, b) in batch3.iter().enumerate() {
                    let one = cells3(x[k], y[k], z[k], &params);
                    assert_eq!(
                        (b.f1.to_bits(), f2(b), cell(b)),
                        (one.f1.to_bits(), f2(&one), cell(&one)),
                        "3D {metric:?} period {period} at ({}, {}, {})",
                        x[k],
                        y[k],
                        z[k]
                    );
                }
            }
        }
    }
    // Through the node too: F1 <= F2 and F2 - F1 >= 0 for 3D cells.
    let pts = Rng(12).points(2000, -5.0, 5.0);
    let node = |feature: &str| {
        eval_single("voronoi", &[("feature", t(feature)), ("dimensions", t("3d")), ("scale", f(1.0))], &pts)[0]
            .channel(0)
            .to_vec()
    };
    let (f1, f2) = (node("f1"), node("f2"));
    assert!(f1.iter().zip(&f2).all(|(a, b)| a <= b));
}

#[test]
fn checker_uses_floor_on_negative_coordinates() {
    let pts: Vec<[f32; 3]> = (-8..8).map(|k| [k as f32 + 0.5, 0.5, 0.5]).collect();
    let mask = eval_single("checker", &[("scale", f(1.0))], &pts)[1].channel(0).to_vec();
    for (k, m) in (-8..8i32).zip(&mask) {
        assert_eq!(*m, k.rem_euclid(2) as f32, "cell x = {k}");
    }
    // Truncation would give the cells [-1, 0) and [0, 1) the same colour.
    assert_ne!(mask[7], mask[8]);
}

#[test]
fn color_ramp_hits_its_stops_exactly() {
    let stops = [
        (0.0, [0.1, 0.2, 0.3, 1.0]),
        (0.3, [0.9, 0.1, 0.4, 1.0]),
        (0.7, [0.05, 0.8, 0.6, 0.5]),
        (1.0, [1.0, 1.0, 0.0, 1.0]),
    ];
    let value = ParamValue::List(
        stops.iter().map(|(p, c)| ParamValue::List(vec![f(*p as f64), ParamValue::numbers(c)])).collect(),
    );
    for mode in ["linear", "constant", "smooth"] {
        for (pos, color) in &stops {
            let got = patina_core::nodes::color_ramp::ramp_at(
                &stops,
                ["linear", "constant", "smooth"].iter().position(|m| *m == mode).unwrap(),
                *pos,
            );
            assert_eq!(&got, color, "{mode} at {pos}");
        }
        // And through a graph: a value node into the ramp.
        for (pos, color) in &stops {
            let extra = patina_core::graph::Node {
                kind: "value".into(),
                params: [("value".to_string(), f(*pos as f64))].into(),
                ..Default::default()
            };
            let g = common::graph_with(
                "color_ramp",
                &[("stops", value.clone()), ("interpolation", t(mode))],
                &[("value", "v")],
                &[("v", extra)],
            );
            let p = patina_core::compile::compile(&g).unwrap();
            assert_eq!(
                p.eval_node(p.index["n"], &common::batch(&[[0.0; 3]]))[0].lane(0),
                color.to_vec(),
                "{mode} at {pos}"
            );
        }
    }
    let mid = patina_core::nodes::color_ramp::ramp_at(&stops, 0, 0.15);
    assert!((mid[0] - 0.5).abs() < 1e-6 && (mid[1] - 0.15).abs() < 1e-6, "linear halfway: {mid:?}");
    assert_eq!(patina_core::nodes::color_ramp::ramp_at(&stops, 1, 0.5), stops[1].1, "constant holds the lower stop");
}

#[test]
fn the_ramp_over_lanes_gives_the_point_wise_bits() {
    use patina_core::nodes::color_ramp::{ramp_at, ramp_lanes};
    let ramps: [&[(f32, [f32; 4])]; 4] = [
        &[(0.2, [0.1, 0.2, 0.3, 1.0])],
        &[(0.0, [0.0, 0.0, 0.0, 1.0]), (1.0, [1.0, 0.5, 0.25, 0.0])],
        // Repeated and out-of-order positions: segments that do not grow are skipped.
        &[
            (0.1, [0.3, 0.1, 0.9, 1.0]),
            (0.4, [0.9, 0.9, 0.1, 1.0]),
            (0.4, [0.0, 1.0, 0.0, 0.5]),
            (0.3, [1.0, 0.0, 0.0, 1.0]),
            (0.8, [0.2, 0.2, 0.2, 0.2]),
        ],
        &[
            (0.0, [0.1, 0.0, 0.0, 1.0]),
            (0.25, [0.2, 0.0, 0.0, 1.0]),
            (0.5, [0.3, 0.0, 0.0, 1.0]),
            (0.75, [0.4, 0.0, 0.0, 1.0]),
            (1.0, [0.5, 0.0, 0.0, 1.0]),
        ],
    ];
    // Ends, stops themselves, NaN, infinities, and a sweep; 37 lanes (two blocks and a tail).
    let mut values = vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0, 0.1, 0.3, 0.4, 0.8, 1.0, 1.5];
    values.extend((0..27).map(|k| -0.1 + 1.2 * k as f32 / 26.0));
    for stops in ramps {
        for mode in 0..3 {
            let mut planes = vec![vec![0.0f32; values.len()]; 4];
            let mut out: Vec<&mut [f32]> = planes.iter_mut().map(Vec::as_mut_slice).collect();
            ramp_lanes(stops, mode, &values, &mut out);
            for (i, &v) in values.iter().enumerate() {
                let want = ramp_at(stops, mode, v).map(f32::to_bits);
                let got = [0, 1, 2, 3].map(|c| planes[c][i].to_bits());
                assert_eq!(got, want, "mode {mode} at {v} with {} stops", stops.len());
            }
        }
    }
}

#[test]
fn periodic_nodes_tile_left_to_right_and_top_to_bottom() {
    let cases: &[(&str, Vec<(&str, ParamValue)>)] = &[
        ("gradient_noise_2d", vec![("frequency", f(5.0)), ("period", i(5))]),
        ("gradient_noise_3d", vec![("frequency", f(6.0)), ("period", i(6))]),
        ("value_noise", vec![("frequency", f(4.0)), ("period", i(4))]),
        ("voronoi", vec![("scale", f(7.0)), ("period", i(7)), ("feature", t("f2_minus_f1"))]),
        ("fbm", vec![("wavelength", f(0.25)), ("period", i(4)), ("octaves", i(7))]),
        ("turbulence", vec![("wavelength", f(0.5)), ("period", i(2)), ("lacunarity", f(3.0))]),
        ("checker", vec![("scale", f(6.0))]),
    ];
    let along: Vec<f32> = (0..97).map(|k| k as f32 / 96.0).collect();
    for (kind, params) in cases {
        let edge = |pts: Vec<[f32; 3]>| eval_single(kind, params, &pts)[0].channel(0).to_vec();
        let left = edge(along.iter().map(|&v| [0.0, v, 0.0]).collect());
        let right = edge(along.iter().map(|&v| [1.0, v, 0.0]).collect());
        let top = edge(along.iter().map(|&u| [u, 0.0, 0.0]).collect());
        let bottom = edge(along.iter().map(|&u| [u, 1.0, 0.0]).collect());
        assert_eq!(left, right, "{kind}: left and right edges differ");
        assert_eq!(top, bottom, "{kind}: top and bottom edges differ");
        // Not trivially constant.
        assert!(left.iter().any(|v| (v - left[0]).abs() > 1e-3), "{kind}: the edge is constant");
    }
}

#[test]
fn mappings_match_hand_computed_coordinates() {
    // (mode, axis, point, expected (u, v)) with h = 2 and l = 2.
    let cases: &[(&str, &str, [f32; 3], [f32; 2])] = &[
        ("cylindrical", "xy", [0.0, 1.0, 0.5], [0.75, 0.25]),
        ("cylindrical", "xy", [-1.0, 0.0, 0.0], [1.0, 0.0]),
        ("cylindrical", "xy", [1.0, 0.0, 3.0], [0.5, 1.5]),
        ("spherical", "xy", [0.0, 0.0, 2.0], [0.5, 1.0]),
        ("spherical", "xy", [1.0, 0.0, 0.0], [0.5, 0.5]),
        ("spherical", "xy", [0.0, -1.0, 1.0], [0.25, 0.75]),
        ("planar", "xy", [2.0, 5.0, 4.0], [1.0, 2.5]),
        ("planar", "xz", [2.0, 5.0, 4.0], [1.0, 2.0]),
        ("planar", "yz", [2.0, 5.0, 4.0], [2.5, 2.0]),
    ];
    for (mode, axis, p, expected) in cases {
        let extra = [("src", patina_core::graph::Node { kind: "position".into(), ..Default::default() })];
        let g = common::graph_with(
            "mapping",
            &[("mode", t(mode)), ("axis", t(axis)), ("height", f(2.0)), ("scale", f(2.0))],
            &[("source", "src.point")],
            &extra,
        );
        let program = patina_core::compile::compile(&g).unwrap();
        let got = program.eval_node(program.index["n"], &common::batch(&[*p]))[0].lane(0);
        assert!(
            (got[0] - expected[0]).abs() < 1e-6 && (got[1] - expected[1]).abs() < 1e-6,
            "{mode} {axis} at {p:?}: {got:?}"
        );
        assert_eq!(got[2], 0.0, "the texture is sampled at p = (u, v, 0)");
    }
    // Solid texturing is the identity and mesh uv reads the surface coordinates.
    let g = common::graph_with(
        "mapping",
        &[("mode", t("solid"))],
        &[("source", "src.point")],
        &[("src", patina_core::graph::Node { kind: "position".into(), ..Default::default() })],
    );
    let program = patina_core::compile::compile(&g).unwrap();
    assert_eq!(
        program.eval_node(program.index["n"], &common::batch(&[[0.3, -2.0, 7.0]]))[0].lane(0),
        vec![0.3, -2.0, 7.0]
    );
}

#[test]
fn triplanar_weights_sum_to_one_and_follow_the_normal() {
    use patina_core::nodes::mapping::triplanar_weights;
    let mut rng = Rng(5);
    for _ in 0..5000 {
        let v = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-3);
        let n = [v[0] / l, v[1] / l, v[2] / l];
        let w = triplanar_weights(n, rng.range(0.5, 64.0), rng.range(0.0, 2.0));
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{w:?}");
        assert!(w.iter().all(|x| (0.0..=1.0).contains(x)));
    }
    assert_eq!(triplanar_weights([0.0, 0.0, 1.0], 4.0, 0.0), [1.0, 0.0, 0.0], "a flat bake sees only t(u, v)");
    let sharp = triplanar_weights([0.6, 0.0, 0.8], 32.0, 0.0);
    assert!(sharp[0] > 0.99, "a high exponent picks the dominant axis: {sharp:?}");
}

/// The distance between two f32 values in units in the last place.
fn ulps(a: f32, b: f32) -> u32 {
    let key = |x: f32| {
        let bits = x.to_bits() as i32;
        if bits < 0 {
            i32::MIN - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}

#[test]
fn our_inverse_trigonometry_is_within_a_few_ulp_of_the_exact_angle() {
    use patina_core::kernels::trig::{acos, asin, atan, atan2};
    let mut rng = Rng(99);
    let mut worst = [0u32; 4];
    let mut check = |k: usize, got: f32, exact: f64, what: String| {
        let e = ulps(got, exact as f32);
        // Near zero an ulp is tiny: an absolute 1e-7 also passes there.
        assert!(e <= 4 || (got as f64 - exact).abs() < 1e-7, "{what}: {got} vs {exact} ({e} ulp)");
        worst[k] = worst[k].max(e.min(1 << 20));
    };
    for _ in 0..200_000 {
        let scale = 10f32.powf(rng.range(-6.0, 6.0));
        let (y, x) = (rng.range(-1.0, 1.0) * scale, rng.range(-1.0, 1.0) * 10f32.powf(rng.range(-6.0, 6.0)));
        check(0, atan2(y, x), (y as f64).atan2(x as f64), format!("atan2({y}, {x})"));
        check(1, atan(y), (y as f64).atan(), format!("atan({y})"));
        let s = rng.range(-1.0, 1.0);
        check(2, asin(s), (s as f64).asin(), format!("asin({s})"));
        check(3, acos(s), (s as f64).acos(), format!("acos({s})"));
    }
    // The axes and the cut: exact quadrant angles, and +pi on the negative x axis for a
    // zero y of either sign.
    assert_eq!(atan2(0.0, 1.0), 0.0);
    assert_eq!(atan2(1.0, 0.0), std::f32::consts::FRAC_PI_2);
    assert_eq!(atan2(-1.0, 0.0), -std::f32::consts::FRAC_PI_2);
    assert_eq!(atan2(0.0, -1.0), std::f32::consts::PI);
    assert_eq!(atan2(-0.0, -1.0), std::f32::consts::PI);
    assert_eq!(atan2(0.0, 0.0), 0.0);
    assert_eq!((asin(2.0), acos(-3.0)), (std::f32::consts::FRAC_PI_2, std::f32::consts::PI));
    assert!(atan2(f32::NAN, 1.0).is_nan());
    println!("worst ulp: atan2 {}, atan {}, asin {}, acos {}", worst[0], worst[1], worst[2], worst[3]);
}

#[test]
fn enum_options_reach_kernels_as_their_rust_enums() {
    use patina_core::node::ParamKind;
    use patina_core::nodes::{blend, fractal, mapping, math, reaction_diffusion, voronoi};
    // Each declaration lists the Rust enum's names, so an index resolved by `compile` is
    // the variant a kernel matches on.
    let options = |node: &str, param: &str| -> &'static [&'static str] {
        let def = patina_core::nodes::find(node).unwrap();
        match def.param(param).unwrap().kind {
            ParamKind::Enum { options, .. } => options,
            _ => panic!("{node}.{param} is not an enum"),
        }
    };
    assert_eq!(options("math", "op"), math::Op::NAMES);
    assert_eq!(options("blend", "mode"), blend::Mode::NAMES);
    assert_eq!(options("fbm", "basis"), fractal::Basis::NAMES);
    assert_eq!(options("mapping", "mode"), mapping::Mode::NAMES);
    assert_eq!(options("voronoi", "feature"), voronoi::Feature::NAMES);
    assert_eq!(options("voronoi", "metric"), patina_core::kernels::voronoi::Metric::NAMES);
    for (k, v) in math::Op::ALL.iter().enumerate() {
        assert_eq!(*v as usize, k);
        assert_eq!(v.name(), math::Op::NAMES[k]);
    }
    // Reaction-diffusion's options are `custom`, then its presets in order.
    let presets: Vec<&str> = reaction_diffusion::PRESETS.iter().map(|p| p.0).collect();
    assert_eq!(options("reaction_diffusion", "preset")[0], "custom");
    assert_eq!(&options("reaction_diffusion", "preset")[1..], presets.as_slice());
}
