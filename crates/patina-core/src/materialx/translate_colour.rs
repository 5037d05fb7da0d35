//! The colour nodes' counterparts: `blend` as per-channel arithmetic and `mix`, `hsv` as
//! `rgbtohsv` and `hsvtorgb` around Patina's own adjustments.

use super::{Operand, Writer};
use crate::nodes::blend::Mode as BlendMode;
use crate::value::ValueType;

impl Writer<'_> {
    /// The `blend` node: per channel `mix(base, mode(base, layer), opacity * layer.a)`,
    /// the base's alpha kept (see `nodes::blend`).
    pub(super) fn blend(&mut self, n: usize) -> Result<Operand, super::NoCounterpart> {
        use crate::node::Options as _;
        let mode = match self.program.nodes[n].param("mode") {
            Some(crate::ir::ParamVal::Enum(i)) => BlendMode::ALL[*i],
            _ => BlendMode::Normal,
        };
        let base = self.named_input(n, "base")?;
        let layer = self.named_input(n, "layer")?;
        let opacity = self.named_input(n, "opacity")?;
        let alpha = self.channel(&layer, 3);
        let t = self.binary("multiply", &opacity, &alpha);
        let mut parts = Vec::with_capacity(4);
        for c in 0..3 {
            let (b, l) = (self.channel(&base, c), self.channel(&layer, c));
            let m = self.blend_channel(mode, &b, &l);
            parts.push(self.node("mix", ValueType::Scalar, &[("fg", &m), ("bg", &b), ("mix", &t)]));
        }
        parts.push(self.channel(&base, 3));
        Ok(self.combine(&parts))
    }

    /// One channel of `mode(b, l)`, in the order of `nodes::blend::blend_channel`.
    fn blend_channel(&mut self, mode: BlendMode, b: &Operand, l: &Operand) -> Operand {
        let (zero, one, half, two) = (Self::float(0.0), Self::float(1.0), Self::float(0.5), Self::float(2.0));
        match mode {
            BlendMode::Normal => l.clone(),
            BlendMode::Multiply => self.binary("multiply", b, l),
            BlendMode::Screen => {
                let (nb, nl) = (self.binary("subtract", &one, b), self.binary("subtract", &one, l));
                let p = self.binary("multiply", &nb, &nl);
                self.binary("subtract", &one, &p)
            }
            BlendMode::Overlay => {
                let two_b = self.binary("multiply", &two, b);
                let dark = self.binary("multiply", &two_b, l);
                let (nb, nl) = (self.binary("subtract", &one, b), self.binary("subtract", &one, l));
                let two_nb = self.binary("multiply", &two, &nb);
                let p = self.binary("multiply", &two_nb, &nl);
                let light = self.binary("subtract", &one, &p);
                // b < 0.5 as 0.5 > b.
                self.choose("ifgreater", &half, b, &dark, &light)
            }
            BlendMode::Add => {
                let s = self.binary("add", b, l);
                self.binary("min", &s, &one)
            }
            BlendMode::Subtract => {
                let d = self.binary("subtract", b, l);
                self.binary("max", &d, &zero)
            }
            BlendMode::Difference => {
                let d = self.binary("subtract", b, l);
                self.node("absval", ValueType::Scalar, &[("in", &d)])
            }
            BlendMode::Darken => self.binary("min", b, l),
            BlendMode::Lighten => self.binary("max", b, l),
            BlendMode::SoftLight => self.soft_light(b, l),
        }
    }

    /// The W3C soft light of one channel, both branches computed and one chosen.
    fn soft_light(&mut self, b: &Operand, l: &Operand) -> Operand {
        let (one, two) = (Self::float(1.0), Self::float(2.0));
        // l <= 0.5: b - (1 - 2 l) b (1 - b).
        let two_l = self.binary("multiply", &two, l);
        let k = self.binary("subtract", &one, &two_l);
        let kb = self.binary("multiply", &k, b);
        let nb = self.binary("subtract", &one, b);
        let kbb = self.binary("multiply", &kb, &nb);
        let low = self.binary("subtract", b, &kbb);
        // Otherwise b + (2 l - 1)(d - b), d = ((16 b - 12) b + 4) b up to b = 0.25, sqrt(b) above.
        let b16 = self.binary("multiply", &Self::float(16.0), b);
        let p = self.binary("subtract", &b16, &Self::float(12.0));
        let p = self.binary("multiply", &p, b);
        let p = self.binary("add", &p, &Self::float(4.0));
        let poly = self.binary("multiply", &p, b);
        let root = self.node("sqrt", ValueType::Scalar, &[("in", b)]);
        let d = self.choose("ifgreater", b, &Self::float(0.25), &root, &poly);
        let s = self.binary("subtract", &two_l, &one);
        let db = self.binary("subtract", &d, b);
        let sd = self.binary("multiply", &s, &db);
        let high = self.binary("add", b, &sd);
        self.choose("ifgreater", l, &Self::float(0.5), &high, &low)
    }

    /// The `hsv` node: the hue turned, the saturation scaled and clamped to [0, 1], the
    /// value scaled, between `rgbtohsv` and `hsvtorgb` (which keep the alpha).
    pub(super) fn hsv(&mut self, n: usize) -> Result<Operand, super::NoCounterpart> {
        let (dh, ds) = (self.float_param(n, "hue", 0.0), self.float_param(n, "saturation", 1.0));
        let dv = self.float_param(n, "value", 1.0);
        let color = self.named_input(n, "color")?;
        let hsv = self.node("rgbtohsv", ValueType::Color, &[("in", &color)]);
        let [h, s, v, a] = [0, 1, 2, 3].map(|c| self.channel(&hsv, c));
        let h = self.binary("add", &h, &dh);
        let s = self.binary("multiply", &s, &ds);
        let s = self.unit(&s);
        let v = self.binary("multiply", &v, &dv);
        let adjusted = self.combine(&[h, s, v, a]);
        Ok(self.node("hsvtorgb", ValueType::Color, &[("in", &adjusted)]))
    }
}
