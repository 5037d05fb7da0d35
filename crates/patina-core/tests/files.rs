//! Graph files: round trips, byte-stable saves, and a broken file for each kind of error.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::example_graphs;
use patina_core::compile::{validate, validate_in, Severity};
use patina_core::file;

#[test]
fn every_example_graph_round_trips_and_saves_byte_stably() {
    for (name, path) in example_graphs() {
        let graph = file::load(&path).unwrap();
        let text = file::to_string(&graph);
        let again = file::from_str(&text, &name).unwrap();
        assert_eq!(graph, again, "{name}: load -> save -> load changed the graph");
        assert_eq!(text, file::to_string(&again), "{name}: saving twice gave different bytes");
    }
}

#[test]
fn save_is_atomic_and_leaves_no_temporary_file() {
    let dir = std::env::temp_dir().join(format!("patina-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, path) = &example_graphs()[0];
    let graph = file::load(path).unwrap();
    let out = dir.join("copy.ron");
    file::save(&graph, &out).unwrap();
    file::save(&graph, &out).unwrap();
    assert_eq!(file::load(&out).unwrap(), graph);
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("copy.ron")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Each file in `tests/broken/` starts with `// expect: <text>` lines: every one must appear
/// in the error (load error, or an error diagnostic from validation), and nothing panics.
/// The whole message is a snapshot too (`tests/snapshots/broken/<file>.txt`, the
/// workspace's folder written `$ROOT`), so a reviewer reads what a user would.
fn check_broken(path: &std::path::Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let expected: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("// expect: ")).collect();
    assert!(!expected.is_empty(), "{}: no `// expect:` line", path.display());
    let name = path.file_name().unwrap().to_string_lossy();
    let message = match file::from_str(&text, &name) {
        Err(e) => e.to_string(),
        Ok(graph) => {
            let cx = patina_core::subgraph::Context { dir: path.parent(), ..Default::default() };
            let diags = validate_in(&graph, &cx);
            let errors: Vec<String> =
                diags.iter().filter(|d| d.severity == Severity::Error).map(ToString::to_string).collect();
            assert!(!errors.is_empty(), "{name}: expected an error, the graph is valid");
            errors.join("\n")
        }
    };
    for e in expected {
        assert!(message.contains(e), "{name}: error does not mention `{e}`:\n{message}");
    }
    let root = common::root().display().to_string();
    let snapshot = format!("{}\n", message.replace(&root, "$ROOT"));
    common::check_text_snapshot(&format!("broken/{}.txt", name.trim_end_matches(".ron")), &snapshot);
}

#[test]
fn every_broken_file_gives_its_error() {
    let dir = common::root().join("tests/broken");
    let mut snapshots = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            check_broken(&path);
            snapshots.push(format!("{}.txt", path.file_stem().unwrap().to_string_lossy()));
        }
    }
    assert!(snapshots.len() >= 15, "expected the broken-file cases, found {}", snapshots.len());
    common::check_no_stale_snapshots("broken", &snapshots);
}

#[test]
fn unconnected_required_input_is_a_warning_and_uses_the_default() {
    let text = r#"(version: 1, nodes: {"ramp": (type: "color_ramp"), "out": (type: "output", inputs: {"base_color": "ramp"})})"#;
    let graph = file::from_str(text, "inline").unwrap();
    let program = patina_core::compile::compile(&graph).unwrap();
    assert_eq!(program.warnings.len(), 1);
    assert_eq!(program.warnings[0].node.as_deref(), Some("ramp"));
    assert!(program.warnings[0].message.contains("`value` is not connected"));
    let out = program.eval_output(&common::batch(&[[0.3, 0.3, 0.0]]));
    assert_eq!(out[0].lane(0), vec![0.0, 0.0, 0.0, 1.0], "value 0 gives the first stop");
}

#[test]
fn unknown_nodes_and_parameters_survive_a_round_trip() {
    let text = r#"(version: 1, nodes: {"x": (type: "from_the_future", params: {"knob": [1, "two", 3.5, true]}), "out": (type: "output")})"#;
    let graph = file::from_str(text, "inline").unwrap();
    assert!(!validate(&graph).is_empty());
    let again = file::from_str(&file::to_string(&graph), "again").unwrap();
    assert_eq!(graph, again);
}
