//! What a MaterialX export makes of each node type ([`fidelity`]: exact, approximate or
//! baked, in words for the docs) and the table of them all in `docs/materialx.md`
//! ([`node_table`]).

use std::fmt::Write as _;

/// What becomes of a node type in a MaterialX export.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fidelity {
    /// The same formula in MaterialX nodes (the words say which).
    Exact(&'static str),
    /// A MaterialX node alike in kind that computes something else (the words say how).
    Approximate(&'static str),
    /// No counterpart: baked.
    Baked,
}

/// What becomes of nodes of type `kind` (see [`Fidelity`]).
pub fn fidelity(kind: &str) -> Fidelity {
    use Fidelity::*;
    match kind {
        "value" | "color" | "vector" => Exact("`constant`"),
        "math" => Exact(
            "`add`, `subtract`, `multiply`, `divide`, `min`, `max`, `power`, `modulo`, `absval`, `sin`, `cos`, \
             `floor`, `sqrt`; Patina's domain rules (0 for a division by 0, a power of a base <= 0, a root of a \
             negative) through `ifequal` and `ifgreater`",
        ),
        "clamp" => Exact("`max` then `min`"),
        "remap" => Exact("`subtract`, `divide`, `max`, `min`, `mix`"),
        "smoothstep" => Exact(
            "`smoothstep` where the edges rise; where they fall, are equal or are exposed, its formula in \
             `subtract`, `divide`, `max`, `min`, `multiply` (MaterialX's node gives 1 above `high` even when \
             `high < low`)",
        ),
        "mix" => Exact("`mix`"),
        "invert" => Exact("`multiply` and `add` (a colour keeps its alpha)"),
        "color_ramp" => Exact(
            "one `mix` per stop, its weight a clamped `remap` (linear), a `smoothstep` (smooth) or an \
             `ifgreatereq` (constant)",
        ),
        "uv" => Exact("`texcoord`, its v turned to grow downwards as Patina's does"),
        "transform" => Exact(
            "the point scaled (`multiply`), turned by the rotation's matrix (a `dotproduct` per row) and moved \
             (`add`), for the translated nodes it re-samples; baked where it re-samples a baked node",
        ),
        "rings" => Exact("`subtract`, `multiply`, `add`, `sqrt` and `cos` at the point, as Patina computes it"),
        "warp" => Exact(
            "the point moved (`multiply`, `add`: `p + strength * offset`, the offset at the unmoved point), for \
             the translated nodes it re-samples; baked where it re-samples a baked node",
        ),
        "normal" => Exact("the constant `(0, 0, 1)`: a flat bake's normal"),
        "blend" => Exact(
            "per channel, `mix` of the base and the mode's result (`multiply`, `add`, `subtract`, `min`, `max`, \
             `absval`; overlay and soft light through `ifgreater`) by `opacity` times the layer's alpha; the \
             base's alpha kept",
        ),
        "quantize" => Exact("per channel `max`, `min`, `multiply`, `floor`, `divide` (a colour keeps its alpha)"),
        "levels" => Exact(
            "per channel `subtract`, `divide`, `max`, `min`, `power`, `multiply`, `add` (a colour keeps its \
             alpha; a step through `ifgreatereq` for equal input black and white)",
        ),
        "split" => Exact("`extract`"),
        "combine" => Exact("`combine4` (colour) and `combine3` (vector)"),
        "graph_input" | "graph_input_color" | "graph_input_vector" => {
            Exact("what the instance wires in, or its default as a value (a port left unwired inside an instance)")
        }
        "hsv" => Exact(
            "`rgbtohsv`, the hue turned, the saturation scaled and clamped to [0, 1], the value scaled, then \
             `hsvtorgb` (which gives pure grey below a saturation of 0.0001, where Patina's colour differs by \
             less than 0.0001 of its value)",
        ),
        "checker" => Exact("`floor`, `add`, `modulo` and `mix` at the point: `(u, v, 0)` in a flat bake, or where a transform moves it"),
        "position" => Exact(
            "the texture coordinates `(u, v, 0)`: the point of a flat bake, which Patina's maps are (not the \
             object's position, which the 3D preview reads)",
        ),
        "fbm" => Approximate(
            "`fractal3d` with the same octaves, lacunarity, gain and amplitude at `p / wavelength`: MaterialX's \
             own Perlin noise, so another pattern of the same character; no rotation, seed or period",
        ),
        "sobel_normal" => Approximate(
            "`heighttonormal` of the translated height, its scale 16 x `strength` so that its slopes match: \
             MaterialX's slopes are screen-space derivatives at the shading rate, not a Sobel filter at the \
             node's resolution; y turned into Patina's frame",
        ),
        "value_noise" => Approximate(
            "`cellnoise3d` at the 8 corners of the lattice cell of `frequency * p`, blended by the same \
             smoothing polynomial: the same lattice and smoothness, MaterialX's own random values; no seed or \
             period",
        ),
        "turbulence" | "ridged" => Approximate(
            "its octaves summed, each a `noise3d` at `p * lacunarity^k / wavelength`, `|n|` (turbulence) or \
             `(1 - |n|)^2` (ridged) weighed by `amplitude * gain^k`: MaterialX's own Perlin noise, so another \
             pattern of the same character; no rotation, seed or period; a wired source is baked",
        ),
        "gradient_noise_2d" | "gradient_noise_3d" => Approximate(
            "`noise3d` at `frequency * p`: MaterialX's own Perlin noise, signed like Patina's; no seed, period or \
             smoothing choice",
        ),
        "voronoi" => Approximate(
            "`worleynoise3d` at `scale * p` with the same jitter, MaterialX's own cells: F1 its distance, F2 and \
             F2 - F1 from its two distances (`vector2`), the cell value and colour its `Solid` style (a random \
             value or colour per cell); Euclidean only, the other metrics baked in hybrid and refused in \
             procedural mode",
        ),
        _ => Baked,
    }
}

/// The table of every node type in the registry and what a MaterialX export makes of it
/// (Markdown rows for `docs/materialx.md`).
pub fn node_table() -> String {
    let mut t = String::from("| node | MaterialX | how |\n|---|---|---|\n");
    for def in crate::nodes::REGISTRY.iter() {
        let (what, how) = match fidelity(def.id) {
            Fidelity::Exact(how) => ("exact", how.to_string()),
            Fidelity::Approximate(how) => ("approximate (procedural mode; baked in hybrid)", how.to_string()),
            Fidelity::Baked if crate::ir::is_passthrough(def.id) => {
                ("passes through", "its wire, resolved when compiling".into())
            }
            Fidelity::Baked if def.id == crate::ir::OUTPUT_KIND => {
                ("the material", "its inputs feed the surface shader".into())
            }
            Fidelity::Baked => ("baked (hybrid); refused in procedural mode", "a 16-bit PNG of its output".into()),
        };
        let _ = writeln!(t, "| {} (`{}`) | {what} | {how} |", def.label, def.id);
    }
    t
}
