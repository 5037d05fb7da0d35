//! Colour ramp: a number mapped to a colour through key colours.

use crate::kernels::smooth;
use crate::node::{choice, color_out, required_in, Discontinuity, NodeDef, ParamDef, ParamKind};
use crate::value::ValueType;

/// Interpolation modes.
pub const MODES: &[&str] = &["linear", "constant", "smooth"];

/// The ramp's colour at `v`: find k with `v_k <= v <= v_{k+1}`,
/// `t = (v - v_k) / (v_{k+1} - v_k)`, `c = (1 - t) c_k + t c_{k+1}` (this form hits the
/// stops exactly). Below the first stop or above the last, the end colour.
/// `mode`: 0 linear, 1 constant (`c_k` on `[v_k, v_{k+1})`), 2 smooth (t smoothstepped).
pub fn ramp_at(stops: &[(f32, [f32; 4])], mode: usize, v: f32) -> [f32; 4] {
    let first = stops[0];
    let last = stops[stops.len() - 1];
    if v.is_nan() || v <= first.0 {
        // Also catches NaN, which takes the first colour.
        return first.1;
    }
    if v >= last.0 {
        return last.1;
    }
    for w in stops.windows(2) {
        let ((v0, c0), (v1, c1)) = (w[0], w[1]);
        if v <= v1 && v1 > v0 {
            let mut t = (v - v0) / (v1 - v0);
            match mode {
                1 => return if v < v1 { c0 } else { c1 },
                2 => t = smooth(0, t),
                _ => {}
            }
            return [0, 1, 2, 3].map(|c| (1.0 - t) * c0[c] + t * c1[c]);
        }
    }
    last.1
}

/// [`ramp_at`] over lanes, bit for bit: `out[c][i]` is `ramp_at(stops, mode, v[i])[c]`.
/// The search runs stop by stop across a block of lanes, each lane keeping the first
/// segment that holds it (a select, not a branch), so that it runs in SIMD; the same
/// operations per lane as the point-wise search.
pub fn ramp_lanes(stops: &[(f32, [f32; 4])], mode: usize, v: &[f32], out: &mut [&mut [f32]]) {
    #[inline(always)]
    fn each(stops: &[(f32, [f32; 4])], mode: usize, v: &[f32], out: &mut [&mut [f32]]) {
        match mode {
            1 => blocks::<1>(stops, v, out),
            2 => blocks::<2>(stops, v, out),
            _ => blocks::<0>(stops, v, out),
        }
    }
    crate::kernels::simd_call!(each(stops: &[(f32, [f32; 4])], mode: usize, v: &[f32], out: &mut [&mut [f32]]))
}

const BLOCK: usize = 16;

#[inline(always)]
fn blocks<const MODE: usize>(stops: &[(f32, [f32; 4])], v: &[f32], out: &mut [&mut [f32]]) {
    for start in (0..v.len()).step_by(BLOCK) {
        let n = BLOCK.min(v.len() - start);
        let mut x = [0.0f32; BLOCK];
        x[..n].copy_from_slice(&v[start..start + n]);
        let c = block::<MODE>(stops, &x);
        for (ch, o) in out.iter_mut().take(4).enumerate() {
            o[start..start + n].copy_from_slice(&c[ch][..n]);
        }
    }
}

/// One block of [`ramp_lanes`]: the end colours first, then every segment in order.
#[inline(always)]
fn block<const MODE: usize>(stops: &[(f32, [f32; 4])], x: &[f32; BLOCK]) -> [[f32; BLOCK]; 4] {
    let (first, last) = (stops[0], stops[stops.len() - 1]);
    let mut done = [false; BLOCK];
    let mut c = [[0.0f32; BLOCK]; 4];
    for i in 0..BLOCK {
        // NaN takes the first colour, as in `ramp_at`.
        let low = x[i].is_nan() || x[i] <= first.0;
        let high = x[i] >= last.0;
        for ch in 0..4 {
            c[ch][i] = if low { first.1[ch] } else { last.1[ch] };
        }
        done[i] = low || high;
    }
    // Segments that do not grow (and NaN positions) hold no value, as in `ramp_at`.
    for ((v0, c0), (v1, c1)) in stops.windows(2).map(|w| (w[0], w[1])).filter(|((v0, _), (v1, _))| v1 > v0) {
        for i in 0..BLOCK {
            let hit = !done[i] && x[i] <= v1;
            let mut t = (x[i] - v0) / (v1 - v0);
            if MODE == 2 {
                t = smooth(0, t);
            }
            for ch in 0..4 {
                let value = if MODE == 1 {
                    if x[i] < v1 {
                        c0[ch]
                    } else {
                        c1[ch]
                    }
                } else {
                    (1.0 - t) * c0[ch] + t * c1[ch]
                };
                c[ch][i] = if hit { value } else { c[ch][i] };
            }
            done[i] |= hit;
        }
    }
    c
}

/// The colour ramp node.
pub static COLOR_RAMP: NodeDef = NodeDef {
    id: "color_ramp",
    discontinuity: Some(Discontinuity::moving("the constant interpolation jumps at each stop")),
    buffer: None,
    work: crate::node::Work::ONE,
    label: "Colour ramp",
    category: crate::node::Category::Color,
    doc: "Maps a number to a colour through key colours `c_k` at positions `v_k`, with \
          linear, constant or smooth interpolation. Any number of stops.",
    params: &[
        ParamDef {
            name: "stops",
            doc: "The key colours: `[[position, [r, g, b, a]], ...]`, positions in [0, 1].",
            kind: ParamKind::Ramp { default: &[(0.0, [0.0, 0.0, 0.0, 1.0]), (1.0, [1.0, 1.0, 1.0, 1.0])] },
            slider: crate::node::Slider::PLAIN,
        },
        choice("interpolation", "How colours between stops are blended.", "linear", MODES),
    ],
    inputs: &[required_in("value", "The number to map.", ValueType::Scalar, 0.0)],
    outputs: &[color_out("color", "The ramp's colour.")],
    wgsl: include_str!("../../../../shaders/nodes/color_ramp.wgsl"),
    eval: |call| {
        let stops = call.ramp("stops");
        let mode = call.choice("interpolation");
        let v = call.take("value");
        let mut out = call.out(0).channels_mut();
        ramp_lanes(stops, mode, v.channel(0), &mut out);
    },
};
