let mode = $enum.mode;
let b = in_base;
let l = in_layer;
let t = in_opacity * l.w;
return $out(vec4<f32>(
    patina_lerp(b.x, patina_blend_channel(mode, b.x, l.x), t),
    patina_lerp(b.y, patina_blend_channel(mode, b.y, l.y), t),
    patina_lerp(b.z, patina_blend_channel(mode, b.z, l.z), t),
    b.w,
));
