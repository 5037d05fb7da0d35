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

/// Column or row `q` of a line of `n`, wrapped (`periodic`) or clamped onto it, for a `q`
/// at most one length off the line (`-n <= q < 2 n`; further is held there): [`edge`]
/// without a division, in `i32` lanes that run in SIMD.
#[inline(always)]
pub fn edge_near(q: i32, n: i32, periodic: bool) -> i32 {
    let q = q.clamp(-n, 2 * n - 1);
    if !periodic {
        q.clamp(0, n - 1)
    } else if q < 0 {
        q + n
    } else if q >= n {
        q - n
    } else {
        q
    }
}

/// `plane` averaged over blocks of `factor x factor` texels (wrapping or clamping past its
/// edges), and the new side; `plane` itself for a factor of 1.
pub fn block_average(
    plane: &[f32],
    size: usize,
    factor: usize,
    periodic: bool,
) -> (std::borrow::Cow<'_, [f32]>, usize) {
    if factor <= 1 {
        return (std::borrow::Cow::Borrowed(plane), size);
    }
    let side = size.div_ceil(factor);
    let n = size as isize;
    let mut out = crate::kernels::plane::zeroed(side * side);
    out.par_chunks_mut(side).enumerate().for_each(|(j, row)| {
        for (i, o) in row.iter_mut().enumerate() {
            let mut sum = 0.0;
            for y in j * factor..(j + 1) * factor {
                let line = &plane[edge(y as isize, n, periodic) * size..][..size];
                for x in i * factor..(i + 1) * factor {
                    sum += line[edge(x as isize, n, periodic)];
                }
            }
            *o = sum / (factor * factor) as f32;
        }
    });
    (std::borrow::Cow::Owned(out), side)
}

/// The largest standard deviation, in texels, blurred with exact Gaussian taps; wider ones
/// take [`BOX_PASSES`] box filters, whose cost does not grow with the radius.
pub const EXACT_SIGMA: f32 = 3.0;
/// Box filters that make a wide Gaussian (four: a cubic B-spline, smooth to its second
/// derivative, so the Laplacian of a blurred height has no steps).
pub const BOX_PASSES: usize = 4;

/// `plane` blurred by a separable Gaussian of `sigma` texels, wrapping at the edges
/// (`periodic`) or repeating the edge texels. Up to [`EXACT_SIGMA`] with exact taps,
/// wider by [`BOX_PASSES`] running-sum box filters of the same variance (Kovesi 2010,
/// "Fast almost-Gaussian filtering"): the same work per texel at any radius.
pub fn gaussian_blur(plane: &[f32], size: usize, sigma: f32, periodic: bool) -> Vec<f32> {
    if sigma > EXACT_SIGMA && sigma.is_finite() {
        return box_blur(plane, size, &box_radii(sigma), periodic);
    }
    let w = gaussian_taps(sigma);
    if w.len() == 1 {
        return plane.to_vec();
    }
    let r = w.len() - 1;
    let mut out = super::plane::zeroed(plane.len());
    // Bands of rows in parallel. A band blurs along the rows it reads (its own and `r` on
    // each side) one at a time into a ring of the last `2 r + 1`, and down the columns of
    // the ring as soon as it holds an output row's: the ring stays in the cache, and
    // there is no intermediate image.
    let m = 2 * r + 1;
    // The taps' texels along a padded row.
    let along_row: Vec<(usize, usize)> = (0..=r).map(|k| (r - k, r + k)).collect();
    out.par_chunks_mut(BAND * size).enumerate().for_each_init(
        || (vec![0.0f32; size + 2 * r], vec![0.0f32; m * ring_stride(size)], Vec::with_capacity(r + 1)),
        |(padded, ring, slots), (b, chunk)| {
            let stride = ring_stride(size);
            let y0 = (b * BAND) as isize;
            // Row `j` of the band's rows along (image row `y0 + j - r`) into its slot.
            let mut along = |j: usize, ring: &mut [f32]| {
                pad_row(plane, size, y0 + j as isize - r as isize, periodic, padded);
                taps(padded, &along_row, &w, &mut ring[j % m * stride..][..size]);
            };
            for j in 0..2 * r {
                along(j, ring);
            }
            for (dy, o) in chunk.chunks_mut(size).enumerate() {
                along(dy + 2 * r, ring);
                slots.clear();
                slots.extend((0..=r).map(|k| ((dy + r - k) % m * stride, (dy + r + k) % m * stride)));
                taps(ring, slots, &w, o);
            }
        },
    );
    out
}

/// The distance between the rows of the exact blur's ring: a cache line more than a row,
/// since rows a power of two apart would share the cache's sets, and the column taps read
/// `2 r + 1` of them at once.
const fn ring_stride(size: usize) -> usize {
    size + 16
}

/// Rows per task of the exact blur (each recomputes the `2 r` rows around it along the
/// rows: a few percent).
const BAND: usize = 64;

