//! Voronoi / cellular noise (Worley 1996).

use crate::kernels::hash::{rehash, seed_hash, to_unit};
use crate::kernels::voronoi::{cells2_batch, cells3_batch, CellParams, Cells, Metric};
use crate::node::{choice, color_out, float, int, scalar_out, seed, Discontinuity, NodeDef, Options};
use crate::value::{scale_lanes, Scratch, MAX_LANES};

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
        };
        let n = call.len();
        // Fixed-size scratch on the stack, a chunk of lanes at a time: no allocation.
        let mut found = [Cells { f1: 0.0, f2: 0.0, cell: 0 }; MAX_LANES];
        let mut scaled: Scratch = [[0.0f32; MAX_LANES]; 3];
        let axes = if three_d { 3 } else { 2 };
        for start in (0..n).step_by(MAX_LANES) {
            let lanes = start..(start + MAX_LANES).min(n);
            let m = lanes.len();
            scale_lanes(&call.batch().p, lanes.clone(), s, axes, &mut scaled);
            let [x, y, z] = &scaled;
            let found = &mut found[..m];
            if three_d {
                cells3_batch(&x[..m], &y[..m], &z[..m], &params, found);
            } else {
                cells2_batch(&x[..m], &y[..m], &params, found);
            }
            if call.wants(0) {
                let value = &mut call.out(0).channel_mut(0)[lanes.clone()];
                for (o, c) in value.iter_mut().zip(found.iter()) {
                    *o = match feature {
                        Feature::F2 => c.f2,
                        Feature::F2MinusF1 => c.f2 - c.f1,
                        Feature::CellValue => to_unit(rehash(c.cell, 7)),
                        Feature::F1 => c.f1,
                    };
                }
            }
            if call.wants(1) {
                let out = call.out(1);
                for ch in 0..3 {
                    for (o, c) in out.channel_mut(ch)[lanes.clone()].iter_mut().zip(found.iter()) {
                        *o = to_unit(rehash(c.cell, 8 + ch as u32));
                    }
                }
            }
        }
        if call.wants(1) {
            call.out(1).channel_mut(3).fill(1.0);
        }
    },
};
