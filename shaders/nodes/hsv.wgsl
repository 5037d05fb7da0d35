// Twins of rgb_to_hsv and hsv_to_rgb in src/nodes/hsv.rs.
fn patina_rgb_to_hsv(c: vec3<f32>) -> vec3<f32> {
    let mx = max(max(c.x, c.y), c.z);
    let mn = min(min(c.x, c.y), c.z);
    let d = mx - mn;
    var s = 0.0;
    if (mx > 0.0) {
        s = d / mx;
    }
    var h = 0.0;
    if (d <= 0.0) {
        h = 0.0;
    } else if (mx == c.x) {
        h = (c.y - c.z) / d;
    } else if (mx == c.y) {
        h = 2.0 + (c.z - c.x) / d;
    } else {
        h = 4.0 + (c.x - c.y) / d;
    }
    h = h / 6.0;
    if (h < 0.0) {
        h = h + 1.0;
    }
    return vec3<f32>(h, s, mx);
}

fn patina_hsv_to_rgb(h: f32, s: f32, v: f32) -> vec3<f32> {
    let h6 = (h - floor(h)) * 6.0;
    let sector = floor(h6);
    let f = h6 - sector;
    let p = v * (1.0 - s);
    let q = v * (1.0 - s * f);
    let t = v * (1.0 - s * (1.0 - f));
    let k = i32(sector);
    if (k == 0) {
        return vec3<f32>(v, t, p);
    } else if (k == 1) {
        return vec3<f32>(q, v, p);
    } else if (k == 2) {
        return vec3<f32>(p, v, t);
    } else if (k == 3) {
        return vec3<f32>(p, q, v);
    } else if (k == 4) {
        return vec3<f32>(t, p, v);
    }
    return vec3<f32>(v, p, q);
}
// @body
let hsv = patina_rgb_to_hsv(in_color.xyz);
let rgb = patina_hsv_to_rgb(hsv.x + $p.hue, patina_clamp01(hsv.y * $p.saturation), hsv.z * $p.value);
return $out(vec4<f32>(rgb, in_color.w));
