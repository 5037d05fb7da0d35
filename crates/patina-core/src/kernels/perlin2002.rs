//! Ken Perlin's reference "improved noise" (2002), with his published permutation table,
//! in f32. It reproduces the Java reference implementation to about 1e-6.

use super::gradient::grad3;
use super::{floor_i, lerp, smooth};

/// Perlin's permutation of 0..=255, as published with the reference implementation.
pub const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69, 142, 8, 99, 37, 240,
    21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219, 203, 117, 35, 11, 32, 57, 177, 33, 88,
    237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83,
    111, 229, 122, 60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216,
    80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173, 186,
    3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206, 59, 227, 47, 16, 58, 17,
    182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153, 101, 155, 167, 43, 172, 9, 129,
    22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238,
    210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184,
    84, 204, 176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195,
    78, 66, 215, 61, 156, 180,
];

#[inline(always)]
fn perm(i: i32) -> i32 {
    PERMUTATION[(i & 255) as usize] as i32
}

/// Perlin's improved noise at one point, following the reference code step by step.
/// `offset` shifts the lattice (how the node's seed works; 0 is the reference).
pub fn perlin2002(x: f32, y: f32, z: f32, offset: [i32; 3]) -> f32 {
    let (fx, fy, fz) = (floor_i(x), floor_i(y), floor_i(z));
    let cx = (fx.wrapping_add(offset[0])) & 255;
    let cy = (fy.wrapping_add(offset[1])) & 255;
    let cz = (fz.wrapping_add(offset[2])) & 255;
    let (x, y, z) = (x - fx as f32, y - fy as f32, z - fz as f32);
    let (u, v, w) = (smooth(1, x), smooth(1, y), smooth(1, z));
    let a = perm(cx) + cy;
    let aa = perm(a) + cz;
    let ab = perm(a + 1) + cz;
    let b = perm(cx + 1) + cy;
    let ba = perm(b) + cz;
    let bb = perm(b + 1) + cz;
    let g = |h: i32, x: f32, y: f32, z: f32| grad3(perm(h) as u32, x, y, z);
    lerp(
        lerp(
            lerp(g(aa, x, y, z), g(ba, x - 1.0, y, z), u),
            lerp(g(ab, x, y - 1.0, z), g(bb, x - 1.0, y - 1.0, z), u),
            v,
        ),
        lerp(
            lerp(g(aa + 1, x, y, z - 1.0), g(ba + 1, x - 1.0, y, z - 1.0), u),
            lerp(g(ab + 1, x, y - 1.0, z - 1.0), g(bb + 1, x - 1.0, y - 1.0, z - 1.0), u),
            v,
        ),
        w,
    )
}
