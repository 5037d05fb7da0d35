//! Tile sampler and scatter: instances of a shape or of a wired pattern laid on a grid
//! (or scattered in its cells), each with its own random size, turn, shift, value and
//! chance of being left out, overlapping neighbours blended by max or by sum.

use crate::eval::Eval;
use crate::kernels::hash::{hash2, rehash, seed_hash, to_unit};
use crate::kernels::{clamp01, count_period, floor_i, wrap};
use crate::node::{
    choice, float, int, scalar_out, seed, Discontinuity, InputDef, InputDefault, InputType, NodeDef, Options, ParamDef,
    Sampling, Taps,
};
use crate::value::ValueType;

crate::options! {
    /// What each instance is.
    pub enum Instance {
        /// A soft disc.
        Disc = "disc",
        /// A soft square.
        Square = "square",
        /// The wired `pattern`, over the instance's square (its [0, 1] x [0, 1]).
        Pattern = "pattern",
    }
}

crate::options! {
    /// How overlapping instances combine.
    pub enum Blend {
        /// The highest wins (and gives its value and number).
        Max = "max",
        /// They add up.
        Add = "add",
    }
}

/// What the kernel reads, for both nodes.
struct Layout {
    columns: f32,
    rows: f32,
    per_cell: u32,
    size: f32,
    scale_random: f32,
    rotation: f32,
    rotation_random: f32,
    offset_random: f32,
    value_random: f32,
    drop: f32,
    softness: f32,
    instance: Instance,
    blend: Blend,
    seed: u32,
}

/// One instance near a point: where the point falls in it, and its randoms.
struct Placed {
    /// The point in the instance's frame, [-0.5, 0.5] across it.
    u: f32,
    v: f32,
    /// Its value, and its number.
    value: f32,
    random: f32,
    number: f32,
}

/// The instance `k` of cell `(ci, cj)` as seen from point `(x, y)`, or `None` if dropped.
fn place(l: &Layout, x: f32, y: f32, ci: i32, cj: i32, k: u32) -> Option<Placed> {
    let (pi, pj) = (wrap(ci, count_period(l.columns)), wrap(cj, count_period(l.rows)));
    let h = rehash(hash2(pi, pj, l.seed), 16 + k);
    if to_unit(rehash(h, 1)) < l.drop {
        return None;
    }
    let cx = (ci as f32 + 0.5 + l.offset_random * (to_unit(rehash(h, 2)) - 0.5)) / l.columns;
    let cy = (cj as f32 + 0.5 + l.offset_random * (to_unit(rehash(h, 3)) - 0.5)) / l.rows;
    let scale = l.size * (1.0 - l.scale_random * to_unit(rehash(h, 4)));
    let angle = (l.rotation + l.rotation_random * (2.0 * to_unit(rehash(h, 5)) - 1.0)).to_radians();
    let (s, c) = angle.sin_cos();
    // In cell units, turned by -angle, over the instance's size.
    let (dx, dy) = ((x - cx) * l.columns, (y - cy) * l.rows);
    let u = (c * dx + s * dy) / scale;
    let v = (c * dy - s * dx) / scale;
    let value = 1.0 - l.value_random * to_unit(rehash(h, 6));
    let number = (pj * 4096 + pi) as f32;
    Some(Placed { u, v, value, random: to_unit(rehash(h, 7)), number })
}

/// A built-in instance's coverage at `(u, v)`.
fn coverage(l: &Layout, u: f32, v: f32) -> f32 {
    let d = match l.instance {
        Instance::Disc => (u * u + v * v).sqrt() - 0.5,
        _ => u.abs().max(v.abs()) - 0.5,
    };
    if l.softness > 0.0 {
        clamp01(0.5 - d / l.softness)
    } else if d <= 0.0 {
        1.0
    } else {
        0.0
    }
}

fn layout(call: &Eval<'_>, per_cell: u32, offset_random: f32) -> Layout {
    Layout {
        columns: call.float("columns"),
        rows: call.float("rows"),
        per_cell,
        size: call.float("size"),
        scale_random: call.float("scale_random"),
        rotation: call.float("rotation"),
        rotation_random: call.float("rotation_random"),
        offset_random,
        value_random: call.float("value_random"),
        drop: call.float("drop"),
        softness: call.float("softness"),
        instance: call.option("instance"),
        blend: call.option("blend"),
        seed: seed_hash(call.seed("seed")),
    }
}

