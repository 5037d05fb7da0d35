//! Distance and bevel: the exact Euclidean distance to a mask's shapes, and a height
//! shaped from the distance inside them.

use crate::buffer::{BufferError, BufferImage, BufferJob, Resolution, SAMPLE_WGSL};
use crate::kernels::distance::{edge_distance, edge_distance_into};
use crate::node::{choice, field_in, flag, float, resolution, scalar_out, NodeDef, Options};
use crate::value::ValueType;
use rayon::prelude::*;

const TILEABLE: crate::node::ParamDef =
    flag("tileable", "The mask repeats over the unit square: distances are measured across its edges.", true);

/// The distance node.
pub static DISTANCE: NodeDef = NodeDef {
    id: "distance",
    discontinuity: None,
    buffer: Some(distance_image),
    work: crate::node::Work::BUFFER,
    label: "Distance",
    category: crate::node::Category::Buffer,
    doc: "How far each point is from the nearest shape of `mask` (where it is at least 0.5), in \
          texture units, divided by `max_distance` and capped at 1: 0 on the shapes, rising to 1 \
          `max_distance` away. Exact Euclidean distance (Felzenszwalb and Huttenlocher's two-pass \
          transform) to the edge placed between texels from the mask's coverage (Gustavson and \
          Strand's anti-aliased transform), so glows, outlines and falloffs are round, and the same at every resolution.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("max_distance", "The distance that maps to 1, in texture units.", 0.05, 1.0e-4, 1.0)
            .soft(0.005, 0.5)
            .log(),
        TILEABLE,
    ],
    inputs: &[field_in("mask", "The shapes: 1 inside, 0 outside.", ValueType::Scalar, 0.0)],
    outputs: &[
        scalar_out("value", "Distance to the shapes over `max_distance`, in [0, 1]."),
        scalar_out("inside", "The same measured inside the shapes, from their edge."),
    ],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn distance_image(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let max = job.float("max_distance");
    let reach = (max * size as f32).ceil() as usize + 1;
    let cover = job.coverage("mask", periodic);
    let scale = 1.0 / (max * size as f32);
    // Zero pages, which the system gives without touching them: an output nobody reads
    // costs no memory.
    let mut data = crate::kernels::plane::zeroed(2 * size * size);
    for (k, (plane, name)) in data.chunks_mut(size * size).zip(["value", "inside"]).enumerate() {
        if job.wants(name) {
            edge_distance_into(&cover, size, periodic, reach, k == 1, plane);
            plane.par_iter_mut().for_each(|d| *d = (*d * scale).min(1.0));
        }
        job.progress(0.5 * (k + 1) as f32);
    }
    drop(cover);
    Ok(BufferImage::from_planes(size, 2, data).wrapping(periodic))
}

crate::options! {
    /// The shape of a bevel's slope.
    pub enum Profile {
        /// A straight slope.
        Linear = "linear",
        /// An S-curve, flat at both ends.
        Smooth = "smooth",
        /// A quarter circle: steep at the edge, flat on top (pillows, pebbles).
        Round = "round",
    }
}

/// The bevel profile at `t` in [0, 1].
pub fn profile(kind: Profile, t: f32) -> f32 {
    match kind {
        Profile::Linear => t,
        Profile::Smooth => t * t * (3.0 - 2.0 * t),
        Profile::Round => (1.0 - (1.0 - t) * (1.0 - t)).max(0.0).sqrt(),
    }
}

/// The bevel node.
pub static BEVEL: NodeDef = NodeDef {
    id: "bevel",
    discontinuity: None,
    buffer: Some(bevel_image),
    work: crate::node::Work::BUFFER,
    label: "Bevel",
    category: crate::node::Category::Buffer,
    doc: "Turns a mask's shapes into raised, bevelled heights: with `d` the distance from a point \
          inside a shape to its edge (in texture units, exact, the edge placed to a fraction of a texel, so \
          slopes are smooth at every size), the height is `profile(min(d / width, 1))`: \
          0 at the edge, 1 once `width` in. Linear makes chamfers, smooth soft edges, round \
          pillows and pebbles. 0 outside the shapes.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("width", "How far in from the edge the bevel reaches full height, in texture units.", 0.02, 1.0e-4, 1.0)
            .soft(0.002, 0.2)
            .log(),
        choice("profile", "The slope's shape.", "smooth", Profile::NAMES),
        TILEABLE,
    ],
    inputs: &[field_in("mask", "The shapes to bevel: 1 inside, 0 outside.", ValueType::Scalar, 0.0)],
    outputs: &[scalar_out("height", "0 outside and at the edges, 1 inside past `width`.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn bevel_image(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let width = job.float("width");
    let kind: Profile = job.option("profile");
    let reach = (width * size as f32).ceil() as usize + 1;
    let cover = job.coverage("mask", periodic);
    let mut data = edge_distance(&cover, size, periodic, reach, true);
    drop(cover);
    let scale = 1.0 / (width * size as f32);
    data.iter_mut().for_each(|d| *d = profile(kind, (*d * scale).min(1.0)));
    Ok(BufferImage::from_planes(size, 1, data).wrapping(periodic))
}

/// The edge detect node.
pub static EDGE_DETECT: NodeDef = NodeDef {
    id: "edge_detect",
    discontinuity: None,
    buffer: Some(edge_image),
    work: crate::node::Work::BUFFER,
    label: "Edge detect",
    category: crate::node::Category::Buffer,
    doc: "Outlines the shapes of a mask: 1 on their edges (where the mask crosses 0.5), falling \
          to 0 `width` away on both sides, measured with the exact distance transform, so the \
          line is as wide at every resolution and round at corners.",
    params: &[
        resolution(Resolution::OUTPUT),
        float("width", "Half the line's width, in texture units.", 0.004, 1.0e-4, 0.5).soft(0.0005, 0.05).log(),
        TILEABLE,
    ],
    inputs: &[field_in("mask", "The shapes whose edges to draw.", ValueType::Scalar, 0.0)],
    outputs: &[scalar_out("value", "1 on the edges, 0 away from them.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

fn edge_image(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let size = job.size();
    let periodic = job.flag("tileable");
    let width = job.float("width");
    let reach = (width * size as f32).ceil() as usize + 2;
    let cover = job.coverage("mask", periodic);
    let mut data = edge_distance(&cover, size, periodic, reach, false);
    let inside = edge_distance(&cover, size, periodic, reach, true);
    drop(cover);
    let scale = 1.0 / (width * size as f32);
    for (o, b) in data.iter_mut().zip(&inside) {
        // One of the two is 0: the distance to the edge on whichever side the texel is.
        *o = (1.0 - o.max(*b) * scale).max(0.0);
    }
    Ok(BufferImage::from_planes(size, 1, data).wrapping(periodic))
}
