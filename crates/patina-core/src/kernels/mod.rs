//! Point-wise maths shared by several nodes: integer hashes, smoothing polynomials,
//! lattice noises and cellular noise.
//!
//! Each function here has a WGSL twin with the same name under `shaders/`, written with
//! the same integer hash, the same constants and the same order of f32 operations, so
//! that the CPU and the GPU compute the same bits wherever the hardware allows. Nothing
//! here may use `f32::mul_add`, `sin`-based hashes or platform-dependent intrinsics.

/// Calls `f(args)` through a copy of `f` compiled for AVX-512 or AVX2 when the CPU has it
/// (checked at run time), else the baseline build. `f` must be `#[inline(always)]` so that
/// each copy is compiled with its target's instructions. The copies do the same IEEE
/// operations (Rust never contracts to FMA), so the results are bit-identical. It
/// returns from the function it is written in, so it must be that function's last
/// expression.
macro_rules! simd_call {
    ($f:ident($($a:ident: $t:ty),* $(,)?)) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw")]
            unsafe fn avx512($($a: $t),*) {
                $f($($a),*)
            }
            #[target_feature(enable = "avx2")]
            unsafe fn avx2($($a: $t),*) {
                $f($($a),*)
            }
            match $crate::kernels::simd_level() {
                // SAFETY: the CPU supports these features, checked at run time
                // (`simd_level` never picks a level the CPU lacks).
                $crate::kernels::SimdLevel::Avx512 => return unsafe { avx512($($a),*) },
                // SAFETY: as above.
                $crate::kernels::SimdLevel::Avx2 => return unsafe { avx2($($a),*) },
                $crate::kernels::SimdLevel::Baseline => {}
            }
        }
        $f($($a),*)
    }};
}
pub(crate) use simd_call;

/// Whether the CPU has the AVX-512 subsets the kernels' fast copies use.
#[cfg(target_arch = "x86_64")]
pub fn has_avx512() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512vl")
        && std::arch::is_x86_feature_detected!("avx512dq")
        && std::arch::is_x86_feature_detected!("avx512bw")
}

/// Which copy of the SIMD kernels runs (see `simd_call!`). All give the same bits; only
/// the speed differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimdLevel {
    /// AVX-512 (F, VL, DQ, BW): 16 lanes.
    Avx512,
    /// AVX2: 8 lanes.
    Avx2,
    /// The baseline build (SSE2 on x86-64, or another architecture's own).
    Baseline,
}

/// The SIMD level the kernels run at: the best the CPU has, or a lower one that the
/// environment variable `PATINA_SIMD` (`avx512`, `avx2` or `baseline`) asks for, for
/// comparing speeds or ruling out a CPU's vector unit. A level the CPU lacks, or an
/// unknown word, falls back to the best the CPU has. Decided once per process.
pub fn simd_level() -> SimdLevel {
    static LEVEL: std::sync::OnceLock<SimdLevel> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| pick_level(std::env::var("PATINA_SIMD").ok().as_deref(), cpu_level()))
}

/// The best level this CPU has.
fn cpu_level() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx512() {
            return SimdLevel::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::Baseline
}

/// The level `asked` names (the `PATINA_SIMD` value) when the CPU's `best` level covers
/// it, else `best`.
fn pick_level(asked: Option<&str>, best: SimdLevel) -> SimdLevel {
    let rank = |l: SimdLevel| match l {
        SimdLevel::Baseline => 0,
        SimdLevel::Avx2 => 1,
        SimdLevel::Avx512 => 2,
    };
    let wanted = match asked.map(|a| a.trim().to_ascii_lowercase()) {
        Some(a) if a == "avx512" => SimdLevel::Avx512,
        Some(a) if a == "avx2" => SimdLevel::Avx2,
        Some(a) if a == "baseline" || a == "none" || a == "sse2" => SimdLevel::Baseline,
        _ => return best,
    };
    if rank(wanted) <= rank(best) {
        wanted
    } else {
        best
    }
}

#[cfg(test)]
mod level_tests {
    use super::{pick_level, SimdLevel::*};

    #[test]
    fn the_environment_lowers_the_simd_level_but_never_raises_it() {
        assert_eq!(pick_level(None, Avx512), Avx512);
        assert_eq!(pick_level(Some("avx2"), Avx512), Avx2);
        assert_eq!(pick_level(Some(" Baseline "), Avx512), Baseline);
        assert_eq!(pick_level(Some("avx512"), Avx2), Avx2);
        assert_eq!(pick_level(Some("avx2"), Baseline), Baseline);
        assert_eq!(pick_level(Some("fast"), Avx2), Avx2);
    }
}

