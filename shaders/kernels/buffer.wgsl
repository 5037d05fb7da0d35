// Twin of src/buffer.rs (`Taps` and `sample`): a buffer node's image bilinearly sampled
// at `p`, wrapping or clamped at the edges. The images lie one after the other in
// `patina_buffers`; the node's hidden parameter words `w`, `w + 1` and `w + 2` hold its
// image's first index, its side and whether it wraps.
fn patina_buffer_sample(w: u32, plane: u32, p: vec2<f32>) -> f32 {
    let base = patina_params[w];
    let size = patina_params[w + 1u];
    if (size == 0u) {
        return 0.0;
    }
    let s = f32(size);
    let fx = p.x * s - 0.5;
    let fy = p.y * s - 0.5;
    let ix = patina_floor_i(fx);
    let iy = patina_floor_i(fy);
    let tx = fx - f32(ix);
    let ty = fy - f32(iy);
    let n = i32(size);
    var x0 = u32(clamp(ix, 0, n - 1));
    var y0 = u32(clamp(iy, 0, n - 1));
    var x1 = u32(clamp(ix + 1, 0, n - 1));
    var y1 = u32(clamp(iy + 1, 0, n - 1));
    if (patina_params[w + 2u] != 0u) {
        x0 = u32(patina_wrap(ix, n));
        y0 = u32(patina_wrap(iy, n));
        x1 = u32(patina_wrap(i32(x0) + 1, n));
        y1 = u32(patina_wrap(i32(y0) + 1, n));
    }
    let start = base + plane * size * size;
    let row0 = start + y0 * size;
    let row1 = start + y1 * size;
    let a = patina_lerp(patina_buffers[row0 + x0], patina_buffers[row0 + x1], tx);
    let b = patina_lerp(patina_buffers[row1 + x0], patina_buffers[row1 + x1], tx);
    return patina_lerp(a, b, ty);
}
