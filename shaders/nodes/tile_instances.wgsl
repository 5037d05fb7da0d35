// The body shared by the tile sampler and scatter (after their own first lines): twin of
// `sample_instances` in src/nodes/tile_sampler.rs.
let seed = patina_seed_hash($seed.seed);
let cx0 = patina_floor_i(ctx.p.x * columns);
let cy0 = patina_floor_i(ctx.p.y * rows);
var value = 0.0;
var random = 0.0;
var number = 0.0;
var mask = 0.0;
for (var j = -1; j <= 1; j++) {
    for (var i = -1; i <= 1; i++) {
        for (var k = 0u; k < per_cell; k++) {
            let pl = patina_tile_place(ctx.p.x, ctx.p.y, cx0 + i, cy0 + j, k, columns, rows, $p.size, $p.scale_random, $p.rotation, $p.rotation_random, offset, $p.value_random, $p.drop, seed);
            if (!pl.kept) {
                continue;
            }
            var cover = 0.0;
            if ($enum.instance == 2u) {
                var at = ctx;
                at.p = vec3<f32>(pl.u + 0.5, pl.v + 0.5, 0.0);
                let s = $sample.pattern(at);
                if (abs(pl.u) <= 0.5 && abs(pl.v) <= 0.5) {
                    cover = s;
                }
            } else {
                cover = patina_tile_coverage($enum.instance, pl.u, pl.v, $p.softness);
            }
            let c = cover * pl.value;
            if ($enum.blend == 0u) {
                if (c > value) {
                    value = c;
                    random = pl.random;
                    number = pl.number;
                }
            } else {
                value += c;
                if (cover > 0.0) {
                    random = pl.random;
                    number = pl.number;
                }
            }
            mask = max(mask, patina_clamp01(cover));
        }
    }
}
return $out(value, random, number, mask);
