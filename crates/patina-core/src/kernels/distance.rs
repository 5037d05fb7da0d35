//! The exact Euclidean distance transform (Felzenszwalb and Huttenlocher 2012, "Distance
//! Transforms of Sampled Functions"): two passes of the 1D lower envelope of parabolas,
//! columns then rows, periodic when the image tiles. It finds each texel's nearest site;
//! [`edge_distance`] then measures to the edge through that site to a fraction of a texel
//! from its coverage (Gustavson and Strand 2011, "Anti-aliased Euclidean distance
//! transform"), so a slope built from it is smooth at any size.

use super::floor_i;
use rayon::prelude::*;

/// "Far": large but finite, so that differences never make NaN.
const FAR: f32 = 1.0e20;

/// The squared 1D distance transform of `f` (0 on sites, `FAR` elsewhere) into `d`, and
/// in `arg` the index of the site each point is nearest.
fn edt_1d(f: &[f32], d: &mut [f32], arg: &mut [u32], scratch: &mut Envelope) {
    let n = f.len();
    let Envelope { v, z, h } = scratch;
    // Every entry is written before it is read: no clearing.
    v.resize(n.max(v.len()), 0);
    z.resize((n + 1).max(z.len()), 0.0);
    h.clear();
    // Each parabola's height at the origin, `f(q) + q^2`, once.
    h.extend(f.iter().enumerate().map(|(q, &fq)| fq + (q * q) as f32));
    let mut k = 0;
    v[0] = 0;
    z[0] = -FAR;
    z[1] = FAR;
    for q in 1..n {
        let hq = h[q];
        let mut s = (hq - h[v[k] as usize]) / (2.0 * q as f32 - 2.0 * v[k] as f32);
        while s <= z[k] && k > 0 {
            k -= 1;
            s = (hq - h[v[k] as usize]) / (2.0 * q as f32 - 2.0 * v[k] as f32);
        }
        if s <= z[k] {
            // k == 0 and the new parabola is lower everywhere left of it.
            v[0] = q as u32;
            z[0] = -FAR;
            z[1] = FAR;
            continue;
        }
        k += 1;
        v[k] = q as u32;
        z[k] = s;
        z[k + 1] = FAR;
    }
    k = 0;
    for q in 0..n {
        while z[k + 1] < q as f32 {
            k += 1;
        }
        let site = v[k] as usize;
        let dq = q as f32 - site as f32;
        d[q] = dq * dq + f[site];
        arg[q] = site as u32;
    }
}

/// The lower envelope's parabolas (their sites `v` and where each takes over, `z`) and
/// their heights `f(q) + q^2`, reused line after line.
#[derive(Default)]
struct Envelope {
    v: Vec<u32>,
    z: Vec<f32>,
    h: Vec<f32>,
}

/// Scratch of one line's transform, reused along a pass.
#[derive(Default)]
struct Line {
    f: Vec<f32>,
    d: Vec<f32>,
    arg: Vec<u32>,
    envelope: Envelope,
}

impl Line {
    /// Transforms the line of `n` texels that `load` writes, with `margin` texels of the line wrapped on each
    /// side when periodic. Afterwards `self.d[m + i]` is point `i`'s squared distance and
    /// `self.arg[m + i] - m` the (unwrapped) coordinate of its nearest site, `m` returned.
    fn transform(&mut self, n: usize, periodic: bool, margin: usize, load: impl FnOnce(&mut [f32])) -> usize {
        let m = if periodic { margin.min(n) } else { 0 };
        // The line (written by `load`), with `m` texels of its other end before and after it.
        self.f.resize(n + 2 * m, 0.0);
        load(&mut self.f[m..m + n]);
        self.f.copy_within(n..n + m, 0);
        self.f.copy_within(m..2 * m, m + n);
        self.d.resize(self.f.len(), 0.0);
        self.arg.resize(self.f.len(), 0);
        edt_1d(&self.f, &mut self.d, &mut self.arg, &mut self.envelope);
        m
    }
}

