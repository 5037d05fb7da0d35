//! Normals of height fields: central-difference slopes and the unit normal from them, used
//! by the normal-from-height and Sobel nodes and by the bake's normal channel.

use crate::value::Batch;
use glam::Vec3;

/// The unit normal of the surface `z = strength * h(x, y)` from its slopes:
/// `normalize(-strength dh/dx, -strength dh/dy, 1)`. The bake's normal channel uses it too.
#[inline(always)]
pub fn normal_from_slopes(dhdx: f32, dhdy: f32, strength: f32) -> [f32; 3] {
    // glam's `normalize` is `v * (1 / sqrt(v . v))`: the same operations as the WGSL twin
    // `patina_normal_from_slopes` (z = 1, so z * z = 1 and z / |v| = 1 / |v|).
    Vec3::new(-strength * dhdx, -strength * dhdy, 1.0).normalize().to_array()
}

/// Central-difference slopes of `height` at `batch`'s points, `eps` apart: the batch is
/// shifted four times (`+-eps` in x and y) and `height` evaluated at each.
pub fn slopes(batch: &Batch, eps: f32, mut height: impl FnMut(&Batch) -> Vec<f32>) -> (Vec<f32>, Vec<f32>) {
    let shifted = |axis: usize, d: f32| {
        let mut p = batch.p.clone();
        p[axis].iter_mut().for_each(|x| *x += d);
        batch.with_points(p)
    };
    let (xp, xm) = (height(&shifted(0, eps)), height(&shifted(0, -eps)));
    let (yp, ym) = (height(&shifted(1, eps)), height(&shifted(1, -eps)));
    let inv = 1.0 / (2.0 * eps);
    let dx = xp.iter().zip(&xm).map(|(a, b)| (a - b) * inv).collect();
    let dy = yp.iter().zip(&ym).map(|(a, b)| (a - b) * inv).collect();
    (dx, dy)
}
