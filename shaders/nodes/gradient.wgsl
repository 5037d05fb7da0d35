// Twin of `repeat` in src/nodes/gradient.rs.
fn patina_gradient_repeat(t: f32, mode: u32) -> f32 {
    if (mode == 0u) {
        return patina_clamp01(t);
    }
    if (mode == 1u) {
        return t - floor(t);
    }
    let u = t * 0.5;
    return 1.0 - abs((u - floor(u)) * 2.0 - 1.0);
}
// @body
let c = $p.center;
let size = $p.size;
let a = radians($p.angle);
let s = sin(a);
let co = cos(a);
let qx = ctx.p.x - c.x;
let qy = ctx.p.y - c.y;
let u = co * qx + s * qy;
let v = co * qy - s * qx;
let shape = $enum.shape;
var t = 0.5 + u / size;
if (shape == 1u) {
    t = 2.0 * sqrt(u * u + v * v) / size;
} else if (shape == 3u) {
    t = 2.0 * (abs(u) + abs(v)) / size;
} else if (shape == 2u) {
    t = patina_atan2(v, u) / 6.2831855 + 0.5;
}
return $out(patina_gradient_repeat(t, $enum.repeat));
