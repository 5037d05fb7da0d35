// p' = R (s p) + t, with R the rotation matrix `compile` built once (`euler_matrix`),
// applied column by column as glam's `Mat3 * Vec3` does in transform.rs.
let m = $p.rotate;
let q = ctx.p * $p.scale;
var c = ctx;
c.p = m[0] * q.x + m[1] * q.y + m[2] * q.z + $p.translate;
return $out($sample.source(c));