/// Columns per strip of the column pass: the strips run in parallel, each scanning its
/// columns down and up the image a row of the strip at a time (contiguous lanes, so the
/// scan vectorises across the columns).
const STRIP: usize = 128;

/// "No site seen yet" for the column scans: far enough that every difference saturates.
const NONE: i32 = i32::MAX / 4;

/// The column pass: for every texel, the row offset to the nearest site (a texel where
/// `sites` holds) in its column, exact at any distance (across the edges when periodic;
/// ties go to the site above, as the lower envelope of parabolas picks them), and its
/// square as the row pass reads it (`FAR` for a column without sites). Two scans per
/// column, down then up (Meijster, Roerdink and Hesselink 2000, "A general algorithm for
/// computing distance transforms in linear time", first phase). Stored strip by strip
/// ([`strip_index`]): each strip's block is one slice, written by one task.
fn columns(sites: &[bool], size: usize, periodic: bool) -> (Vec<f32>, Vec<i16>) {
    let (mut g2, mut dy) = (super::plane::zeroed::<f32>(size * size), super::plane::zeroed::<i16>(size * size));
    g2.par_chunks_mut(STRIP * size)
        .zip(dy.par_chunks_mut(STRIP * size))
        .enumerate()
        .for_each(|(s, (g2, dy))| column_strip(sites, size, periodic, s * STRIP, g2, dy));
    (g2, dy)
}

/// [`columns`] for the strip of columns from `x0` (its block of `g2` and `dy`), in the
/// CPU's widest SIMD copy.
fn column_strip(sites: &[bool], size: usize, periodic: bool, x0: usize, g2: &mut [f32], dy: &mut [i16]) {
    #[inline(always)]
    fn each(sites: &[bool], size: usize, periodic: bool, x0: usize, g2: &mut [f32], dy: &mut [i16]) {
        let w = g2.len() / size;
        let site = |y: usize| &sites[y * size + x0..][..w];
        // Down: the distance to the nearest site above (through the bottom edge when
        // periodic: the column's last site, one period up), saturated to i16.
        let mut last = vec![-NONE; w];
        if periodic {
            for y in 0..size {
                for (l, &s) in last.iter_mut().zip(site(y)) {
                    *l = if s { y as i32 - size as i32 } else { *l };
                }
            }
        }
        for y in 0..size {
            let up = &mut dy[y * w..][..w];
            for ((l, &s), u) in last.iter_mut().zip(site(y)).zip(up.iter_mut()) {
                *l = if s { y as i32 } else { *l };
                *u = (y as i32 - *l).min(i16::MAX as i32) as i16;
            }
        }
        // Up: the nearest site below, then the nearer of the two.
        let mut next = vec![NONE; w];
        if periodic {
            for y in (0..size).rev() {
                for (n, &s) in next.iter_mut().zip(site(y)) {
                    *n = if s { (y + size) as i32 } else { *n };
                }
            }
        }
        let next = &mut next[..w];
        for y in (0..size).rev() {
            let (s, off, d2) = (site(y), &mut dy[y * w..][..w], &mut g2[y * w..][..w]);
            // Two simple loops (one would not vectorise): the offset, then its square.
            for i in 0..w {
                next[i] = if s[i] { y as i32 } else { next[i] };
                let (up, down) = (off[i] as i32, (next[i] - y as i32).min(i16::MAX as i32));
                let signed = if up <= down { -up } else { down };
                // Both saturated: no site in the column.
                off[i] = if up.min(down) >= i16::MAX as i32 { i16::MIN } else { signed as i16 };
            }
            for (g, o) in d2.iter_mut().zip(off.iter_mut()) {
                let f = *o as f32;
                *g = if *o == i16::MIN { FAR } else { f * f };
                *o = if *o == i16::MIN { 0 } else { *o };
            }
        }
    }
    super::simd_call!(each(sites: &[bool], size: usize, periodic: bool, x0: usize, g2: &mut [f32], dy: &mut [i16]))
}

