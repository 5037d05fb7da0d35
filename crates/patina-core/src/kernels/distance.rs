//! The exact Euclidean distance transform (Felzenszwalb and Huttenlocher 2012, "Distance
//! Transforms of Sampled Functions"): two passes of the 1D lower envelope of parabolas,
//! columns then rows, periodic when the image tiles.

use rayon::prelude::*;

/// "Far": large but finite, so that differences never make NaN.
const FAR: f32 = 1.0e20;

/// The squared 1D distance transform of `f` (0 on features, `FAR` elsewhere) into `d`.
fn edt_1d(f: &[f32], d: &mut [f32]) {
    let n = f.len();
    let mut v = vec![0usize; n];
    let mut z = vec![0.0f32; n + 1];
    let mut k = 0;
    z[0] = -FAR;
    z[1] = FAR;
    let sq = |q: usize| (q * q) as f32;
    for q in 1..n {
        let mut s = ((f[q] + sq(q)) - (f[v[k]] + sq(v[k]))) / (2.0 * q as f32 - 2.0 * v[k] as f32);
        while s <= z[k] && k > 0 {
            k -= 1;
            s = ((f[q] + sq(q)) - (f[v[k]] + sq(v[k]))) / (2.0 * q as f32 - 2.0 * v[k] as f32);
        }
        if s <= z[k] {
            // k == 0 and the new parabola is lower everywhere left of it.
            v[0] = q;
            z[0] = -FAR;
            z[1] = FAR;
            continue;
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = FAR;
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f32 {
            k += 1;
        }
        let dq = q as f32 - v[k] as f32;
        *out = dq * dq + f[v[k]];
    }
}

/// One line's transform, with `margin` texels of the line wrapped on each side when periodic.
fn line(f: &[f32], periodic: bool, margin: usize) -> Vec<f32> {
    let n = f.len();
    if !periodic {
        let mut d = vec![0.0; n];
        edt_1d(f, &mut d);
        return d;
    }
    let m = margin.min(n);
    let ext: Vec<f32> = (0..n + 2 * m).map(|i| f[(i + n - m) % n]).collect();
    let mut d = vec![0.0; ext.len()];
    edt_1d(&ext, &mut d);
    d[m..m + n].to_vec()
}

/// The distance in texels from every texel of a `size x size` image to the nearest texel
/// where `feature` holds, exact up to `reach` texels (beyond it, at least `reach`).
pub fn distance(features: &[bool], size: usize, periodic: bool, reach: usize) -> Vec<f32> {
    let margin = reach + 1;
    let init: Vec<f32> = features.iter().map(|&f| if f { 0.0 } else { FAR }).collect();
    // Columns: transpose, transform each row, transpose back.
    let cols: Vec<Vec<f32>> = (0..size)
        .into_par_iter()
        .map(|x| {
            let col: Vec<f32> = (0..size).map(|y| init[y * size + x]).collect();
            line(&col, periodic, margin)
        })
        .collect();
    let rows: Vec<Vec<f32>> = (0..size)
        .into_par_iter()
        .map(|y| {
            let row: Vec<f32> = (0..size).map(|x| cols[x][y]).collect();
            line(&row, periodic, margin)
        })
        .collect();
    rows.into_iter().flatten().map(|d2| d2.min(FAR).sqrt()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let size = 23;
        let mut f = vec![false; size * size];
        for &(x, y) in &[(3, 4), (17, 9), (11, 20), (0, 0)] {
            f[y * size + x] = true;
        }
        for periodic in [false, true] {
            let d = distance(&f, size, periodic, size);
            for y in 0..size {
                for x in 0..size {
                    let mut best = f32::MAX;
                    for (i, _) in f.iter().enumerate().filter(|(_, v)| **v) {
                        let (fx, fy) = ((i % size) as f32, (i / size) as f32);
                        let mut dx = (x as f32 - fx).abs();
                        let mut dy = (y as f32 - fy).abs();
                        if periodic {
                            dx = dx.min(size as f32 - dx);
                            dy = dy.min(size as f32 - dy);
                        }
                        best = best.min((dx * dx + dy * dy).sqrt());
                    }
                    assert!(
                        (d[y * size + x] - best).abs() < 1e-4,
                        "({x}, {y}) {periodic}: {} vs {best}",
                        d[y * size + x]
                    );
                }
            }
        }
    }
}
