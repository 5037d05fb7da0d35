//! Quantising to file levels: 8 and 16 bits, and 8-bit sRGB straight from linear values
//! through a table (`Srgb8`), in SIMD where the CPU has it. Every copy gives the levels of
//! [`quantize`].

use crate::bake::srgb_encode;
use crate::kernels::clamp01;

/// `v` in [0, 1] to an integer level of `max` (NaN gives 0), rounding halves up: the
/// result of `round` for these non-negative values, written with a truncating conversion
/// and a compare (exact: `x - trunc(x)` is), which vectorises on any x86-64 where `round`
/// and `floor` are library calls.
#[inline(always)]
pub fn quantize(v: f32, max: f32) -> f32 {
    if v.is_nan() {
        return 0.0;
    }
    let x = clamp01(v) * max;
    let i = x as u32;
    (i + (x - i as f32 >= 0.5) as u32) as f32
}

/// 8-bit sRGB levels straight from linear values: `quantize(srgb_encode(c), 255)` for
/// every `c`, without a power per value. The levels' thresholds (the least `f32` giving
/// each level, found by bisection on [`srgb_encode`] itself) and, per bucket of `f32` bit
/// patterns (`bits >> 14`), one word: the level at the bucket's start (bits 15 and up)
/// and where in the bucket the next threshold lies (the low 15 bits; 2^14, past the
/// bucket, when it lies further). A bucket holds at most one threshold, so a lookup is one
/// read and one integer compare: one gather a vector of values.
pub struct Srgb8 {
    buckets: Box<[u32; SRGB_BUCKETS]>,
}

/// The buckets of [`Srgb8`]: the bit patterns of [0, 1] shifted right by 14.
const SRGB_BUCKETS: usize = (0x3f80_0000 >> 14) + 1;
/// The bits of a pattern within its bucket.
const SRGB_IN_BUCKET: u32 = (1 << 14) - 1;

impl Srgb8 {
    /// The table, built on first use (255 bisections).
    pub fn get() -> &'static Srgb8 {
        static TABLE: std::sync::OnceLock<Srgb8> = std::sync::OnceLock::new();
        TABLE.get_or_init(Srgb8::build)
    }

    fn build() -> Srgb8 {
        let level = |bits: u32| quantize(srgb_encode(f32::from_bits(bits)), 255.0) as usize;
        let one = 1.0f32.to_bits();
        // thresholds[k]: the least bit pattern in [0, 1] whose level is at least k.
        let mut thresholds = vec![0u32; 257];
        for (k, t) in thresholds.iter_mut().enumerate().skip(1) {
            let (mut lo, mut hi) = (0u32, one + 1);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if mid <= one && level(mid) >= k {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *t = lo;
        }
        let mut buckets = Box::new([0u32; SRGB_BUCKETS]);
        for (i, word) in buckets.iter_mut().enumerate() {
            let start = (i as u32) << 14;
            let b = level(start.min(one));
            let next = if b < 255 && thresholds[b + 1] <= one { thresholds[b + 1] } else { u32::MAX };
            let offset = next.saturating_sub(start).min(SRGB_IN_BUCKET + 1);
            *word = (b as u32) << 15 | offset;
        }
        Srgb8 { buckets }
    }

    /// The 8-bit sRGB level of linear `v` (NaN gives 0).
    #[inline(always)]
    pub fn level(&self, v: f32) -> u8 {
        let bits = clamp01(v).to_bits();
        // -0.0 (which the clamp may keep) is 0; any other pattern is at most 1.0's, whose
        // bucket is the last: the bound lets the compiler drop the index check.
        let bits = if bits > 0x3f80_0000 { 0 } else { bits };
        let word = self.buckets[((bits >> 14) as usize).min(SRGB_BUCKETS - 1)];
        ((word >> 15) + ((bits & SRGB_IN_BUCKET) >= (word & 0x7fff)) as u32) as u8
    }

    /// [`Srgb8::level`] of every value of `v` into `out`, in SIMD where the CPU has it
    /// (the table read becomes a gather).
    pub fn levels(&self, v: &[f32], out: &mut [u8]) {
        #[inline(always)]
        fn each(table: &Srgb8, v: &[f32], out: &mut [u8]) {
            for (o, &x) in out.iter_mut().zip(v) {
                *o = table.level(x);
            }
        }
        let table = self;
        crate::kernels::simd_call!(each(table: &Srgb8, v: &[f32], out: &mut [u8]))
    }

    /// The thresholds the table holds, as bit patterns (for its tests).
    #[cfg(test)]
    fn thresholds(&self) -> impl Iterator<Item = u32> + '_ {
        self.buckets
            .iter()
            .enumerate()
            .filter(|(_, w)| *w & 0x7fff <= SRGB_IN_BUCKET)
            .map(|(i, w)| ((i as u32) << 14) + (w & 0x7fff))
    }
}

/// [`quantize`] to 8 bits of every value of `d` into `o`, in SIMD where the CPU has it.
pub(crate) fn quantize8(d: &[f32], o: &mut [u8]) {
    #[inline(always)]
    fn each(d: &[f32], o: &mut [u8]) {
        for (o, &v) in o.iter_mut().zip(d) {
            *o = quantize_lane(v, 255.0) as u8;
        }
    }
    crate::kernels::simd_call!(each(d: &[f32], o: &mut [u8]))
}