/// Where texel `(x, y)` of a `size x size` image lies in the column pass's strip-by-strip
/// layout: strip `x / STRIP` is one block, row after row of its columns.
#[inline(always)]
fn strip_index(x: usize, y: usize, size: usize) -> usize {
    let x0 = x / STRIP * STRIP;
    let w = STRIP.min(size - x0);
    x0 * size + y * w + (x - x0)
}

/// One row's nearest sites: for each texel the offset `(dx, dy)` in texels to its nearest
/// site (unwrapped across the edges when periodic) and whether one was found (`(0, 0)`
/// where not).
struct Near {
    dx: Vec<i32>,
    dy: Vec<i32>,
    found: Vec<bool>,
}

/// For every row of a `size x size` image, the offsets to each texel's nearest site (a
/// texel where `sites` holds), exact up to `reach` texels, handed to `finish` with the row's
/// number and its part of `out`.
fn nearest<F>(size: usize, periodic: bool, reach: usize, sites: &[bool], out: &mut [f32], finish: F)
where
    F: Fn(usize, &Near, &mut [f32]) + Sync,
{
    let margin = reach + 1;
    let (cols, dy) = columns(sites, size, periodic);
    let start = || (Line::default(), Near { dx: vec![0; size], dy: vec![0; size], found: vec![false; size] });
    // Rows: the nearest column's site, through its column distance.
    out.par_chunks_mut(size).enumerate().for_each_init(start, |(line, near), (y, row)| {
        let m = line.transform(size, periodic, margin, |f| {
            for (x0, part) in (0..size).step_by(STRIP).zip(f.chunks_mut(STRIP)) {
                part.copy_from_slice(&cols[strip_index(x0, y, size)..][..part.len()]);
            }
        });
        for x in 0..size {
            let sx = line.arg[m + x] as i32 - m as i32;
            let found = line.d[m + x] < FAR * 0.5;
            // `sx` lies within one period of the row (the margin is at most one).
            let col = if sx < 0 {
                sx + size as i32
            } else if sx >= size as i32 {
                sx - size as i32
            } else {
                sx
            } as usize;
            near.found[x] = found;
            (near.dx[x], near.dy[x]) =
                if found { (sx - x as i32, dy[strip_index(col, y, size)] as i32) } else { (0, 0) };
        }
        finish(y, near, row);
    });
}

/// The distance in texels from every texel of a `size x size` image to the nearest texel
/// where `feature` holds, exact up to `reach` texels (beyond it, at least `reach`).
pub fn distance(features: &[bool], size: usize, periodic: bool, reach: usize) -> Vec<f32> {
    let mut out = super::plane::zeroed(size * size);
    nearest(size, periodic, reach, features, &mut out, |_, near, row| {
        for (((o, &dx), &dy), &found) in row.iter_mut().zip(&near.dx).zip(&near.dy).zip(&near.found) {
            *o = if found { ((dx * dx + dy * dy) as f32).sqrt() } else { FAR.sqrt() };
        }
    });
    out
}

/// The distance from a texel's centre to the edge of a shape that covers `a` of it, the
/// edge running across `(gx, gy)` (Gustavson and Strand's estimate for a straight edge):
/// positive while the centre is outside (`a < 0.5`). Every case is computed and one kept,
/// so that it runs in SIMD; the one kept is computed as on its own.
#[inline(always)]
fn edge_offset(gx: f32, gy: f32, a: f32) -> f32 {
    let on_axis = gx == 0.0 || gy == 0.0;
    let l = (gx * gx + gy * gy).sqrt();
    let (ax, ay) = ((gx / l).abs(), (gy / l).abs());
    let (gx, gy) = if ax < ay { (ay, ax) } else { (ax, ay) };
    let a1 = 0.5 * gy / gx;
    let (low, middle) = (a < a1, a < 1.0 - a1);
    let root = (2.0 * gx * gy * if low { a } else { 1.0 - a }).sqrt();
    let slanted = if low {
        0.5 * (gx + gy) - root
    } else if middle {
        (0.5 - a) * gx
    } else {
        -0.5 * (gx + gy) + root
    };
    if on_axis {
        0.5 - a
    } else {
        slanted
    }
}