/// Texels a blur keeps in registers at once while it adds up all its taps (two AVX2 or one
/// AVX-512 register): each output is stored once, not once per tap.
const LANES: usize = 16;

/// `out[x] = w[0] data[s0 + x] + sum_k w[k] (data[up_k + x] + data[down_k + x])` where
/// `slots[k] = (up_k, down_k)` are the starts of the texels `k` before and after (`slots[0]`
/// the texel itself, twice): along a padded row (`slots[k] = (r - k, r + k)`) or down the
/// rows of the ring. The taps are added in order (the same sums, bit for bit, as one texel
/// at a time), [`LANES`] texels' sums in registers, in the CPU's widest SIMD copy.
fn taps(data: &[f32], slots: &[(usize, usize)], w: &[f32], out: &mut [f32]) {
    #[inline(always)]
    fn each(data: &[f32], slots: &[(usize, usize)], w: &[f32], out: &mut [f32]) {
        let blocks = out.len() / LANES * LANES;
        let (body, tail) = out.split_at_mut(blocks);
        for (b, o) in body.chunks_exact_mut(LANES).enumerate() {
            let x = b * LANES;
            // Not `array::from_fn`: its closure would run outside the SIMD copy.
            let mut acc = [0.0f32; LANES];
            for (a, c) in acc.iter_mut().zip(&data[slots[0].0 + x..][..LANES]) {
                *a = w[0] * c;
            }
            for (&wk, &(up, down)) in w.iter().zip(slots).skip(1) {
                let (up, down) = (&data[up + x..][..LANES], &data[down + x..][..LANES]);
                for j in 0..LANES {
                    acc[j] += wk * (up[j] + down[j]);
                }
            }
            o.copy_from_slice(&acc);
        }
        for (x, o) in (blocks..).zip(tail) {
            *o = w[0] * data[slots[0].0 + x];
            for (&wk, &(up, down)) in w.iter().zip(slots).skip(1) {
                *o += wk * (data[up + x] + data[down + x]);
            }
        }
    }
    super::simd_call!(each(data: &[f32], slots: &[(usize, usize)], w: &[f32], out: &mut [f32]))
}

/// Row `y` of a `size`-texel-wide `plane` into `padded`, with `r` texels of its edges
/// (wrapped or repeated) on each side, so that taps across it run without a test per texel.
pub(crate) fn pad_row(plane: &[f32], size: usize, y: isize, periodic: bool, padded: &mut [f32]) {
    let n = size as isize;
    let r = (padded.len() - size) / 2;
    let src = &plane[edge(y, n, periodic) * size..][..size];
    padded[r..r + size].copy_from_slice(src);
    for e in 0..r {
        padded[e] = src[edge(e as isize - r as isize, n, periodic)];
        padded[r + size + e] = src[edge((size + e) as isize, n, periodic)];
    }
}

/// The radii of [`BOX_PASSES`] box filters whose sum has variance close to `sigma^2`
/// (Kovesi's widths: the passes differ by at most one step).
fn box_radii(sigma: f32) -> Vec<usize> {
    let n = BOX_PASSES as f64;
    let var = (sigma as f64).powi(2);
    let ideal = (12.0 * var / n + 1.0).sqrt();
    let mut wl = ideal.floor() as i64;
    if wl % 2 == 0 {
        wl -= 1;
    }
    let wl = wl.max(1);
    let wl_f = wl as f64;
    let m = ((12.0 * var - n * wl_f * wl_f - 4.0 * n * wl_f - 3.0 * n) / (-4.0 * wl_f - 4.0)).round() as i64;
    (0..BOX_PASSES as i64).map(|i| if i < m { (wl - 1) as usize / 2 } else { (wl + 1) as usize / 2 }).collect()
}

/// Rows of the image [`box_blur`] sums down in one go: fixed, so that where a running
/// sum starts (and so its rounding) does not depend on the thread count.
const BANDS: usize = 16;

/// `plane` through box filters of `radii`, along rows then down columns, with running
/// sums (in f64, so that they do not drift along a 16384-texel line).
fn box_blur(plane: &[f32], size: usize, radii: &[usize], periodic: bool) -> Vec<f32> {
    let n = size as isize;
    let at = |i: isize| edge(i, n, periodic);
    let mut out = super::plane::copied(plane);
    out.par_chunks_mut(size).for_each(|row| {
        let mut tmp = vec![0.0f32; size];
        for &r in radii {
            let (r, inv) = (r as isize, 1.0 / (2 * r + 1) as f64);
            let mut sum: f64 = (-r..=r).map(|k| row[at(k)] as f64).sum();
            for (x, t) in tmp.iter_mut().enumerate() {
                *t = (sum * inv) as f32;
                let x = x as isize;
                sum += row[at(x + r + 1)] as f64 - row[at(x - r)] as f64;
            }
            row.copy_from_slice(&tmp);
        }
    });
    let mut next = super::plane::zeroed(plane.len());
    let band = size.div_ceil(BANDS).max(1);
    for &r in radii {
        let (r, inv) = (r as isize, 1.0 / (2 * r + 1) as f64);
        let src = &out;
        let row = |y: isize| &src[at(y) * size..][..size];
        next.par_chunks_mut(band * size).enumerate().for_each(|(b, chunk)| {
            let y0 = (b * band) as isize;
            let mut acc = vec![0.0f64; size];
            for k in -r..=r {
                acc.iter_mut().zip(row(y0 + k)).for_each(|(a, v)| *a += *v as f64);
            }
            for (dy, o) in chunk.chunks_mut(size).enumerate() {
                let y = y0 + dy as isize;
                o.iter_mut().zip(&acc).for_each(|(o, a)| *o = (a * inv) as f32);
                let (add, sub) = (row(y + r + 1), row(y - r));
                for ((a, p), m) in acc.iter_mut().zip(add).zip(sub) {
                    *a += *p as f64 - *m as f64;
                }
            }
        });
        std::mem::swap(&mut out, &mut next);
    }
    out
}

