//! Parameter values set from outside the file (`patina bake --set NODE.PARAM=VALUE`),
//! applied before and after flattening.

use crate::diagnostic::{Diagnostic, Severity};
use crate::graph::{is_valid_id, Graph, ParamValue};

/// A parameter value set from outside the file: `node.param=value`, where `node` may be a
/// path into a subgraph instance (`wall/bricks`) and `param` an instance's exposed
/// parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The node (a path through instances).
    pub node: String,
    /// The parameter.
    pub param: String,
    /// The value, as a file would hold it.
    pub value: ParamValue,
}

impl std::str::FromStr for Override {
    type Err = String;

    /// `NODE.PARAM=VALUE`; the value is written as in a graph file (`12`, `0.5`, `[1, 0, 0, 1]`,
    /// `"quintic"`), a bare word being taken as text (`quintic`).
    fn from_str(s: &str) -> Result<Override, String> {
        let (target, value) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NODE.PARAM=VALUE"))?;
        let (node, param) = target
            .rsplit_once('.')
            .ok_or_else(|| format!("`{target}` is not NODE.PARAM (a node, a dot, a parameter)"))?;
        if !node.split('/').all(is_valid_id) || !is_valid_id(param) {
            return Err(format!("`{target}` is not NODE.PARAM: ids are letters, digits, `_` and `-`"));
        }
        let value = value.trim();
        let parsed = ron::from_str::<ParamValue>(value)
            .or_else(|_| if is_valid_id(value) { Ok(ParamValue::Text(value.to_string())) } else { Err(()) })
            .map_err(|_| format!("`{value}` is not a value: write a number, true or false, a list [..] or a word"))?;
        Ok(Override { node: node.to_string(), param: param.to_string(), value: parsed })
    }
}

impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}={}", self.node, self.param, self.value)
    }
}

/// Applies `overrides` to `graph`'s own nodes (an instance's exposed parameters too),
/// leaving those inside instances (paths with `/`) for [`apply_inner_overrides`].
pub fn apply_overrides(graph: &mut Graph, overrides: &[Override]) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for o in overrides.iter().filter(|o| !o.node.contains('/')) {
        match graph.nodes.get_mut(&o.node) {
            Some(n) => {
                n.params.insert(o.param.clone(), o.value.clone());
            }
            None => diags.push(Diagnostic {
                node: None,
                severity: Severity::Error,
                message: format!("--set {o}: there is no node `{}`", o.node),
            }),
        }
    }
    diags
}

/// Applies the overrides that reach inside instances to the flattened graph.
pub fn apply_inner_overrides(flat: &mut Graph, overrides: &[Override]) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for o in overrides.iter().filter(|o| o.node.contains('/')) {
        match flat.nodes.get_mut(&o.node) {
            Some(n) => {
                n.params.insert(o.param.clone(), o.value.clone());
            }
            None => diags.push(Diagnostic {
                node: None,
                severity: Severity::Error,
                message: format!(
                    "--set {o}: there is no node `{}` (inside an instance, name a node of its graph; \
                     an instance's exposed parameters are set on the instance itself)",
                    o.node
                ),
            }),
        }
    }
    diags
}
