//! The point nodes are evaluated at, and what reads it: `transform` (exact: the point it
//! moves, for what it re-samples) and the noise nodes' approximate counterparts
//! (procedural mode): gradient noise as `noise3d`, Voronoi's F1 as `worleynoise3d`, fBm as
//! `fractal3d`, MaterialX's own noise at Patina's scales.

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

    /// The `transform` node: its source translated at `R (s p) + t`, or baked (in hybrid
    /// mode) where the source reads a node that only an image holds, which is at the flat
    /// bake's points.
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
        let point = self.point;
        // What an attempt that fails must take back: what it wrote and what it cached.
        let (xml, images, interface) = (self.out.xml.len(), self.out.images.len(), self.out.interface.len());
        let (coords, interface_nodes) = (self.coords.clone(), self.interface_nodes.clone());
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
        self.points.push(Some(moved));
        self.point = self.points.len() - 1;
        let source = self.input(n, 0);
        self.point = point;
        match source {
            Err(_) if self.mode == super::Mode::Hybrid && point == 0 => {
                // Forget what the attempt wrote; the transform is baked whole.
                self.out.xml.truncate(xml);
                self.out.images.truncate(images);
                self.out.interface.truncate(interface);
                (self.coords, self.interface_nodes) = (coords, interface_nodes);
                Ok(self.image(n, 0))
            }
            other => other,
        }
    }
}
