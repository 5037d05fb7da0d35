var c = ctx;
c.p = ctx.p + $p.strength * in_offset;
return $out($sample.source(c));
