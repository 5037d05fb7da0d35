//! Voronoi / cellular noise (Worley 1996).

use crate::kernels::hash::{rehash, seed_hash, to_unit};
use crate::kernels::voronoi::{cells2_batch, cells3_batch, CellLanes, CellParams, Metric};
use crate::node::{choice, color_out, float, int, scalar_out, seed, Discontinuity, NodeDef, Options};
use crate::value::{scale_lanes, Scratch, CHUNK_LANES};

crate::options! {
    /// What the `value` output reports.
    pub enum Feature {
        /// The distance to the nearest feature point.
        F1 = "f1",
        /// The distance to the second nearest.
        F2 = "f2",
        /// Their difference: zero on cell borders.
        F2MinusF1 = "f2_minus_f1",
        /// A random value per cell.
        CellValue = "cell_value",
    }
}

/// What the `value` output reports, by name.
pub const FEATURES: &[&str] = Feature::NAMES;

crate::options! {
    /// Which coordinates the cells are laid in.
    pub enum Dimensions {
        /// `p.xy`: faster, for flat textures.
        Two = "2d",
        /// `p`.
        Three = "3d",
    }
}

/// The Voronoi node.
pub static VORONOI: NodeDef = NodeDef {
    id: "voronoi",
    discontinuity: Some(Discontinuity::moving("cell borders: where two feature points are nearly equidistant, rounding may pick either cell (cell value, colour, F2 - F1's kink)")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Voronoi",
    category: crate::node::Category::Noise,
    doc: "Cellular noise of `scale * p`: one feature point per lattice cell at a hashed \
          position, `f(p) = min_k d(p, c_k)`. Reports F1 (nearest distance), F2 (second \
          nearest), F2 - F1 (cell borders) or a random value per cell; `color` is a random \
          colour per cell. In 2D, F1 is exact for any jitter and F2 for jitter <= 0.5 with \
          the Euclidean or Chebyshev metric.",
    params: &[
        float("scale", "Cells per unit.", 8.0, 0.001, 1.0e4).soft(1.0, 64.0).log(),
        choice("feature", "What `value` reports.", "f1", FEATURES),
        choice("metric", "Distance function.", "euclidean", Metric::NAMES),
        float(
            "jitter",
            "How far points stray from cell centres (0: a regular grid, 1: anywhere in the cell).",
            1.0,
            0.0,
            1.0,
        ),
        choice("dimensions", "`2d` uses p.xy (faster, for flat textures); `3d` uses p.", "2d", Dimensions::NAMES),
        seed(),
        int(
            "period",
            "Repeat the cells every this many (0: never); set it to `scale` for a seamless bake.",
            0,
            0,
            65536,
        ),
    ],
    inputs: &[],
    outputs: &[scalar_out("value", "The chosen feature."), color_out("color", "A random colour per cell.")],
    wgsl: include_str!("../../../../shaders/nodes/voronoi.wgsl"),
    eval: |call| {
        let s = call.float("scale");
        let feature = call.option::<Feature>("feature");
        let three_d = call.option::<Dimensions>("dimensions") == Dimensions::Three;
        let params = CellParams {
            seed: seed_hash(call.seed("seed")),
            period: call.int("period"),
            jitter: call.float("jitter"),
            metric: call.option::<Metric>("metric"),
            need_f2: matches!(feature, Feature::F2 | Feature::F2MinusF1),
            need_cell: call.wants(1) || feature == Feature::CellValue,
        };
        let n = call.len();
        // Fixed-size scratch on the stack, a chunk of lanes at a time: no allocation.
        let (mut f1, mut f2, mut cell) = ([0.0f32; CHUNK_LANES], [0.0f32; CHUNK_LANES], [0u32; CHUNK_LANES]);
        let mut scaled: Scratch = [[0.0f32; CHUNK_LANES]; 3];
        let axes = if three_d { 3 } else { 2 };
        for start in (0..n).step_by(CHUNK_LANES) {
            let lanes = start..(start + CHUNK_LANES).min(n);
            let m = lanes.len();
            scale_lanes(&call.batch().p, lanes.clone(), s, axes, &mut scaled);
            let [x, y, z] = &scaled;
            let mut found = CellLanes { f1: &mut f1[..m], f2: &mut f2[..m], cell: &mut cell[..m] };
            if three_d {
                cells3_batch(&x[..m], &y[..m], &z[..m], &params, &mut found);
            } else {
                cells2_batch(&x[..m], &y[..m], &params, &mut found);
            }
            if call.wants(0) {
                let value = &mut call.out_to_fill(0).channel_mut(0)[lanes.clone()];
                match feature {
                    Feature::F1 => value.copy_from_slice(&f1[..m]),
                    Feature::F2 => value.copy_from_slice(&f2[..m]),
                    Feature::F2MinusF1 => {
                        for ((o, a), b) in value.iter_mut().zip(&f1).zip(&f2) {
                            *o = b - a;
                        }
                    }
                    Feature::CellValue => cell_values(&cell[..m], 7, value),
                }
            }
            if call.wants(1) {
                let out = call.out_to_fill(1);
                for ch in 0..3 {
                    cell_values(&cell[..m], 8 + ch as u32, &mut out.channel_mut(ch)[lanes.clone()]);
                }
            }
        }
        if call.wants(1) {
            call.out_to_fill(1).channel_mut(3).fill(1.0);
        }
    },
};

/// A random value in `[0, 1)` per cell, from the cells' hashes (`to_unit(rehash(cell, k))`).
fn cell_values(cells: &[u32], k: u32, out: &mut [f32]) {
    #[inline(always)]
    fn each(cells: &[u32], k: u32, out: &mut [f32]) {
        for (o, &c) in out.iter_mut().zip(cells) {
            *o = to_unit(rehash(c, k));
        }
    }
    crate::kernels::simd_call!(each(cells: &[u32], k: u32, out: &mut [f32]))
}
