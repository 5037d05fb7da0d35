//! The CPU evaluator: runs a [`Program`] over a [`Batch`] of contexts.
//!
//! Within one batch every node is computed at most once (value inputs are shared). A field
//! input is different: the consumer asks for its upstream subgraph at new points through
//! [`Eval::sample`], which evaluates that subgraph afresh on the transformed batch.

use crate::ir::{output_bit, Binding, CompiledNode, ParamVal, Program};
use crate::node::Sampling;
use crate::value::{Batch, Value, ValueType};
use std::borrow::Cow;

impl Program {
    /// Every output of node `node` over `batch`.
    ///
    /// Iterative, not recursive, so that a long chain of nodes cannot overflow the stack:
    /// wires always go from a lower index to a higher one, so one backward sweep marks the
    /// value-input ancestors of `node` and one forward sweep computes them.
    pub fn eval_node(&self, node: usize, batch: &Batch) -> Vec<Value> {
        let plan = Plan::new(self, &[node], true);
        let mut memo = Vec::new();
        plan.run(self, batch, &mut memo);
        memo[node].take().expect("the requested node is computed")
    }

    /// The Output node's channels over `batch`, in its declaration order.
    pub fn eval_output(&self, batch: &Batch) -> Vec<Value> {
        self.eval_node(self.output, batch)
    }

    /// Only the Output node's inputs `which` (indices in its declaration order: 0 base
    /// colour, 1 height, ...) over `batch`, the same values as [`Program::eval_output`]
    /// gives for them, without evaluating what the other channels need (a bake of the
    /// height computes no colour). [`OutputEval`] does the same batch after batch.
    pub fn eval_output_inputs(&self, batch: &Batch, which: &[usize]) -> Vec<Value> {
        let mut eval = OutputEval::new(self, which);
        eval.run(batch);
        (0..which.len()).map(|k| eval.input(k).clone()).collect()
    }

    /// Runs node `node`'s kernel for the outputs `wanted` (a bit per output, as in
    /// [`Program::read_outputs`]); its value inputs are already in `memo`. `spare` holds
    /// the node's outputs of an earlier batch, whose buffers it reuses.
    fn compute(
        &self,
        node: usize,
        wanted: u64,
        batch: &Batch,
        memo: &[Option<Vec<Value>>],
        spare: Vec<Value>,
    ) -> Vec<Value> {
        let compiled = &self.nodes[node];
        let mut inputs = Vec::with_capacity(compiled.inputs.len());
        for (i, binding) in compiled.inputs.iter().enumerate() {
            let ty = compiled.input_types[i];
            let value = match binding {
                _ if compiled.def.inputs[i].sampling.is_field() => None,
                Binding::Wire { node: src, output } => {
                    let v = &memo[*src].as_ref().expect("ancestors are computed first")[*output];
                    Some(if v.ty() == ty { Cow::Borrowed(v) } else { Cow::Owned(v.convert(ty)) })
                }
                Binding::Constant(lane) => Some(Cow::Owned(Value::splat(ty, batch.len(), lane))),
                Binding::Builtin => None,
            };
            inputs.push(value);
        }
        let outputs = vec![None; compiled.output_types.len()];
        let params = Params::of(self, compiled);
        let spare = spare.into_iter().map(Some).collect();
        let mut call =
            Eval { params, program: self, index: node, node: compiled, batch, inputs, outputs, wanted, spare };
        (compiled.def.eval)(&mut call);
        // A kernel that never touched a wanted output leaves it zero; one nobody reads
        // has no lanes.
        let Eval { outputs, .. } = call;
        outputs
            .into_iter()
            .zip(&compiled.output_types)
            .enumerate()
            .map(|(k, (v, &t))| {
                v.unwrap_or_else(|| Value::zeros(t, if wanted & output_bit(k) != 0 { batch.len() } else { 0 }))
            })
            .collect()
    }
}

/// Which nodes an evaluation computes, in order, and which of their outputs.
struct Plan {
    /// Node indices, ascending (inputs before the nodes that read them).
    nodes: Vec<usize>,
    /// The outputs each of `nodes` computes ([`Program::read_outputs`] bits).
    wanted: Vec<u64>,
    /// One past the largest index.
    len: usize,
}

