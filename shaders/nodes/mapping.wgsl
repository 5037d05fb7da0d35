// `map_uv` in mapping.rs.
let mode = $enum.mode;
if (mode == 4u) {
    return $out($sample.source(ctx));
}
let p = ctx.p;
let around = patina_atan2(p.y, p.x) * 0.15915494 + 0.5;
var uv = ctx.uv;
if (mode == 1u) {
    uv = vec2<f32>(around, p.z / $p.height);
} else if (mode == 2u) {
    uv = vec2<f32>(around, patina_atan2(p.z, sqrt(p.x * p.x + p.y * p.y)) * 0.31830987 + 0.5);
} else if (mode == 3u) {
    let l = $p.scale;
    let axis = $enum.axis;
    if (axis == 1u) {
        uv = vec2<f32>(p.x / l, p.z / l);
    } else if (axis == 2u) {
        uv = vec2<f32>(p.y / l, p.z / l);
    } else {
        uv = vec2<f32>(p.x / l, p.y / l);
    }
}
var c = ctx;
c.p = vec3<f32>(uv, 0.0);
c.uv = uv;
return $out($sample.source(c));