/// Sobel slopes of `plane` per unit of texture space (`dh/du`, `dh/dv`, v down the image),
/// wrapping at the edges (`periodic`) or repeating the edge texels.
pub fn sobel(plane: &[f32], size: usize, periodic: bool) -> (Vec<f32>, Vec<f32>) {
    // The kernel sums 8 texel differences two texels apart: 8 * 2 / size per unit slope.
    let scale = size as f32 / 8.0;
    let mut dx = super::plane::zeroed(plane.len());
    let mut dy = super::plane::zeroed(plane.len());
    dx.par_chunks_mut(size).zip(dy.par_chunks_mut(size)).enumerate().for_each_init(
        || [vec![0.0f32; size + 2], vec![0.0f32; size + 2], vec![0.0f32; size + 2]],
        |rows, (y, (rx, ry))| {
            // The rows above, at and below, each with its edge texel (wrapped or repeated)
            // on both sides: `p[x + 1]` is texel `x`.
            for (padded, dy) in rows.iter_mut().zip(-1..=1) {
                pad_row(plane, size, y as isize + dy, periodic, padded);
            }
            sobel_row(rows, scale, rx, ry);
        },
    );
    (dx, dy)
}

/// One row of [`sobel`] from its padded rows above, at and below, in the CPU's widest
/// SIMD copy (the sums in the order of one texel at a time).
fn sobel_row(rows: &[Vec<f32>; 3], scale: f32, rx: &mut [f32], ry: &mut [f32]) {
    #[inline(always)]
    fn each(rows: &[Vec<f32>; 3], scale: f32, rx: &mut [f32], ry: &mut [f32]) {
        let n = rx.len();
        let [u, m, d] = rows;
        let (u, m, d) = (&u[..n + 2], &m[..n + 2], &d[..n + 2]);
        for (x, (ox, oy)) in rx.iter_mut().zip(ry.iter_mut()).enumerate() {
            let gx = (u[x + 2] + 2.0 * m[x + 2] + d[x + 2]) - (u[x] + 2.0 * m[x] + d[x]);
            let gy = (d[x] + 2.0 * d[x + 1] + d[x + 2]) - (u[x] + 2.0 * u[x + 1] + u[x + 2]);
            *ox = gx * scale;
            *oy = gy * scale;
        }
    }
    super::simd_call!(each(rows: &[Vec<f32>; 3], scale: f32, rx: &mut [f32], ry: &mut [f32]))
}

/// Periodic fractal noise over the unit square, `octaves` of 2D gradient noise from
/// `frequency` cells across (rounded to a whole number so it tiles), doubling the
/// frequency and halving the amplitude each time; in about `[0, 1]`.
pub fn periodic_noise(size: usize, frequency: f32, octaves: u32, seed: u32) -> Vec<f32> {
    let mut out = super::plane::zeroed(size * size);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wide_blurs_match_the_gaussian() {
        // A bright texel blurred wide: the box passes' spread is the Gaussian's, and the
        // peak within the few per cent that four boxes are flatter than a Gaussian.
        let size = 128;
        let mut plane = vec![0.0; size * size];
        plane[64 * size + 64] = 1.0;
        for sigma in [3.5f32, 6.0, 11.3] {
            let fast = gaussian_blur(&plane, size, sigma, true);
            let w = gaussian_taps(sigma);
            let total: f32 = fast.iter().sum();
            assert!((total - 1.0).abs() < 1e-4, "sigma {sigma}: total {total}");
            let var: f32 = (0..size).map(|x| fast[64 * size + x] * ((x as f32 - 64.0).powi(2))).sum::<f32>()
                / (0..size).map(|x| fast[64 * size + x]).sum::<f32>();
            assert!((var.sqrt() - sigma).abs() < 0.15, "sigma {sigma}: measured {}", var.sqrt());
            let peak = fast[64 * size + 64];
            let exact = w[0] * w[0];
            assert!((peak - exact).abs() < 0.12 * exact, "sigma {sigma}: peak {peak} vs {exact}");
        }
    }
}