/// The rotation `Rz Ry Rx` for Euler angles in degrees (X first, then Y, then Z): the
/// matrix a rotation parameter resolves to, once, at compile time.
pub fn euler_matrix(deg: [f32; 3]) -> glam::Mat3 {
    let [a, b, c] = deg.map(f32::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    // Row by row, as written in the docs; glam stores columns.
    glam::Mat3::from_cols_array_2d(&[
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ])
    .transpose()
}

pub mod distance;
pub mod gradient;
pub mod hash;
pub mod hsv;
pub mod image;
pub mod normal;
pub mod perlin2002;
pub mod plane;
pub mod trig;
pub mod value_noise;
pub mod voronoi;

crate::options! {
    /// The interpolation polynomial of a lattice noise (lecture: "Détails d'implémentation").
    pub enum Smoothing {
        /// `3t^2 - 2t^3`: C1, the 1985 noise.
        Cubic = "cubic",
        /// `6t^5 - 15t^4 + 10t^3`: C2, the 2002 improved noise.
        Quintic = "quintic",
        /// `-20t^7 + 70t^6 - 84t^5 + 35t^4`: C3.
        Septic = "septic",
    }
}

impl Smoothing {
    /// Evaluates the polynomial at `t` in `[0, 1]`.
    #[inline(always)]
    pub fn apply(self, t: f32) -> f32 {
        smooth(self as u8, t)
    }
}

/// The smoothing polynomial number `kind` (0 cubic, 1 quintic, 2 septic), in Horner form.
/// A `const`-friendly free function so that kernels specialise on it.
#[inline(always)]
pub fn smooth(kind: u8, t: f32) -> f32 {
    match kind {
        0 => t * t * (3.0 - 2.0 * t),
        1 => t * t * t * (t * (t * 6.0 - 15.0) + 10.0),
        _ => t * t * t * t * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t))),
    }
}

/// `floor(x)` as an integer, exact for `|x| < 2^31` (WGSL: `i32(floor(x))`); NaN gives the
/// lowest cell. Written so that it vectorises everywhere: `f32::floor` is a library call on
/// plain SSE2, and Rust's saturating `as i32` is lowered lane by lane, so the value is
/// clamped first and then converted with the plain truncating instruction.
#[inline(always)]
#[allow(clippy::manual_clamp)] // `clamp` would keep a NaN, which the conversion below must never see.
pub fn floor_i(x: f32) -> i32 {
    // f32::max returns the non-NaN operand, so NaN becomes the lower bound here.
    let c = x.max(-2_147_483_520.0).min(2_147_483_520.0);
    // SAFETY: `c` is finite and inside i32's range (2147483520 is the largest f32 below 2^31).
    let i = unsafe { c.to_int_unchecked::<i32>() };
    i - ((i as f32 > c) as i32)
}

/// sRGB-encoded `c` in `[0, 1]` to linear (the inverse of [`crate::bake::srgb_encode`]).
pub fn srgb_decode(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// `a + t (b - a)`, the interpolation every kernel uses (not WGSL's `mix`, whose
/// formula differs in rounding).
#[inline(always)]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + t * (b - a)
}

/// `x` clamped to `[0, 1]`, with NaN going to 0 (`f32::clamp` would keep the NaN).
#[inline(always)]
#[allow(clippy::manual_clamp)]
pub fn clamp01(x: f32) -> f32 {
    x.max(0.0).min(1.0)
}

/// The period in cells of a pattern with `count` cells per unit: the count when it is a
/// whole number in [1, 4096] (so the pattern tiles over the unit square), else 0 (none).
/// Twin: `patina_count_period` in `shaders/prelude.wgsl`.
#[inline(always)]
pub fn count_period(count: f32) -> i32 {
    if count == count.floor() && (1.0..=4096.0).contains(&count) {
        count as i32
    } else {
        0
    }
}

/// Wraps a lattice coordinate into `[0, period)`; `period <= 0` means no wrapping.
#[inline(always)]
pub fn wrap(i: i32, period: i32) -> i32 {
    if period <= 0 {
        return i;
    }
    let r = i % period;
    if r < 0 {
        r + period
    } else {
        r
    }
}
