//! Shape: a disc, ring, rounded rectangle, regular polygon or star as a signed distance and
//! a soft-edged mask (the distance functions after Inigo Quilez's 2D SDF catalogue).

use crate::kernels::{clamp01, trig};
use crate::node::{choice, float, int, scalar_out, Discontinuity, NodeDef, Options, ParamDef, ParamKind, Slider};

crate::options! {
    /// The shapes.
    pub enum Kind {
        /// A filled circle of radius `size`.
        Disc = "disc",
        /// A circle's outline `thickness` wide.
        Ring = "ring",
        /// A rectangle `2 size` wide and `2 size aspect` tall, corners rounded by `corner`.
        Rectangle = "rectangle",
        /// A regular polygon of `sides` corners on a circle of radius `size`.
        Polygon = "polygon",
        /// A star of `sides` points, its tips on a circle of radius `size`.
        Star = "star",
    }
}

/// What the distance functions read.
#[derive(Clone, Copy)]
pub struct Shape {
    /// Which shape.
    pub kind: Kind,
    /// Its radius or half width.
    pub size: f32,
    /// Height over width (rectangle).
    pub aspect: f32,
    /// Corner radius (rectangle).
    pub corner: f32,
    /// Outline width (ring).
    pub thickness: f32,
    /// Corners or points.
    pub sides: i32,
    /// Star: how sharp the points are, from 2 (a polygon) to `sides`.
    pub sharpness: f32,
}

/// The signed distance from `(x, y)` (relative to the centre, unrotated) to the shape:
/// negative inside.
pub fn distance(s: &Shape, x: f32, y: f32) -> f32 {
    match s.kind {
        Kind::Disc => (x * x + y * y).sqrt() - s.size,
        Kind::Ring => ((x * x + y * y).sqrt() - s.size).abs() - 0.5 * s.thickness,
        Kind::Rectangle => {
            let c = s.corner.min(s.size).min(s.size * s.aspect);
            let qx = x.abs() - (s.size - c);
            let qy = y.abs() - (s.size * s.aspect - c);
            let (mx, my) = (qx.max(0.0), qy.max(0.0));
            (mx * mx + my * my).sqrt() + qx.max(qy).min(0.0) - c
        }
        Kind::Polygon | Kind::Star => {
            let n = s.sides as f32;
            let an = std::f32::consts::PI / n;
            let (acs_x, acs_y) = (an.cos(), an.sin());
            // m = 2 is the polygon itself; up to n, ever sharper points.
            let m = if s.kind == Kind::Star { s.sharpness.clamp(2.0, n.max(2.0)) } else { 2.0 };
            let en = std::f32::consts::PI / m;
            let (ecs_x, ecs_y) = (en.cos(), en.sin());
            let a = trig::atan2(x, y);
            let period = 2.0 * an;
            let bn = a - period * (a / period).floor() - an;
            let r = (x * x + y * y).sqrt();
            let (mut px, mut py) = (r * bn.cos(), r * bn.sin().abs());
            px -= s.size * acs_x;
            py -= s.size * acs_y;
            let t = (-(px * ecs_x + py * ecs_y)).clamp(0.0, s.size * acs_y / ecs_y);
            px += ecs_x * t;
            py += ecs_y * t;
            (px * px + py * py).sqrt() * if px < 0.0 { -1.0 } else { 1.0 }
        }
    }
}

/// The shape node.
pub static SHAPE: NodeDef = NodeDef {
    id: "shape",
    discontinuity: Some(Discontinuity::moving(
        "with no softness the mask steps at the outline; a polygon's distance has creases on its corners' bisectors",
    )),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Shape",
    category: crate::node::Category::Pattern,
    doc: "A disc, ring, rounded rectangle, regular polygon or star centred on `center`, turned \
          by `rotation`. `distance` is the signed distance to its outline in texture units \
          (negative inside), so outlines, glows and bevels can be built from it; `mask` is \
          `clamp(0.5 - distance / softness, 0, 1)`: 1 inside, 0 outside, with an edge `softness` \
          wide (a hard edge at 0). Polygon and star distances after Inigo Quilez.",
    params: &[
        choice("kind", "Which shape.", "disc", Kind::NAMES),
        ParamDef {
            name: "center",
            doc: "Its centre.",
            kind: ParamKind::Vec3 { default: [0.5, 0.5, 0.0], min: -1.0e4, max: 1.0e4 },
            slider: Slider::PLAIN,
        },
        float(
            "size",
            "Radius (disc, ring, polygon, star) or half width (rectangle), in texture units.",
            0.3,
            0.0,
            100.0,
        )
        .soft(0.01, 0.5),
        float("rotation", "Turn, in degrees anticlockwise.", 0.0, -360.0, 360.0),
        float("softness", "Width of the mask's edge, in texture units (0: hard).", 0.01, 0.0, 10.0).soft(0.0, 0.1),
        float("aspect", "Rectangle: height over width.", 1.0, 0.001, 1000.0).soft(0.1, 10.0).log(),
        float("corner", "Rectangle: radius of its rounded corners.", 0.0, 0.0, 100.0).soft(0.0, 0.2),
        float("thickness", "Ring: width of the outline.", 0.05, 0.0, 100.0).soft(0.0, 0.2),
        int("sides", "Polygon: corners; star: points.", 5, 3, 64),
        float("sharpness", "Star: 2 for the deepest points, up to `sides` for a polygon.", 2.5, 2.0, 64.0)
            .soft(2.0, 8.0),
    ],
    inputs: &[],
    outputs: &[
        scalar_out("mask", "1 inside, 0 outside, with a soft edge."),
        scalar_out("distance", "Signed distance to the outline, in texture units (negative inside)."),
    ],
    wgsl: include_str!("../../../../shaders/nodes/shape.wgsl"),
    eval: |call| {
        let s = Shape {
            kind: call.option("kind"),
            size: call.float("size"),
            aspect: call.float("aspect"),
            corner: call.float("corner"),
            thickness: call.float("thickness"),
            sides: call.int("sides"),
            sharpness: call.float("sharpness"),
        };
        let c = call.vec3("center");
        let soft = call.float("softness");
        let a = call.float("rotation").to_radians();
        let (sin, cos) = (a.sin(), a.cos());
        let p = &call.batch().p;
        let n = call.len();
        let (mut mask, mut dist) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (qx, qy) = (p[0][i] - c[0], p[1][i] - c[1]);
            // Into the shape's own frame: turned by -rotation.
            let (x, y) = (cos * qx + sin * qy, cos * qy - sin * qx);
            let d = distance(&s, x, y);
            dist[i] = d;
            mask[i] = if soft > 0.0 {
                clamp01(0.5 - d / soft)
            } else if d <= 0.0 {
                1.0
            } else {
                0.0
            };
        }
        call.out(0).channel_mut(0).copy_from_slice(&mask);
        call.out(1).channel_mut(0).copy_from_slice(&dist);
    },
};
