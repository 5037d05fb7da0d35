//! Parameter presets: named sets of values for a graph's exposed parameters (a file's
//! `presets` section), checked against what the graph exposes and applied to an instance
//! (the inspector) or to the graph itself (`patina bake --values NAME`).

use super::Interface;
use crate::graph::{Graph, Node, ParamValue, Preset};

/// Why a preset cannot be applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PresetError {
    /// No preset of that name.
    #[error("there is no preset `{name}`: {}", known_presets(.known))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The presets the graph has.
        known: Vec<String>,
    },
    /// A preset sets a parameter the graph does not expose.
    #[error("preset `{preset}` sets `{param}`, which the graph does not expose (it exposes {known})")]
    NotExposed {
        /// The preset.
        preset: String,
        /// The parameter it names.
        param: String,
        /// What the graph exposes, comma-separated.
        known: String,
    },
    /// A preset's value lies outside the exposed parameter's range.
    #[error("preset `{preset}`, parameter `{param}`: {message}")]
    Range {
        /// The preset.
        preset: String,
        /// The parameter.
        param: String,
        /// What is wrong.
        message: String,
    },
}

fn known_presets(known: &[String]) -> String {
    if known.is_empty() {
        "the graph has none".into()
    } else {
        format!("the graph has {}", known.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", "))
    }
}

/// Preset `name` of `graph`, checked: every value names an exposed parameter and lies in
/// its range (a value of the wrong kind is reported where it lands, by compiling).
pub fn preset<'g>(graph: &'g Graph, name: &str) -> Result<&'g Preset, PresetError> {
    let values = graph.presets.get(name).ok_or_else(|| PresetError::Unknown {
        name: name.to_string(),
        known: graph.presets.keys().cloned().collect(),
    })?;
    for (param, value) in values {
        let Some(exposed) = graph.params.get(param) else {
            let known: Vec<&str> = graph.params.keys().map(String::as_str).collect();
            return Err(PresetError::NotExposed {
                preset: name.to_string(),
                param: param.clone(),
                known: super::list(&known),
            });
        };
        super::check_range(exposed, value).map_err(|message| PresetError::Range {
            preset: name.to_string(),
            param: param.clone(),
            message,
        })?;
    }
    Ok(values)
}

/// Writes preset `name`'s values into the parameters `graph`'s exposed parameters bind:
/// the graph as an instance setting them would make it.
pub fn apply_preset(graph: &mut Graph, name: &str) -> Result<(), PresetError> {
    let values = preset(graph, name)?.clone();
    for (param, value) in values {
        let targets = graph.params.get(&param).map(|e| e.bind.clone()).unwrap_or_default();
        for target in targets {
            // A broken binding is reported by compiling, as for an instance.
            let Some((n, p)) = target.split_once('.') else { continue };
            if let Some(node) = graph.nodes.get_mut(n) {
                node.params.insert(p.to_string(), value.clone());
            }
        }
    }
    Ok(())
}

/// Sets preset `name` on `instance`, whose graph's interface is `face`: its values replace
/// the instance's, the exposed parameters it leaves out go back to their defaults, and the
/// seed stays. `false` when the graph has no usable preset of that name.
pub fn set_instance_preset(instance: &mut Node, face: &Interface, name: &str) -> bool {
    let Some(values) = face.presets.get(name) else { return false };
    instance.params.retain(|k, _| !is_exposed(face, k));
    instance.params.extend(values.iter().map(|(k, v)| (k.clone(), v.clone())));
    true
}

/// The preset `instance`'s values match, if one does: every value the preset sets is the
/// instance's, and the instance sets nothing else the graph exposes.
pub fn current_preset<'f>(instance: &Node, face: &'f Interface) -> Option<&'f str> {
    let set = |k: &str| instance.params.get(k);
    face.presets.iter().find_map(|(name, values)| {
        let same = values.iter().all(|(k, v)| set(k).is_some_and(|x| same_value(x, v)))
            && instance.params.keys().all(|k| values.contains_key(k) || !is_exposed(face, k));
        same.then_some(name.as_str())
    })
}

fn is_exposed(face: &Interface, name: &str) -> bool {
    name != super::SEED && face.params.iter().any(|p| p.name == name)
}

/// Whether two file values are the same value (`8` and `8.0` are).
fn same_value(a: &ParamValue, b: &ParamValue) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}
