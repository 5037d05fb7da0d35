//! Diagnostics: what is wrong with a graph, by node. Every check that judges user data
//! (compiling, flattening subgraphs, buffer inputs read from files, costs) reports in
//! these; the editor and the command line show them.

use crate::graph::NodeId;
use std::fmt;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The graph still evaluates; something is probably not what the author meant.
    Warning,
    /// The graph cannot be evaluated.
    Error,
}

/// One problem found in a graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// The node it is about, or `None` for the graph as a whole.
    pub node: Option<NodeId>,
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, naming the parameter or port.
    pub message: String,
}

impl Severity {
    /// `error` or `warning`, as messages begin.
    pub fn name(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let level = self.severity.name();
        match &self.node {
            Some(n) => write!(f, "{level}: node `{n}`: {}", self.message),
            None => write!(f, "{level}: {}", self.message),
        }
    }
}

impl Diagnostic {
    /// An error on node `node`.
    pub fn error(node: &str, message: impl Into<String>) -> Diagnostic {
        Diagnostic { node: Some(node.to_string()), severity: Severity::Error, message: message.into() }
    }

    /// A warning on node `node`.
    pub fn warning(node: &str, message: impl Into<String>) -> Diagnostic {
        Diagnostic { node: Some(node.to_string()), severity: Severity::Warning, message: message.into() }
    }
}
