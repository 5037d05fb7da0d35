//! Inverse trigonometric functions of our own: `atan`, `atan2`, `asin`, `acos`.
//!
//! WGSL leaves the precision of its `atan2`, `asin` and `acos` to the implementation, so a
//! GPU and the CPU's libm disagree in the last bits, and near a branch cut (the mapping
//! node's seam) in the quadrant. These are written with only `+ - * /`, `abs`, `sqrt` and
//! comparisons, in the same order as their WGSL twins in `shaders/kernels/trig.wgsl`, so
//! that both compute the same bits where the hardware rounds its basic operations
//! correctly. Accuracy: within 2e-7 (a few ulp) of the exact value (tested).
//!
//! The argument reduction and polynomial are Cephes' `atanf` (Moshier): with
//! `t = x`, `(x - 1) / (x + 1)` or `-1 / x` so that `|t| <= tan(pi / 8)`,
//! `atan(x) = base + t + t z (c1 + z (c2 + z (c3 + z c4)))`, `z = t^2`.
//!
//! Signs are decided by comparisons, never by the sign bit, because WGSL lets an
//! implementation ignore the sign of zero: `atan2(-0, -1)` is `+pi` here, like
//! `atan2(+0, -1)`, on both sides.

// pi, pi / 2 and pi / 4 as f32: 3.1415927, 1.5707964 and 0.7853982 in the WGSL twin.
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// tan(3 pi / 8).
const TAN_3PI_8: f32 = 2.4142137;
/// tan(pi / 8).
const TAN_PI_8: f32 = 0.41421357;

/// `atan(a)` for `a >= 0` (NaN gives NaN).
#[inline(always)]
fn atan_nonneg(a: f32) -> f32 {
    let (base, t) = if a > TAN_3PI_8 {
        (FRAC_PI_2, -1.0 / a)
    } else if a > TAN_PI_8 {
        (FRAC_PI_4, (a - 1.0) / (a + 1.0))
    } else {
        (0.0, a)
    };
    let z = t * t;
    let poly = ((0.080537446 * z - 0.13877685) * z + 0.19977711) * z - 0.3333295;
    base + (poly * z * t + t)
}

/// The arc tangent of `x`, in `[-pi / 2, pi / 2]`.
#[inline(always)]
pub fn atan(x: f32) -> f32 {
    if x < 0.0 {
        -atan_nonneg(-x)
    } else {
        atan_nonneg(x)
    }
}

/// The angle of the point `(x, y)`, in `[-pi, pi]`; 0 at the origin. The cut is along the
/// negative x axis, where a zero `y` (of either sign) gives `+pi`.
#[inline(always)]
pub fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    // The smaller over the larger, so that the ratio is in [0, 1] and never 0 / 0.
    let a = if ay <= ax {
        if ax == 0.0 {
            0.0
        } else {
            atan_nonneg(ay / ax)
        }
    } else {
        FRAC_PI_2 - atan_nonneg(ax / ay)
    };
    let a = if x < 0.0 { PI - a } else { a };
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// The arc sine of `x` clamped to `[-1, 1]`, in `[-pi / 2, pi / 2]`:
/// `atan2(x, sqrt((1 - x)(1 + x)))`.
#[inline(always)]
pub fn asin(x: f32) -> f32 {
    let x = x.clamp(-1.0, 1.0);
    atan2(x, ((1.0 - x) * (1.0 + x)).sqrt())
}

/// The arc cosine of `x` clamped to `[-1, 1]`, in `[0, pi]`:
/// `atan2(sqrt((1 - x)(1 + x)), x)`.
#[inline(always)]
pub fn acos(x: f32) -> f32 {
    let x = x.clamp(-1.0, 1.0);
    atan2(((1.0 - x) * (1.0 + x)).sqrt(), x)
}
