let t = patina_turbulence(ctx.p, $p.octaves, $p.wavelength, $seed.seed);
let r = 0.5 * (1.0 + sin(6.2831855 * $p.frequency * (ctx.p.x + $p.amount * t)));
let vein = $p.vein;
let base = $p.base;
return $out(vein + r * (base - vein), r);
