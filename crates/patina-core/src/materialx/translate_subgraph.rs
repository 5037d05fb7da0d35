//! Subgraph instances as nodes of their own. Where everything an instance's graph computes
//! translates, the graph becomes a `nodedef` (inputs: the input ports and the exposed
//! parameters its nodes read; outputs: its output ports) implemented by a nodegraph,
//! written once, and each instance a node of that definition with its own values and
//! wires: the material keeps the graph's structure, and a MaterialX tool edits an
//! instance as Patina's inspector does. Instances inside instances become definitions
//! used by definitions.
//!
//! In hybrid mode, what the graph holds that has no counterpart is baked per instance, and
//! the definition reads it through inputs of its own (`image0` and its scale and offset),
//! which each instance sets to its own image. An instance re-sampled by a transform or a
//! warp, or (in procedural mode) whose graph holds a node without a counterpart, is
//! translated node by node instead, as if it were not one.

use super::{mx_type, valid_name, values, Attr, NoCounterpart, Operand, Writer};
use crate::graph::ParamValue;
use crate::ir::{Binding, Instance, ParamVal};
use crate::value::ValueType;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// What the writer of a definition knows of the instance it writes.
pub(super) struct Body {
    /// The ids of the instance's nodes start so (`wall/`).
    prefix: String,
    /// Its input ports' `graph_input*` nodes: node index -> port name.
    ports: BTreeMap<usize, String>,
    /// What outside the instance each port passes on (wires resolve through ports):
    /// node output -> port name.
    sources: BTreeMap<(usize, usize), String>,
    /// The ports the definition reads, and their types.
    used: BTreeMap<String, ValueType>,
}

impl Body {
    fn new(program: &crate::ir::Program, instance: &Instance, path: &str) -> Body {
        let (mut ports, mut sources) = (BTreeMap::new(), BTreeMap::new());
        for (port, id) in &instance.inputs {
            let Some(&g) = program.index.get(id) else { continue };
            ports.insert(g, port.clone());
            if let Some(Binding::Wire { node, output }) = program.nodes[g].inputs.first() {
                sources.entry((*node, *output)).or_insert_with(|| port.clone());
            }
        }
        Body { prefix: format!("{path}/"), ports, sources, used: BTreeMap::new() }
    }
}

