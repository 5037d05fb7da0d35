//! The buffer kernels alone, on mask images given to them (no rasterising), against the
//! `imageproc` crate on the same masks, side by side in one run; the masks are written as
//! PNG files for `benches/opencv_buffers.py`, which times OpenCV on them.
//!
//! Exact distance (to the nearest texel outside the shape, as OpenCV's and imageproc's
//! transforms measure it), connected regions (Patina's flood fill also gives every region
//! its value, colour, gradient and size: 7 planes) and Gaussian blur at sigma 2, 20 and
//! 200 texels. `PATINA_BENCH_KERNEL_SIZE` sets the side (4096). Then the relief filters
//! alone on heights given to them (no contender: their target is 40 ns a texel at any
//! radius): ambient occlusion, curvature and slope blur, on the brick mask blurred into a
//! bevelled height and on a rolling height whose slopes turn everywhere.

use patina::buffer::BufferImage;
use patina::kernels::distance::distance;
use patina::kernels::image::gaussian_blur;
use patina::nodes::flood_fill::{fill, FillLook};
use patina::nodes::relief::{bends, occlusion, Occlusion};
use patina::nodes::slope_blur::smear;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// A mask: 1 inside the shapes, 0 outside.
struct Mask {
    name: &'static str,
    side: usize,
    inside: Vec<bool>,
}

impl Mask {
    /// A disc of radius 0.4 of the side at the centre.
    fn disc(side: usize) -> Mask {
        let c = side as f32 / 2.0;
        let r2 = (0.4 * side as f32).powi(2);
        let inside = (0..side * side)
            .map(|i| {
                let (x, y) = ((i % side) as f32 + 0.5 - c, (i / side) as f32 + 0.5 - c);
                x * x + y * y <= r2
            })
            .collect();
        Mask { name: "disc", side, inside }
    }

    /// Running-bond bricks, 16 rows of 8, mortar 1/64 of a brick's height wide: 136
    /// regions (the half bricks at the ends included).
    fn bricks(side: usize) -> Mask {
        let row_h = side / 16;
        let mortar = (row_h / 8).max(1);
        let brick_w = side / 8;
        let inside = (0..side * side)
            .map(|i| {
                let (x, y) = (i % side, i / side);
                let row = y / row_h;
                let shift = if row % 2 == 1 { brick_w / 2 } else { 0 };
                let bx = (x + shift) % brick_w;
                y % row_h >= mortar && bx >= mortar
            })
            .collect();
        Mask { name: "bricks", side, inside }
    }

    fn gray(&self) -> image::GrayImage {
        gray(self.side, &self.inside)
    }
}

/// A mask as an 8-bit image: 255 where it holds, 0 elsewhere.
fn gray(side: usize, mask: &[bool]) -> image::GrayImage {
    let bytes = mask.iter().map(|&v| if v { 255 } else { 0 }).collect();
    image::GrayImage::from_raw(side as u32, side as u32, bytes).expect("a square mask")
}

/// The best of `runs` runs of `work` on a pool of `threads`.
fn best(threads: usize, runs: usize, work: &(dyn Fn() + Sync)) -> Duration {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            pool.install(work);
            t.elapsed()
        })
        .min()
        .expect("at least one run")
}

/// One line of the table: Patina's time per texel on one thread and all, and each
/// contender's (one thread), as ratios (theirs / ours: above 1, Patina is faster).
fn line(what: &str, texels: usize, ours: [Duration; 2], theirs: &[(&str, Option<Duration>)]) {
    let ns = |d: Duration| d.as_secs_f64() * 1e9 / texels as f64;
    let mut text = format!("  {what:<28} patina {:>7.2} ns ({:>6.2} ns on all threads)", ns(ours[0]), ns(ours[1]));
    for (who, t) in theirs {
        match t {
            Some(t) => {
                text += &format!("   {who} {:>7.2} ns = {:.2}x", ns(*t), t.as_secs_f64() / ours[0].as_secs_f64())
            }
            None => text += &format!("   {who}: skipped (O(sigma), minutes)"),
        }
    }
    println!("{text}");
}

