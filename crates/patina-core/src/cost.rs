//! What one pixel costs: the number of kernel evaluations it takes to evaluate a node at
//! one point, counted before anything runs, so that a graph which would never finish is
//! refused with its cost instead of being run.
//!
//! Evaluating node `i` at a batch runs every node in its *value closure* `S(i)` (itself
//! and the nodes its value inputs reach through value inputs) once: value inputs are
//! memoised, so a shared subgraph counts once. Each of those nodes also re-evaluates the
//! upstream of each of its wired field inputs afresh, `taps` times per point (octaves for a
//! fractal, 1 for a warp, 3 for tri-planar, 4 for normal from height). So
//!
//! ```text
//! own(j)  = 1 + sum over wired field inputs k of taps_k * cost(source_k)
//!             + sum over unconnected built-in field inputs of taps_k   (fBm's own noise)
//! cost(i) = sum over j in S(i) of own(j)
//! ```
//!
//! A buffer node resets the count: its image is computed once, before any point is
//! evaluated, and reading it is one bilinear lookup (`own = 1`). What computing that image
//! costs per texel, `sum taps_k * cost(source_k)` over its rasterised inputs, is held to
//! the same limits, since a texel of its image is a pixel of a bake.
//!
//! The limits come from measurements on one core (docs/graph-format.md, "Cost"): a kernel
//! evaluation takes 3.4 to 4.5 ns per point whether it is a re-sampled fBm octave, a warp
//! or a plain `math` node, so [`MAX_COST`] evaluations per pixel is about 10 s for a
//! 2048 x 2048 bake on one core, and [`WARN_COST`] about 1 s.

pub mod time;

use crate::diagnostic::{Diagnostic, Severity};
pub use crate::ir::Costs;
use crate::ir::{Binding, CompiledNode, ParamVal};
use crate::node::{Sampling, Taps, Work};

/// Evaluations per pixel above which a node gets a warning: a 2048 x 2048 bake of it takes
/// about a second on one core, and the editor's previews slow down.
pub const WARN_COST: f64 = 64.0;

/// Evaluations per pixel above which a graph does not compile: a 2048 x 2048 bake of it
/// would take more than about 10 s on one core (measured: three nested 8-octave fBm, 585
/// evaluations, take 9.1 s), and a GPU could hit its driver's timeout.
pub const MAX_COST: f64 = 640.0;

/// Node `node`'s own work with its parameters, in kernel evaluations (see [`Work`]).
pub fn work(node: &CompiledNode) -> f64 {
    let Work { fixed, per } = node.def.work;
    let per = per.map_or(0.0, |(name, each)| {
        each * match node.param(name) {
            Some(ParamVal::Int(n)) => *n as f64,
            Some(ParamVal::Float(f)) => *f as f64,
            _ => 0.0,
        }
    });
    fixed + per
}

/// How many points node `node` samples its field input at per point, for `taps`.
fn taps(node: &CompiledNode, taps: Taps) -> f64 {
    match taps {
        Taps::Fixed(n) => n as f64,
        Taps::Param(name) => match node.param(name) {
            Some(ParamVal::Int(n)) => (*n).max(0) as f64,
            _ => 1.0,
        },
        Taps::ParamTimes(name, k) => self::taps(node, Taps::Param(name)) * k as f64,
    }
}

/// What the field inputs of `node` cost per point (per texel for a buffer node), with the
/// one that costs most: `(total, Some((input index, its cost)))`.
fn field_cost(node: &CompiledNode, point: &[f64]) -> (f64, Option<(usize, f64)>) {
    let mut total = 0.0;
    let mut worst: Option<(usize, f64)> = None;
    for (k, (input, binding)) in node.def.inputs.iter().zip(&node.inputs).enumerate() {
        let Sampling::Field(t) = input.sampling else { continue };
        let c = match binding {
            Binding::Wire { node: src, .. } => taps(node, t) * point[*src],
            Binding::Builtin => taps(node, t),
            _ => 0.0,
        };
        total += c;
        if worst.is_none_or(|(_, w)| c > w) {
            worst = Some((k, c));
        }
    }
    (total, worst)
}

