//! Bricks: a running-bond brick pattern with mortar, bevelled edges and a random value,
//! colour and number per brick.

use crate::kernels::hash::{hash2, rehash, to_unit};
use crate::kernels::{clamp01, count_period, floor_i, wrap};
use crate::node::{color_out, float, scalar_out, seed, vec3_out, Discontinuity, NodeDef};

/// The bricks node.
pub static BRICKS: NodeDef = NodeDef {
    id: "bricks",
    discontinuity: Some(Discontinuity::moving(
        "brick joints: the mask, value, colour and number jump from one brick to the next",
    )),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Bricks",
    category: crate::node::Category::Pattern,
    doc: "Rows of bricks over the unit square, each row shifted by `offset` bricks (0.5: a running \
          bond). With `y = rows p.y` and its course `r = floor(y)` (counted within the tile when \
          `rows` is whole), `x = columns p.x + offset r`, a brick is a cell of `(floor x, r)`; `d` is the distance from the point to its brick's edge in texture \
          units (its sides pulled in by a random fraction up to `size_jitter`). `mask` is 1 where \
          `d > mortar`; `height` rises smoothly from 0 at the mortar to 1 a `bevel` further in. \
          Each brick has a random `value`, a random `color` and a `number` (`row * 4096 + column`). \
          Whole `rows` and `columns` tile, whatever the offset: courses are counted within the \
          tile, so the course below the last is the first again.",
    params: &[
        float("rows", "Courses of bricks per unit, top to bottom.", 8.0, 0.01, 1024.0).soft(1.0, 64.0).log(),
        float("columns", "Bricks per unit along a course.", 4.0, 0.01, 1024.0).soft(1.0, 64.0).log(),
        float(
            "offset",
            "How far each course is shifted, in bricks (0.5: running bond, 0: stack bond).",
            0.5,
            -16.0,
            16.0,
        )
        .soft(0.0, 1.0),
        float("mortar", "Half the width of the joints, in texture units.", 0.006, 0.0, 0.5).soft(0.0, 0.05),
        float("bevel", "How far in from the mortar a brick reaches its full height, in texture units.", 0.01, 0.0, 0.5)
            .soft(0.0, 0.05),
        float(
            "size_jitter",
            "Each brick's sides are pulled in by a random fraction of its length up to this.",
            0.0,
            0.0,
            0.5,
        )
        .soft(0.0, 0.2),
        seed(),
    ],
    inputs: &[],
    outputs: &[
        scalar_out("height", "0 in the mortar, rising over `bevel` to 1 inside a brick."),
        scalar_out("mask", "1 on a brick, 0 in the mortar."),
        scalar_out("value", "A random number in [0, 1) per brick."),
        color_out("color", "A random colour per brick."),
        scalar_out("number", "The brick's number, `row * 4096 + column` (rows and columns counted within the tile)."),
        vec3_out("uv", "Where the point is within its brick: (0, 0) at its top-left, (1, 1) at its bottom-right."),
    ],
    wgsl: include_str!("../../../../shaders/nodes/bricks.wgsl"),
    eval: |call| {
        let (rows, cols) = (call.float("rows"), call.float("columns"));
        let (offset, mortar, bevel, jitter) =
            (call.float("offset"), call.float("mortar"), call.float("bevel"), call.float("size_jitter"));
        let seed = crate::kernels::hash::seed_hash(call.seed("seed"));
        let (rp, cp) = (count_period(rows), count_period(cols));
        let n = call.len();
        let mut outs = vec![vec![0.0f32; n]; 12];
        let p = &call.batch().p;
        for i in 0..n {
            let y = p[1][i] * rows;
            let row = floor_i(y);
            let fy = y - row as f32;
            // The course's shift counts courses within the tile, so the tile repeats whole.
            let rw = wrap(row, rp);
            let x = p[0][i] * cols + offset * rw as f32;
            let col = floor_i(x);
            let fx = x - col as f32;
            let cw = wrap(col, cp);
            let h = hash2(cw, rw, seed);
            let shrink = jitter * to_unit(rehash(h, 1));
            let dx = (fx.min(1.0 - fx) - shrink) / cols;
            let dy = fy.min(1.0 - fy) / rows;
            let d = dx.min(dy);
            let t = if bevel > 0.0 {
                clamp01((d - mortar) / bevel)
            } else if d > mortar {
                1.0
            } else {
                0.0
            };
            outs[0][i] = t * t * (3.0 - 2.0 * t);
            outs[1][i] = if d > mortar { 1.0 } else { 0.0 };
            outs[2][i] = to_unit(h);
            outs[3][i] = to_unit(rehash(h, 2));
            outs[4][i] = to_unit(rehash(h, 3));
            outs[5][i] = to_unit(rehash(h, 4));
            outs[6][i] = 1.0;
            outs[7][i] = (rw * 4096 + cw) as f32;
            outs[8][i] = fx;
            outs[9][i] = fy;
        }
        let lanes: [(usize, usize, usize); 10] = [
            (0, 0, 0),
            (1, 0, 1),
            (2, 0, 2),
            (3, 0, 3),
            (3, 1, 4),
            (3, 2, 5),
            (3, 3, 6),
            (4, 0, 7),
            (5, 0, 8),
            (5, 1, 9),
        ];
        for (out, channel, k) in lanes {
            call.out(out).channel_mut(channel).copy_from_slice(&outs[k]);
        }
    },
};
