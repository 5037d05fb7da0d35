return $out(ctx.p, ctx.p.x, ctx.p.y, ctx.p.z);
