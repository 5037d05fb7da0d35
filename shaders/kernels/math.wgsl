// The `math` node's operators, twin of `apply` in src/nodes/math.rs (same domain rules).

fn patina_math(op: u32, a: f32, b: f32) -> f32 {
    switch op {
        case 0u: { return a + b; }
        case 1u: { return a - b; }
        case 2u: { return a * b; }
        case 3u: { return select(a / b, 0.0, b == 0.0); }
        case 4u: { return min(a, b); }
        case 5u: { return max(a, b); }
        case 6u: { return select(pow(a, b), 0.0, a <= 0.0); }
        case 7u: { return select(a - b * floor(a / b), 0.0, b == 0.0); }
        case 8u: { return abs(a); }
        case 9u: { return sin(a); }
        case 10u: { return cos(a); }
        case 11u: { return f32(patina_floor_i(a)); }
        case 12u: { return a - f32(patina_floor_i(a)); }
        default: { return sqrt(max(a, 0.0)); }
    }
}

// `triplanar_weights` in src/nodes/mapping.rs: (xy, xz, yz) weights summing to 1.
fn patina_triplanar_weights(n: vec3<f32>, mu: f32, noise: f32) -> vec3<f32> {
    let z = select(pow(abs(n.z), mu), 0.0, n.z == 0.0) + noise;
    let y = select(pow(abs(n.y), mu), 0.0, n.y == 0.0) + noise;
    let x = select(pow(abs(n.x), mu), 0.0, n.x == 0.0) + noise;
    let sum = z + y + x;
    if (sum > 0.0) {
        return vec3<f32>(z / sum, y / sum, x / sum);
    }
    return vec3<f32>(1.0, 0.0, 0.0);
}
