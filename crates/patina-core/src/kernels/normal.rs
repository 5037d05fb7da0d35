//! Normals of height fields: the unit normal from slopes, used by the normal-from-height
//! and Sobel nodes and by the bake's normal channel.

use glam::Vec3;

/// The unit normal of the surface `z = strength * h(x, y)` from its slopes:
/// `normalize(-strength dh/dx, -strength dh/dy, 1)`. The bake's normal channel uses it too.
#[inline(always)]
pub fn normal_from_slopes(dhdx: f32, dhdy: f32, strength: f32) -> [f32; 3] {
    // glam's `normalize` is `v * (1 / sqrt(v . v))`: the same operations as the WGSL twin
    // `patina_normal_from_slopes` (z = 1, so z * z = 1 and z / |v| = 1 / |v|).
    Vec3::new(-strength * dhdx, -strength * dhdy, 1.0).normalize().to_array()
}
