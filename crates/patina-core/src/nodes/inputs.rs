//! The evaluation context as nodes: position, uv and normal (SPEC section 6).

use crate::node::{scalar_out, vec3_out, NodeDef};

/// The point being shaded.
pub static POSITION: NodeDef = NodeDef {
    id: "position",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Position",
    category: crate::node::Category::Input,
    doc: "The point `p` being evaluated: object space in 3D, `(u, v, 0)` in a flat bake \
          (u right, v down, both in [0, 1]).",
    params: &[],
    inputs: &[],
    outputs: &[
        vec3_out("point", "`p`."),
        scalar_out("x", "`p.x`."),
        scalar_out("y", "`p.y`."),
        scalar_out("z", "`p.z`."),
    ],
    wgsl: include_str!("../../../../shaders/nodes/position.wgsl"),
    eval: |call| {
        let b = call.batch();
        for c in 0..3 {
            call.out(0).channel_mut(c).copy_from_slice(&b.p[c]);
            call.out(1 + c).channel_mut(0).copy_from_slice(&b.p[c]);
        }
    },
};

/// The surface texture coordinates.
pub static UV: NodeDef = NodeDef {
    id: "uv",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "UV",
    category: crate::node::Category::Input,
    doc: "The surface's texture coordinates `(u, v)`; in a flat bake the pixel's position in [0, 1].",
    params: &[],
    inputs: &[],
    outputs: &[vec3_out("uv", "`(u, v, 0)`."), scalar_out("u", "`u`."), scalar_out("v", "`v`.")],
    wgsl: include_str!("../../../../shaders/nodes/uv.wgsl"),
    eval: |call| {
        let b = call.batch();
        for c in 0..2 {
            call.out(0).channel_mut(c).copy_from_slice(&b.uv[c]);
            call.out(1 + c).channel_mut(0).copy_from_slice(&b.uv[c]);
        }
    },
};

/// The surface normal.
pub static NORMAL: NodeDef = NodeDef {
    id: "normal",
    discontinuity: None,
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Normal",
    category: crate::node::Category::Input,
    doc: "The surface normal `n` (unit length); `(0, 0, 1)` in a flat bake.",
    params: &[],
    inputs: &[],
    outputs: &[vec3_out("normal", "`n`.")],
    wgsl: include_str!("../../../../shaders/nodes/normal.wgsl"),
    eval: |call| {
        let b = call.batch();
        for c in 0..3 {
            call.out(0).channel_mut(c).copy_from_slice(&b.n[c]);
        }
    },
};
