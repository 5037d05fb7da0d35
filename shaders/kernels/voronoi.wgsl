// Cellular noise, twin of src/kernels/voronoi.rs (same search order, same tie rules).

struct PatinaCells {
    f1: f32,
    f2: f32,
    cell: u32,
}

// What the search compares (Metric::rank): the squared distance for the Euclidean metric.
fn patina_rank(metric: u32, d: vec3<f32>) -> f32 {
    if (metric == 0u) {
        return d.x * d.x + d.y * d.y + d.z * d.z;
    }
    if (metric == 1u) {
        return abs(d.x) + abs(d.y) + abs(d.z);
    }
    return max(max(abs(d.x), abs(d.y)), abs(d.z));
}

// The distance of a rank (Metric::from_rank).
fn patina_from_rank(metric: u32, r: f32) -> f32 {
    return select(r, sqrt(r), metric == 0u);
}

fn patina_finish_cells(c: PatinaCells, metric: u32) -> PatinaCells {
    return PatinaCells(patina_from_rank(metric, c.f1), patina_from_rank(metric, c.f2), c.cell);
}

// The cells around a point's cell in the order the searches visit them (ORDER2, ORDER3):
// its own, then those sharing a face, an edge, a corner.
const PATINA_ORDER2 = array<vec2<i32>, 9>(
    vec2<i32>(0, 0),
    vec2<i32>(0, -1),
    vec2<i32>(-1, 0),
    vec2<i32>(1, 0),
    vec2<i32>(0, 1),
    vec2<i32>(-1, -1),
    vec2<i32>(1, -1),
    vec2<i32>(-1, 1),
    vec2<i32>(1, 1),
);
const PATINA_ORDER3 = array<vec3<i32>, 27>(
    vec3<i32>(0, 0, 0), vec3<i32>(0, 0, -1), vec3<i32>(0, -1, 0), vec3<i32>(-1, 0, 0),
    vec3<i32>(1, 0, 0), vec3<i32>(0, 1, 0), vec3<i32>(0, 0, 1), vec3<i32>(0, -1, -1),
    vec3<i32>(-1, 0, -1), vec3<i32>(1, 0, -1), vec3<i32>(0, 1, -1), vec3<i32>(-1, -1, 0),
    vec3<i32>(1, -1, 0), vec3<i32>(-1, 1, 0), vec3<i32>(1, 1, 0), vec3<i32>(0, -1, 1),
    vec3<i32>(-1, 0, 1), vec3<i32>(1, 0, 1), vec3<i32>(0, 1, 1), vec3<i32>(-1, -1, -1),
    vec3<i32>(1, -1, -1), vec3<i32>(-1, 1, -1), vec3<i32>(1, 1, -1), vec3<i32>(-1, -1, 1),
    vec3<i32>(1, -1, 1), vec3<i32>(-1, 1, 1), vec3<i32>(1, 1, 1),
);

fn patina_feature_offset(h: u32, axis: u32, jitter: f32) -> f32 {
    return 0.5 + (patina_to_unit(patina_rehash(h, axis)) - 0.5) * jitter;
}

fn patina_consider(c: ptr<function, PatinaCells>, d: f32, h: u32) {
    if (d < (*c).f1) {
        (*c).f2 = (*c).f1;
        (*c).f1 = d;
        (*c).cell = h;
    } else if (d < (*c).f2) {
        (*c).f2 = d;
    }
}

fn patina_cells2(x: f32, y: f32, seed: u32, period: i32, jitter: f32, metric: u32, need_f2: bool) -> PatinaCells {
    let ix = patina_floor_i(x);
    let iy = patina_floor_i(y);
    let fx = x - f32(ix);
    let fy = y - f32(iy);
    var c = PatinaCells(3.40282347e38, 3.40282347e38, 0u);
    for (var k = 0; k < 9; k++) {
        let o = PATINA_ORDER2[k];
        let h = patina_hash2(patina_wrap(ix + o.x, period), patina_wrap(iy + o.y, period), seed);
        let px = f32(o.x) + patina_feature_offset(h, 0u, jitter) - fx;
        let py = f32(o.y) + patina_feature_offset(h, 1u, jitter) - fy;
        patina_consider(&c, patina_rank(metric, vec3<f32>(px, py, 0.0)), h);
    }
    let reach = 1.0 + min(min(fx, 1.0 - fx), min(fy, 1.0 - fy));
    if (patina_from_rank(metric, select(c.f1, c.f2, need_f2)) > reach) {
        for (var dy = -2; dy <= 2; dy++) {
            for (var dx = -2; dx <= 2; dx++) {
                if (abs(dx) == 2 || abs(dy) == 2) {
                    let h = patina_hash2(patina_wrap(ix + dx, period), patina_wrap(iy + dy, period), seed);
                    let px = f32(dx) + patina_feature_offset(h, 0u, jitter) - fx;
                    let py = f32(dy) + patina_feature_offset(h, 1u, jitter) - fy;
                    patina_consider(&c, patina_rank(metric, vec3<f32>(px, py, 0.0)), h);
                }
            }
        }
    }
    return patina_finish_cells(c, metric);
}

fn patina_cells3_visit(c: ptr<function, PatinaCells>, i: vec3<i32>, d: vec3<i32>, f: vec3<f32>, seed: u32, period: i32, jitter: f32, metric: u32) {
    let h = patina_hash3(patina_wrap(i.x + d.x, period), patina_wrap(i.y + d.y, period), patina_wrap(i.z + d.z, period), seed);
    let px = f32(d.x) + patina_feature_offset(h, 0u, jitter) - f.x;
    let py = f32(d.y) + patina_feature_offset(h, 1u, jitter) - f.y;
    let pz = f32(d.z) + patina_feature_offset(h, 2u, jitter) - f.z;
    patina_consider(c, patina_rank(metric, vec3<f32>(px, py, pz)), h);
}

fn patina_cells3(x: f32, y: f32, z: f32, seed: u32, period: i32, jitter: f32, metric: u32, need_f2: bool) -> PatinaCells {
    let i = vec3<i32>(patina_floor_i(x), patina_floor_i(y), patina_floor_i(z));
    let f = vec3<f32>(x - f32(i.x), y - f32(i.y), z - f32(i.z));
    var c = PatinaCells(3.40282347e38, 3.40282347e38, 0u);
    for (var k = 0; k < 27; k++) {
        patina_cells3_visit(&c, i, PATINA_ORDER3[k], f, seed, period, jitter, metric);
    }
    let reach = 1.0 + min(min(min(f.x, 1.0 - f.x), min(f.y, 1.0 - f.y)), min(f.z, 1.0 - f.z));
    if (patina_from_rank(metric, select(c.f1, c.f2, need_f2)) > reach) {
        for (var dz = -2; dz <= 2; dz++) {
            for (var dy = -2; dy <= 2; dy++) {
                for (var dx = -2; dx <= 2; dx++) {
                    if (abs(dx) == 2 || abs(dy) == 2 || abs(dz) == 2) {
                        patina_cells3_visit(&c, i, vec3<i32>(dx, dy, dz), f, seed, period, jitter, metric);
                    }
                }
            }
        }
    }
    return patina_finish_cells(c, metric);
}
