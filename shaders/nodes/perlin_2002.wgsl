let f = $p.frequency;
let n = patina_perlin2002(ctx.p.x * f, ctx.p.y * f, ctx.p.z * f, patina_perlin_seed_offset($seed.seed));
return $out(n, 0.5 + 0.5 * n);
