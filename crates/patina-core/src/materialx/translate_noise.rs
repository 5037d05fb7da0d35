//! The noise nodes' approximate counterparts (procedural mode): gradient noise as
//! `noise3d`, Voronoi's F1 as `worleynoise3d`, fBm as `fractal3d`; MaterialX's own noise,
//! at Patina's scales.

use super::{Attr, Operand, Writer};
use crate::ir::ParamVal;
use crate::value::ValueType;

impl Writer<'_> {
    /// `p` (the texture coordinates, see [`Writer::uv`]) times `scale`.
    fn scaled_p(&mut self, scale: &Operand) -> String {
        let p = self.uv(0);
        let p = self.binary("multiply", &p, scale);
        self.named(p)
    }

    /// Gradient noise's output `o` (signed, unsigned) as `noise3d`.
    pub(super) fn noise(&mut self, n: usize, o: usize) -> Operand {
        let frequency = self.float_param(n, "frequency", 8.0);
        let position = self.scaled_p(&frequency);
        let name = self.raw("noise3d", "float", &[("position", "vector3", Attr::Node(position))]);
        let value = Operand::Node(name, ValueType::Scalar);
        if o == 1 {
            let half = self.binary("multiply", &value, &Self::float(0.5));
            return self.binary("add", &half, &Self::float(0.5));
        }
        value
    }

    /// Voronoi's F1 as `worleynoise3d`.
    pub(super) fn cells(&mut self, n: usize) -> Operand {
        let scale = self.float_param(n, "scale", 8.0);
        let jitter = self.program.nodes[n].float("jitter").unwrap_or(1.0);
        let position = self.scaled_p(&scale);
        let jitter = self.param_attr(n, "jitter", "float", format!("{jitter:?}"));
        let inputs = [("position", "vector3", Attr::Node(position)), ("jitter", "float", jitter)];
        Operand::Node(self.raw("worleynoise3d", "float", &inputs), ValueType::Scalar)
    }

    /// The `fbm` node as `fractal3d` (see [`super::fidelity`]).
    pub(super) fn fbm(&mut self, n: usize) -> Operand {
        let node = &self.program.nodes[n];
        let f = |name: &str, default: f32| node.float(name).unwrap_or(default);
        let (amplitude, wavelength) = (f("amplitude", 0.5), f("wavelength", 0.25));
        let (lacunarity, gain) = (f("lacunarity", 2.0), f("gain", 0.5));
        let octaves = match node.param("octaves") {
            Some(ParamVal::Int(o)) => *o,
            _ => 6,
        };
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
}
