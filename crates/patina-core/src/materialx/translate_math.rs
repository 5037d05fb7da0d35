//! The maths nodes' counterparts: `math`'s operators with Patina's domain rules,
//! `remap`, `smoothstep` and the colour ramp, in MaterialX's arithmetic nodes.

use super::{NoCounterpart, Operand, Writer};
use crate::ir::ParamVal;
use crate::value::ValueType;

impl Writer<'_> {
    /// The `smoothstep` node: MaterialX's `smoothstep` where the edges are fixed and rise;
    /// otherwise its formula in arithmetic (`t = clamp((value - edge0) / (edge1 - edge0))`,
    /// `t t (3 - 2 t)`; a step at `edge0` when the edges are equal), since MaterialX's node
    /// gives 1 above `high` even when `high < low`.
    pub(super) fn smoothstep(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        let node = &self.program.nodes[n];
        let (a, b) = (node.float("edge0").unwrap_or(0.0), node.float("edge1").unwrap_or(1.0));
        let v = self.named_input(n, "value")?;
        let exposed = self.is_exposed(n, "edge0") || self.is_exposed(n, "edge1");
        let (e0, e1) = (self.float_param(n, "edge0", 0.0), self.float_param(n, "edge1", 1.0));
        if !exposed && a < b {
            return Ok(self.node("smoothstep", ValueType::Scalar, &[("in", &v), ("low", &e0), ("high", &e1)]));
        }
        let (zero, one) = (Self::float(0.0), Self::float(1.0));
        let step = self.choose("ifgreatereq", &v, &e0, &one, &zero);
        if !exposed && a == b {
            return Ok(step);
        }
        let span = self.binary("subtract", &e1, &e0);
        let shifted = self.binary("subtract", &v, &e0);
        let t = self.binary("divide", &shifted, &span);
        let t = self.unit(&t);
        let tt = self.binary("multiply", &t, &t);
        let two_t = self.binary("multiply", &Self::float(2.0), &t);
        let k = self.binary("subtract", &Self::float(3.0), &two_t);
        let s = self.binary("multiply", &tt, &k);
        Ok(if exposed { self.choose("ifequal", &span, &zero, &step, &s) } else { s })
    }

    /// The `math` node's operator.
    pub(super) fn math(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        use crate::node::Options as _;
        use crate::nodes::math::Op;
        let node = &self.program.nodes[n];
        let op = match node.param("op") {
            Some(ParamVal::Enum(i)) => Op::ALL[*i],
            _ => Op::Add,
        };
        let (a, b) = (self.named_input(n, "a")?, self.named_input(n, "b")?);
        let zero = Self::float(0.0);
        Ok(match op {
            Op::Add => self.binary("add", &a, &b),
            Op::Subtract => self.binary("subtract", &a, &b),
            Op::Multiply => self.binary("multiply", &a, &b),
            Op::Divide => {
                let q = self.binary("divide", &a, &b);
                self.choose("ifequal", &b, &zero, &zero, &q)
            }
            Op::Minimum => self.binary("min", &a, &b),
            Op::Maximum => self.binary("max", &a, &b),
            Op::Power => {
                let p = self.binary("power", &a, &b);
                self.choose("ifgreater", &a, &zero, &p, &zero)
            }
            Op::Modulo => {
                let m = self.binary("modulo", &a, &b);
                self.choose("ifequal", &b, &zero, &zero, &m)
            }
            Op::Absolute => self.node("absval", ValueType::Scalar, &[("in", &a)]),
            Op::Sine => self.node("sin", ValueType::Scalar, &[("in", &a)]),
            Op::Cosine => self.node("cos", ValueType::Scalar, &[("in", &a)]),
            Op::Floor => self.node("floor", ValueType::Scalar, &[("in", &a)]),
            Op::Fract => {
                let f = self.node("floor", ValueType::Scalar, &[("in", &a)]);
                self.binary("subtract", &a, &f)
            }
            Op::Sqrt => {
                let positive = self.binary("max", &a, &zero);
                self.node("sqrt", ValueType::Scalar, &[("in", &positive)])
            }
        })
    }

    /// The `remap` node: `t = (value - from_min) / span` (0 for an empty span), clamped if
    /// asked, then `mix(to_min, to_max, t)`.
    pub(super) fn remap(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        let node = &self.program.nodes[n];
        let f = |name: &str| node.float(name).unwrap_or(0.0);
        let (a, b) = (f("from_min"), f("from_max"));
        let clamp = matches!(node.param("clamp"), Some(ParamVal::Bool(true)));
        let v = self.named_input(n, "value")?;
        let zero = Self::float(0.0);
        let mut t = if self.is_exposed(n, "from_min") || self.is_exposed(n, "from_max") {
            // The span computed in the document, so that editing either end rescales.
            let (a, b) = (self.float_param(n, "from_min", 0.0), self.float_param(n, "from_max", 0.0));
            let span = self.binary("subtract", &b, &a);
            let shifted = self.binary("subtract", &v, &a);
            let t = self.binary("divide", &shifted, &span);
            self.choose("ifequal", &span, &zero, &zero, &t)
        } else if b - a == 0.0 {
            zero
        } else {
            let shifted = self.binary("subtract", &v, &Self::float(a));
            self.binary("divide", &shifted, &Self::float(b - a))
        };
        if clamp {
            t = self.unit(&t);
        }
        let (c, d) = (self.float_param(n, "to_min", 0.0), self.float_param(n, "to_max", 0.0));
        Ok(self.node("mix", ValueType::Scalar, &[("fg", &d), ("bg", &c), ("mix", &t)]))
    }

    /// `v` clamped to [0, 1].
    pub(super) fn unit(&mut self, v: &Operand) -> Operand {
        let low = self.binary("max", v, &Self::float(0.0));
        self.binary("min", &low, &Self::float(1.0))
    }

    /// The colour ramp: the first colour, then each stop's colour mixed in by its segment's
    /// weight, in order (see [`fidelity`]).
    pub(super) fn ramp(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        let node = &self.program.nodes[n];
        let stops = match node.param("stops") {
            Some(ParamVal::Ramp(s)) => s.clone(),
            _ => vec![(0.0, [0.0, 0.0, 0.0, 1.0])],
        };
        let mode = match node.param("interpolation") {
            Some(ParamVal::Enum(i)) => *i,
            _ => 0,
        };
        let x = self.named_input(n, "value")?;
        let color = |c: [f32; 4]| Operand::Value(c.to_vec(), ValueType::Color);
        let mut out = color(stops[0].1);
        for w in stops.windows(2).filter(|w| w[1].0 > w[0].0) {
            let ((v0, _), (v1, c1)) = (w[0], w[1]);
            out = match mode {
                1 => self.node(
                    "ifgreatereq",
                    ValueType::Color,
                    &[("value1", &x), ("value2", &Self::float(v1)), ("in1", &color(c1)), ("in2", &out)],
                ),
                _ => {
                    let t = if mode == 2 {
                        self.node(
                            "smoothstep",
                            ValueType::Scalar,
                            &[("in", &x), ("low", &Self::float(v0)), ("high", &Self::float(v1))],
                        )
                    } else {
                        let shifted = self.binary("subtract", &x, &Self::float(v0));
                        let t = self.binary("divide", &shifted, &Self::float(v1 - v0));
                        self.unit(&t)
                    };
                    self.node("mix", ValueType::Color, &[("fg", &color(c1)), ("bg", &out), ("mix", &t)])
                }
            };
        }
        Ok(out)
    }

    /// `f` applied to each channel of `v`: a number, a vector's three, a colour's three with
    /// its alpha kept (as Patina's per-channel adjustments do).
    fn per_channel(&mut self, v: &Operand, f: &dyn Fn(&mut Self, Operand) -> Operand) -> Operand {
        let ty = v.ty();
        if ty == ValueType::Scalar {
            return f(self, v.clone());
        }
        let mut parts: Vec<Operand> = (0..3)
            .map(|c| {
                let part = self.channel(v, c);
                f(self, part)
            })
            .collect();
        if ty == ValueType::Color {
            parts.push(self.channel(v, 3));
        }
        self.combine(&parts)
    }

    /// The `quantize` node: `min(floor(clamp(x, 0, 1) levels), levels - 1) / (levels - 1)`
    /// per channel.
    pub(super) fn quantize(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        let levels = match self.program.nodes[n].param("levels") {
            Some(ParamVal::Int(l)) => *l as f32,
            _ => 4.0,
        };
        let v = self.named_input(n, "value")?;
        Ok(self.per_channel(&v, &|w, x| {
            let x = w.unit(&x);
            let scaled = w.binary("multiply", &x, &Self::float(levels));
            let step = w.node("floor", ValueType::Scalar, &[("in", &scaled)]);
            let top = w.binary("min", &step, &Self::float(levels - 1.0));
            w.binary("divide", &top, &Self::float(levels - 1.0))
        }))
    }

    /// The `levels` node, per channel: `t = clamp((x - in_black) / span, 0, 1)` (a step at
    /// `in_black` for an empty span), `out_black + t^(1 / gamma) (out_white - out_black)`.
    pub(super) fn levels(&mut self, n: usize) -> Result<Operand, NoCounterpart> {
        let node = &self.program.nodes[n];
        let f = |name: &str| node.float(name).unwrap_or(0.0);
        let (ib, iw, gamma, ob, ow) = (f("in_black"), f("in_white"), f("gamma"), f("out_black"), f("out_white"));
        let v = self.named_input(n, "value")?;
        Ok(self.per_channel(&v, &|w, x| {
            let t = if iw - ib == 0.0 {
                w.choose("ifgreatereq", &x, &Self::float(ib), &Self::float(1.0), &Self::float(0.0))
            } else {
                let shifted = w.binary("subtract", &x, &Self::float(ib));
                let t = w.binary("divide", &shifted, &Self::float(iw - ib));
                w.unit(&t)
            };
            let curved = w.binary("power", &t, &Self::float(1.0 / gamma));
            let scaled = w.binary("multiply", &curved, &Self::float(ow - ob));
            w.binary("add", &Self::float(ob), &scaled)
        }))
    }
}
