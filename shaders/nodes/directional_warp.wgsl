let a = radians($p.angle);
let k = $p.strength * in_intensity;
var c = ctx;
c.p = vec3<f32>(ctx.p.x + k * cos(a), ctx.p.y + k * sin(a), ctx.p.z);
return $out($sample.source(c));