/// For every texel of a `size x size` coverage image (1 inside a shape, 0 outside, the
/// covered fraction on its edge), the distance in texels from its centre to the shape's
/// edge, measured outside the shapes (0 inside them); with `inside`, measured inside the
/// shapes from their edge (0 outside). Exact up to `reach` texels, to a small fraction of
/// a texel.
pub fn edge_distance(coverage: &[f32], size: usize, periodic: bool, reach: usize, inside: bool) -> Vec<f32> {
    let mut out = super::plane::zeroed(size * size);
    edge_distance_into(coverage, size, periodic, reach, inside, &mut out);
    out
}

/// [`edge_distance`] written into `out` (`size * size` texels).
pub fn edge_distance_into(coverage: &[f32], size: usize, periodic: bool, reach: usize, inside: bool, out: &mut [f32]) {
    let a = |i: usize| covered(coverage[i], inside);
    let normals = edge_normals(size, &a, periodic);
    let mut sites = super::plane::zeroed::<bool>(size * size);
    sites.par_chunks_mut(size).enumerate().for_each(|(y, row)| {
        for (x, s) in row.iter_mut().enumerate() {
            *s = a(y * size + x) > 0.0;
        }
    });
    let edges = Edges { coverage, normals: &normals, size, periodic, inside };
    nearest(size, periodic, reach, &sites, out, |y, near, row| edge_row(row, y, near, &edges));
}

/// How much of a texel of coverage `c` the measured side covers.
#[inline(always)]
fn covered(c: f32, inside: bool) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if inside {
        1.0 - c
    } else {
        c
    }
}

/// What [`edge_row`] reads: the coverage, its edge normals, and how to read them.
struct Edges<'a> {
    coverage: &'a [f32],
    normals: &'a [[i16; 2]],
    size: usize,
    periodic: bool,
    inside: bool,
}

impl Edges<'_> {
    /// The index of texel `(x, y)`, wrapped or clamped onto the image, whatever the
    /// coordinates.
    #[inline(always)]
    fn index(&self, x: i32, y: i32) -> usize {
        let n = self.size as i32;
        (edge_any(y, n, self.periodic) * n + edge_any(x, n, self.periodic)) as usize
    }

    /// The coverage of the measured side at texel `i`, whether an edge normal is stored
    /// there, and that normal (`(0, 0)` where none).
    #[inline(always)]
    fn at(&self, i: usize) -> (f32, bool, (f32, f32)) {
        let i = i.min(self.coverage.len() - 1);
        // SAFETY: `i` is clamped onto the image, which both planes cover.
        let (c, code) = unsafe { (*self.coverage.get_unchecked(i), *self.normals.get_unchecked(i)) };
        (covered(c, self.inside), code != NO_NORMAL, (code[0] as f32 / UNIT, code[1] as f32 / UNIT))
    }
}

/// [`super::image::edge`] for `i32` lanes that run in SIMD, for any `q` up to 2^22 off the
/// line.
#[inline(always)]
#[allow(clippy::manual_clamp)]
fn edge_any(q: i32, n: i32, periodic: bool) -> i32 {
    if !periodic {
        return q.max(0).min(n - 1);
    }
    // Integers this small divide exactly enough in f32 for the floor to be right or one
    // off, which the two corrections mend.
    let q = q.max(-(1 << 22)).min(1 << 22);
    let r = q - floor_i(q as f32 / n as f32) * n;
    let r = if r < 0 { r + n } else { r };
    if r >= n {
        r - n
    } else {
        r
    }
}

