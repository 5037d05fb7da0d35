//! Tidy: the rules ARCHITECTURE.md states about the code, checked on the source text (as
//! rust-analyzer's `xtask/src/tidy.rs` does), so that breaking one fails a test rather
//! than waiting for a reviewer. Each test names the rule it checks and every place that
//! breaks it.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Files longer than this hold more than one concern (vendored code aside).
const MAX_LINES: usize = 800;

/// The modules of the core that may import each other in a cycle: the node API (a node's
/// declaration names its kernel, whose `Eval` reads the compiled program, whose nodes name
/// their declarations), with the program's types and the buffer images it holds.
const NODE_API: &[&str] = &["buffer", "eval", "ir", "node"];

/// Every file under `dir` (recursively) whose name ends with `ext`, skipping build output
/// and vendored code.
fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return out };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !matches!(name.as_str(), "target" | "vendor" | ".git" | "node_modules") {
                out.extend(files(&path, ext));
            }
        } else if name.ends_with(ext) {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The Rust files of the workspace: the application, the engine crates, tests, benches.
fn rust_files() -> Vec<PathBuf> {
    let root = common::root();
    ["src", "crates", "tests", "benches"].iter().flat_map(|d| files(&root.join(d), ".rs")).collect()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `path` relative to the workspace, for messages.
fn relative(path: &Path) -> String {
    path.strip_prefix(common::root()).unwrap_or(path).display().to_string()
}

/// The lines of `text` that are code: comments (`//`, `///`, `//!`) and string-only doc
/// lines dropped, and a trailing `// ...` cut off.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(k, line)| {
        let t = line.trim_start();
        if t.starts_with("//") {
            return None;
        }
        let code = match line.find("// ") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        Some((k + 1, code))
    })
}

/// Fails with every place in `broken`, one a line.
fn report(rule: &str, broken: Vec<String>) {
    assert!(broken.is_empty(), "{rule}:\n  {}", broken.join("\n  "));
}

#[test]
fn every_rust_file_opens_with_its_module_doc() {
    let broken =
        rust_files().into_iter().filter(|p| !read(p).trim_start().starts_with("//!")).map(|p| relative(&p)).collect();
    report("every file opens with `//!` saying what it is for", broken);
}

#[test]
fn no_file_is_longer_than_800_lines() {
    let mut broken = Vec::new();
    for path in rust_files().into_iter().chain(files(&common::root().join("shaders"), ".wgsl")) {
        let n = read(&path).lines().count();
        if n > MAX_LINES {
            broken.push(format!("{}: {n} lines", relative(&path)));
        }
    }
    report("no file over 800 lines outside vendored code (split it along its concerns)", broken);
}

#[test]
fn the_graph_model_imports_only_serde() {
    let path = common::root().join("crates/patina-core/src/graph.rs");
    let mut broken = Vec::new();
    for (k, line) in code_lines(&read(&path)) {
        let t = line.trim_start();
        let foreign_use = t.starts_with("use ") && !t.starts_with("use serde") && !t.starts_with("use std");
        if foreign_use || line.contains("crate::") || line.contains("super::") {
            broken.push(format!("graph.rs:{k}: {}", line.trim()));
        }
    }
    report("graph.rs imports only serde: the model knows nothing of the library or the evaluator", broken);
}

#[test]
fn kernels_never_fuse_multiply_adds() {
    let root = common::root();
    let src = root.join("crates/patina-core/src");
    let mut broken = Vec::new();
    for path in files(&src, ".rs") {
        for (k, line) in code_lines(&read(&path)) {
            if line.contains("mul_add") {
                broken.push(format!("{}:{k}: {}", relative(&path), line.trim()));
            }
        }
    }
    for path in files(&root.join("shaders"), ".wgsl") {
        for (k, line) in code_lines(&read(&path)) {
            if line.contains("fma(") {
                broken.push(format!("{}:{k}: {}", relative(&path), line.trim()));
            }
        }
    }
    report("no `mul_add` or `fma`: the CPU and the GPU do the same rounded operations", broken);
}

#[test]
fn only_the_editor_uses_egui() {
    let root = common::root();
    let mut broken = Vec::new();
    for path in rust_files() {
        let rel = relative(&path);
        let allowed = rel.starts_with("src/editor/")
            || rel.starts_with("tests/editor")
            || rel == "benches/editor.rs"
            || rel.ends_with("tests/tidy.rs");
        if allowed {
            continue;
        }
        for (k, line) in code_lines(&read(&path)) {
            if line.contains("egui") || line.contains("eframe") {
                broken.push(format!("{rel}:{k}: {}", line.trim()));
            }
        }
    }
    // The engine crates could not even name it: they do not depend on it.
    for krate in ["crates/patina-core/Cargo.toml", "crates/patina-gpu/Cargo.toml"] {
        let manifest = read(&root.join(krate));
        if manifest.contains("egui") || manifest.contains("eframe") {
            broken.push(format!("{krate} depends on egui"));
        }
    }
    report("egui only under src/editor (the engine runs headless)", broken);
}

