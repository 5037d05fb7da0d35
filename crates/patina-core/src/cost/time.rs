//! What a bake will take, predicted before it runs: the kernel evaluations of every pixel
//! (see [`super`]) and of every buffer node's texels at the bake's size, at the speed
//! measured per evaluation, plus each buffer kernel's own work per texel. A bake predicted
//! to take longer than a limit is refused before any work, naming the node that costs most.

use crate::ir::Program;

/// Nanoseconds one kernel evaluation takes per point on one core, everything a bake does
/// per pixel included (the normal's slopes, quantising, compressing): fitted so that the 35
/// example graphs' one-thread bakes at 1024 take the predicted time at the median, on a
/// 2-core AMD EPYC with AVX2. With each node's own work weighed (`NodeDef::work`), all 35
/// take 0.3 to 3.1 times the prediction (2026-12-24).
pub const NS_PER_EVALUATION: f64 = 7.0;

/// The default limit on a bake's predicted time: 10 minutes.
pub const DEFAULT_MAX_SECONDS: f64 = 600.0;

/// A bake's predicted time.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Seconds on one thread.
    pub seconds: f64,
    /// The part that costs most: a buffer node's image, or the pixels through the output
    /// (the node there that costs most per pixel), with its seconds on one thread.
    pub costliest: Costliest,
}

/// Where most of a bake's time goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Costliest {
    /// The node's id.
    pub node: String,
    /// Its type.
    pub kind: &'static str,
    /// Its seconds on one thread.
    pub seconds: f64,
    /// Whether it is a buffer node's image (else the pixels it makes costly).
    pub buffer: bool,
}

impl Estimate {
    /// Seconds on `threads` threads (the work spreads over them).
    pub fn on(&self, threads: usize) -> f64 {
        self.seconds / threads.max(1) as f64
    }
}

/// The predicted time of a `width x height` bake of `program` (`normal`: the normal map is
/// among its channels, which reads the height at four points), its buffers at that size.
pub fn estimate(program: &Program, width: u32, height: u32, normal: bool) -> Estimate {
    let pixels = width as f64 * height as f64;
    let taps = if normal { 5.0 } else { 1.0 };
    let point = pixels * program.costs.work[program.output] * taps * NS_PER_EVALUATION * 1e-9;
    let heaviest = (0..program.nodes.len())
        .filter(|&i| i != program.output && program.nodes[i].def.buffer.is_none())
        .max_by(|&a, &b| own(program, a).total_cmp(&own(program, b)))
        .unwrap_or(program.output);
    let mut costliest = Costliest {
        node: program.nodes[heaviest].id.to_string(),
        kind: program.nodes[heaviest].def.id,
        seconds: point,
        buffer: false,
    };
    let mut seconds = point;
    let footprint = program.buffer_footprint(width.max(height), Some(program.output));
    for node in &footprint.nodes {
        let own = crate::cost::work(&program.nodes[node.node]);
        let per_texel = (program.costs.work_raster[node.node] + own) * NS_PER_EVALUATION;
        let s = node.texels() as f64 * per_texel * 1e-9;
        seconds += s;
        if s > costliest.seconds {
            costliest = Costliest { node: node.id.clone(), kind: node.kind, seconds: s, buffer: true };
        }
    }
    Estimate { seconds, costliest }
}

/// About what node `i` adds to a pixel's evaluations itself: its cost less the costliest
/// node its value inputs read (what it re-samples through field inputs counts as its own).
fn own(program: &Program, i: usize) -> f64 {
    let node = &program.nodes[i];
    let upstream = node
        .def
        .inputs
        .iter()
        .zip(&node.inputs)
        .filter(|(input, _)| !input.sampling.is_field())
        .filter_map(|(_, binding)| match binding {
            crate::ir::Binding::Wire { node, .. } => Some(program.costs.work[*node]),
            _ => None,
        })
        .fold(0.0, f64::max);
    program.costs.work[i] - upstream
}

/// Why a bake is refused before it starts.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "a {width} x {height} bake would take about {} on {threads} thread(s), over the limit of {} (--max-time): \
     {}; bake smaller, {}, or raise --max-time",
    duration(.estimate.on(*.threads)),
    duration(*.limit),
    costliest(&.estimate.costliest, *.threads),
    remedy(&.estimate.costliest)
)]
pub struct TooSlow {
    /// The bake's size.
    pub width: u32,
    /// Its height.
    pub height: u32,
    /// The threads it would run on.
    pub threads: usize,
    /// What it was predicted to take.
    pub estimate: Estimate,
    /// The limit, in seconds.
    pub limit: f64,
}