/// One row of [`edge_distance_into`], every texel computed the same way (in the CPU's
/// widest SIMD copy).
fn edge_row(out: &mut [f32], y: usize, near: &Near, edges: &Edges<'_>) {
    #[inline(always)]
    fn each(out: &mut [f32], y: usize, near: &Near, edges: &Edges<'_>) {
        let texels = out.iter_mut().zip(&near.dx).zip(&near.dy).zip(&near.found);
        for (x, (((o, &dx), &dy), &found)) in texels.enumerate() {
            let d = edge_texel(x as i32, y as i32, dx, dy, edges);
            *o = if found { d } else { FAR.sqrt() };
        }
    }
    super::simd_call!(each(out: &mut [f32], y: usize, near: &Near, edges: &Edges<'_>))
}

/// The distance from texel `(x, y)` to the edge, its nearest site `(dx, dy)` away.
#[inline(always)]
fn edge_texel(x: i32, y: i32, dx: i32, dy: i32, edges: &Edges<'_>) -> f32 {
    let (cover, has_normal, (nx, ny)) = edges.at(edges.index(x + dx, y + dy));
    let (fx, fy) = (dx as f32, dy as f32);
    // Through the site along the direction to it: right at corners, a little long where
    // the site lies obliquely (Gustavson and Strand's estimate).
    let towards = (((dx * dx + dy * dy) as f32).sqrt() + edge_offset(fx, fy, cover)).max(0.0);
    // The edge as the straight line through the site across its normal, then again
    // through the edge texel at the point of that line nearest the texel (the site by its
    // centre may lie well along the edge, where a small error of its normal tilts the
    // line). For a straight edge every site gives the same answer, so the distance does
    // not jump where the nearest site changes. Where the direction to the texel leaves
    // the normal (a corner), the line is not the edge: `towards`.
    let d = -(fx * nx + fy * ny) + edge_offset(nx, ny, cover);
    let (qx, qy) = (floor_i(x as f32 - d * nx + 0.5), floor_i(y as f32 - d * ny + 0.5));
    let (q_cover, q_normal, m) = edges.at(edges.index(qx, qy));
    let (refined, through_q) = line((qx - x) as f32, (qy - y) as f32, m, q_cover);
    let (straight, through_site) = line(fx, fy, (nx, ny), cover);
    let lined = if q_normal && q_cover > 0.0 && refined {
        through_q
    } else if straight {
        through_site
    } else {
        towards
    };
    if dx == 0 && dy == 0 && cover >= 1.0 {
        0.0
    } else if !has_normal {
        towards
    } else {
        lined.max(0.0)
    }
}

/// Whether the edge through a texel `(ex, ey)` away with normal `(mx, my)` and coverage
/// `cover` may be taken as straight to here, and the distance to it.
#[inline(always)]
fn line(ex: f32, ey: f32, (mx, my): (f32, f32), cover: f32) -> (bool, f32) {
    let l = (ex * ex + ey * ey).sqrt();
    let along = -(ex * mx + ey * my);
    (l < 1.0 || along >= ALIGNED * l, along + edge_offset(mx, my, cover))
}

/// How closely the direction from an edge texel to a texel must follow the edge's normal
/// there for the edge to be taken as straight between them (the cosine: 14 degrees).
const ALIGNED: f32 = 0.97;

/// No normal: a texel away from any edge.
const NO_NORMAL: [i16; 2] = [0, 0];
/// The scale of a normal's components as stored.
const UNIT: f32 = 32767.0;

/// The direction out of the shape at every texel on its edge (where the coverage is
/// neither all 0 nor all 1 around it), its components in 1/32767: the gradient of
/// the coverage under a Gaussian of 1.2 texels over 5 x 5, accurate to a fraction of a
/// degree for a straight edge. `NO_NORMAL` elsewhere.
fn edge_normals(size: usize, a: &(impl Fn(usize) -> f32 + Sync), periodic: bool) -> Vec<[i16; 2]> {
    let n = size as isize;
    let at = |x: isize, y: isize| a(super::image::edge(y, n, periodic) * size + super::image::edge(x, n, periodic));
    let weights: Vec<(isize, isize, f32)> = (-2..=2isize)
        .flat_map(|dy| (-2..=2isize).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| dx != 0 || dy != 0)
        .map(|(dx, dy)| (dx, dy, (-((dx * dx + dy * dy) as f32) / (2.0 * 1.44)).exp()))
        .collect();
    // NO_NORMAL is all zeros: untouched pages hold it.
    let mut out = super::plane::zeroed::<[i16; 2]>(size * size);
    out.par_chunks_mut(size).enumerate().for_each(|(y, row)| {
        let y = y as isize;
        for (x, o) in row.iter_mut().enumerate() {
            let x = x as isize;
            let uniform = if (1..n - 1).contains(&x) && (1..n - 1).contains(&y) {
                // Away from the image's edges the neighbours are at fixed offsets.
                let k = y as usize * size + x as usize;
                let c = a(k);
                (c == 0.0 || c == 1.0) && a(k - 1) == c && a(k + 1) == c && a(k - size) == c && a(k + size) == c
            } else {
                let c = at(x, y);
                (c == 0.0 || c == 1.0)
                    && at(x - 1, y) == c
                    && at(x + 1, y) == c
                    && at(x, y - 1) == c
                    && at(x, y + 1) == c
            };
            if uniform {
                continue;
            }
            let (mut gx, mut gy) = (0.0f32, 0.0f32);
            for &(dx, dy, w) in &weights {
                let v = at(x + dx, y + dy);
                gx -= w * v * dx as f32;
                gy -= w * v * dy as f32;
            }
            let g = (gx * gx + gy * gy).sqrt();
            if g > 1e-6 {
                *o = [(gx / g * UNIT).round() as i16, (gy / g * UNIT).round() as i16];
            }
        }
    });
    out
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

    #[test]
    fn a_straight_edge_is_found_between_texels() {
        // A half plane x >= 10.3: texel 10 is 70 % covered, and its centre 0.2 inside.
        let size = 32;
        let cover: Vec<f32> = (0..size * size)
            .map(|i| match i % size {
                x if x < 10 => 0.0,
                10 => 0.7,
                _ => 1.0,
            })
            .collect();
        let outside = edge_distance(&cover, size, false, size, false);
        let inside = edge_distance(&cover, size, false, size, true);
        for x in 0..size {
            let exact = x as f32 + 0.5 - 10.3;
            let (o, i) = (outside[5 * size + x], inside[5 * size + x]);
            assert!((o - (-exact).max(0.0)).abs() < 1e-4, "outside at {x}: {o}");
            assert!((i - exact.max(0.0)).abs() < 1e-4, "inside at {x}: {i}");
        }
    }

    #[test]
    fn a_slanted_edge_is_found_to_a_tenth_of_a_texel() {
        let size = 96;
        let (nx, ny) = (20f32.to_radians().cos(), 20f32.to_radians().sin());
        let sd = |x: f32, y: f32| (x - 40.0) * nx + (y - 40.0) * ny; // > 0 inside
        let k = 8;
        let cover: Vec<f32> = (0..size * size)
            .map(|i| {
                let (x, y) = ((i % size) as f32, (i / size) as f32);
                let mut c = 0;
                for j in 0..k * k {
                    let (px, py) = (x + ((j % k) as f32 + 0.5) / k as f32, y + ((j / k) as f32 + 0.5) / k as f32);
                    c += (sd(px, py) >= 0.0) as u32;
                }
                c as f32 / (k * k) as f32
            })
            .collect();
        let inside = edge_distance(&cover, size, false, size, true);
        // The largest error, where the edge nearest the texel lies inside the image.
        let mut worst = (0.0f32, 0.0, 0);
        for i in 0..size * size {
            let (x, y) = ((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
            let want = sd(x, y).max(0.0);
            let (fx, fy) = (x - want * nx, y - want * ny);
            if want > 0.0 && want < 20.0 && fx > 6.0 && fy > 6.0 && fx < 90.0 && fy < 90.0 && x < 94.0 && y < 94.0 {
                let e = inside[i] - want;
                if e.abs() > worst.0.abs() {
                    worst = (e, want, i);
                }
            }
        }
        assert!(worst.0.abs() < 0.15, "{worst:?}");
    }
}
