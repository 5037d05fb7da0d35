// One Gray-Scott step on the GPU: the twin of `GrayScott::step` in
// src/nodes/reaction_diffusion.rs, with the same stencil, the same operations in the same
// order. Run by `Gpu::iterate`: binding 0 the rates, then the fixed planes (feed, kill),
// the state read (a, b) and the state written (a, b).

struct PatinaGrayScott {
    n: u32,
    da: f32,
    db: f32,
    dt: f32,
}

@group(0) @binding(0) var<uniform> rates: PatinaGrayScott;
@group(0) @binding(1) var<storage, read> feed: array<f32>;
@group(0) @binding(2) var<storage, read> kill: array<f32>;
@group(0) @binding(3) var<storage, read> a_in: array<f32>;
@group(0) @binding(4) var<storage, read> b_in: array<f32>;
@group(0) @binding(5) var<storage, read_write> a_out: array<f32>;
@group(0) @binding(6) var<storage, read_write> b_out: array<f32>;

@compute @workgroup_size(8, 8)
fn patina_gray_scott_step(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = rates.n;
    if (id.x >= n || id.y >= n) {
        return;
    }
    let x = id.x;
    let l = (x + n - 1u) % n;
    let r = (x + 1u) % n;
    let c = id.y * n;
    let u = ((id.y + n - 1u) % n) * n;
    let d = ((id.y + 1u) % n) * n;
    let ac = a_in[c + x];
    let bc = b_in[c + x];
    let la = 0.2 * (a_in[c + l] + a_in[c + r] + a_in[u + x] + a_in[d + x])
        + 0.05 * (a_in[u + l] + a_in[u + r] + a_in[d + l] + a_in[d + r]) - ac;
    let lb = 0.2 * (b_in[c + l] + b_in[c + r] + b_in[u + x] + b_in[d + x])
        + 0.05 * (b_in[u + l] + b_in[u + r] + b_in[d + l] + b_in[d + r]) - bc;
    let abb = ac * bc * bc;
    let f = feed[c + x];
    let k = kill[c + x];
    a_out[c + x] = clamp(ac + rates.dt * (rates.da * la - abb + f * (1.0 - ac)), -4.0, 4.0);
    b_out[c + x] = clamp(bc + rates.dt * (rates.db * lb + abb - (f + k) * bc), -4.0, 4.0);
}
