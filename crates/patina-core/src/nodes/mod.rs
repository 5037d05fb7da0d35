//! The node library. One file per node or node family; each declares its `static`
//! [`NodeDef`]s (parameters, ports, docs, CPU kernel). [`REGISTRY`] lists them all: adding
//! a node is its file plus one line there, and the registry-wide tests cover it.

use crate::node::{NodeDef, Registry};

pub mod adjust;
pub mod blend;
pub mod bricks;
pub mod buffers;
pub mod channels;
pub mod checker;
pub mod color_ramp;
pub mod constant;
pub mod distance;
pub mod flood_fill;
pub mod fractal;
pub mod gradient;
pub mod gradient_noise;
pub mod hsv;
pub mod inputs;
pub mod interface;
pub mod mapping;
pub mod marble;
pub mod math;
pub mod mesh_map;
pub mod normal;
pub mod output;
pub mod perlin_2002;
pub mod picture;
pub mod pixel_synthesis;
pub mod quilt;
pub mod reaction_diffusion;
pub mod relief;
pub mod rings;
pub mod shape;
pub mod slope_blur;
pub mod tile_sampler;
pub mod tone;
pub mod transform;
pub mod value_noise;
pub mod voronoi;
pub mod warp;
pub mod weathering;
pub mod wood;

/// Every node type, in menu order.
pub static REGISTRY: Registry = Registry(&[
    &constant::VALUE,
    &constant::COLOR,
    &constant::VECTOR,
    &inputs::POSITION,
    &inputs::UV,
    &inputs::NORMAL,
    &picture::IMAGE,
    &mesh_map::MESH_MAP,
    &transform::TRANSFORM,
    &warp::WARP,
    &warp::DIRECTIONAL_WARP,
    &mapping::MAPPING,
    &mapping::TRIPLANAR,
    &checker::CHECKER,
    &bricks::BRICKS,
    &gradient::GRADIENT,
    &shape::SHAPE,
    &tile_sampler::TILE_SAMPLER,
    &tile_sampler::SCATTER,
    &rings::RINGS,
    &gradient_noise::GRADIENT_NOISE_2D,
    &gradient_noise::GRADIENT_NOISE_3D,
    &perlin_2002::PERLIN_2002,
    &value_noise::VALUE_NOISE,
    &fractal::FBM,
    &fractal::TURBULENCE,
    &fractal::RIDGED,
    &voronoi::VORONOI,
    &wood::WOOD,
    &marble::MARBLE,
    &color_ramp::COLOR_RAMP,
    &math::MATH,
    &math::CLAMP,
    &math::REMAP,
    &math::SMOOTHSTEP,
    &math::MIX,
    &blend::BLEND,
    &adjust::INVERT,
    &adjust::LEVELS,
    &tone::QUANTIZE,
    &tone::HISTOGRAM_SCAN,
    &tone::HISTOGRAM_RANGE,
    &hsv::HSV,
    &channels::SPLIT,
    &channels::COMBINE,
    &normal::NORMAL_FROM_HEIGHT,
    &buffers::CACHE,
    &buffers::BLUR,
    &buffers::SOBEL_NORMAL,
    &buffers::AUTO_LEVELS,
    &distance::DISTANCE,
    &distance::BEVEL,
    &distance::EDGE_DETECT,
    &slope_blur::SLOPE_BLUR,
    &flood_fill::FLOOD_FILL,
    &relief::AMBIENT_OCCLUSION,
    &relief::CURVATURE,
    &reaction_diffusion::REACTION_DIFFUSION,
    &quilt::QUILT,
    &pixel_synthesis::PIXEL_SYNTHESIS,
    &weathering::RUST,
    &weathering::DIRT,
    &weathering::EDGE_WEAR,
    &weathering::MOSS,
    &weathering::STREAKS,
    &interface::GRAPH_INPUT,
    &interface::GRAPH_INPUT_COLOR,
    &interface::GRAPH_INPUT_VECTOR,
    &interface::GRAPH_OUTPUT,
    &interface::REROUTE,
    &output::OUTPUT,
]);

/// The node type with stable id `id`.
pub fn find(id: &str) -> Option<&'static NodeDef> {
    REGISTRY.find(id)
}

/// Writes `a + t (b - a)` per lane into colour output `out` (shared by wood and marble).
pub(crate) fn mix_colors(call: &mut crate::eval::Eval<'_>, out: usize, a: [f32; 4], b: [f32; 4], t: &[f32]) {
    let o = call.out(out);
    for c in 0..4 {
        for (x, t) in o.channel_mut(c).iter_mut().zip(t) {
            *x = crate::kernels::lerp(a[c], b[c], *t);
        }
    }
}
