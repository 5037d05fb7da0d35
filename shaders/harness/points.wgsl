// Evaluates `patina_root` at explicit contexts: point `p` and normal `n` (two vec4s each),
// `uv = p.xy`, as `Batch::points` does on the CPU (crates/patina-gpu/src/device.rs).
@group(0) @binding(1) var<storage, read> patina_points: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> patina_values: array<vec4<f32>>;

@compute @workgroup_size(64)
fn patina_eval_points(@builtin(global_invocation_id) id: vec3<u32>) {
    _ = patina_params[0];
    let i = id.y * 4194304u + id.x;
    if (i >= arrayLength(&patina_values)) {
        return;
    }
    let q = patina_points[2u * i].xyz;
    let n = patina_points[2u * i + 1u].xyz;
    patina_values[i] = patina_root(PatinaContext(q, n, q.xy));
}
