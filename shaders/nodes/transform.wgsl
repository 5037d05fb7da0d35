// p' = R (s p) + t, with R = Rz Ry Rx built exactly as `euler_matrix` in transform.rs.
let s = $p.scale;
let t = $p.translate;
let r = $p.rotate * 0.017453292;
let sa = sin(r.x);
let ca = cos(r.x);
let sb = sin(r.y);
let cb = cos(r.y);
let sc = sin(r.z);
let cc = cos(r.z);
let m0 = vec3<f32>(cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa);
let m1 = vec3<f32>(sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa);
let m2 = vec3<f32>(-sb, cb * sa, cb * ca);
let q = ctx.p * s;
var c = ctx;
c.p = vec3<f32>(
    m0.x * q.x + m0.y * q.y + m0.z * q.z + t.x,
    m1.x * q.x + m1.y * q.y + m1.z * q.z + t.y,
    m2.x * q.x + m2.y * q.y + m2.z * q.z + t.z,
);
return $out($sample.source(c));
