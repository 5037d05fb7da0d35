//! Integer hashes on `u32`, identical in Rust and WGSL (no `fract(sin(x) * 43758.5)`).

/// Per-axis odd multipliers that spread lattice coordinates before the finaliser.
pub const PRIME_X: u32 = 0x8da6_b343;
/// See [`PRIME_X`].
pub const PRIME_Y: u32 = 0xd816_3841;
/// See [`PRIME_X`].
pub const PRIME_Z: u32 = 0xcb1a_b31f;

/// The "lowbias32" finaliser (C. Wellons): two multiplies and three xor-shifts with fixed
/// shift amounts, so it vectorises on any SIMD width.
#[inline(always)]
pub fn finalize(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    h
}

/// The cheap hash of a lattice corner for gradient noise, whose result only picks one of 16
/// gradients: one multiply (the per-axis products are shared by the corners) and a shift
/// that folds the well-mixed high bits into the low ones. FastNoise uses the same scheme.
#[inline(always)]
pub fn lattice(h: u32) -> u32 {
    let h = h.wrapping_mul(0x27d4_eb2d);
    h ^ (h >> 15)
}

/// A seed turned into a value to xor into lattice hashes.
#[inline(always)]
pub fn seed_hash(seed: u32) -> u32 {
    finalize(seed.wrapping_add(0x9e37_79b9))
}

/// Hash of a 3D lattice point.
#[inline(always)]
pub fn hash3(x: i32, y: i32, z: i32, seed: u32) -> u32 {
    finalize(
        (x as u32).wrapping_mul(PRIME_X) ^ (y as u32).wrapping_mul(PRIME_Y) ^ (z as u32).wrapping_mul(PRIME_Z) ^ seed,
    )
}

/// Hash of a 2D lattice point (the 3D hash at `z = 0`).
#[inline(always)]
pub fn hash2(x: i32, y: i32, seed: u32) -> u32 {
    finalize((x as u32).wrapping_mul(PRIME_X) ^ (y as u32).wrapping_mul(PRIME_Y) ^ seed)
}

/// The top 24 bits of a hash as a float in `[0, 1)`, exactly representable.
#[inline(always)]
pub fn to_unit(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// A second, independent hash derived from `h` (for a feature point's y, a colour's g...).
#[inline(always)]
pub fn rehash(h: u32, lane: u32) -> u32 {
    finalize(h ^ lane.wrapping_mul(0x68e3_1da4))
}
