return $out(ctx.n);
