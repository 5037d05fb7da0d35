let rows = $p.rows;
let cols = $p.columns;
let mortar = $p.mortar;
let bevel = $p.bevel;
let seed = patina_seed_hash($seed.seed);
let y = ctx.p.y * rows;
let row = patina_floor_i(y);
let fy = y - f32(row);
let rw = patina_wrap(row, patina_count_period(rows));
let x = ctx.p.x * cols + $p.offset * f32(rw);
let col = patina_floor_i(x);
let fx = x - f32(col);
let cw = patina_wrap(col, patina_count_period(cols));
let h = patina_hash2(cw, rw, seed);
let shrink = $p.size_jitter * patina_to_unit(patina_rehash(h, 1u));
let dx = (min(fx, 1.0 - fx) - shrink) / cols;
let dy = min(fy, 1.0 - fy) / rows;
let d = min(dx, dy);
var t = select(0.0, 1.0, d > mortar);
if (bevel > 0.0) {
    t = patina_clamp01((d - mortar) / bevel);
}
let col4 = vec4<f32>(
    patina_to_unit(patina_rehash(h, 2u)),
    patina_to_unit(patina_rehash(h, 3u)),
    patina_to_unit(patina_rehash(h, 4u)),
    1.0,
);
return $out(t * t * (3.0 - 2.0 * t), select(0.0, 1.0, d > mortar), patina_to_unit(h), col4, f32(rw * 4096 + cw), vec3<f32>(fx, fy, 0.0));