impl Plan {
    /// The plan for `roots` and every node they read by value. Every output of a root is
    /// computed when `whole_roots`; otherwise, as for the other nodes, only the outputs a
    /// wire reads (the others have no lanes).
    fn new(program: &Program, roots: &[usize], whole_roots: bool) -> Plan {
        let len = roots.iter().copied().max().map_or(0, |m| m + 1);
        let mut needed = vec![false; len];
        for &r in roots {
            needed[r] = true;
        }
        for i in (0..len).rev() {
            if !needed[i] {
                continue;
            }
            let compiled = &program.nodes[i];
            for (k, binding) in compiled.inputs.iter().enumerate() {
                if let Binding::Wire { node: src, .. } = binding {
                    if compiled.def.inputs[k].sampling == Sampling::Value {
                        needed[*src] = true;
                    }
                }
            }
        }
        let nodes: Vec<usize> = (0..len).filter(|&i| needed[i]).collect();
        let wanted = nodes
            .iter()
            .map(|&i| if whole_roots && roots.contains(&i) { u64::MAX } else { program.read_outputs[i] })
            .collect();
        Plan { nodes, wanted, len }
    }

    /// Computes the plan's nodes over `batch` into `memo` (`None` for the nodes it does not
    /// need), each once, reusing the buffers of what `memo` held.
    fn run(&self, program: &Program, batch: &Batch, memo: &mut Vec<Option<Vec<Value>>>) {
        memo.resize_with(self.len, || None);
        for (&i, &wanted) in self.nodes.iter().zip(&self.wanted) {
            let spare = memo[i].take().unwrap_or_default();
            memo[i] = Some(program.compute(i, wanted, batch, memo, spare));
        }
    }
}

/// Some of the Output node's inputs evaluated batch after batch (a bake's band): what
/// [`Program::eval_output_inputs`] gives, with the plan made once and the buffers of one
/// batch reused by the next.
pub struct OutputEval<'p> {
    program: &'p Program,
    which: Vec<usize>,
    plan: Plan,
    memo: Vec<Option<Vec<Value>>>,
    /// Per input of `which`: its value when it is not a wired value of its very type.
    own: Vec<Option<Value>>,
}

impl<'p> OutputEval<'p> {
    /// An evaluation of the Output node's inputs `which` (indices in its declaration
    /// order: 0 base colour, 1 height, ...).
    pub fn new(program: &'p Program, which: &[usize]) -> OutputEval<'p> {
        let out = &program.nodes[program.output];
        let roots: Vec<usize> = which
            .iter()
            .filter_map(|&k| match out.inputs[k] {
                Binding::Wire { node, .. } => Some(node),
                _ => None,
            })
            .collect();
        let plan = Plan::new(program, &roots, false);
        OutputEval { program, which: which.to_vec(), plan, memo: Vec::new(), own: vec![None; which.len()] }
    }

    /// Evaluates the inputs over `batch`; read them with [`OutputEval::input`].
    pub fn run(&mut self, batch: &Batch) {
        self.plan.run(self.program, batch, &mut self.memo);
        let out = &self.program.nodes[self.program.output];
        for (own, &k) in self.own.iter_mut().zip(&self.which) {
            let ty = out.input_types[k];
            *own = match &out.inputs[k] {
                Binding::Wire { node, output } => {
                    let v = &self.memo[*node].as_ref().expect("wired inputs are computed")[*output];
                    (v.ty() != ty).then(|| v.convert(ty))
                }
                Binding::Constant(lane) => Some(Value::splat(ty, batch.len(), lane)),
                Binding::Builtin => Some(Value::zeros(ty, batch.len())),
            };
        }
    }

    /// The `k`-th input asked for (in `which`'s order), as of the last [`OutputEval::run`].
    pub fn input(&self, k: usize) -> &Value {
        if let Some(v) = &self.own[k] {
            return v;
        }
        let out = &self.program.nodes[self.program.output];
        match &out.inputs[self.which[k]] {
            Binding::Wire { node, output } => &self.memo[*node].as_ref().expect("computed by run")[*output],
            _ => unreachable!("unwired inputs have their own value"),
        }
    }
}

/// One output of one node evaluated batch after batch (a buffer node's raster of an
/// input): the node computes that output alone, the plan is made once and each batch
/// reuses the buffers of the one before.
pub struct NodeOutputEval<'p> {
    program: &'p Program,
    node: usize,
    output: usize,
    plan: Plan,
    memo: Vec<Option<Vec<Value>>>,
}

