//! How a node type is declared: its parameters, ports, documentation and CPU kernel.
//!
//! A node type is one `static NodeDef` in its own file under `src/nodes/`, plus one line
//! in [`crate::nodes::REGISTRY`]. Everything else (validation, the command line's node
//! list, the evaluator, the tests that sweep the registry) reads these declarations.

use crate::eval::Eval;
use crate::value::ValueType;

/// A set of node types, looked up by stable id: what compiling and flattening resolve a
/// node's `type` in. The shipped one is [`crate::nodes::REGISTRY`]; the passes are handed
/// one at their entry point (in [`crate::subgraph::Context`]) and never name the library.
#[derive(Clone, Copy)]
pub struct Registry(pub &'static [&'static NodeDef]);

impl Registry {
    /// The node type with stable id `id`.
    pub fn find(self, id: &str) -> Option<&'static NodeDef> {
        self.0.iter().copied().find(|d| d.id == id)
    }
}

impl std::ops::Deref for Registry {
    type Target = [&'static NodeDef];

    fn deref(&self) -> &Self::Target {
        self.0
    }
}

impl IntoIterator for Registry {
    type Item = &'static &'static NodeDef;
    type IntoIter = std::slice::Iter<'static, &'static NodeDef>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Registry({} node types)", self.0.len())
    }
}

/// A node type.
pub struct NodeDef {
    /// Stable type id written in graph files. Never renamed: a changed behaviour gets a
    /// new id (`fbm_v2`) so old files keep rendering the same.
    pub id: &'static str,
    /// Human-readable name.
    pub label: &'static str,
    /// Where the node is listed in menus, and its header's colour.
    pub category: Category,
    /// What the node computes, with its formula.
    pub doc: &'static str,
    /// Parameters, in display order.
    pub params: &'static [ParamDef],
    /// Input ports, in display order.
    pub inputs: &'static [InputDef],
    /// Output ports; the first is the default one a wire `"node"` refers to.
    pub outputs: &'static [OutputDef],
    /// Where the node's output may jump, and why, or `None` for a continuous node. The
    /// CPU = GPU conformance tests allow a small fraction of samples to differ near a jump
    /// (rounding may put a point on either side of it) instead of a bound on every one,
    /// and demand agreement at the points exactly on it that the declaration lists.
    pub discontinuity: Option<Discontinuity>,
    /// The WGSL twin of `eval` (`shaders/nodes/<id>.wgsl`): the body of the node's
    /// function, written in the template language of [`crate::wgsl`].
    pub wgsl: &'static str,
    /// The CPU kernel: reads inputs and parameters from the call, writes every output.
    /// A buffer node's kernel is [`crate::buffer::sample`], which reads its image.
    pub eval: fn(&mut Eval<'_>),
    /// For a buffer node (see [`crate::buffer`]): computes its image from its rasterised
    /// inputs, before any point is evaluated. `None` for a point-wise node.
    pub buffer: Option<BufferFn>,
    /// What its own kernel does, for the predicted time of a bake (see [`Work`]).
    pub work: Work,
}

/// What a node's own kernel does, in ordinary kernel evaluations (`cost::time`'s
/// `NS_PER_EVALUATION` each on one core): per point of a point node, per texel of a buffer
/// node's image. Only the predicted time reads it; the compile limits count evaluations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Work {
    /// Evaluations whatever the parameters.
    pub fixed: f64,
    /// More evaluations per unit of a number parameter: its name, and how many each.
    pub per: Option<(&'static str, f64)>,
}

impl Work {
    /// One evaluation: most point nodes.
    pub const ONE: Work = Work { fixed: 1.0, per: None };
    /// A buffer kernel measured at up to about 100 ns a texel (ambient occlusion, distance,
    /// blur...).
    pub const BUFFER: Work = Work { fixed: 14.0, per: None };

    /// `fixed` evaluations, and `each` more per unit of parameter `name`.
    pub const fn per(fixed: f64, name: &'static str, each: f64) -> Work {
        Work { fixed, per: Some((name, each)) }
    }
}

/// A Rust enum whose variants are an enum parameter's options, declared with
/// [`options!`](crate::options): `compile` resolves the option's name to its index once,
/// and a kernel reads the variant (`call.option::<Metric>("metric")`) and matches on it,
/// never on a string.
pub trait Options: Copy + 'static {
    /// The variants, in the order of [`Options::NAMES`].
    const ALL: &'static [Self];
    /// The stable option names written in files, in display order.
    const NAMES: &'static [&'static str];

    /// The stable name of `self`.
    fn name(self) -> &'static str;
}