/// The costs of `nodes`, which are in topological order (wires go from lower to higher
/// indices).
pub fn costs(nodes: &[CompiledNode]) -> Costs {
    let n = nodes.len();
    let words = n.div_ceil(64);
    // closure[i]: the value closure S(i) as a bit set.
    let mut closure: Vec<Vec<u64>> = Vec::with_capacity(n);
    let mut own = vec![0.0; n];
    let mut point = vec![0.0; n];
    let mut raster = vec![0.0; n];
    // The same, each node's own evaluation weighed by its work.
    let (mut own_work, mut work_point, mut work_raster) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (i, node) in nodes.iter().enumerate() {
        let mut set = vec![0u64; words];
        set[i / 64] |= 1 << (i % 64);
        for (input, binding) in node.def.inputs.iter().zip(&node.inputs) {
            if let (Sampling::Value, Binding::Wire { node: src, .. }) = (input.sampling, binding) {
                for (w, s) in set.iter_mut().zip(&closure[*src]) {
                    *w |= s;
                }
            }
        }
        let (fields, _) = field_cost(node, &point);
        let (weighed, _) = field_cost(node, &work_point);
        if node.def.buffer.is_some() {
            (own[i], own_work[i]) = (1.0, 1.0);
            (raster[i], work_raster[i]) = (fields, weighed);
        } else {
            own[i] = 1.0 + fields;
            own_work[i] = work(node) + weighed;
        }
        point[i] = members(&set).map(|j| own[j]).sum();
        work_point[i] = members(&set).map(|j| own_work[j]).sum();
        closure.push(set);
    }
    Costs { point, raster, work: work_point, work_raster }
}

/// The indices in bit set `set`.
fn members(set: &[u64]) -> impl Iterator<Item = usize> + '_ {
    set.iter().enumerate().flat_map(|(w, bits)| (0..64).filter(move |b| bits >> b & 1 == 1).map(move |b| w * 64 + b))
}

/// A cost as people read it: `4,681`, or `1.1e12` once digits stop helping.
pub fn format_cost(cost: f64) -> String {
    if cost >= 1e9 {
        return format!("{cost:.1e}");
    }
    let digits = format!("{}", cost.round() as u64);
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A warning for each node whose cost passes [`WARN_COST`] and an error for each that
/// passes [`MAX_COST`], on the node that makes the graph expensive: one over the threshold
/// whose wired inputs are all under it (the nodes downstream are expensive because of it).
pub fn diagnostics(nodes: &[CompiledNode], costs: &Costs) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (threshold, severity) in [(MAX_COST, Severity::Error), (WARN_COST, Severity::Warning)] {
        for (i, node) in nodes.iter().enumerate() {
            let over = costs.worst(i) > threshold;
            let caused_upstream =
                node.inputs.iter().any(|b| matches!(b, Binding::Wire { node, .. } if costs.worst(*node) > threshold));
            let reported = out.iter().any(|d: &Diagnostic| d.node.as_deref() == Some(node.id.as_str()));
            if over && !caused_upstream && !reported {
                out.push(Diagnostic { node: Some(node.id.clone()), severity, message: message(nodes, costs, i) });
            }
        }
    }
    out
}

/// Why node `i` is expensive, and what to do about it.
fn message(nodes: &[CompiledNode], costs: &Costs, i: usize) -> String {
    let node = &nodes[i];
    let buffer = node.def.buffer.is_some();
    let cost = costs.worst(i);
    let unit = if buffer { "one texel of its image" } else { "one pixel" };
    let mut text = format!(
        "{unit} costs {} kernel evaluations here (warnings start at {}, the limit is {})",
        format_cost(cost),
        format_cost(WARN_COST),
        format_cost(MAX_COST)
    );
    let (_, worst) = field_cost(node, &costs.point);
    let hot_field = worst.filter(|&(_, c)| c > 0.0);
    // The costliest value input, for nodes made expensive by what they combine.
    let hot_value = node
        .def
        .inputs
        .iter()
        .zip(&node.inputs)
        .enumerate()
        .filter_map(|(k, (input, b))| match (input.sampling, b) {
            (Sampling::Value, Binding::Wire { node: src, .. }) => Some((k, costs.point[*src])),
            _ => None,
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match (hot_field, hot_value) {
        (Some((k, c)), v) if v.is_none_or(|(_, vc)| c >= vc) => {
            let input = &node.def.inputs[k];
            let Sampling::Field(t) = input.sampling else { unreachable!("field_cost only returns fields") };
            let n = taps(node, t);
            match &node.inputs[k] {
                Binding::Wire { node: src, .. } => {
                    text += &format!(
                        ": `{}` re-samples `{}` ({} evaluations) {} per point. Put a `cache` node \
                     between `{}` and `{}`",
                        input.name,
                        nodes[*src].id,
                        format_cost(costs.point[*src]),
                        if n == 1.0 { "once".to_string() } else { format!("{n} times") },
                        nodes[*src].id,
                        input.name
                    )
                }
                _ => text += &format!(": its built-in `{}` is evaluated {n} times per point", input.name),
            }
            if let Taps::Param(p) | Taps::ParamTimes(p, _) = t {
                text += &format!(", or lower `{p}`");
            }
        }
        (_, Some((k, c))) => {
            text += &format!(
                ": its inputs together cost that much (`{}` alone {}). Put a `cache` node on the costliest \
                 input, or simplify what feeds it",
                node.def.inputs[k].name,
                format_cost(c)
            );
        }
        _ => {}
    }
    text
}
