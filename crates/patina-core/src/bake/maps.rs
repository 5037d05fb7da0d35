//! The material baked for the 3D preview: base colour, normal, roughness and metallic on
//! a grid of texels, already in the 8-bit formats the preview uploads.

use crate::bake::{quantize, row_batches, Srgb8, BAND_ROWS};
use crate::ir::Program;
use crate::kernels::normal::normal_from_slopes;
use crate::value::MAX_LANES;
use rayon::prelude::*;

/// A material on a grid of texels, for the 3D preview to sample instead of evaluating
/// the graph per fragment: what the graph gives at texel centres
/// `u = u0 + (x + 0.5) / W * du`, `v = v0 + (y + 0.5) / H * dv` for the domain
/// `[u0, v0, du, dv]` (the unit square `[0, 0, 1, 1]` is what a bake sees), already in
/// the texture formats the preview uploads, so that nothing is converted on the thread
/// that draws.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialMaps {
    /// The uv rectangle covered: `[u0, v0, du, dv]`.
    pub domain: [f32; 4],
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Base colour (8-bit sRGB levels, as a bake writes them) and alpha (linear): 4
    /// bytes a texel.
    pub color: Vec<u8>,
    /// The tangent-space normal from height (x along +u, y along +v; z, out of the
    /// surface, is `sqrt(1 - x^2 - y^2)`) as the 8-bit levels of `0.5 + 0.5 n`, then
    /// roughness and metallic as 8-bit levels: 4 bytes a texel. The normal is the bake's
    /// normal channel: the surface `z = normal_strength * height` over uv, by central
    /// differences on the texels. (Two maps, not three: a software adapter pays for every
    /// texture read of every pixel. The preview does not shade occlusion.)
    pub surface: Vec<u8>,
    /// The height, one value a texel.
    pub heights: Vec<f32>,
}

/// The Output node's inputs a [`MaterialMaps`] holds (base colour, height, roughness,
/// metallic, alpha), in their declaration order.
const MAP_INPUTS: [usize; 5] = [0, 1, 2, 3, 4];

/// Evaluates `program`'s material at `width x height` texels over `domain` (see
/// [`MaterialMaps`]; in bands over rayon, like a bake, each band writing its own rows);
/// `None` once `cancel` says so (asked before every batch).
pub fn material_maps(
    program: &Program,
    width: u32,
    height: u32,
    domain: [f32; 4],
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<MaterialMaps> {
    let texels = width as usize * height as usize;
    let mut maps = MaterialMaps {
        domain,
        width,
        height,
        color: vec![0; texels * 4],
        surface: vec![0; texels * 4],
        heights: vec![0.0; texels],
    };
    let band = BAND_ROWS as usize * width as usize;
    let finished = maps
        .color
        .par_chunks_mut(band * 4)
        .zip(maps.surface.par_chunks_mut(band * 4))
        .zip(maps.heights.par_chunks_mut(band))
        .with_max_len(1) // One band per task, as in `bake`.
        .enumerate()
        .all(|(k, ((color, surface), heights))| {
            let first = k as u32 * BAND_ROWS;
            let rows = first..(first + BAND_ROWS).min(height);
            map_rows(program, (width, height), domain, rows, (color, surface, heights), cancel).is_some()
        });
    if !finished {
        return None;
    }
    let strength = program.nodes[program.output].float("normal_strength").unwrap_or(0.0);
    normals_of_heights(&mut maps, strength);
    Some(maps)
}

/// The texels of `rows` into a band's slices of [`MaterialMaps::color`], `surface`
/// (roughness and metallic; the normal is written once every height is known) and
/// `heights` (`None` once `cancel` says so): one batch per chunk of a row, its `v`
/// rewritten row after row.
fn map_rows(
    program: &Program,
    (width, height): (u32, u32),
    domain: [f32; 4],
    rows: std::ops::Range<u32>,
    (color, surface, heights): (&mut [u8], &mut [u8], &mut [f32]),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<()> {
    let srgb = Srgb8::get();
    let mut at = 0;
    row_batches(program, (width, height), domain, rows, &MAP_INPUTS, cancel, |batch, eval| {
        let m = |k: usize| eval.input(k);
        let (r, g, b) = (m(0).channel(0), m(0).channel(1), m(0).channel(2));
        let (h, ro, me, a) = (m(1).channel(0), m(2).channel(0), m(3).channel(0), m(4).channel(0));
        let n = batch.len();
        let mut levels = [[0u8; MAX_LANES]; 3];
        for (l, c) in levels.iter_mut().zip([r, g, b]) {
            srgb.levels(c, &mut l[..n]);
        }
        let texels =
            color[at * 4..(at + n) * 4].chunks_exact_mut(4).zip(surface[at * 4..(at + n) * 4].chunks_exact_mut(4));
        for (i, (c, s)) in texels.enumerate() {
            c.copy_from_slice(&[levels[0][i], levels[1][i], levels[2][i], unorm(a[i])]);
            s[2..].copy_from_slice(&[unorm(ro[i]), unorm(me[i])]);
        }
        heights[at..at + n].copy_from_slice(h);
        at += n;
    })
}

/// `v` in [0, 1] as an 8-bit level ([`quantize`]).
fn unorm(v: f32) -> u8 {
    quantize(v, 255.0) as u8
}

/// The normals of [`MaterialMaps::surface`] from `maps.heights`: central differences,
/// wrapping around the unit square (a tiling bake) and clamped at the edges of a larger
/// domain; rows over rayon.
fn normals_of_heights(maps: &mut MaterialMaps, strength: f32) {
    let (w, h) = (maps.width as usize, maps.height as usize);
    let wrap = maps.domain == [0.0, 0.0, 1.0, 1.0];
    let at = |x: isize, y: isize| {
        let (x, y) = if wrap {
            (x.rem_euclid(w as isize) as usize, y.rem_euclid(h as isize) as usize)
        } else {
            (x.clamp(0, w as isize - 1) as usize, y.clamp(0, h as isize - 1) as usize)
        };
        maps.heights[y * w + x]
    };
    // Two texels apart, in uv units.
    let (step_u, step_v) = (2.0 * maps.domain[2] / w as f32, 2.0 * maps.domain[3] / h as f32);
    maps.surface.par_chunks_mut((w * 4).max(1)).enumerate().for_each(|(y, row)| {
        let y = y as isize;
        for (x, texel) in row.chunks_exact_mut(4).enumerate() {
            let x = x as isize;
            let dx = (at(x + 1, y) - at(x - 1, y)) / step_u;
            let dy = (at(x, y + 1) - at(x, y - 1)) / step_v;
            let [nx, ny, _] = normal_from_slopes(dx, dy, strength);
            texel[..2].copy_from_slice(&[unorm(0.5 + 0.5 * nx), unorm(0.5 + 0.5 * ny)]);
        }
    });
}