impl<'p> NodeOutputEval<'p> {
    /// An evaluation of node `node`'s output `output`.
    pub fn new(program: &'p Program, node: usize, output: usize) -> NodeOutputEval<'p> {
        let mut plan = Plan::new(program, &[node], false);
        if let Some(k) = plan.nodes.iter().position(|&i| i == node) {
            plan.wanted[k] = crate::ir::output_bit(output);
        }
        NodeOutputEval { program, node, output, plan, memo: Vec::new() }
    }

    /// The output over `batch` (what [`Program::eval_node`] gives for it).
    pub fn run(&mut self, batch: &Batch) -> &Value {
        self.plan.run(self.program, batch, &mut self.memo);
        &self.memo[self.node].as_ref().expect("the requested node is computed")[self.output]
    }
}

/// A node's parameters by name, typed by their declarations, with the program's seed
/// offset: what both a point kernel ([`Eval`]) and a buffer computation
/// ([`crate::buffer::BufferJob`]) read (both dereference to it).
#[derive(Clone, Copy)]
pub struct Params<'a> {
    node: &'a CompiledNode,
    seed_offset: u32,
}

impl<'a> Params<'a> {
    /// The parameters of `node` in `program`.
    pub fn of(program: &Program, node: &'a CompiledNode) -> Params<'a> {
        Params { node, seed_offset: program.seed_offset }
    }

    fn param(&self, name: &str) -> &'a ParamVal {
        let node: &'a CompiledNode = self.node;
        node.param(name).unwrap_or_else(|| panic!("node `{}` declares no parameter `{name}`", node.def.id))
    }

    /// A float parameter.
    pub fn float(&self, name: &str) -> f32 {
        match self.param(name) {
            ParamVal::Float(f) => *f,
            other => panic!("parameter `{name}` is {other:?}, not a float"),
        }
    }

    /// An integer parameter.
    pub fn int(&self, name: &str) -> i32 {
        match self.param(name) {
            ParamVal::Int(i) => *i,
            other => panic!("parameter `{name}` is {other:?}, not an integer"),
        }
    }

    /// A `seed` parameter, with the program's seed offset added.
    pub fn seed(&self, name: &str) -> u32 {
        (self.int(name) as u32).wrapping_add(self.seed_offset)
    }

    /// A bool parameter.
    pub fn flag(&self, name: &str) -> bool {
        match self.param(name) {
            ParamVal::Bool(b) => *b,
            other => panic!("parameter `{name}` is {other:?}, not a bool"),
        }
    }

    /// The index of the chosen option of an enum parameter, in its declaration's order
    /// (resolved from its name once, by `compile`).
    pub fn choice(&self, name: &str) -> usize {
        match self.param(name) {
            ParamVal::Enum(i) => *i,
            other => panic!("parameter `{name}` is {other:?}, not an enum"),
        }
    }

    /// The chosen option of an enum parameter as its Rust enum.
    pub fn option<T: crate::node::Options>(&self, name: &str) -> T {
        T::ALL[self.choice(name)]
    }

    /// A colour parameter.
    pub fn color(&self, name: &str) -> [f32; 4] {
        match self.param(name) {
            ParamVal::Color(c) => *c,
            other => panic!("parameter `{name}` is {other:?}, not a colour"),
        }
    }

    /// A vector parameter.
    pub fn vec3(&self, name: &str) -> [f32; 3] {
        match self.param(name) {
            ParamVal::Vec3(v) => *v,
            other => panic!("parameter `{name}` is {other:?}, not a vector"),
        }
    }

    /// A rotation parameter's matrix (built once, by `compile`).
    pub fn rotation(&self, name: &str) -> glam::Mat3 {
        match self.param(name) {
            ParamVal::Rotation { matrix, .. } => *matrix,
            other => panic!("parameter `{name}` is {other:?}, not a rotation"),
        }
    }

    /// A colour-ramp parameter's stops, sorted by position.
    pub fn ramp(&self, name: &str) -> &'a [(f32, [f32; 4])] {
        match self.param(name) {
            ParamVal::Ramp(r) => r,
            other => panic!("parameter `{name}` is {other:?}, not a ramp"),
        }
    }

    /// A path parameter as written.
    pub fn text(&self, name: &str) -> &'a str {
        match self.param(name) {
            ParamVal::Text(t) => t,
            other => panic!("parameter `{name}` is {other:?}, not a path"),
        }
    }
}

/// One node's evaluation over one batch: what a node kernel reads and writes. Its
/// parameters are read through [`Params`] (`call.float("scale")`).
pub struct Eval<'a> {
    params: Params<'a>,
    program: &'a Program,
    index: usize,
    node: &'a CompiledNode,
    batch: &'a Batch,
    /// Borrowed from the upstream node's outputs where no conversion is needed.
    inputs: Vec<Option<Cow<'a, Value>>>,
    /// Created on first write, so that kernels which `set_out` a whole value allocate once.
    outputs: Vec<Option<Value>>,
    /// The outputs anybody reads, a bit each ([`Program::read_outputs`]).
    wanted: u64,
    /// This node's outputs of an earlier batch, whose buffers `out` reuses.
    spare: Vec<Option<Value>>,
}

