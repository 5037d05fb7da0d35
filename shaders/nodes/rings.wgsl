let c = $p.center;
let dx = ctx.p.x - c.x;
let dy = ctx.p.y - c.y;
let r = sqrt(dx * dx + dy * dy);
return $out(0.5 + 0.5 * cos(6.2831855 * $p.frequency * r));