/// A definition's input: name, MaterialX type, default (as written) and doc.
type Input = (String, &'static str, String, String);

impl<'a> Writer<'a> {
    /// In a definition, output `o` of node `n` when it lies outside the instance: the port
    /// it comes through, or an error for what no port passes on. `None` for the
    /// instance's own nodes, and outside definitions.
    pub(super) fn outside(&mut self, n: usize, o: usize) -> Result<Option<Operand>, NoCounterpart> {
        let Some(body) = &self.body else { return Ok(None) };
        let node = &self.program.nodes[n];
        let (port, ty) = if let Some(port) = body.ports.get(&n) {
            (port.clone(), node.output_types[0])
        } else if let Some(port) = body.sources.get(&(n, o)) {
            (port.clone(), node.output_types[o])
        } else if node.id.starts_with(&body.prefix) {
            return Ok(None);
        } else {
            return Err(NoCounterpart { node: node.id.clone(), kind: node.def.id });
        };
        if let Some(body) = &mut self.body {
            body.used.insert(port.clone(), ty);
        }
        Ok(Some(Operand::Node(self.interface_constant(&valid_name(&port), mx_type(ty)), ty)))
    }

    /// Output `o` of node `n` as an output of the instance holding it, written as a node
    /// of its own definition; `None` where `n` is in no instance (directly under this
    /// writer), the point is moved, or the instance has no definition.
    pub(super) fn instance_output(&mut self, n: usize, o: usize) -> Option<Operand> {
        if self.point != 0 {
            return None;
        }
        let prefix = self.body.as_ref().map_or("", |b| b.prefix.as_str());
        let (first, _) = self.program.nodes[n].id.strip_prefix(prefix)?.split_once('/')?;
        let path = format!("{prefix}{first}");
        let instance = self.program.subgraphs.get(&path)?;
        let port = instance.outputs.iter().position(|(_, id)| {
            self.program.index.get(id).is_some_and(|&g| {
                g == n || self.program.nodes[g].inputs.first() == Some(&Binding::Wire { node: n, output: o })
            })
        })?;
        if !self.instances.contains_key(&path) {
            let made = self.define(&path);
            self.instances.insert(path.clone(), made);
        }
        self.instances[&path].as_ref().map(|outputs| outputs[port].clone())
    }

    /// Instance `path` as a node of its definition (written first if new): its outputs'
    /// operands, or `None` where its graph does not translate whole.
    fn define(&mut self, path: &str) -> Option<Vec<Operand>> {
        let program: &'a crate::ir::Program = self.program;
        let instance = &program.subgraphs[path];
        let mut body = Writer::new(program, self.mode, self.stem, &instance.params, &format!("{path}/"));
        body.body = Some(Body::new(program, instance, path));
        body.out.defined = self.out.defined.clone();
        let mut outputs = Vec::new();
        for (port, id) in &instance.outputs {
            let g = *program.index.get(id)?;
            let ty = program.nodes[g].output_types[0];
            let v = body.input(g, 0).ok()?;
            let v = body.convert(v, ty);
            outputs.push((valid_name(port), body.named(v), ty));
        }
        let inputs = self.definition_inputs(instance, &body)?;
        for output in &mut outputs {
            if inputs.iter().any(|i| i.0 == output.0) {
                output.0.push_str("_out");
            }
        }
        let mut names: Vec<&str> =
            inputs.iter().map(|i| i.0.as_str()).chain(outputs.iter().map(|o| o.0.as_str())).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) {
            // Two ports or parameters one MaterialX name stands for (`a-b`, `a_b`).
            return None;
        }
        let signature = format!("{inputs:?} {outputs:?}\n{}", body.out.xml);
        self.out.definitions.push_str(&body.out.definitions);
        self.out.defined = std::mem::take(&mut body.out.defined);
        let known = self.out.defined.iter().find(|(_, s)| *s == signature).map(|(c, _)| c.clone());
        let category = match known {
            Some(category) => category,
            None => self.write_definition(instance, &inputs, &outputs, &body.out.xml, signature),
        };
        self.instance_node(path, instance, &category, &inputs, &body, &outputs)
    }

    /// The inputs of `instance`'s definition as `body` wrote it: the ports it reads (their
    /// defaults the graph's), then the exposed parameters (defaults the graph's where it
    /// gives one as a number, else this instance's value).
    fn definition_inputs(&self, instance: &Instance, body: &Writer) -> Option<Vec<Input>> {
        let used = &body.body.as_ref()?.used;
        let mut inputs = Vec::new();
        for (port, id) in &instance.inputs {
            let Some(ty) = used.get(port) else { continue };
            let node = &self.program.nodes[*self.program.index.get(id)?];
            let default = match node.param("default") {
                Some(ParamVal::Float(f)) => values(&[*f]),
                Some(ParamVal::Color(c)) => values(c),
                Some(ParamVal::Vec3(v)) => values(v),
                _ => values(&vec![0.0; ty.channels()]),
            };
            let doc = match node.param("doc") {
                Some(ParamVal::Text(t)) => t.clone(),
                _ => String::new(),
            };
            inputs.push((valid_name(port), mx_type(*ty), default, doc));
        }
        for i in &body.out.interface {
            let graph_default = instance.params.iter().find(|(k, _)| valid_name(k) == i.name).and_then(|(_, e)| {
                let written = numbers(e.default.as_ref()?)?;
                (written.len() == i.value.split(',').count()).then(|| values(&written))
            });
            inputs.push((i.name.clone(), i.ty, graph_default.unwrap_or_else(|| i.value.clone()), i.doc.clone()));
        }
        for (j, image) in body.out.images.iter().enumerate() {
            let node = &self.program.nodes[image.node];
            let id = node.id.strip_prefix(&body.body.as_ref()?.prefix).unwrap_or(&node.id);
            let doc = format!("The image Patina baked of node `{id}`'s `{}`.", node.def.outputs[image.output].name);
            inputs.push((format!("image{j}"), "filename", String::new(), doc));
            inputs.push((format!("image{j}_scale"), "float", "1.0".into(), "Its values' span.".into()));
            inputs.push((format!("image{j}_offset"), "float", "0.0".into(), "Its lowest value.".into()));
        }
        Some(inputs)
    }

    /// Writes `instance`'s definition (a `nodedef` and its nodegraph holding `xml`), named
    /// after its graph (`patina_stripes`, then `patina_stripes_2`... for other contents);
    /// returns its node category.
    fn write_definition(
        &mut self,
        instance: &Instance,
        inputs: &[Input],
        outputs: &[(String, String, ValueType)],
        xml: &str,
        signature: String,
    ) -> String {
        let base = format!("patina_{}", valid_name(&instance.graph));
        let taken = |c: &str| self.out.defined.iter().any(|(d, _)| d == c);
        let category = std::iter::once(base.clone())
            .chain((2..).map(|k| format!("{base}_{k}")))
            .find(|c| !taken(c))
            .expect("a free name");
        let attribute = super::super::attribute;
        let x = &mut self.out.definitions;
        let doc = attribute(&instance.doc);
        let _ = writeln!(x, r#"  <nodedef name="ND_{category}" node="{category}" doc="{doc}">"#);
        for (name, ty, default, doc) in inputs {
            let doc = if doc.is_empty() { String::new() } else { format!(r#" doc="{}""#, attribute(doc)) };
            let _ = writeln!(x, r#"    <input name="{name}" type="{ty}" value="{default}"{doc} />"#);
        }
        for (name, _, ty) in outputs {
            let _ = writeln!(x, r#"    <output name="{name}" type="{}" />"#, mx_type(*ty));
        }
        let _ = writeln!(x, r#"  </nodedef>"#);
        let _ = writeln!(x, r#"  <nodegraph name="NG_{category}" nodedef="ND_{category}">"#);
        x.push_str(xml);
        for (name, node, ty) in outputs {
            let _ = writeln!(x, r#"    <output name="{name}" type="{}" nodename="{node}" />"#, mx_type(*ty));
        }
        let _ = writeln!(x, r#"  </nodegraph>"#);
        self.out.defined.push((category.clone(), signature));
        category
    }

    /// Instance `path` as a node of `category`: the ports wired as the instance wires
    /// them, the parameters at its values (or the interface inputs the graph around
    /// exposes them as); its outputs' operands (through a `dot` each, for several).
    fn instance_node(
        &mut self,
        path: &str,
        instance: &Instance,
        category: &str,
        inputs: &[Input],
        body: &Writer,
        outputs: &[(String, String, ValueType)],
    ) -> Option<Vec<Operand>> {
        let mut set: Vec<(String, &'static str, Attr)> = Vec::new();
        for (port, id) in &instance.inputs {
            let Some((name, ty, default, _)) = inputs.iter().find(|i| i.0 == valid_name(port)) else { continue };
            let g = *self.program.index.get(id)?;
            match self.program.nodes[g].inputs.first() {
                Some(Binding::Wire { .. }) => {
                    let (_, attr) = self.input(g, 0).ok()?.attr();
                    set.push((name.clone(), ty, attr));
                }
                Some(Binding::Constant(v)) if values(v) != *default => {
                    set.push((name.clone(), ty, Attr::Value(values(v))))
                }
                _ => {}
            }
        }
        for i in &body.out.interface {
            let exposed = instance.params.keys().find(|k| valid_name(k) == i.name)?;
            let attr = match self.interface_node_of(path, exposed, i.ty, i.value.clone()) {
                Some(node) => Attr::Node(node),
                None => Attr::Value(i.value.clone()),
            };
            set.push((i.name.clone(), i.ty, attr));
        }
        for (j, image) in body.out.images.iter().enumerate() {
            let [file, span, low] = self.image_inputs(image.node, image.output);
            set.push((format!("image{j}"), "filename", file));
            set.push((format!("image{j}_scale"), "float", span));
            set.push((format!("image{j}_offset"), "float", low));
        }
        let refs: Vec<(&str, &str, Attr)> = set.iter().map(|(n, t, a)| (n.as_str(), *t, a.clone())).collect();
        let ty = match outputs {
            [(_, _, ty)] => mx_type(*ty),
            _ => "multioutput",
        };
        let node = self.raw(category, ty, &refs);
        if let [(_, _, ty)] = outputs {
            return Some(vec![Operand::Node(node, *ty)]);
        }
        let dots = outputs.iter().map(|(name, _, ty)| {
            let t = mx_type(*ty);
            Operand::Node(self.raw("dot", t, &[("in", t, Attr::Output(node.clone(), name.clone()))]), *ty)
        });
        Some(dots.collect())
    }
}

/// The numbers a parameter value holds (one, or a list), as f32.
fn numbers(v: &ParamValue) -> Option<Vec<f32>> {
    match v {
        ParamValue::List(items) => items.iter().map(|x| Some(x.as_f64()? as f32)).collect(),
        x => Some(vec![x.as_f64()? as f32]),
    }
}
