let f = $p.frequency;
let n = patina_gradient2($enum.smoothing, ctx.p.x * f, ctx.p.y * f, patina_seed_hash($seed.seed), $p.period);
return $out(n, 0.5 + 0.5 * n);
