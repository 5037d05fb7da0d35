//! Undo and redo by whole-graph snapshots (LESSONS.md: PyFlow and ComfyUI moved to
//! snapshots; a command pattern drifts from the model).
//!
//! An edit is recorded once the graph has changed and the user is no longer interacting
//! (no pointer button held), so a slider drag or a node move is one step, not hundreds.

use crate::graph::Graph;

/// The undo and redo stacks around the last committed state.
#[derive(Debug, Clone)]
pub struct History {
    committed: Graph,
    undo: Vec<Graph>,
    redo: Vec<Graph>,
}

/// How many steps are kept.
pub const MAX_STEPS: usize = 500;

impl History {
    /// A history whose first state is `graph`.
    pub fn new(graph: &Graph) -> History {
        History { committed: graph.clone(), undo: Vec::new(), redo: Vec::new() }
    }

    /// Called once per frame with the current graph: commits a step when the graph
    /// differs from the last committed state and no interaction is in progress.
    pub fn update(&mut self, graph: &Graph, interacting: bool) {
        if interacting || *graph == self.committed {
            return;
        }
        self.undo.push(std::mem::replace(&mut self.committed, graph.clone()));
        if self.undo.len() > MAX_STEPS {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// The state before the last step, if any (`graph` is the current one, which may hold
    /// an edit not committed yet: it becomes redoable).
    pub fn undo(&mut self, graph: &Graph) -> Option<Graph> {
        self.update(graph, false);
        let previous = self.undo.pop()?;
        self.redo.push(std::mem::replace(&mut self.committed, previous.clone()));
        Some(previous)
    }

    /// The state the last undo left, if any.
    pub fn redo(&mut self) -> Option<Graph> {
        let next = self.redo.pop()?;
        self.undo.push(std::mem::replace(&mut self.committed, next.clone()));
        Some(next)
    }

    /// Whether `graph` is the last committed state.
    pub fn is_current(&self, graph: &Graph) -> bool {
        self.committed == *graph
    }

    /// Takes `graph` as the current state without a step: a change that is not an edit
    /// (the previews' settings written into the layout as the file is saved).
    pub fn amend(&mut self, graph: &Graph) {
        self.committed = graph.clone();
    }

    /// Forgets every step: a new or freshly opened document.
    pub fn reset(&mut self, graph: &Graph) {
        *self = History::new(graph);
    }

    /// Number of steps that can be undone.
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    /// Number of steps that can be redone.
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }
}
