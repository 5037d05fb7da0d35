//! Whole-image operations on square, periodic planes (`size * size`, row-major), shared
//! by the buffer nodes: Gaussian blur, Sobel slopes, the Laplacian, periodic noise. Rows
//! are computed in parallel; each output texel depends only on the input, so the result
//! does not depend on the thread count.

use super::gradient::{gradient2, LatticeParams};
use super::hash::seed_hash;
use super::Smoothing;
use rayon::prelude::*;

/// The normalised Gaussian taps `w[0..=r]` (`w[k]` for offsets `+-k`) of standard
/// deviation `sigma` texels, truncated at three sigmas.
pub fn gaussian_taps(sigma: f32) -> Vec<f32> {
    if sigma <= 0.0 || !sigma.is_finite() {
        return vec![1.0];
    }
    let r = (3.0 * sigma).ceil().min(2048.0) as usize;
    let mut w: Vec<f32> = (0..=r).map(|k| (-((k * k) as f32) / (2.0 * sigma * sigma)).exp()).collect();
    let total: f32 = w[0] + 2.0 * w[1..].iter().sum::<f32>();
    w.iter_mut().for_each(|x| *x /= total);
    w
}

/// Texel index `i` of a row or column of `n`, wrapping (`periodic`) or clamped to the edge.
#[inline(always)]
pub fn edge(i: isize, n: isize, periodic: bool) -> usize {
    if (0..n).contains(&i) {
        i as usize
    } else if periodic {
        i.rem_euclid(n) as usize
    } else {
        i.clamp(0, n - 1) as usize
    }
}

/// `plane` blurred by a separable Gaussian of `sigma` texels, wrapping at the edges
/// (`periodic`) or repeating the edge texels.
pub fn gaussian_blur(plane: &[f32], size: usize, sigma: f32, periodic: bool) -> Vec<f32> {
    let w = gaussian_taps(sigma);
    if w.len() == 1 {
        return plane.to_vec();
    }
    let n = size as isize;
    let at = |i: isize| edge(i, n, periodic);
    let mut rows = vec![0.0; plane.len()];
    rows.par_chunks_mut(size).enumerate().for_each(|(y, out)| {
        let src = &plane[y * size..(y + 1) * size];
        for (x, o) in out.iter_mut().enumerate() {
            let mut acc = w[0] * src[x];
            for (k, wk) in w.iter().enumerate().skip(1) {
                let k = k as isize;
                acc += wk * (src[at(x as isize - k)] + src[at(x as isize + k)]);
            }
            *o = acc;
        }
    });
    let mut out = vec![0.0; plane.len()];
    out.par_chunks_mut(size).enumerate().for_each(|(y, out)| {
        let row = |dy: isize| &rows[at(y as isize + dy) * size..][..size];
        let centre = row(0);
        for (o, c) in out.iter_mut().zip(centre) {
            *o = w[0] * c;
        }
        for (k, wk) in w.iter().enumerate().skip(1) {
            let (up, down) = (row(-(k as isize)), row(k as isize));
            for ((o, u), d) in out.iter_mut().zip(up).zip(down) {
                *o += wk * (u + d);
            }
        }
    });
    out
}

/// Sobel slopes of `plane` per unit of texture space (`dh/du`, `dh/dv`, v down the image),
/// wrapping at the edges (`periodic`) or repeating the edge texels.
pub fn sobel(plane: &[f32], size: usize, periodic: bool) -> (Vec<f32>, Vec<f32>) {
    let n = size as isize;
    let at = |x: isize, y: isize| plane[edge(y, n, periodic) * size + edge(x, n, periodic)];
    // The kernel sums 8 texel differences two texels apart: 8 * 2 / size per unit slope.
    let scale = size as f32 / 8.0;
    let mut dx = vec![0.0; plane.len()];
    let mut dy = vec![0.0; plane.len()];
    dx.par_chunks_mut(size).zip(dy.par_chunks_mut(size)).enumerate().for_each(|(y, (rx, ry))| {
        let y = y as isize;
        for x in 0..n {
            let gx = (at(x + 1, y - 1) + 2.0 * at(x + 1, y) + at(x + 1, y + 1))
                - (at(x - 1, y - 1) + 2.0 * at(x - 1, y) + at(x - 1, y + 1));
            let gy = (at(x - 1, y + 1) + 2.0 * at(x, y + 1) + at(x + 1, y + 1))
                - (at(x - 1, y - 1) + 2.0 * at(x, y - 1) + at(x + 1, y - 1));
            rx[x as usize] = gx * scale;
            ry[x as usize] = gy * scale;
        }
    });
    (dx, dy)
}

/// Periodic fractal noise over the unit square, `octaves` of 2D gradient noise from
/// `frequency` cells across (rounded to a whole number so it tiles), doubling the
/// frequency and halving the amplitude each time; in about `[0, 1]`.
pub fn periodic_noise(size: usize, frequency: f32, octaves: u32, seed: u32) -> Vec<f32> {
    let mut out = vec![0.0; size * size];
    out.par_chunks_mut(size).enumerate().for_each(|(y, row)| {
        let v = (y as f32 + 0.5) / size as f32;
        for (x, o) in row.iter_mut().enumerate() {
            let u = (x as f32 + 0.5) / size as f32;
            let (mut sum, mut amp, mut total) = (0.0, 1.0, 0.0);
            for k in 0..octaves.max(1) {
                let cells = (frequency.max(1.0).round() as i32) << k.min(12);
                let p = LatticeParams {
                    seed: seed_hash(seed.wrapping_add(k)),
                    period: cells,
                    smoothing: Smoothing::Quintic,
                };
                sum += amp * gradient2(u * cells as f32, v * cells as f32, &p);
                total += amp;
                amp *= 0.5;
            }
            *o = 0.5 + 0.5 * sum / total;
        }
    });
    out
}

/// The smallest and largest value of `plane` (ignoring NaNs; `(0, 0)` if none).
pub fn range(plane: &[f32]) -> (f32, f32) {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for &x in plane {
        if x.is_finite() {
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    if lo > hi {
        (0.0, 0.0)
    } else {
        (lo, hi)
    }
}
