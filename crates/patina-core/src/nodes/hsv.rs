//! HSV: shift a colour's hue, scale its saturation and value.

use crate::kernels::clamp01;
use crate::node::{float, InputDef, InputDefault, InputType, NodeDef, Sampling};
use crate::value::ValueType;

/// RGB to hue (turns, [0, 1)), saturation and value.
pub fn rgb_to_hsv(r: f32, g: f32, b: f32) -> [f32; 3] {
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let s = if max > 0.0 { d / max } else { 0.0 };
    let mut h = if d <= 0.0 {
        0.0
    } else if max == r {
        (g - b) / d
    } else if max == g {
        2.0 + (b - r) / d
    } else {
        4.0 + (r - g) / d
    };
    h /= 6.0;
    if h < 0.0 {
        h += 1.0;
    }
    [h, s, max]
}

/// Hue (turns), saturation and value to RGB.
pub fn hsv_to_rgb(h: f32, s: f32, v: f32) -> [f32; 3] {
    let h6 = (h - h.floor()) * 6.0;
    let sector = h6.floor();
    let f = h6 - sector;
    let p = v * (1.0 - s);
    let q = v * (1.0 - s * f);
    let t = v * (1.0 - s * (1.0 - f));
    match sector as i32 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}

/// The HSV node.
pub static HSV: NodeDef = NodeDef {
    id: "hsv",
    discontinuity: Some(crate::node::Discontinuity::moving(
        "near greys the hue is ill-defined, and a hue shift crosses the red boundary",
    )),
    buffer: None,
    label: "HSV adjust",
    category: crate::node::Category::Color,
    doc: "Converts a colour to hue, saturation and value (the hexcone model), turns the hue by \
          `hue` (in turns: 0.5 is the opposite colour), multiplies the saturation by `saturation` \
          (clamped to [0, 1]) and the value by `value`, and converts back; alpha is kept.",
    params: &[
        float("hue", "Hue shift in turns (1 = all the way round).", 0.0, -1.0, 1.0),
        float("saturation", "Saturation multiplier: 0 grey, 1 unchanged.", 1.0, 0.0, 10.0).soft(0.0, 2.0),
        float("value", "Value (brightness) multiplier.", 1.0, 0.0, 10.0).soft(0.0, 2.0),
    ],
    inputs: &[InputDef {
        name: "color",
        doc: "The colour to adjust.",
        ty: InputType::Fixed(ValueType::Color),
        sampling: Sampling::Value,
        default: InputDefault::Required(0.5),
    }],
    outputs: &[crate::node::color_out("color", "The adjusted colour.")],
    wgsl: include_str!("../../../../shaders/nodes/hsv.wgsl"),
    eval: |call| {
        let (dh, ds, dv) = (call.float("hue"), call.float("saturation"), call.float("value"));
        let c = call.take("color");
        let n = call.len();
        let out = call.out(0);
        let mut rgb = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for i in 0..n {
            let [h, s, v] = rgb_to_hsv(c.channel(0)[i], c.channel(1)[i], c.channel(2)[i]);
            let [r, g, b] = hsv_to_rgb(h + dh, clamp01(s * ds), v * dv);
            (rgb[0][i], rgb[1][i], rgb[2][i]) = (r, g, b);
        }
        for (k, lane) in rgb.iter().enumerate() {
            out.channel_mut(k).copy_from_slice(lane);
        }
        out.channel_mut(3).copy_from_slice(c.channel(3));
    },
};
