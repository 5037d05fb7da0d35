// `slopes` and `normal_from_slopes` in normal.rs.
let eps = $p.eps;
var c = ctx;
c.p.x = ctx.p.x + eps;
let xp = $sample.height(c);
c.p.x = ctx.p.x + -eps;
let xm = $sample.height(c);
c = ctx;
c.p.y = ctx.p.y + eps;
let yp = $sample.height(c);
c.p.y = ctx.p.y + -eps;
let ym = $sample.height(c);
let inv = 1.0 / (2.0 * eps);
let n = patina_normal_from_slopes((xp - xm) * inv, (yp - ym) * inv, $p.strength);
return $out(n, vec4<f32>(0.5 + 0.5 * n, 1.0));
