//! The point nodes are evaluated at, and what reads it: `transform` and `warp` (exact: the
//! point they move, for what they re-sample) and the noise nodes' approximate counterparts
//! (procedural mode): gradient noise as `noise3d`, value noise from `cellnoise3d`, Voronoi
//! as `worleynoise3d`, fBm as `fractal3d`: MaterialX's own noise at Patina's scales.

use super::{Attr, Operand, Writer};
use crate::ir::ParamVal;
use crate::value::ValueType;

impl Writer<'_> {
    /// The point nodes are evaluated at: `(u, v, 0)` in a flat bake (see [`Writer::uv`]),
    /// or where a transform moved it.
    pub(super) fn p(&mut self) -> Operand {
        match &self.points[self.point] {
            Some(p) => p.clone(),
            None => self.uv(0),
        }
    }

    /// The point times `scale`.
    fn scaled_p(&mut self, scale: &Operand) -> String {
        let p = self.p();
        let p = self.binary("multiply", &p, scale);
        self.named(p)
    }

    /// `0.5 + 0.5 v`: a signed value (or a unit vector) into [0, 1].
    fn unsigned(&mut self, v: &Operand) -> Operand {
        let half = self.binary("multiply", v, &Self::float(0.5));
        self.binary("add", &half, &Self::float(0.5))
    }

    /// Gradient noise's output `o` (signed, unsigned) as `noise3d`.
    pub(super) fn noise(&mut self, n: usize, o: usize) -> Result<Operand, super::NoCounterpart> {
        if o == 1 {
            let value = self.output(n, 0)?;
            return Ok(self.unsigned(&value));
        }
        let frequency = self.float_param(n, "frequency", 8.0);
        let position = self.scaled_p(&frequency);
        let name = self.raw("noise3d", "float", &[("position", "vector3", Attr::Node(position))]);
        Ok(Operand::Node(name, ValueType::Scalar))
    }

    /// Voronoi's output `o` as `worleynoise3d`: F1 its distance, F2 and F2 - F1 from its two
    /// distances (`vector2`), the cell value and colour its `Solid` style (a random value
    /// or colour per cell).
    pub(super) fn cells(&mut self, n: usize, o: usize) -> Operand {
        let scale = self.float_param(n, "scale", 8.0);
        let jitter = self.program.nodes[n].float("jitter").unwrap_or(1.0);
        let feature = match self.program.nodes[n].param("feature") {
            Some(ParamVal::Enum(f)) => *f,
            _ => 0,
        };
        let position = self.scaled_p(&scale);
        let jitter = self.param_attr(n, "jitter", "float", format!("{jitter:?}"));
        // (type, style): the feature's `worleynoise3d`; style 1 gives the cell's random value.
        let (ty, style) = match (o, feature) {
            (1, _) => ("vector3", 1),
            (_, 3) => ("float", 1),
            (_, 0) => ("float", 0),
            _ => ("vector2", 0),
        };
        let inputs = [
            ("position", "vector3", Attr::Node(position)),
            ("jitter", "float", jitter),
            ("style", "integer", Attr::Value(style.to_string())),
        ];
        let cells = self.raw("worleynoise3d", ty, &inputs);
        match (o, feature) {
            (1, _) => {
                let mut parts: Vec<Operand> = (0..3).map(|c| self.extract(&cells, "vector3", c)).collect();
                parts.push(Self::float(1.0));
                self.combine(&parts)
            }
            (_, 1) => self.extract(&cells, "vector2", 1),
            (_, 2) => {
                let (f1, f2) = (self.extract(&cells, "vector2", 0), self.extract(&cells, "vector2", 1));
                self.binary("subtract", &f2, &f1)
            }
            _ => Operand::Node(cells, ValueType::Scalar),
        }
    }

    /// Value noise's output `o` (signed, unsigned) from `cellnoise3d`: a random value at
    /// each lattice corner of `frequency * p` (MaterialX's hash, not Patina's), blended by
    /// the node's smoothing polynomial as Patina blends them.
    pub(super) fn value_noise(&mut self, n: usize, o: usize) -> Result<Operand, super::NoCounterpart> {
        if o == 1 {
            let value = self.output(n, 0)?;
            return Ok(self.unsigned(&value));
        }
        let frequency = self.float_param(n, "frequency", 8.0);
        let smoothing = match self.program.nodes[n].param("smoothing") {
            Some(ParamVal::Enum(k)) => *k,
            _ => 1,
        };
        let p = self.p();
        let q = self.binary("multiply", &p, &frequency);
        let cell = self.node("floor", ValueType::Vec3, &[("in", &q)]);
        let t = self.binary("subtract", &q, &cell);
        let w = self.smoothing(smoothing, &t);
        let weights: Vec<Operand> = (0..3).map(|c| self.channel(&w, c)).collect();
        // Corner (x, y, z) of the cell: `cellnoise3d` floors its position itself.
        let mut corners: Vec<Operand> = (0..8)
            .map(|k| {
                let offset =
                    Operand::Value(vec![(k & 1) as f32, (k >> 1 & 1) as f32, (k >> 2) as f32], ValueType::Vec3);
                let at = if k == 0 { q.clone() } else { self.binary("add", &q, &offset) };
                let r = self.node("cellnoise3d", ValueType::Scalar, &[("position", &at)]);
                let twice = self.binary("multiply", &r, &Self::float(2.0));
                self.binary("subtract", &twice, &Self::float(1.0))
            })
            .collect();
        // Along x, then y, then z, as `kernels::value_noise::value3` blends.
        for weight in &weights {
            corners = corners
                .chunks(2)
                .map(|pair| self.node("mix", ValueType::Scalar, &[("fg", &pair[1]), ("bg", &pair[0]), ("mix", weight)]))
                .collect();
        }
        Ok(corners.remove(0))
    }

    /// Smoothing polynomial `kind` (0 cubic, 1 quintic, 2 septic) of `t`, per channel, in
    /// [`crate::kernels::smooth`]'s Horner form.
    fn smoothing(&mut self, kind: usize, t: &Operand) -> Operand {
        let f = Self::float;
        let t2 = self.binary("multiply", t, t);
        match kind {
            0 => {
                let twice = self.binary("multiply", &f(2.0), t);
                let rest = self.binary("subtract", &f(3.0), &twice);
                self.binary("multiply", &t2, &rest)
            }
            1 => {
                let t3 = self.binary("multiply", &t2, t);
                let six = self.binary("multiply", t, &f(6.0));
                let a = self.binary("subtract", &six, &f(15.0));
                let b = self.binary("multiply", t, &a);
                let c = self.binary("add", &b, &f(10.0));
                self.binary("multiply", &t3, &c)
            }
            _ => {
                let t4 = self.binary("multiply", &t2, &t2);
                let twenty = self.binary("multiply", &f(20.0), t);
                let a = self.binary("subtract", &f(70.0), &twenty);
                let b = self.binary("multiply", t, &a);
                let c = self.binary("add", &f(-84.0), &b);
                let d = self.binary("multiply", t, &c);
                let e = self.binary("add", &f(35.0), &d);
                self.binary("multiply", &t4, &e)
            }
        }
    }

    /// The Sobel normal map's output `o` (unit normal, colour) as `heighttonormal` of the
    /// translated height, its scale `16 x strength` (MaterialX divides by 16 for parity with
    /// a Sobel filter), its y turned into Patina's frame (v growing downwards).
    pub(super) fn height_to_normal(&mut self, n: usize, o: usize) -> Result<Operand, super::NoCounterpart> {
        if o == 1 {
            let unit = self.output(n, 0)?;
            let color = self.unsigned(&unit);
            return Ok(self.convert(color, ValueType::Color));
        }
        let height = self.input(n, 0)?;
        let strength = self.float_param(n, "strength", 0.05);
        let scale = self.binary("multiply", &strength, &Self::float(16.0));
        let encoded = self.node("heighttonormal", ValueType::Vec3, &[("in", &height), ("scale", &scale)]);
        let twice = self.binary("multiply", &encoded, &Self::float(2.0));
        let decoded = self.binary("subtract", &twice, &Self::float(1.0));
        Ok(self.binary("multiply", &decoded, &Operand::Value(vec![1.0, -1.0, 1.0], ValueType::Vec3)))
    }

    /// Turbulence (`ridged`: false) or the ridged fractal as its octaves' sum, each a
    /// `noise3d` at `p * lacunarity^k / wavelength`: `a_k |n|` or `a_k (1 - |n|)^2`, with
    /// `a_k = amplitude * gain^k` (MaterialX's `fractal3d` sums the signed noise only).
    pub(super) fn fractal_sum(&mut self, n: usize, ridged: bool) -> Operand {
        let Fractal { octaves, amplitude, wavelength, lacunarity, gain } = Fractal::of(&self.program.nodes[n]);
        let p = self.p();
        let (mut sum, mut frequency, mut weight) = (None, 1.0 / wavelength, amplitude);
        for _ in 0..octaves {
            let at = self.binary("multiply", &p, &Self::float(frequency));
            let noise = self.node("noise3d", ValueType::Scalar, &[("position", &at)]);
            let mut v = self.node("absval", ValueType::Scalar, &[("in", &noise)]);
            if ridged {
                let crest = self.binary("subtract", &Self::float(1.0), &v);
                v = self.binary("multiply", &crest, &crest);
            }
            let term = self.binary("multiply", &v, &Self::float(weight));
            sum = Some(match sum {
                Some(total) => self.binary("add", &total, &term),
                None => term,
            });
            (frequency, weight) = (frequency * lacunarity, weight * gain);
        }
        sum.unwrap_or(Self::float(0.0))
    }

    /// Axial rings: `0.5 + 0.5 cos(2 pi frequency r)`, `r` the distance of the point from
    /// the axis through `center` (as Patina sums it).
    pub(super) fn rings(&mut self, n: usize) -> Operand {
        let node = &self.program.nodes[n];
        let center = match node.param("center") {
            Some(ParamVal::Vec3(c)) => *c,
            _ => [0.5, 0.5, 0.0],
        };
        let frequency = node.float("frequency").unwrap_or(8.0);
        let turns = if self.is_exposed(n, "frequency") {
            let f = self.float_param(n, "frequency", 8.0);
            self.binary("multiply", &Self::float(std::f32::consts::TAU), &f)
        } else {
            Self::float(std::f32::consts::TAU * frequency)
        };
        let p = self.p();
        let squares: Vec<Operand> = (0..2)
            .map(|c| {
                let axis = self.channel(&p, c);
                let d = self.binary("subtract", &axis, &Self::float(center[c]));
                self.binary("multiply", &d, &d)
            })
            .collect();
        let sum = self.binary("add", &squares[0], &squares[1]);
        let r = self.node("sqrt", ValueType::Scalar, &[("in", &sum)]);
        let angle = self.binary("multiply", &turns, &r);
        let wave = self.node("cos", ValueType::Scalar, &[("in", &angle)]);
        self.unsigned(&wave)
    }

    /// The `fbm` node as `fractal3d` (see [`super::fidelity`]).
    pub(super) fn fbm(&mut self, n: usize) -> Operand {
        let Fractal { octaves, amplitude, wavelength, lacunarity, gain } = Fractal::of(&self.program.nodes[n]);
        let frequency = if self.is_exposed(n, "wavelength") {
            let w = self.float_param(n, "wavelength", 0.25);
            self.binary("divide", &Self::float(1.0), &w)
        } else {
            Self::float(1.0 / wavelength)
        };
        let position = self.scaled_p(&frequency);
        let inputs = [
            ("amplitude", "float", self.param_attr(n, "amplitude", "float", format!("{amplitude:?}"))),
            ("octaves", "integer", self.param_attr(n, "octaves", "integer", octaves.to_string())),
            ("lacunarity", "float", self.param_attr(n, "lacunarity", "float", format!("{lacunarity:?}"))),
            ("diminish", "float", self.param_attr(n, "gain", "float", format!("{gain:?}"))),
            ("position", "vector3", Attr::Node(position)),
        ];
        Operand::Node(self.raw("fractal3d", "float", &inputs), ValueType::Scalar)
    }

    /// The `transform` node: its source translated at `R (s p) + t` ([`Writer::resample`]).
    pub(super) fn transform(&mut self, n: usize) -> Result<Operand, super::NoCounterpart> {
        let node = &self.program.nodes[n];
        let vec3 = |name: &str, default: f32| match node.param(name) {
            Some(ParamVal::Vec3(v)) => *v,
            _ => [default; 3],
        };
        let (scale, translate) = (vec3("scale", 1.0), vec3("translate", 0.0));
        let matrix = match node.param("rotate") {
            Some(ParamVal::Rotation { matrix, .. }) => *matrix,
            _ => glam::Mat3::IDENTITY,
        };
        let mark = self.mark();
        let p = self.p();
        let scaled = self.binary("multiply", &p, &Operand::Value(scale.to_vec(), ValueType::Vec3));
        let rows: Vec<Operand> = (0..3)
            .map(|r| {
                let row = Operand::Value(matrix.row(r).to_array().to_vec(), ValueType::Vec3);
                self.node("dotproduct", ValueType::Scalar, &[("in1", &scaled), ("in2", &row)])
            })
            .collect();
        let turned = self.node("combine3", ValueType::Vec3, &[("in1", &rows[0]), ("in2", &rows[1]), ("in3", &rows[2])]);
        let moved = self.binary("add", &turned, &Operand::Value(translate.to_vec(), ValueType::Vec3));
        self.resample(n, mark, moved)
    }

    /// The `warp` node: its source translated at `p + strength * offset(p)`, the offset (a
    /// number on all three axes) at the unmoved point ([`Writer::resample`]).
    pub(super) fn warp(&mut self, n: usize) -> Result<Operand, super::NoCounterpart> {
        let mark = self.mark();
        let offset = self.input(n, 1)?;
        let strength = self.float_param(n, "strength", 0.1);
        let p = self.p();
        let push = self.binary("multiply", &strength, &offset);
        let moved = self.binary("add", &p, &push);
        self.resample(n, mark, moved)
    }

    /// What an attempt to re-sample must take back if it fails: what it wrote and cached.
    fn mark(&self) -> Mark {
        Mark {
            out: self.out.clone(),
            coords: self.coords.clone(),
            interface_nodes: self.interface_nodes.clone(),
            done: self.done.clone(),
            instances: self.instances.clone(),
        }
    }

    /// Input 0 of re-sampling node `n` translated at point `moved`. Where it reads a node
    /// only an image holds (at the flat bake's points), `n` is baked whole in hybrid mode
    /// (what the attempt wrote since `mark` taken back), or the error returned.
    fn resample(&mut self, n: usize, mark: Mark, moved: Operand) -> Result<Operand, super::NoCounterpart> {
        let point = self.point;
        self.points.push(Some(moved));
        self.point = self.points.len() - 1;
        let source = self.input(n, 0);
        self.point = point;
        match source {
            Err(_) if self.mode == super::Mode::Hybrid && point == 0 => {
                (self.out, self.coords, self.interface_nodes) = (mark.out, mark.coords, mark.interface_nodes);
                (self.done, self.instances) = (mark.done, mark.instances);
                Ok(self.image(n, 0))
            }
            other => other,
        }
    }
}

/// A fractal node's parameters (`nodes::fractal::FRACTAL_PARAMS`), their defaults where
/// missing.
struct Fractal {
    octaves: i32,
    amplitude: f32,
    wavelength: f32,
    lacunarity: f32,
    gain: f32,
}

impl Fractal {
    fn of(node: &crate::ir::CompiledNode) -> Fractal {
        let f = |name: &str, default: f32| node.float(name).unwrap_or(default);
        let octaves = match node.param("octaves") {
            Some(ParamVal::Int(o)) => *o,
            _ => 6,
        };
        Fractal {
            octaves,
            amplitude: f("amplitude", 0.5),
            wavelength: f("wavelength", 0.25),
            lacunarity: f("lacunarity", 2.0),
            gain: f("gain", 0.5),
        }
    }
}

/// What a writer had written and cached ([`Writer::mark`]).
struct Mark {
    out: super::Translation,
    coords: Option<[Operand; 2]>,
    interface_nodes: std::collections::BTreeMap<String, String>,
    /// What was translated (operands naming nodes the attempt may write).
    done: std::collections::BTreeMap<(usize, usize, usize), Operand>,
    instances: std::collections::BTreeMap<String, Option<Vec<Operand>>>,
}