#[test]
fn engine_functions_return_typed_errors() {
    let root = common::root();
    let mut broken = Vec::new();
    for krate in ["crates/patina-core/src", "crates/patina-gpu/src"] {
        for path in files(&root.join(krate), ".rs") {
            let text = read(&path);
            for (k, signature) in public_signatures(&text) {
                if signature.contains(", String>") && signature.contains("Result<") {
                    broken.push(format!("{}:{k}: {signature}", relative(&path)));
                }
            }
        }
    }
    report("the engine's public functions return thiserror types, not `Result<_, String>`", broken);
}

/// Each `pub fn`'s signature (its lines joined up to the body's brace), with its line.
fn public_signatures(text: &str) -> Vec<(usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        if !line.trim_start().starts_with("pub fn ") {
            continue;
        }
        let mut signature = String::new();
        for l in &lines[k..] {
            signature.push_str(l.trim());
            signature.push(' ');
            if l.contains('{') || l.trim_end().ends_with(';') {
                break;
            }
        }
        out.push((k + 1, signature.trim().to_string()));
    }
    out
}

/// The core's modules (`pub mod` in its `lib.rs`) and, for each, the others its code names
/// (`crate::name`, comments left out).
fn core_imports() -> BTreeMap<String, BTreeSet<String>> {
    let src = common::root().join("crates/patina-core/src");
    let lib = read(&src.join("lib.rs"));
    let modules: BTreeSet<String> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod ").map(|m| m.trim_end_matches(';').to_string()))
        .collect();
    let mut imports = BTreeMap::new();
    for module in &modules {
        let single = src.join(format!("{module}.rs"));
        let paths = if single.is_file() { vec![single] } else { files(&src.join(module), ".rs") };
        let mut named = BTreeSet::new();
        for path in paths {
            for (_, line) in code_lines(&read(&path)) {
                for part in line.split("crate::").skip(1) {
                    let name: String = part.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    if modules.contains(&name) && name != *module {
                        named.insert(name);
                    }
                }
            }
        }
        imports.insert(module.clone(), named);
    }
    imports
}

/// Whether `to` is reachable from `from` in `imports`.
fn reaches(imports: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(m) = stack.pop() {
        for next in imports.get(&m).into_iter().flatten() {
            if next == to {
                return true;
            }
            if seen.insert(next.clone()) {
                stack.push(next.clone());
            }
        }
    }
    false
}

#[test]
fn only_the_node_api_is_an_import_cycle_of_the_core() {
    let imports = core_imports();
    assert!(imports.len() > 10, "read the core's modules: {imports:?}");
    let mut broken = Vec::new();
    for (module, named) in &imports {
        for other in named {
            let api = NODE_API.contains(&module.as_str()) && NODE_API.contains(&other.as_str());
            if !api && reaches(&imports, other, module) {
                broken.push(format!("{module} -> {other} -> ... -> {module}"));
            }
        }
    }
    report(
        "the core's passes import the program's types (ir) and are handed the registry: only the node \
         API (node, eval, buffer, ir) may import each other in a cycle",
        broken,
    );
    // The passes never name the node library: it reaches them in the `Context`, whose
    // default (in `subgraph`) is the one place it is named.
    for pass in ["buffer", "compile", "cost", "eval", "ir", "wgsl"] {
        assert!(
            !imports[pass].contains("nodes"),
            "`{pass}` names the node library: take the registry from the `Context`"
        );
    }
    assert_eq!(code_mentions("subgraph", "crate::nodes"), 2, "subgraph names the library beyond `Context`'s defaults");
}

/// How many code lines of core module `module` mention `what`.
fn code_mentions(module: &str, what: &str) -> usize {
    let src = common::root().join("crates/patina-core/src");
    let single = src.join(format!("{module}.rs"));
    let paths = if single.is_file() { vec![single] } else { files(&src.join(module), ".rs") };
    paths.iter().map(|p| code_lines(&read(p)).filter(|(_, l)| l.contains(what)).count()).sum()
}

#[test]
fn every_crate_takes_the_workspace_lints() {
    let root = common::root();
    let workspace = read(&root.join("Cargo.toml"));
    assert!(workspace.contains("[workspace.lints.clippy]"), "Cargo.toml has no [workspace.lints.clippy]");
    assert!(workspace.contains("unwrap_used"), "the workspace lints do not deny `unwrap` on user data");
    let mut broken = Vec::new();
    for manifest in ["Cargo.toml", "crates/patina-core/Cargo.toml", "crates/patina-gpu/Cargo.toml"] {
        let text = read(&root.join(manifest));
        if !text.contains("[lints]\nworkspace = true") {
            broken.push(manifest.to_string());
        }
    }
    report("every crate's `[lints]` is `workspace = true`", broken);
}
