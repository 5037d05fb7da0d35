let s = $p.scale;
let sum = patina_floor_i(ctx.p.x * s) + patina_floor_i(ctx.p.y * s) + patina_floor_i(ctx.p.z * s);
let m = f32(sum & 1);
return $out(select($p.color_a, $p.color_b, m != 0.0), m);