/// Both nodes' kernel: every instance of the 3 x 3 cells around each point.
fn sample_instances(call: &mut Eval<'_>, l: &Layout) {
    let n = call.len();
    let b = call.batch();
    let (mut value, mut random, mut number, mut mask) =
        (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    for j in -1..=1 {
        for i in -1..=1 {
            for k in 0..l.per_cell {
                let placed: Vec<Option<Placed>> = (0..n)
                    .map(|q| {
                        let (x, y) = (b.p[0][q], b.p[1][q]);
                        let (cx, cy) = (floor_i(x * l.columns), floor_i(y * l.rows));
                        place(l, x, y, cx + i, cy + j, k)
                    })
                    .collect();
                let cover: Vec<f32> = if l.instance == Instance::Pattern {
                    let local =
                        |f: fn(&Placed) -> f32| placed.iter().map(|p| p.as_ref().map_or(0.0, f) + 0.5).collect();
                    let points = [local(|p| p.u), local(|p| p.v), vec![0.0; n]];
                    let pattern = call.sample("pattern", &b.with_points(points));
                    let inside = |p: &Placed| p.u.abs() <= 0.5 && p.v.abs() <= 0.5;
                    placed
                        .iter()
                        .zip(pattern.channel(0))
                        .map(|(p, s)| p.as_ref().filter(|p| inside(p)).map_or(0.0, |_| *s))
                        .collect()
                } else {
                    placed.iter().map(|p| p.as_ref().map_or(0.0, |p| coverage(l, p.u, p.v))).collect()
                };
                for q in 0..n {
                    let Some(p) = &placed[q] else { continue };
                    let c = cover[q] * p.value;
                    match l.blend {
                        Blend::Max if c > value[q] => {
                            (value[q], random[q], number[q]) = (c, p.random, p.number);
                        }
                        Blend::Max => {}
                        Blend::Add => {
                            value[q] += c;
                            if cover[q] > 0.0 {
                                (random[q], number[q]) = (p.random, p.number);
                            }
                        }
                    }
                    mask[q] = mask[q].max(clamp01(cover[q]));
                }
            }
        }
    }
    for (o, lane) in [value, random, number, mask].iter().enumerate() {
        call.out(o).channel_mut(0).copy_from_slice(lane);
    }
}

/// The `pattern` input, sampled `taps` times per point.
const fn pattern(taps: Taps) -> InputDef {
    InputDef {
        name: "pattern",
        doc: "With `instance` = pattern: what each instance shows, sampled over its square.",
        ty: InputType::Fixed(ValueType::Scalar),
        sampling: Sampling::Field(taps),
        default: InputDefault::Constant(1.0),
    }
}

/// The parameters both nodes have, after `columns`.
const fn common_params(columns: f32) -> [ParamDef; 14] {
    [
        float("columns", "Cells per unit, left to right.", columns, 0.01, 4096.0).soft(1.0, 64.0).log(),
        float("rows", "Cells per unit, top to bottom.", 8.0, 0.01, 4096.0).soft(1.0, 64.0).log(),
        choice("instance", "What each instance is.", "disc", Instance::NAMES),
        float("size", "An instance's size, in cells (1 fills its cell).", 0.8, 0.0, 16.0).soft(0.0, 2.0),
        float("scale_random", "Each instance is smaller by a random fraction up to this.", 0.0, 0.0, 1.0),
        float("rotation", "Every instance's turn, in degrees.", 0.0, -360.0, 360.0),
        float("rotation_random", "Plus a random turn up to this many degrees either way.", 0.0, 0.0, 180.0),
        float("offset_random", "Each instance is shifted by a random fraction of a cell up to this.", 0.0, 0.0, 4.0)
            .soft(0.0, 1.0),
        float("value_random", "Each instance's value is 1 minus a random fraction up to this.", 0.0, 0.0, 1.0),
        float("drop", "The chance that an instance is left out.", 0.0, 0.0, 1.0),
        float("softness", "Edge width of the built-in disc and square, in instance sizes.", 0.05, 0.0, 1.0)
            .soft(0.0, 0.5),
        choice("blend", "How overlapping instances combine.", "max", Blend::NAMES),
        seed(),
        // The last: the scatter's count replaces it (see `SCATTER_PARAMS`).
        int("count", "Instances scattered in each cell.", 3, 1, 16),
    ]
}

const TILE_PARAMS: [ParamDef; 13] = {
    let all = common_params(8.0);
    let mut out = [all[0]; 13];
    let mut i = 0;
    while i < 13 {
        out[i] = all[i];
        i += 1;
    }
    out
};

const SCATTER_PARAMS: [ParamDef; 14] = common_params(4.0);

const OUTPUTS: &[crate::node::OutputDef] = &[
    scalar_out("value", "The instances' coverage times their values, blended."),
    scalar_out("random", "The random number of the instance seen at the point (0 between instances)."),
    scalar_out("number", "The number of the cell of that instance, `row * 4096 + column`."),
    scalar_out("mask", "1 where any instance covers the point."),
];

/// The tile sampler node.
pub static TILE_SAMPLER: NodeDef = NodeDef {
    id: "tile_sampler",
    discontinuity: Some(Discontinuity::moving("instance edges, and where one instance overtakes another")),
    buffer: None,
    // Each of the 9 cells around a point draws its instance: about 4 evaluations each
    // (fitted to `ceramic_tiles.ron`'s bake on this project's AVX2 machine).
    work: crate::node::Work { fixed: 36.0, per: None },
    label: "Tile sampler",
    category: crate::node::Category::Pattern,
    doc: "A grid of `columns` x `rows` cells with one instance in each: a soft disc, a soft \
          square or the wired `pattern` (sampled over the instance's own square, turned and \
          scaled with it). Each instance gets a seeded random size (`scale_random`), turn \
          (`rotation_random`), shift (`offset_random`), value (`value_random`) and chance of \
          being left out (`drop`). Instances may overlap their neighbours (the 3 x 3 cells \
          around a point are looked at), combined by max or by sum. Whole counts tile.",
    params: &TILE_PARAMS,
    inputs: &[pattern(Taps::Fixed(9))],
    outputs: OUTPUTS,
    wgsl: concat!(
        include_str!("../../../../shaders/nodes/tile_sampler.wgsl"),
        include_str!("../../../../shaders/nodes/tile_instances.wgsl")
    ),
    eval: |call| {
        let offset = call.float("offset_random");
        let l = layout(call, 1, offset);
        sample_instances(call, &l);
    },
};

/// The scatter node.
pub static SCATTER: NodeDef = NodeDef {
    id: "scatter",
    discontinuity: Some(Discontinuity::moving("instance edges, and where one instance overtakes another")),
    buffer: None,
    // `count` instances in each of the 9 cells around a point, about 4 evaluations each
    // (fitted to `pebbles.ron`'s bake).
    work: crate::node::Work::per(1.0, "count", 36.0),
    label: "Scatter",
    category: crate::node::Category::Pattern,
    doc: "Splatters `count` instances in each of `columns` x `rows` cells at random places \
          (anywhere in their cell, plus `offset_random` cells), with the tile sampler's random \
          size, turn, value and drop-out: pebbles, leaves, scratches, stars. Overlaps from the \
          3 x 3 cells around a point combine by max or by sum. Whole counts tile.",
    params: &SCATTER_PARAMS,
    inputs: &[pattern(Taps::ParamTimes("count", 9))],
    outputs: OUTPUTS,
    wgsl: concat!(
        include_str!("../../../../shaders/nodes/scatter.wgsl"),
        include_str!("../../../../shaders/nodes/tile_instances.wgsl")
    ),
    eval: |call| {
        let per_cell = call.int("count").max(1) as u32;
        let offset = 1.0 + call.float("offset_random");
        let l = layout(call, per_cell, offset);
        sample_instances(call, &l);
    },
};