/// Refuses a bake predicted to take longer than `limit` seconds on `threads` threads.
pub fn check_time(estimate: Estimate, (width, height): (u32, u32), threads: usize, limit: f64) -> Result<(), TooSlow> {
    if estimate.on(threads) <= limit {
        return Ok(());
    }
    Err(TooSlow { width, height, threads, estimate, limit })
}

impl Costliest {
    /// What its time goes to, before its name: "computing the image of" a buffer node, or
    /// "the pixels through" a point node.
    pub fn what(&self) -> &'static str {
        if self.buffer {
            "computing the image of"
        } else {
            "the pixels through"
        }
    }
}

fn costliest(c: &Costliest, threads: usize) -> String {
    let what = c.what();
    format!("most of it ({}) is {what} node `{}` ({})", duration(c.seconds / threads.max(1) as f64), c.node, c.kind)
}

fn remedy(c: &Costliest) -> String {
    if c.buffer {
        format!("give `{}` a smaller resolution", c.node)
    } else {
        format!("lower `{}`'s octaves or what it samples", c.node)
    }
}

/// Seconds for people: `40 s`, `12 min`, `3.5 h`.
pub fn duration(seconds: f64) -> String {
    match seconds {
        s if s < 1.0 => format!("{s:.2} s"),
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s => format!("{:.1} h", s / 3600.0),
    }
}

/// Why a `--max-time` value is not a duration.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DurationError {
    /// A unit other than s, m or h.
    #[error("unknown unit `{unit}` in `{text}`: use s, m or h (`90s`, `10m`, `2h`)")]
    Unit {
        /// The unit written.
        unit: String,
        /// The whole value.
        text: String,
    },
    /// Not a positive number.
    #[error("`{0}` is not a positive duration (`90s`, `10m`, `2h`)")]
    Number(String),
}

/// `--max-time` values: seconds (`90`, `90s`), minutes (`10m`) or hours (`2h`).
pub fn parse_duration(text: &str) -> Result<f64, DurationError> {
    let t = text.trim();
    let (number, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((k, _)) => t.split_at(k),
        None => (t, "s"),
    };
    let scale = match unit.trim() {
        "s" => 1.0,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        other => return Err(DurationError::Unit { unit: other.to_string(), text: text.to_string() }),
    };
    match number.trim().parse::<f64>() {
        Ok(n) if n.is_finite() && n > 0.0 => Ok(n * scale),
        _ => Err(DurationError::Number(text.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_and_print() {
        assert_eq!(parse_duration("90"), Ok(90.0));
        assert_eq!(parse_duration("10m"), Ok(600.0));
        assert_eq!(parse_duration("2h"), Ok(7200.0));
        assert_eq!(parse_duration(" 1.5 min "), Ok(90.0));
        assert!(parse_duration("0").is_err());
        assert!(parse_duration("NaN").is_err());
        assert!(parse_duration("5 days").unwrap_err().to_string().contains("unknown unit `days`"));
        assert_eq!(duration(0.25), "0.25 s");
        assert_eq!(duration(40.0), "40 s");
        assert_eq!(duration(720.0), "12 min");
        assert_eq!(duration(12_600.0), "3.5 h");
    }

    fn scatter(count: i64) -> Program {
        use crate::graph::{Graph, Node, ParamValue, Source};
        let mut g = Graph::default();
        let mut stones = Node { kind: "scatter".into(), ..Node::default() };
        stones.params.insert("count".into(), ParamValue::Int(count));
        g.nodes.insert("stones".into(), stones);
        let out = Node {
            kind: "output".into(),
            inputs: [("roughness".into(), Source::node("stones"))].into(),
            ..Node::default()
        };
        g.nodes.insert("out".into(), out);
        crate::compile::compile(&g).expect("a valid graph")
    }

    #[test]
    fn a_node_that_does_more_per_point_is_predicted_to_take_longer() {
        // Scatter draws `count` instances in each of 9 cells: its work grows with the count,
        // while the evaluations the compile limits count do not.
        let (one, eight) = (scatter(1), scatter(8));
        let (a, b) = (estimate(&one, 1024, 1024, false), estimate(&eight, 1024, 1024, false));
        assert!(b.seconds > 6.0 * a.seconds, "{} s against {} s", b.seconds, a.seconds);
        assert_eq!(one.costs.point, eight.costs.point);
        assert_eq!(b.costliest.node, "stones");
    }
}