/// Declares an enum and its stable option names together (so the two cannot drift):
/// `options! { pub enum Metric { Euclidean = "euclidean", Manhattan = "manhattan" } }`
/// implements [`Options`](crate::node::Options) with `ALL` and `NAMES` in that order.
#[macro_export]
macro_rules! options {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        $vis enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $crate::node::Options for $name {
            const ALL: &'static [$name] = &[$($name::$variant),+];
            const NAMES: &'static [&'static str] = &[$($text),+];

            fn name(self) -> &'static str {
                <$name as $crate::node::Options>::NAMES[self as usize]
            }
        }
    };
}

/// The families of nodes, for menus and the canvas's header colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Category {
    /// The evaluation context and constants.
    Input,
    /// Noises and cellular noise.
    Noise,
    /// Fractal sums of noise.
    Fractal,
    /// Regular patterns: checker, rings, wood, marble.
    Pattern,
    /// Re-sampling: transform, warp, mappings, normals.
    Transform,
    /// Colour ramps, blends and adjustments.
    Color,
    /// Arithmetic and vector maths.
    Math,
    /// The material output.
    Output,
    /// Nodes that freeze their input into an image: cache, blur, Sobel.
    Buffer,
    /// Example-based synthesis and reaction-diffusion.
    Synthesis,
    /// Weathering masks: rust, dirt, edge wear, streaks, moss.
    Weathering,
    /// A subgraph's interface (its inputs and outputs) and wire reroute points.
    Graph,
}

impl Category {
    /// The stable lower-case name `patina nodes` prints and the add-node search matches.
    pub fn name(self) -> &'static str {
        match self {
            Category::Input => "input",
            Category::Noise => "noise",
            Category::Fractal => "fractal",
            Category::Pattern => "pattern",
            Category::Transform => "transform",
            Category::Color => "color",
            Category::Math => "math",
            Category::Output => "output",
            Category::Buffer => "buffer",
            Category::Synthesis => "synthesis",
            Category::Weathering => "weathering",
            Category::Graph => "graph",
        }
    }

    /// The colour of a node header of this family, as sRGB bytes.
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Category::Input => [70, 90, 120],
            Category::Noise | Category::Fractal => [110, 70, 130],
            Category::Pattern => [120, 90, 50],
            Category::Transform => [50, 110, 110],
            Category::Color => [130, 70, 70],
            Category::Math => [70, 100, 70],
            Category::Output => [150, 120, 40],
            Category::Buffer => [40, 90, 140],
            Category::Synthesis => [40, 120, 90],
            Category::Weathering => [120, 80, 40],
            Category::Graph => [90, 90, 90],
        }
    }
}

impl std::fmt::Display for Category {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a node's output jumps.
#[derive(Clone, Copy, Debug)]
pub struct Discontinuity {
    /// Where and why, for people.
    pub why: &'static str,
    /// Points `p` exactly on a jump at the node's default parameters (whatever its inputs),
    /// where the CPU and the GPU must still agree because both compute the same bits
    /// there: the conformance tests add them to their random points. Empty where the
    /// jumps move with the inputs (a Voronoi border, a ramp stop).
    pub on: &'static [[f32; 3]],
}

impl Discontinuity {
    /// A discontinuity whose place depends on the node's inputs.
    pub const fn moving(why: &'static str) -> Discontinuity {
        Discontinuity { why, on: &[] }
    }
}

/// How a buffer node computes its image; an `Err` is a message about the node's input
/// (an unreadable example image, say), shown on the node.
pub type BufferFn =
    fn(&mut crate::buffer::BufferJob<'_>) -> Result<crate::buffer::BufferImage, crate::buffer::BufferError>;

impl NodeDef {
    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&'static ParamDef> {
        self.params.iter().find(|p| p.name == name)
    }

    /// The index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    /// The index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|p| p.name == name)
    }
}

/// A parameter declaration.
#[derive(Clone, Copy)]
pub struct ParamDef {
    /// Stable name written in graph files.
    pub name: &'static str,
    /// What it does, for tooltips and `patina nodes`.
    pub doc: &'static str,
    /// Its type, default and range.
    pub kind: ParamKind,
    /// How the editor's slider spans it (numbers only).
    pub slider: Slider,
}

/// How the editor's slider for a number spans it: the *soft* range is the useful span a
/// drag covers (typing a value beyond it, within the hard range, is allowed), and a
/// logarithmic slider suits multiplicative quantities (frequencies, scales, wavelengths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slider {
    /// The span a full drag covers; `None`: the hard range.
    pub soft: Option<(f32, f32)>,
    /// Whether equal drags multiply rather than add (needs a positive soft range).
    pub log: bool,
}

impl Slider {
    /// The hard range, linearly.
    pub const PLAIN: Slider = Slider { soft: None, log: false };
}

