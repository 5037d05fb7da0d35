// ramp_at in color_ramp.rs: stops are [position, r, g, b, a], sorted by position.
let v = in_value;
let n = $count.stops;
let base = $base.stops;
let first = patina_f32(base);
let last = patina_f32(base + (n - 1u) * 5u);
if (v <= first) {
    return $out(patina_vec4(base + 1u));
}
if (v >= last) {
    return $out(patina_vec4(base + (n - 1u) * 5u + 1u));
}
for (var k = 0u; k + 1u < n; k++) {
    let v0 = patina_f32(base + k * 5u);
    let v1 = patina_f32(base + (k + 1u) * 5u);
    if (v <= v1 && v1 > v0) {
        let c0 = patina_vec4(base + k * 5u + 1u);
        let c1 = patina_vec4(base + (k + 1u) * 5u + 1u);
        var t = (v - v0) / (v1 - v0);
        if ($enum.interpolation == 1u) {
            return $out(select(c1, c0, v < v1));
        }
        if ($enum.interpolation == 2u) {
            t = patina_smooth(0u, t);
        }
        return $out((1.0 - t) * c0 + t * c1);
    }
}
return $out(patina_vec4(base + (n - 1u) * 5u + 1u));
