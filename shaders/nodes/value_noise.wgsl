let f = $p.frequency;
let n = patina_value3($enum.smoothing, ctx.p.x * f, ctx.p.y * f, ctx.p.z * f, patina_seed_hash($seed.seed), $p.period);
return $out(n, 0.5 + 0.5 * n);
