//! Reading a parameter's file value against its declaration: from the untyped
//! [`ParamValue`] a file holds to the typed [`ParamVal`] kernels read, or a [`ParamError`]
//! saying what is wrong with it (compile puts it in a diagnostic on the node).

use crate::graph::ParamValue;
use crate::ir::ParamVal;
use crate::node::ParamKind;

/// Why a file value does not fit its parameter's declaration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// Not a number where one is declared.
    #[error("expected a number, found {found}")]
    NotANumber {
        /// What the file holds, described.
        found: String,
    },
    /// NaN or an infinity.
    #[error("{0} is not a finite number")]
    NotFinite(f64),
    /// Not a list where a colour or a vector is declared.
    #[error("expected a list of {len} numbers, found {found}")]
    NotAList {
        /// How many numbers the list should hold.
        len: usize,
        /// What the file holds, described.
        found: String,
    },
    /// A list of the wrong length.
    #[error("expected {expected} numbers, found {found}")]
    WrongLength {
        /// How many numbers the list should hold.
        expected: usize,
        /// How many it holds.
        found: usize,
    },
    /// A number outside the declared range.
    #[error("{value} is out of range [{min}, {max}]")]
    OutOfRange {
        /// The number.
        value: f64,
        /// The declared lower bound (declared as `f32`, printed as such).
        min: f32,
        /// The declared upper bound.
        max: f32,
    },
    /// A fraction where an integer is declared.
    #[error("expected a whole number, found {0}")]
    NotWhole(f64),
    /// Not `true` or `false` for a switch.
    #[error("expected true or false, found {found}")]
    NotABool {
        /// What the file holds, described.
        found: String,
    },
    /// Not a string for a choice.
    #[error("expected one of {options}, found {found}")]
    NotAChoice {
        /// The options, quoted.
        options: String,
        /// What the file holds, described.
        found: String,
    },
    /// A string that names no option.
    #[error("`{name}` is not one of {options}")]
    UnknownOption {
        /// The string.
        name: String,
        /// The options, quoted.
        options: String,
    },
    /// A colour channel outside [0, 1].
    #[error("colour channel {0} is out of range [0, 1]")]
    ColourOutOfRange(f32),
    /// A colour-ramp stop that is not a `[position, colour]` pair.
    #[error("stop {stop}: expected [position, [r, g, b, a]]{}", found_suffix(.found))]
    StopShape {
        /// The stop's index.
        stop: usize,
        /// What the file holds instead, described, when it is not a list at all.
        found: Option<String>,
    },
    /// A colour-ramp stop with a bad position or colour.
    #[error("stop {stop}: {}{error}", if *.position { "position " } else { "" })]
    Stop {
        /// The stop's index.
        stop: usize,
        /// Whether the position (not its number or colour) is out of range.
        position: bool,
        /// What is wrong with it.
        error: Box<ParamError>,
    },
    /// Not a list of stops for a colour ramp.
    #[error("expected a list of stops, found {found}")]
    NotARamp {
        /// What the file holds, described.
        found: String,
    },
    /// A colour ramp without stops.
    #[error("a colour ramp needs at least one stop")]
    EmptyRamp,
    /// Neither a number of texels nor a factor of the output's size.
    #[error(
        "expected a size in texels ({}-{}) or a factor of the output's size (\"x2\", \"x1\", \"x1/2\", \"x1/4\", \"x1/8\", \"x1/16\"), found {found}",
        crate::buffer::MIN_RESOLUTION,
        crate::buffer::MAX_RESOLUTION
    )]
    NotAResolution {
        /// What the file holds, described.
        found: String,
    },
    /// Not a string for a file path or a text.
    #[error("expected a file path in quotes, found {found}")]
    NotAPath {
        /// What the file holds, described.
        found: String,
    },
}

fn found_suffix(found: &Option<String>) -> String {
    found.as_ref().map(|f| format!(", found {f}")).unwrap_or_default()
}

/// Reads a file value against its declaration; `None` gives the default.
pub fn resolve_param(kind: &ParamKind, value: Option<&ParamValue>) -> Result<ParamVal, ParamError> {
    Ok(match kind {
        ParamKind::Float { default, min, max } => match value {
            None => ParamVal::Float(*default),
            Some(v) => {
                let x = number(v)?;
                // Checked as it is kept, an f32: `0.001` in a file is the declared bound
                // `1.0e-3`, though as f64 it lies a little below that f32's value.
                in_range((x as f32) as f64, *min as f64, *max as f64).map_err(|_| out_of_range(x, *min, *max))?;
                ParamVal::Float(x as f32)
            }
        },
        ParamKind::Int { default, min, max } => match value {
            None => ParamVal::Int(*default),
            Some(v) => {
                let x = number(v)?;
                if x.fract() != 0.0 {
                    return Err(ParamError::NotWhole(x));
                }
                in_range(x, *min as f64, *max as f64)?;
                ParamVal::Int(x as i32)
            }
        },
        ParamKind::Bool { default } => match value {
            None => ParamVal::Bool(*default),
            Some(ParamValue::Bool(b)) => ParamVal::Bool(*b),
            Some(v) => return Err(ParamError::NotABool { found: describe(v) }),
        },
        ParamKind::Enum { default, options } => {
            let name = match value {
                None => *default,
                Some(ParamValue::Text(t)) => t.as_str(),
                Some(v) => return Err(ParamError::NotAChoice { options: quoted(options), found: describe(v) }),
            };
            match options.iter().position(|o| *o == name) {
                Some(i) => ParamVal::Enum(i),
                None => return Err(ParamError::UnknownOption { name: name.to_string(), options: quoted(options) }),
            }
        }
        ParamKind::Color { default } => match value {
            None => ParamVal::Color(*default),
            Some(v) => ParamVal::Color(color(numbers(v, &[4, 3])?)?),
        },
        ParamKind::Vec3 { default, min, max } => match value {
            None => ParamVal::Vec3(*default),
            Some(v) => {
                let xs = numbers(v, &[3])?;
                for &x in &xs {
                    in_range(x as f64, *min as f64, *max as f64)?;
                }
                ParamVal::Vec3([xs[0], xs[1], xs[2]])
            }
        },
        ParamKind::Rotation { default } => {
            let degrees = match value {
                None => *default,
                Some(v) => {
                    let xs = numbers(v, &[3])?;
                    for &x in &xs {
                        in_range(x as f64, -360.0, 360.0)?;
                    }
                    [xs[0], xs[1], xs[2]]
                }
            };
            ParamVal::Rotation { degrees, matrix: crate::kernels::euler_matrix(degrees) }
        }
        ParamKind::Ramp { default } => ramp(default, value)?,
        ParamKind::Resolution { default } => match value {
            None => ParamVal::Resolution(*default),
            Some(v) => ParamVal::Resolution(resolution(v)?),
        },
        ParamKind::Path { .. } | ParamKind::Text => match value {
            None => ParamVal::Text(String::new()),
            Some(ParamValue::Text(t)) => ParamVal::Text(t.clone()),
            Some(v) => return Err(ParamError::NotAPath { found: describe(v) }),
        },
    })
}