impl ParamDef {
    /// This parameter with the soft range `[min, max]` for the editor's slider.
    pub const fn soft(self, min: f32, max: f32) -> ParamDef {
        ParamDef { slider: Slider { soft: Some((min, max)), log: self.slider.log }, ..self }
    }

    /// This parameter with a logarithmic slider.
    pub const fn log(self) -> ParamDef {
        ParamDef { slider: Slider { soft: self.slider.soft, log: true }, ..self }
    }
}

/// The type of a parameter with its default and valid range.
#[derive(Clone, Copy, Debug)]
pub enum ParamKind {
    /// A number in `[min, max]`.
    Float {
        /// Value of a new node.
        default: f32,
        /// Smallest accepted value.
        min: f32,
        /// Largest accepted value.
        max: f32,
    },
    /// An integer in `[min, max]` (seeds, octave counts, periods).
    Int {
        /// Value of a new node.
        default: i32,
        /// Smallest accepted value.
        min: i32,
        /// Largest accepted value.
        max: i32,
    },
    /// A switch.
    Bool {
        /// Value of a new node.
        default: bool,
    },
    /// One of a fixed set of stable option names. Changing it changes the generated
    /// code's structure (the WGSL path recompiles on enum edits, not on number edits).
    Enum {
        /// Option of a new node.
        default: &'static str,
        /// The option names, in display order.
        options: &'static [&'static str],
    },
    /// A linear RGBA colour, each channel in `[0, 1]`.
    Color {
        /// Value of a new node.
        default: [f32; 4],
    },
    /// A vector, each component in `[min, max]`.
    Vec3 {
        /// Value of a new node.
        default: [f32; 3],
        /// Smallest accepted component.
        min: f32,
        /// Largest accepted component.
        max: f32,
    },
    /// A rotation as Euler angles in degrees (X, then Y, then Z), each in `[-360, 360]`;
    /// `compile` builds its matrix once ([`crate::kernels::euler_matrix`]), and the GPU
    /// reads that matrix instead of computing sines.
    Rotation {
        /// Angles of a new node.
        default: [f32; 3],
    },
    /// Colour-ramp stops `(position, colour)`.
    Ramp {
        /// Stops of a new node.
        default: &'static [(f32, [f32; 4])],
    },
    /// A file path, relative to the graph file's folder (or absolute), or the file itself
    /// embedded as a `data:image/png;base64,` URI; empty means the node's built-in default.
    /// Read when buffers are computed, not by `compile`.
    Path {
        /// File name extensions offered by the file picker (`png`).
        extensions: &'static [&'static str],
        /// What an empty value means, in a word or two (`built-in`, `none`).
        empty: &'static str,
    },
    /// Free text that changes nothing computed (a subgraph input's description).
    Text,
    /// A buffer node's image size: a factor of the output's size (`"x1"`, `"x1/2"`), or
    /// a number of texels from [`crate::buffer::MIN_RESOLUTION`] to
    /// [`crate::buffer::MAX_RESOLUTION`].
    Resolution {
        /// Size of a new node.
        default: crate::buffer::Resolution,
    },
}

/// The type an input port accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputType {
    /// Exactly this type, after the implicit conversions of [`ValueType::converts_to`].
    Fixed(ValueType),
    /// Whatever type is wired in (an unconnected one counts as scalar); used by generic
    /// nodes such as `mix` or `warp` whose output follows their inputs.
    Any,
}

/// How an input is evaluated (SPEC section 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Evaluated once at the consumer's own context and shared with every other consumer.
    Value,
    /// Re-sampled by the node at contexts it computes (warp, transform, fBm octaves):
    /// the upstream subgraph is evaluated again at the new points, as many times per point
    /// as `Taps` says (what [`crate::cost`] multiplies). A buffer node rasterises its field
    /// inputs once per texel instead.
    Field(Taps),
}

impl Sampling {
    /// Whether the input is re-sampled at points the node computes.
    pub const fn is_field(self) -> bool {
        matches!(self, Sampling::Field(_))
    }
}

/// How many points a node samples a field input at, per point it is evaluated at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Taps {
    /// Always this many (a warp 1, tri-planar 3, normal from height 4).
    Fixed(u32),
    /// As many as the integer parameter of this name (a fractal's `octaves`).
    Param(&'static str),
    /// That parameter times a constant (a scatter's instances per cell, in each of 9 cells).
    ParamTimes(&'static str, u32),
}

/// What an unconnected input uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputDefault {
    /// The value of the parameter of this name (the usual case for number inputs).
    Param(&'static str),
    /// A constant, silently (inputs that are meant to be optional).
    Constant(f32),
    /// A constant, with a "missing input" warning: the node does little without a wire.
    Required(f32),
    /// The node itself handles an unconnected input (fBm's built-in noise basis).
    Builtin,
}

/// An input port declaration.
pub struct InputDef {
    /// Stable port name.
    pub name: &'static str,
    /// What the input means.
    pub doc: &'static str,
    /// The accepted type.
    pub ty: InputType,
    /// Value or re-sampled field.
    pub sampling: Sampling,
    /// What is used when nothing is wired in.
    pub default: InputDefault,
}

/// The type of an output port.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputType {
    /// Always this type.
    Fixed(ValueType),
    /// The widest type (scalar < vec3 < colour) among the named [`InputType::Any`] inputs.
    Widest(&'static [&'static str]),
}

