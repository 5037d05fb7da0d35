let t = patina_turbulence(ctx.p, $p.octaves, $p.wavelength, $seed.seed);
let c = $p.center;
let amount = $p.amount;
let dx = ctx.p.x + amount * t - c.x;
let dy = ctx.p.y + amount * t - c.y;
let r = 0.5 * (1.0 + sin(6.2831855 * $p.rings * sqrt(dx * dx + dy * dy)));
let dark = $p.dark;
let light = $p.light;
return $out(dark + r * (light - dark), r);