/// [`quantize`] to 16 bits of every value of `d` into `o` (big-endian pairs of bytes, as
/// a PNG file holds them).
pub(crate) fn quantize16(d: &[f32], o: &mut [u8]) {
    #[inline(always)]
    fn each(d: &[f32], o: &mut [u8]) {
        // Eight at a time, so the byte swap is one shuffle.
        let (mut od, mut dd) = (o.chunks_exact_mut(16), d.chunks_exact(8));
        for (o, d) in (&mut od).zip(&mut dd) {
            let mut levels = [0i32; 8];
            for (l, &v) in levels.iter_mut().zip(d) {
                *l = quantize_lane(v, 65535.0);
            }
            for (o, l) in o.chunks_exact_mut(2).zip(levels) {
                o.copy_from_slice(&(l as u16).to_be_bytes());
            }
        }
        for (o, &v) in od.into_remainder().chunks_exact_mut(2).zip(dd.remainder()) {
            o.copy_from_slice(&(quantize_lane(v, 65535.0) as u16).to_be_bytes());
        }
    }
    crate::kernels::simd_call!(each(d: &[f32], o: &mut [u8]))
}

/// [`quantize`] as an integer, written to vectorise on any x86-64 with no conversion
/// instruction (Rust's saturating `as i32` does not): `clamp01` sends NaN to 0; for `x`
/// in [0, 65535], adding and taking away 2^23 rounds it to a whole number (exactly), one
/// less where that went up gives its floor, `x - floor` is exact, and the level plus
/// 2^23 holds it in its low mantissa bits.
#[inline(always)]
fn quantize_lane(v: f32, max: f32) -> i32 {
    const MAGIC: f32 = 8_388_608.0;
    let x = clamp01(v) * max;
    let r = (x + MAGIC) - MAGIC;
    let floor = r - if r > x { 1.0 } else { 0.0 };
    let level = floor + if x - floor >= 0.5 { 1.0 } else { 0.0 };
    ((level + MAGIC).to_bits() - MAGIC.to_bits()) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sRGB table gives `quantize(srgb_encode(c), 255)` for a dense sweep of every
    /// `f32` in [0, 1], every value within 300 steps of each level's threshold, and values
    /// outside [0, 1].
    #[test]
    fn srgb_table_levels_equal_encoding_then_quantising() {
        let table = Srgb8::get();
        let exact = |c: f32| quantize(srgb_encode(c), 255.0) as u8;
        let one = 1.0f32.to_bits();
        let mut near: Vec<u32> =
            table.thresholds().flat_map(|t| t.saturating_sub(300)..(t + 300).min(one + 1)).collect();
        near.dedup();
        assert!(near.len() > 255 * 500, "every level has its threshold");
        for bits in (0..=one).step_by(61).chain(near) {
            let c = f32::from_bits(bits);
            assert_eq!(table.level(c), exact(c), "{c:e}");
        }
        for c in [f32::NAN, -1.0, -0.0, 1.5, f32::INFINITY, f32::NEG_INFINITY, f32::MIN_POSITIVE] {
            assert_eq!(table.level(c), exact(c), "{c}");
        }
        // The SIMD pass over a slice gives the same levels (odd length: a tail too).
        let values: Vec<f32> =
            (0..=one).step_by(4099).map(f32::from_bits).chain([f32::NAN, -1.0, -0.0, 2.0, f32::INFINITY]).collect();
        let mut levels = vec![0u8; values.len()];
        table.levels(&values, &mut levels);
        for (c, l) in values.iter().zip(&levels) {
            assert_eq!(*l, exact(*c), "{c:e}");
        }
    }

    /// The SIMD quantisation of file writing gives `quantize`'s levels for every kind of
    /// value: a sweep of [0, 1], the 40 values either side of every halfway point (where
    /// a product rounds across it), out-of-range ones.
    #[test]
    fn batch_quantisation_equals_quantize() {
        let mut d: Vec<f32> = (0..=70_000).map(|k| k as f32 / 65_535.0 - 0.01).collect();
        d.extend((0..=512).map(|k| k as f32 / 510.0));
        d.extend((0..=1.0f32.to_bits()).step_by(4099).map(f32::from_bits));
        for max in [255u32, 65_535] {
            let halfway = (0..max).map(|k| ((k as f64 + 0.5) / max as f64) as f32);
            d.extend(halfway.flat_map(|t| (t.to_bits() - 40..t.to_bits() + 40).map(f32::from_bits)));
        }
        d.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0, 1.5, 0.5 / 255.0, 254.5 / 255.0]);
        let mut eight = vec![0u8; d.len()];
        quantize8(&d, &mut eight);
        let mut sixteen = vec![0u8; 2 * d.len()];
        quantize16(&d, &mut sixteen);
        for (k, &v) in d.iter().enumerate() {
            assert_eq!(eight[k] as f32, quantize(v, 255.0), "{v}");
            let level = u16::from_be_bytes([sixteen[2 * k], sixteen[2 * k + 1]]);
            assert_eq!(level as f32, quantize(v, 65_535.0), "{v}");
        }
    }
}
