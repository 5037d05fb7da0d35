// Inverse trigonometric functions: twins of src/kernels/trig.rs (same operations, same
// order, same constants), used instead of WGSL's atan2 / asin / acos, whose precision the
// specification leaves open. Signs come from comparisons: WGSL may ignore a zero's sign.

fn patina_atan_nonneg(a: f32) -> f32 {
    var base = 0.0;
    var t = a;
    if (a > 2.4142137) {
        base = 1.5707964;
        t = -1.0 / a;
    } else if (a > 0.41421357) {
        base = 0.7853982;
        t = (a - 1.0) / (a + 1.0);
    }
    let z = t * t;
    let poly = ((0.080537446 * z - 0.13877685) * z + 0.19977711) * z - 0.3333295;
    return base + (poly * z * t + t);
}

fn patina_atan(x: f32) -> f32 {
    if (x < 0.0) {
        return -patina_atan_nonneg(-x);
    }
    return patina_atan_nonneg(x);
}

fn patina_atan2(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    var a = 0.0;
    if (ay <= ax) {
        if (ax != 0.0) {
            a = patina_atan_nonneg(ay / ax);
        }
    } else {
        a = 1.5707964 - patina_atan_nonneg(ax / ay);
    }
    if (x < 0.0) {
        a = 3.1415927 - a;
    }
    if (y < 0.0) {
        return -a;
    }
    return a;
}

fn patina_asin(x: f32) -> f32 {
    let c = clamp(x, -1.0, 1.0);
    return patina_atan2(c, sqrt((1.0 - c) * (1.0 + c)));
}

fn patina_acos(x: f32) -> f32 {
    let c = clamp(x, -1.0, 1.0);
    return patina_atan2(sqrt((1.0 - c) * (1.0 + c)), c);
}
