//! HSV: shift a colour's hue, scale its saturation and value.

use crate::kernels::clamp01;
pub use crate::kernels::hsv::{hsv_to_rgb, rgb_to_hsv};
use crate::node::{float, InputDef, InputDefault, InputType, NodeDef, Sampling};
use crate::value::ValueType;

/// The HSV node.
pub static HSV: NodeDef = NodeDef {
    id: "hsv",
    discontinuity: Some(crate::node::Discontinuity::moving(
        "near greys the hue is ill-defined, and a hue shift crosses the red boundary",
    )),
    buffer: None,
    work: crate::node::Work::ONE,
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