/// Times every kernel on both masks; see the module's doc.
pub fn alone(threads: &[usize]) {
    let side: usize = std::env::var("PATINA_BENCH_KERNEL_SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(4096);
    let all = *threads.last().expect("a thread count");
    let dir = std::env::temp_dir().join("patina-bench-masks");
    std::fs::create_dir_all(&dir).expect("a folder for the masks");
    println!("Buffer kernels alone on {side}^2 masks (best of 3; per texel; ratio = imageproc / patina, one thread)");
    for mask in [Mask::disc(side), Mask::bricks(side)] {
        let picture = mask.gray();
        let file = dir.join(format!("{}_{side}.png", mask.name));
        picture.save(&file).expect("mask written");
        println!(" {} ({})", mask.name, file.display());
        let texels = side * side;
        let time = |t: usize, work: &(dyn Fn() + Sync)| best(t, 3, work);
        let outside: Vec<bool> = mask.inside.iter().map(|&v| !v).collect();
        let ours = |work: &(dyn Fn() + Sync)| [time(1, work), time(all, work)];
        let d = ours(&|| drop(std::hint::black_box(distance(&outside, side, false, side))));
        // imageproc measures to the nearest non-zero texel: the outside is the feature.
        let out_img = gray(side, &outside);
        let ip = time(1, &|| {
            let sq = imageproc::distance_transform::euclidean_squared_distance_transform(&out_img);
            let v: Vec<f32> = sq.iter().map(|d| d.sqrt() as f32).collect();
            drop(std::hint::black_box(v));
        });
        line("exact distance", texels, d, &[("imageproc", Some(ip))]);
        // Every output (value, colour, gradient, size), then the value alone: what a bake
        // reading one output computes, and what a labelling gives.
        let look = FillLook { seed: 1, angle: 0.0, random_angle: false, wanted: [true; 4] };
        let f = ours(&|| drop(std::hint::black_box(fill(&mask.inside, side, false, &look))));
        let value = FillLook { wanted: [true, false, false, false], ..look };
        let v = ours(&|| drop(std::hint::black_box(fill(&mask.inside, side, false, &value))));
        let ip = time(1, &|| {
            let labels = imageproc::region_labelling::connected_components(
                &picture,
                imageproc::region_labelling::Connectivity::Four,
                image::Luma([0u8]),
            );
            drop(std::hint::black_box(labels));
        });
        line("flood fill, every output", texels, f, &[("imageproc", Some(ip))]);
        line("flood fill, value only", texels, v, &[("imageproc", Some(ip))]);
        if mask.name == "disc" {
            // The floor under the flood fill: its planes written once, fresh from the
            // system (whose zeroing of the pages is in the time too), and nothing else.
            for (what, planes) in [("fresh planes written: 7", 7), ("fresh planes written: 1", 1)] {
                let written = ours(&|| {
                    let mut data = patina::kernels::plane::zeroed::<f32>(planes * texels);
                    data.par_chunks_mut(side * 16).for_each(|band| band.fill(1.0));
                    drop(std::hint::black_box(data));
                });
                line(what, texels, written, &[]);
            }
        }
        if mask.name != "disc" {
            continue;
        }
        let plane: Vec<f32> = mask.inside.iter().map(|&v| v as u8 as f32).collect();
        let fimg = image::ImageBuffer::<image::Luma<f32>, Vec<f32>>::from_raw(side as u32, side as u32, plane.clone())
            .expect("a square plane");
        for sigma in [2.0f32, 20.0, 200.0] {
            let b = ours(&|| drop(std::hint::black_box(gaussian_blur(&plane, side, sigma, false))));
            let ip = (sigma <= 20.0)
                .then(|| time(1, &|| drop(std::hint::black_box(imageproc::filter::gaussian_blur_f32(&fimg, sigma)))));
            line(&format!("gaussian blur sigma {sigma}"), texels, b, &[("imageproc", ip)]);
        }
    }
    println!("  (OpenCV on the same files: python3 benches/opencv_buffers.py {})\n", dir.display());
    relief(side, all);
}

/// Ambient occlusion, curvature and slope blur alone on two heights at several radii (in
/// texture units, the nodes' own), one thread and `all`.
fn relief(side: usize, all: usize) {
    let bricks: Vec<f32> = Mask::bricks(side).inside.iter().map(|&v| v as u8 as f32).collect();
    let bevelled = gaussian_blur(&bricks, side, side as f32 / 512.0, true);
    let rolling: Vec<f32> = (0..side * side)
        .map(|i| {
            let (x, y) = ((i % side) as f32 / side as f32, (i / side) as f32 / side as f32);
            let tau = std::f32::consts::TAU;
            0.5 + 0.2 * (tau * (3.0 * x + 2.0 * y)).sin() * (tau * 5.0 * y).cos()
                + 0.1 * (tau * (11.0 * x - 7.0 * y)).sin()
        })
        .collect();
    println!("Relief filters alone on {side}^2 heights (best of 3; per texel; target 40 ns at any radius)");
    let texels = side * side;
    let ours = |work: &(dyn Fn() + Sync)| [best(1, 3, work), best(all, 3, work)];
    for (name, h) in [("bevelled bricks", &bevelled), ("rolling", &rolling)] {
        println!(" {name}");
        for radius in [0.005f32, 0.03, 0.1, 0.3] {
            let look = Occlusion {
                radius: radius * side as f32,
                depth: 0.05 * side as f32,
                steps: 12,
                contrast: 1.0,
                periodic: true,
            };
            let t = ours(&|| drop(std::hint::black_box(occlusion(h, side, &look))));
            line(&format!("ambient occlusion r {radius}"), texels, t, &[]);
        }
        for radius in [0.002f32, 0.01, 0.1] {
            let t = ours(&|| drop(std::hint::black_box(bends(h, side, radius, 4.0, true))));
            line(&format!("curvature r {radius}"), texels, t, &[]);
        }
        let source = BufferImage::from_planes(side, 1, patina::kernels::plane::copied(h)).wrapping(true);
        for length in [0.005f32, 0.02, 0.1] {
            let t = ours(&|| {
                let (gx, gy) = patina::kernels::image::sobel(h, side, true);
                drop(std::hint::black_box(smear(&source, &gx, &gy, length * side as f32, 16)))
            });
            line(&format!("slope blur length {length}"), texels, t, &[]);
        }
    }
    println!();
}
