let s = $p.scale;
let feature = $enum.feature;
let need_f2 = feature == 1u || feature == 2u;
let seed = patina_seed_hash($seed.seed);
var cells: PatinaCells;
if ($enum.dimensions == 1u) {
    cells = patina_cells3(ctx.p.x * s, ctx.p.y * s, ctx.p.z * s, seed, $p.period, $p.jitter, $enum.metric, need_f2);
} else {
    cells = patina_cells2(ctx.p.x * s, ctx.p.y * s, seed, $p.period, $p.jitter, $enum.metric, need_f2);
}
var v = cells.f1;
if (feature == 1u) {
    v = cells.f2;
} else if (feature == 2u) {
    v = cells.f2 - cells.f1;
} else if (feature == 3u) {
    v = patina_to_unit(patina_rehash(cells.cell, 7u));
}
let col = vec4<f32>(
    patina_to_unit(patina_rehash(cells.cell, 8u)),
    patina_to_unit(patina_rehash(cells.cell, 9u)),
    patina_to_unit(patina_rehash(cells.cell, 10u)),
    1.0,
);
return $out(v, col);