/// An output port declaration.
pub struct OutputDef {
    /// Stable port name.
    pub name: &'static str,
    /// What it carries.
    pub doc: &'static str,
    /// Its type.
    pub ty: OutputType,
}

/// Shorthand for a scalar output.
pub const fn scalar_out(name: &'static str, doc: &'static str) -> OutputDef {
    OutputDef { name, doc, ty: OutputType::Fixed(ValueType::Scalar) }
}

/// Shorthand for a colour output.
pub const fn color_out(name: &'static str, doc: &'static str) -> OutputDef {
    OutputDef { name, doc, ty: OutputType::Fixed(ValueType::Color) }
}

/// Shorthand for a vec3 output.
pub const fn vec3_out(name: &'static str, doc: &'static str) -> OutputDef {
    OutputDef { name, doc, ty: OutputType::Fixed(ValueType::Vec3) }
}

/// Shorthand for a float parameter.
pub const fn float(name: &'static str, doc: &'static str, default: f32, min: f32, max: f32) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Float { default, min, max }, slider: Slider::PLAIN }
}

/// Shorthand for an integer parameter.
pub const fn int(name: &'static str, doc: &'static str, default: i32, min: i32, max: i32) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Int { default, min, max }, slider: Slider::PLAIN }
}

/// Shorthand for a bool parameter.
pub const fn flag(name: &'static str, doc: &'static str, default: bool) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Bool { default }, slider: Slider::PLAIN }
}

/// Shorthand for an enum parameter.
pub const fn choice(
    name: &'static str,
    doc: &'static str,
    default: &'static str,
    options: &'static [&'static str],
) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Enum { default, options }, slider: Slider::PLAIN }
}

/// Shorthand for a colour parameter.
pub const fn color(name: &'static str, doc: &'static str, default: [f32; 4]) -> ParamDef {
    ParamDef { name, doc, kind: ParamKind::Color { default }, slider: Slider::PLAIN }
}

/// Shorthand for the `seed` parameter every random node has.
pub const fn seed() -> ParamDef {
    int("seed", "Selects another random pattern; the `--seed` of a bake is added to it.", 0, 0, i32::MAX)
}

/// Shorthand for a scalar value input whose unconnected value is the parameter of the same name.
pub const fn scalar_in(name: &'static str, doc: &'static str) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ValueType::Scalar),
        sampling: Sampling::Value,
        default: InputDefault::Param(name),
    }
}

/// Shorthand for a value input of a fixed type with a default that warns when used.
pub const fn required_in(name: &'static str, doc: &'static str, ty: ValueType, default: f32) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ty),
        sampling: Sampling::Value,
        default: InputDefault::Required(default),
    }
}

impl std::fmt::Debug for NodeDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "NodeDef({})", self.id)
    }
}

/// Shorthand for a re-sampled (field) input of a fixed type with a default that warns
/// when used: what buffer nodes rasterise.
pub const fn field_in(name: &'static str, doc: &'static str, ty: ValueType, default: f32) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ty),
        sampling: Sampling::Field(Taps::Fixed(1)),
        default: InputDefault::Required(default),
    }
}

/// Shorthand for a re-sampled (field) input whose unconnected value is the parameter of
/// the same name.
pub const fn scalar_field_in(name: &'static str, doc: &'static str) -> InputDef {
    InputDef {
        name,
        doc,
        ty: InputType::Fixed(ValueType::Scalar),
        sampling: Sampling::Field(Taps::Fixed(1)),
        default: InputDefault::Param(name),
    }
}

/// Shorthand for the `resolution` parameter of a buffer node.
pub const fn resolution(default: crate::buffer::Resolution) -> ParamDef {
    ParamDef {
        name: "resolution",
        doc: "Side of the node's image: a factor of the size baked or previewed (x1 follows it, \
              x1/2 is half as sharp and a quarter of the memory), or a fixed number of texels. \
              Downstream nodes sample the image bilinearly.",
        kind: ParamKind::Resolution { default },
        slider: Slider::PLAIN,
    }
}