/// A buffer size: a whole number of texels in range, or a factor of the output's size.
fn resolution(v: &ParamValue) -> Result<crate::buffer::Resolution, ParamError> {
    use crate::buffer::{Resolution, MAX_RESOLUTION, MIN_RESOLUTION};
    if let ParamValue::Text(t) = v {
        return Resolution::parse(t).ok_or_else(|| ParamError::NotAResolution { found: describe(v) });
    }
    let x = number(v).map_err(|_| ParamError::NotAResolution { found: describe(v) })?;
    if x.fract() != 0.0 {
        return Err(ParamError::NotWhole(x));
    }
    in_range(x, MIN_RESOLUTION as f64, MAX_RESOLUTION as f64)?;
    Ok(Resolution::Absolute(x as u32))
}

/// A finite number.
fn number(v: &ParamValue) -> Result<f64, ParamError> {
    let x = v.as_f64().ok_or_else(|| ParamError::NotANumber { found: describe(v) })?;
    if !x.is_finite() {
        return Err(ParamError::NotFinite(x));
    }
    Ok(x)
}

/// A list of finite numbers, of one of the lengths `lens` (the first is what messages say).
fn numbers(v: &ParamValue, lens: &[usize]) -> Result<Vec<f32>, ParamError> {
    let ParamValue::List(items) = v else {
        return Err(ParamError::NotAList { len: lens[0], found: describe(v) });
    };
    if !lens.contains(&items.len()) {
        return Err(ParamError::WrongLength { expected: lens[0], found: items.len() });
    }
    items.iter().map(|i| number(i).map(|x| x as f32)).collect()
}

/// `x` is outside the declared `[min, max]`.
fn out_of_range(value: f64, min: f32, max: f32) -> ParamError {
    ParamError::OutOfRange { value, min, max }
}

/// `x` within `[min, max]`.
fn in_range(x: f64, min: f64, max: f64) -> Result<(), ParamError> {
    if x < min || x > max {
        // The bounds are declared as f32: print them as such (0.001, not 0.0010000000474974513).
        Err(ParamError::OutOfRange { value: x, min: min as f32, max: max as f32 })
    } else {
        Ok(())
    }
}

/// A colour ramp's stops (the declared `default` for `None`), sorted by position.
fn ramp(default: &[(f32, [f32; 4])], value: Option<&ParamValue>) -> Result<ParamVal, ParamError> {
    let mut stops = match value {
        None => default.to_vec(),
        Some(ParamValue::List(items)) => {
            items.iter().enumerate().map(|(k, item)| stop(k, item)).collect::<Result<_, _>>()?
        }
        Some(v) => return Err(ParamError::NotARamp { found: describe(v) }),
    };
    if stops.is_empty() {
        return Err(ParamError::EmptyRamp);
    }
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(ParamVal::Ramp(stops))
}

/// Stop `k` of a colour ramp: `[position, [r, g, b, a]]`.
fn stop(k: usize, item: &ParamValue) -> Result<(f32, [f32; 4]), ParamError> {
    let ParamValue::List(pair) = item else {
        return Err(ParamError::StopShape { stop: k, found: Some(describe(item)) });
    };
    let [pos, col] = pair.as_slice() else {
        return Err(ParamError::StopShape { stop: k, found: None });
    };
    let at = |position: bool| move |e| ParamError::Stop { stop: k, position, error: Box::new(e) };
    let pos = number(pos).map_err(at(false))?;
    in_range(pos, 0.0, 1.0).map_err(at(true))?;
    let col = numbers(col, &[4, 3]).and_then(color).map_err(at(false))?;
    Ok((pos as f32, col))
}

fn color(xs: Vec<f32>) -> Result<[f32; 4], ParamError> {
    if let Some(x) = xs.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(ParamError::ColourOutOfRange(*x));
    }
    Ok([xs[0], xs[1], xs[2], xs.get(3).copied().unwrap_or(1.0)])
}

fn quoted(options: &[&str]) -> String {
    options.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", ")
}

fn describe(v: &ParamValue) -> String {
    match v {
        ParamValue::Int(i) => format!("the integer {i}"),
        ParamValue::Float(f) => format!("the number {f}"),
        ParamValue::Bool(b) => format!("`{b}`"),
        ParamValue::Text(t) => format!("the string \"{t}\""),
        ParamValue::List(l) => format!("a list of {} items", l.len()),
    }
}
