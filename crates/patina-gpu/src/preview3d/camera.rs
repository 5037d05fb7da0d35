//! The preview's camera and view block: where the eye is, the projection, how finely the
//! mesh is drawn at the panel's size, and the `PatinaView` words the harness reads.

use crate::preview3d::{mapping_mode, AlphaMode, Mapping, Settings};
use glam::Vec3;

/// The camera position for `settings`: `distance` from `target`, at `yaw` around z and
/// `pitch` above the xy plane.
pub fn eye(settings: &Settings) -> [f32; 3] {
    let (cp, sp) = (settings.pitch.cos(), settings.pitch.sin());
    let dir = Vec3::new(cp * settings.yaw.cos(), cp * settings.yaw.sin(), sp);
    (Vec3::from(settings.target) + dir * settings.distance).to_array()
}

/// The camera's vertical field of view, radians.
const FOV_Y: f32 = 40.0 * std::f32::consts::PI / 180.0;

/// The tessellation drawn for `settings` at `size`: the chosen `detail`, but without
/// displacement (when it changes only the outline) no more than keeps the outline of a
/// unit radius within half a pixel of the true curve at this distance (a power of two, at
/// least 16): a software adapter pays for every triangle, visible or not.
pub fn drawn_detail(settings: &Settings, size: (u32, u32)) -> u32 {
    let distance = Vec3::from(eye(settings)).length();
    if settings.displacement != 0.0 || distance <= 1.0 {
        return settings.detail;
    }
    // The unit sphere's radius on screen, and the segments whose chords stray at most
    // half a pixel from it: r (1 - cos(pi / n)) <= 0.5.
    let radius = 0.5 * size.1 as f32 * (1.0 / distance).asin().tan() / (0.5 * FOV_Y).tan();
    let segments = std::f32::consts::PI / (1.0 - 0.5 / radius.max(1.0)).acos().max(1e-3);
    settings.detail.min((segments.ceil() as u32).next_power_of_two().max(16))
}

/// Column-major `projection * view` for a right-handed camera with z up, wgpu depth [0, 1].
pub fn view_projection(eye: [f32; 3], target: [f32; 3], aspect: f32, fov_y: f32) -> [f32; 16] {
    let view = glam::camera::rh::view::look_at_mat4(Vec3::from(eye), Vec3::from(target), Vec3::Z);
    let proj = glam::camera::rh::proj::directx::perspective(fov_y, aspect, 0.05, 100.0);
    (proj * view).to_cols_array()
}

/// The block `PatinaView` of the harness, as 32-bit words; `domain` is the baked maps' uv
/// rectangle (the unit square for a graph's module, which does not read it).
pub(super) fn view_uniform(settings: &Settings, size: (u32, u32), domain: [f32; 4]) -> Vec<u32> {
    let eye = eye(settings);
    let mut f: Vec<f32> = view_projection(eye, settings.target, size.0 as f32 / size.1 as f32, FOV_Y).to_vec();
    let l = [
        settings.light[1].cos() * settings.light[0].cos(),
        settings.light[1].cos() * settings.light[0].sin(),
        settings.light[1].sin(),
    ];
    // The fill light comes from the other side, a little above.
    let fill = Vec3::new(-l[0], -l[1], 0.3).normalize_or(Vec3::Z).to_array();
    f.extend_from_slice(&[eye[0], eye[1], eye[2], 0.0]);
    f.extend_from_slice(&[l[0], l[1], l[2], 2.6]);
    f.extend_from_slice(&[fill[0], fill[1], fill[2], 0.7]);
    f.extend_from_slice(&[settings.background[0], settings.background[1], settings.background[2], 1.0]);
    let cutoff = match settings.alpha {
        AlphaMode::Opaque => -1.0,
        AlphaMode::Cutout => 0.5,
        AlphaMode::Blend => 0.0,
    };
    f.extend_from_slice(&[settings.displacement, settings.normal_strength, 0.002, cutoff]);
    let mut words: Vec<u32> = f.iter().map(|x| x.to_bits()).collect();
    let mode = mapping_mode(settings.mapping);
    let projections = if settings.mapping == Mapping::Triplanar { 3 } else { 1 };
    words.extend_from_slice(&[mode, 5, projections, 0]);
    words.extend_from_slice(&[1.6f32.to_bits(), 1.0f32.to_bits(), 4.0f32.to_bits(), 0]);
    words.extend(domain.map(f32::to_bits));
    words
}
