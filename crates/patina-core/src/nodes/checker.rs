//! Checker: `(floor(x) + floor(y) + floor(z)) mod 2` picks one of two colours.

use crate::kernels::floor_i;
use crate::node::{color, color_out, float, scalar_out, Discontinuity, NodeDef};

/// The checker node.
pub static CHECKER: NodeDef = NodeDef {
    id: "checker",
    discontinuity: Some(Discontinuity {
        why: "square edges: a point within rounding of an edge may fall in either square",
        // On edges at the default scale of 8 squares per unit: p * 8 is a whole number.
        on: &[[0.125, 0.3, 0.7], [0.5, 0.25, -0.375], [-1.0, 0.0, 2.0], [0.0, 0.0, 0.0], [-0.625, 1.5, 0.0625]],
    }),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Checker",
    category: crate::node::Category::Pattern,
    doc: "A 3D checkerboard: with `q = scale * p`, `m = (floor(q.x) + floor(q.y) + floor(q.z)) mod 2` \
          (floored, so it is right for negative coordinates) selects `color_a` (m = 0) or `color_b`.",
    params: &[
        float("scale", "Squares per unit.", 8.0, 0.001, 1.0e4).soft(1.0, 64.0).log(),
        color("color_a", "Colour of the squares where m = 0.", [0.9, 0.9, 0.9, 1.0]),
        color("color_b", "Colour of the squares where m = 1.", [0.1, 0.1, 0.1, 1.0]),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The chosen colour."), scalar_out("mask", "`m`: 0 or 1.")],
    wgsl: include_str!("../../../../shaders/nodes/checker.wgsl"),
    eval: |call| {
        let s = call.float("scale");
        let (a, b) = (call.color("color_a"), call.color("color_b"));
        let p = &call.batch().p;
        let n = call.len();
        let mut mask = vec![0.0; n];
        for (i, m) in mask.iter_mut().enumerate() {
            let sum = floor_i(p[0][i] * s).wrapping_add(floor_i(p[1][i] * s)).wrapping_add(floor_i(p[2][i] * s));
            // `& 1` on two's complement is the floored (non-negative) remainder mod 2.
            *m = (sum & 1) as f32;
        }
        let out = call.out(0);
        for c in 0..4 {
            for (o, m) in out.channel_mut(c).iter_mut().zip(&mask) {
                *o = if *m == 0.0 { a[c] } else { b[c] };
            }
        }
        call.out(1).channel_mut(0).copy_from_slice(&mask);
    },
};