impl<'a> std::ops::Deref for Eval<'a> {
    type Target = Params<'a>;

    fn deref(&self) -> &Params<'a> {
        &self.params
    }
}

impl<'a> Eval<'a> {
    /// The contexts being evaluated.
    pub fn batch(&self) -> &'a Batch {
        self.batch
    }

    /// Number of lanes.
    pub fn len(&self) -> usize {
        self.batch.len()
    }

    /// Whether there are no lanes.
    pub fn is_empty(&self) -> bool {
        self.batch.is_empty()
    }

    /// This buffer node's image, once computed (see [`crate::buffer`]).
    pub fn buffer_image(&self) -> Option<&'a crate::buffer::BufferImage> {
        self.program.buffers.get(self.index)?.as_deref()
    }

    fn input_index(&self, name: &str) -> usize {
        self.node
            .def
            .input_index(name)
            .unwrap_or_else(|| panic!("node `{}` declares no input `{name}`", self.node.def.id))
    }

    /// Whether a wire feeds input `name`.
    pub fn is_connected(&self, name: &str) -> bool {
        matches!(self.node.inputs[self.input_index(name)], Binding::Wire { .. })
    }

    /// The resolved type of input `name`.
    pub fn input_type(&self, name: &str) -> ValueType {
        self.node.input_types[self.input_index(name)]
    }

    /// A value input at this batch's contexts, converted to the input's type.
    pub fn input(&self, name: &str) -> &Value {
        self.inputs[self.input_index(name)]
            .as_ref()
            .unwrap_or_else(|| panic!("input `{name}` is a field or builtin: use `sample`"))
    }

    /// A value input moved out of the call (each input can be taken once), so a kernel
    /// can read it while writing outputs.
    pub fn take(&mut self, name: &str) -> Value {
        let i = self.input_index(name);
        self.inputs[i]
            .take()
            .unwrap_or_else(|| panic!("input `{name}` is a field, builtin or already taken"))
            .into_owned()
    }

    /// A field input re-sampled at `batch` (an unconnected one gives its default).
    pub fn sample(&self, name: &str, batch: &Batch) -> Value {
        let i = self.input_index(name);
        let ty = self.node.input_types[i];
        match &self.node.inputs[i] {
            Binding::Wire { node, output } => {
                let mut outs = self.program.eval_node(*node, batch);
                outs.swap_remove(*output).convert(ty)
            }
            Binding::Constant(lane) => Value::splat(ty, batch.len(), lane),
            Binding::Builtin => Value::zeros(ty, batch.len()),
        }
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.node.output_types.len()
    }

    /// The type output `i` must be written as.
    pub fn output_type(&self, i: usize) -> ValueType {
        self.node.output_types[i]
    }

    /// Whether anybody reads output `i` this time: a kernel may leave the others unwritten
    /// (they then have no lanes) and skip computing them. Every output is wanted when the
    /// node itself is evaluated ([`Program::eval_node`]: thumbnails, the `sample` command).
    pub fn wants(&self, i: usize) -> bool {
        self.wanted & output_bit(i) != 0
    }

    /// Output `i` to write (zero until written).
    pub fn out(&mut self, i: usize) -> &mut Value {
        self.out_with(i, true)
    }

    /// Output `i` for a kernel that writes every lane of it: unlike [`Eval::out`], a buffer
    /// reused from an earlier batch is not zeroed first, so its lanes hold that batch's
    /// values until written. Skipping the zeroing saves a pass over the buffer per batch.
    pub fn out_to_fill(&mut self, i: usize) -> &mut Value {
        self.out_with(i, false)
    }

    fn out_with(&mut self, i: usize, zeroed: bool) -> &mut Value {
        let (ty, len) = (self.node.output_types[i], self.batch.len());
        let spare = &mut self.spare;
        self.outputs[i].get_or_insert_with(|| {
            match spare.get_mut(i).and_then(Option::take).filter(|v| v.ty() == ty && v.len() == len) {
                Some(mut v) => {
                    if zeroed {
                        v.clear();
                    }
                    v
                }
                None => Value::zeros(ty, len),
            }
        })
    }

    /// Replaces output `i` with `v` (which must have the output's type).
    pub fn set_out(&mut self, i: usize, v: Value) {
        debug_assert_eq!(v.ty(), self.node.output_types[i]);
        self.outputs[i] = Some(v);
    }
}
