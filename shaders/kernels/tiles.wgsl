// Twins of `place` and `coverage` in src/nodes/tile_sampler.rs.

struct PatinaPlaced {
    u: f32,
    v: f32,
    value: f32,
    random: f32,
    number: f32,
    kept: bool,
}

fn patina_tile_place(x: f32, y: f32, ci: i32, cj: i32, k: u32, columns: f32, rows: f32, size: f32, scale_random: f32, rotation: f32, rotation_random: f32, offset_random: f32, value_random: f32, drop: f32, seed: u32) -> PatinaPlaced {
    var out: PatinaPlaced;
    let pi = patina_wrap(ci, patina_count_period(columns));
    let pj = patina_wrap(cj, patina_count_period(rows));
    let h = patina_rehash(patina_hash2(pi, pj, seed), 16u + k);
    out.kept = !(patina_to_unit(patina_rehash(h, 1u)) < drop);
    let cx = (f32(ci) + 0.5 + offset_random * (patina_to_unit(patina_rehash(h, 2u)) - 0.5)) / columns;
    let cy = (f32(cj) + 0.5 + offset_random * (patina_to_unit(patina_rehash(h, 3u)) - 0.5)) / rows;
    let scale = size * (1.0 - scale_random * patina_to_unit(patina_rehash(h, 4u)));
    let angle = radians(rotation + rotation_random * (2.0 * patina_to_unit(patina_rehash(h, 5u)) - 1.0));
    let s = sin(angle);
    let c = cos(angle);
    let dx = (x - cx) * columns;
    let dy = (y - cy) * rows;
    out.u = (c * dx + s * dy) / scale;
    out.v = (c * dy - s * dx) / scale;
    out.value = 1.0 - value_random * patina_to_unit(patina_rehash(h, 6u));
    out.random = patina_to_unit(patina_rehash(h, 7u));
    out.number = f32(pj * 4096 + pi);
    return out;
}

fn patina_tile_coverage(kind: u32, u: f32, v: f32, softness: f32) -> f32 {
    var d = max(abs(u), abs(v)) - 0.5;
    if (kind == 0u) {
        d = sqrt(u * u + v * v) - 0.5;
    }
    if (softness > 0.0) {
        return patina_clamp01(0.5 - d / softness);
    }
    return select(0.0, 1.0, d <= 0.0);
}
