// Helpers of this node (module level, emitted once per module): twins of blend_channel in src/nodes/blend.rs.

fn patina_blend_channel(mode: u32, b: f32, l: f32) -> f32 {
    switch mode {
        case 1u: { return b * l; }
        case 2u: { return 1.0 - (1.0 - b) * (1.0 - l); }
        case 3u: {
            if (b < 0.5) {
                return 2.0 * b * l;
            }
            return 1.0 - 2.0 * (1.0 - b) * (1.0 - l);
        }
        case 4u: { return min(b + l, 1.0); }
        case 5u: { return max(b - l, 0.0); }
        case 6u: { return abs(b - l); }
        case 7u: { return min(b, l); }
        case 8u: { return max(b, l); }
        case 9u: {
            if (l <= 0.5) {
                return b - (1.0 - 2.0 * l) * b * (1.0 - b);
            }
            var d = sqrt(b);
            if (b <= 0.25) {
                d = ((16.0 * b - 12.0) * b + 4.0) * b;
            }
            return b + (2.0 * l - 1.0) * (d - b);
        }
        default: { return l; }
    }
}

// @body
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
