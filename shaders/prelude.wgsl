// Patina's shared WGSL: the evaluation context, the material, parameter access and the
// kernels every node may call. Each function here has a Rust twin of the same name
// (without the `patina_` prefix) in src/kernels/ and follows it operation by operation.

struct PatinaContext {
    p: vec3<f32>,
    n: vec3<f32>,
    uv: vec2<f32>,
}

struct PatinaMaterial {
    base_color: vec4<f32>,
    height: f32,
    roughness: f32,
    metallic: f32,
    alpha: f32,
    occlusion: f32,
}

// Parameters, as 32-bit words (floats and integers bit-cast). Word 0 is the seed offset
// added to every seed (the `--seed` of a bake).
fn patina_f32(i: u32) -> f32 {
    return bitcast<f32>(patina_params[i]);
}

fn patina_i32(i: u32) -> i32 {
    return bitcast<i32>(patina_params[i]);
}

fn patina_bool(i: u32) -> bool {
    return patina_params[i] != 0u;
}

fn patina_vec3(i: u32) -> vec3<f32> {
    return vec3<f32>(patina_f32(i), patina_f32(i + 1u), patina_f32(i + 2u));
}

// A rotation parameter's matrix, written column-major by `pack_params`.
fn patina_mat3(i: u32) -> mat3x3<f32> {
    return mat3x3<f32>(patina_vec3(i), patina_vec3(i + 3u), patina_vec3(i + 6u));
}

fn patina_vec4(i: u32) -> vec4<f32> {
    return vec4<f32>(patina_f32(i), patina_f32(i + 1u), patina_f32(i + 2u), patina_f32(i + 3u));
}

fn patina_seed(i: u32) -> u32 {
    return patina_params[i] + patina_params[0];
}

// Implicit conversions between port types (docs/graph-format.md).
fn patina_luminance(c: vec4<f32>) -> f32 {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

fn patina_clamp01(x: f32) -> f32 {
    return min(max(x, 0.0), 1.0);
}

fn patina_lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + t * (b - a);
}

fn patina_floor_i(x: f32) -> i32 {
    let c = min(max(x, -2147483520.0), 2147483520.0);
    let i = i32(c);
    return i - select(0, 1, f32(i) > c);
}

fn patina_count_period(count: f32) -> i32 {
    if (count == floor(count) && count >= 1.0 && count <= 4096.0) {
        return i32(count);
    }
    return 0;
}

fn patina_wrap(i: i32, period: i32) -> i32 {
    if (period <= 0) {
        return i;
    }
    let r = i % period;
    return select(r, r + period, r < 0);
}

fn patina_smooth(kind: u32, t: f32) -> f32 {
    if (kind == 0u) {
        return t * t * (3.0 - 2.0 * t);
    }
    if (kind == 1u) {
        return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    }
    return t * t * t * t * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t)));
}
