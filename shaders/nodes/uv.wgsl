return $out(vec3<f32>(ctx.uv, 0.0), ctx.uv.x, ctx.uv.y);
