// Twin of `distance` in src/nodes/shape.rs.
fn patina_shape_distance(kind: u32, x: f32, y: f32, size: f32, aspect: f32, corner: f32, thickness: f32, sides: i32, sharpness: f32) -> f32 {
    if (kind == 0u) {
        return sqrt(x * x + y * y) - size;
    }
    if (kind == 1u) {
        return abs(sqrt(x * x + y * y) - size) - 0.5 * thickness;
    }
    if (kind == 2u) {
        let c = min(min(corner, size), size * aspect);
        let qx = abs(x) - (size - c);
        let qy = abs(y) - (size * aspect - c);
        let mx = max(qx, 0.0);
        let my = max(qy, 0.0);
        return sqrt(mx * mx + my * my) + min(max(qx, qy), 0.0) - c;
    }
    let n = f32(sides);
    let an = 3.1415927 / n;
    let acs_x = cos(an);
    let acs_y = sin(an);
    var m = 2.0;
    if (kind == 4u) {
        m = clamp(sharpness, 2.0, max(n, 2.0));
    }
    let en = 3.1415927 / m;
    let ecs_x = cos(en);
    let ecs_y = sin(en);
    let a = patina_atan2(x, y);
    let period = 2.0 * an;
    let bn = a - period * floor(a / period) - an;
    let r = sqrt(x * x + y * y);
    var px = r * cos(bn);
    var py = r * abs(sin(bn));
    px -= size * acs_x;
    py -= size * acs_y;
    let t = clamp(-(px * ecs_x + py * ecs_y), 0.0, size * acs_y / ecs_y);
    px += ecs_x * t;
    py += ecs_y * t;
    return sqrt(px * px + py * py) * select(1.0, -1.0, px < 0.0);
}
// @body
let c = $p.center;
let a = radians($p.rotation);
let s = sin(a);
let co = cos(a);
let qx = ctx.p.x - c.x;
let qy = ctx.p.y - c.y;
let x = co * qx + s * qy;
let y = co * qy - s * qx;
let d = patina_shape_distance($enum.kind, x, y, $p.size, $p.aspect, $p.corner, $p.thickness, $p.sides, $p.sharpness);
let soft = $p.softness;
var mask = select(0.0, 1.0, d <= 0.0);
if (soft > 0.0) {
    mask = patina_clamp01(0.5 - d / soft);
}
return $out(mask, d);
