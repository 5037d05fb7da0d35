//! The command line as scripts use it: outputs, exit codes and messages.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

#[path = "../crates/patina-gpu/tests/support/mod.rs"]
mod support;

mod common;

use common::{check_exit, patina_with};
use std::path::{Path, PathBuf};
use std::process::Output;
use support::gpu;

fn patina(args: &[&str]) -> Output {
    patina_with(args, &[])
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

fn png_info(path: &Path) -> (u32, u32, image::ColorType) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (img.width(), img.height(), img.color())
}

#[test]
fn bake_writes_a_png_of_the_requested_size_and_depth() {
    let dir = scratch("bake");
    let out = dir.join("wood.png");
    let o = out.to_str().unwrap();
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", o, "--width", "40", "--height", "24"]), 0, &["wrote"]);
    assert_eq!(png_info(&out), (40, 24, image::ColorType::Rgb8));
    check_exit(
        &patina(&["bake", "graphs/wood.ron", "-o", o, "--size", "16", "--bits", "16", "--channel", "height"]),
        0,
        &[],
    );
    assert_eq!(png_info(&out), (16, 16, image::ColorType::L16));
}

#[test]
fn channel_all_writes_one_png_per_channel_beside_the_output() {
    let dir = scratch("all");
    let out = dir.join("m.png");
    check_exit(
        &patina(&["bake", "graphs/marble.ron", "-o", out.to_str().unwrap(), "--size", "8", "--channel", "all"]),
        0,
        &[],
    );
    for c in ["base_color", "height", "normal", "roughness", "metallic", "alpha"] {
        assert!(dir.join(format!("m_{c}.png")).exists(), "missing m_{c}.png");
    }
}

#[test]
fn bakes_are_deterministic_and_the_seed_changes_them() {
    let dir = scratch("det");
    let bake = |name: &str, seed: &str| {
        let p = dir.join(name);
        check_exit(
            &patina(&["bake", "graphs/fbm.ron", "-o", p.to_str().unwrap(), "--size", "32", "--seed", seed]),
            0,
            &[],
        );
        std::fs::read(p).unwrap()
    };
    assert_eq!(bake("a.png", "0"), bake("b.png", "0"));
    assert_ne!(bake("a.png", "0"), bake("c.png", "5"));
}

#[test]
fn errors_exit_1_with_a_clear_message_and_usage_errors_exit_2() {
    let dir = scratch("err");
    let o = dir.join("x.png");
    let o = o.to_str().unwrap();
    check_exit(&patina(&["bake", "tests/broken/cycle.ron", "-o", o]), 1, &["node `a`", "cycle"]);
    check_exit(&patina(&["bake", "tests/broken/syntax.ron", "-o", o]), 1, &["syntax.ron:6:"]);
    check_exit(&patina(&["bake", "no/such/graph.ron", "-o", o]), 1, &["cannot read no/such/graph.ron"]);
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", o, "--size", "100000"]), 1, &["100000 x 100000", "GiB"]);
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", o, "--size", "0"]), 1, &["at least 1"]);
    check_exit(
        &patina(&["bake", "graphs/wood.ron", "-o", "/no/such/dir/x.png", "--size", "4"]),
        1,
        &["the output folder /no/such/dir does not exist"],
    );
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", o, "--bits", "12"]), 2, &["8 or 16"]);
    check_exit(&patina(&["bake", "graphs/wood.ron"]), 2, &["--output"]);
    check_exit(&patina(&["frobnicate"]), 2, &[]);
    assert!(!Path::new(o).exists(), "a failed bake must not leave an output");
}

#[test]
fn check_sample_and_nodes_commands() {
    let ok = patina(&["check", "graphs/voronoi.ron"]);
    assert_eq!(ok.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("ok"));
    let bad = patina(&["check", "tests/broken/type_mismatch.ron"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stdout).contains("takes a scalar"));

    let s = patina(&["sample", "graphs/checker.ron", "--at", "-0.05,0.01,0", "--node", "checker"]);
    assert_eq!(s.status.code(), Some(0), "{}", String::from_utf8_lossy(&s.stderr));
    let text = String::from_utf8_lossy(&s.stdout);
    assert!(text.contains("checker.mask (scalar) = [1]"), "{text}");
    check_exit(&patina(&["sample", "graphs/checker.ron", "--at", "1,2", "--node", "checker"]), 2, &["x,y,z"]);
    check_exit(&patina(&["sample", "graphs/checker.ron", "--at", "1,2,3", "--node", "nope"]), 1, &["no node `nope`"]);

    let list = String::from_utf8_lossy(&patina(&["nodes"]).stdout).into_owned();
    for def in patina::nodes::REGISTRY {
        assert!(list.contains(&format!("{} (", def.id)), "`patina nodes` lacks {}", def.id);
    }
    check_exit(&patina(&["nodes", "nope"]), 1, &["no node type `nope`"]);
    for cmd in ["bake", "check", "sample", "nodes"] {
        assert_eq!(patina(&[cmd, "--help"]).status.code(), Some(0), "{cmd} --help");
    }
    // The help names every channel a bake can write.
    let help = String::from_utf8_lossy(&patina(&["bake", "--help"]).stdout).into_owned();
    for channel in patina::bake::Channel::ALL {
        assert!(help.contains(channel.name()), "`bake --help` omits `{}`", channel.name());
    }
}

#[test]
fn wgsl_prints_a_module_and_standalone_needs_no_binding() {
    let out = patina(&["wgsl", "graphs/wood.ron"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("fn patina_material(ctx: PatinaContext) -> PatinaMaterial"));
    assert!(text.contains("@group(0) @binding(0) var<storage, read> patina_params"));
    let standalone = String::from_utf8_lossy(&patina(&["wgsl", "graphs/wood.ron", "--standalone"]).stdout).into_owned();
    assert!(!standalone.contains("@group"), "a standalone module binds nothing");
    assert!(standalone.contains("var<private> patina_params"));
    naga::front::wgsl::parse_str(&standalone).expect("the standalone module parses");
    check_exit(&patina(&["wgsl", "tests/broken/cycle.ron"]), 1, &["cycle"]);
}

#[test]
fn an_unreadable_example_image_fails_the_bake_naming_the_node_and_the_file() {
    let dir = scratch("example");
    let graph = dir.join("quilt.ron");
    // A relative path is read beside the graph file, wherever the command runs from.
    std::fs::write(
        &graph,
        r#"(version: 1, nodes: {
            "synth": (type: "quilt", params: {"example": "stones.png", "resolution": 32, "patch": 8, "overlap": 2}),
            "out": (type: "output", inputs: {"base_color": "synth"}),
        })"#,
    )
    .unwrap();
    let out = dir.join("q.png");
    let args = ["bake", graph.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "16"];
    check_exit(&patina(&args), 1, &["node `synth`", "stones.png", "cannot read example image"]);
    assert!(!out.exists(), "nothing written");
    // Not an image at all: also an error on the node.
    std::fs::write(dir.join("stones.png"), b"not a png").unwrap();
    check_exit(&patina(&args), 1, &["node `synth`", "stones.png"]);
    // A real image beside the graph: the bake works and is deterministic.
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/images/cells.png"), dir.join("stones.png"))
        .unwrap();
    check_exit(&patina(&args), 0, &["wrote"]);
    let first = std::fs::read(&out).unwrap();
    check_exit(&patina(&args), 0, &["wrote"]);
    assert_eq!(std::fs::read(&out).unwrap(), first);
}

#[test]
fn a_reader_that_goes_away_ends_the_command_quietly() {
    use std::process::{Command, Stdio};
    let commands: [&[&str]; 4] = [
        &["nodes"],
        &["wgsl", "graphs/wood.ron"],
        &["check", "graphs/wood.ron"],
        &["sample", "graphs/wood.ron", "--at", "0.5,0.5,0"],
    ];
    for args in commands {
        let mut child = Command::new(env!("CARGO_BIN_EXE_patina"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        // Close the pipe before the command writes its first line (`| head -0`).
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?} printed: {stderr}");
    }
}

#[test]
fn a_graph_whose_cost_explodes_is_refused_before_it_runs() {
    let dir = scratch("cost");
    // Six 8-octave fBm, each summing the one before: 8^6 evaluations of the first noise.
    let mut nodes = String::from(r#""f1": (type: "fbm", params: {"octaves": 8}),"#);
    for k in 2..=6 {
        nodes += &format!(r#""f{k}": (type: "fbm", params: {{"octaves": 8}}, inputs: {{"source": "f{}"}}),"#, k - 1);
    }
    let graph = dir.join("nested.ron");
    std::fs::write(
        &graph,
        format!(r#"(version: 1, nodes: {{ {nodes} "out": (type: "output", inputs: {{"height": "f6"}}) }})"#),
    )
    .unwrap();
    let g = graph.to_str().unwrap();
    let out = dir.join("x.png");
    let needles = ["node `f4`", "4,681 kernel evaluations", "the limit is 640", "`cache`"];
    check_exit(&patina(&["bake", g, "-o", out.to_str().unwrap(), "--size", "256"]), 1, &needles);
    assert!(!out.exists());
    let check = patina(&["check", g]);
    assert_eq!(check.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&check.stdout).contains("4,681 kernel evaluations"));
    // A valid graph's check says what one pixel costs.
    let ok = patina(&["check", "graphs/fbm.ron"]);
    assert!(String::from_utf8_lossy(&ok.stdout).contains("kernel evaluations per pixel"));
}

#[test]
fn bakes_predicted_over_the_time_limit_are_refused_naming_the_node_and_nothing_written() {
    let dir = scratch("time");
    let out = dir.join("fbm.png");
    let o = out.to_str().unwrap();
    let needles = [
        "graphs/fbm.ron: a 16384 x 16384 bake would take about",
        "over the limit of 5 s (--max-time)",
        "node `fbm` (fbm)",
        "lower `fbm`'s octaves",
    ];
    check_exit(&patina(&["bake", "graphs/fbm.ron", "-o", o, "--size", "16384", "--max-time", "5s"]), 1, &needles);
    // A buffer node's image is named with its own remedy.
    let args =
        ["bake", "graphs/cobblestones.ron", "-o", o, "--size", "16384", "--max-time", "10", "--max-memory", "1TB"];
    check_exit(&patina(&args), 1, &["computing the image of node", "a smaller resolution"]);
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "nothing written");
    check_exit(&patina(&["bake", "graphs/fbm.ron", "-o", o, "--max-time", "soon"]), 2, &["`90s`, `10m`, `2h`"]);
    // Under the default limit of 10 minutes the same graph bakes; `check` gives the prediction.
    check_exit(&patina(&["bake", "graphs/fbm.ron", "-o", o, "--size", "64"]), 0, &[]);
    let check = patina(&["check", "graphs/fbm.ron", "--size", "4096"]);
    assert!(String::from_utf8_lossy(&check.stdout).contains("a bake at 4096 px, every channel: about"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn buffers_over_the_memory_limit_are_refused_with_the_figure_and_nothing_written() {
    let dir = scratch("memory");
    let out = dir.join("cobbles.png");
    let o = out.to_str().unwrap();
    // At 16384 its flood fill alone keeps seven planes of 16384^2 floats (7.5 GB).
    let needles = [
        "graphs/cobblestones.ron",
        "GB at an output of 16384 px, more than the 2.0 GB allowed",
        "`each` (flood_fill, 16384 x 16384 texels",
        "smaller resolution",
        "--max-memory",
    ];
    let args = ["bake", "graphs/cobblestones.ron", "-o", o, "--size", "16384", "--max-memory", "2GB"];
    check_exit(&patina(&args), 1, &needles);
    assert!(!out.exists() && std::fs::read_dir(&dir).unwrap().next().is_none(), "nothing written");
    check_exit(&patina(&["bake", "graphs/cobblestones.ron", "-o", o, "--max-memory", "lots"]), 2, &["800MB or 12GB"]);
    // An export counts every graph first: the valid small one before it is not written.
    let export = ["export", "graphs/wood.ron", "graphs/cobblestones.ron", "--preset", "gltf", "-o"];
    let folder = dir.join("{graph}");
    let args = [&export[..], &[folder.to_str().unwrap(), "--size", "8192", "--max-memory", "1GB"]].concat();
    check_exit(
        &patina(&args),
        1,
        &["graphs/cobblestones.ron", "more than the 1.0 GB allowed", "`each` (flood_fill, 8192"],
    );
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "nothing exported");
    // `check --size` says what the buffers will cost before anything is baked.
    let check = patina(&["check", "graphs/cobblestones.ron", "--size", "8192"]);
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(text.contains("buffers at 8192 px: 3 node(s), 201.3 M texels, 2.4 GB kept"), "{text}");
    assert!(text.contains("domed                bevel               8192 x 8192"), "{text}");
}

#[test]
fn an_output_format_other_than_png_or_exr_is_a_usage_error() {
    let dir = scratch("format");
    for name in ["x.jpg", "x.tiff", "x"] {
        let out = dir.join(name);
        check_exit(&patina(&["bake", "graphs/wood.ron", "-o", out.to_str().unwrap(), "--size", "4"]), 2, &["png, exr"]);
        assert!(!out.exists(), "{name} written");
    }
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", dir.join("X.PNG").to_str().unwrap(), "--size", "4"]), 0, &[]);
}

#[test]
fn each_error_line_says_error_once() {
    let dir = scratch("once");
    let o = dir.join("x.png");
    let out = patina(&["bake", "tests/broken/cycle.ron", "-o", o.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.lines().count() >= 2, "{stderr}");
    for line in stderr.lines() {
        assert!(line.starts_with("error: tests/broken/cycle.ron: node `"), "{line}");
        assert_eq!(line.matches("error").count(), 1, "{line}");
    }
}

#[test]
fn bake_with_gpu_writes_the_same_png_as_the_cpu_to_one_level() {
    if gpu().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("patina-gpu-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str, gpu_flag: bool| {
        let out = dir.join(name);
        let mut args = vec!["bake", "graphs/marble.ron", "-o", out.to_str().unwrap(), "--size", "48"];
        if gpu_flag {
            args.push("--gpu");
        }
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_patina"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(out).unwrap().to_rgb8()
    };
    let (cpu, gpu_png) = (run("cpu.png", false), run("gpu.png", true));
    let worst = cpu.as_raw().iter().zip(gpu_png.as_raw()).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    assert!(worst <= 1, "--gpu differs from the CPU bake by {worst} levels");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_library_lists_its_graphs_and_a_user_folder_adds_to_it_and_overrides() {
    let out = patina(&["library"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in ["brick_wall (shipped)", "rust_layer (shipped)", "wood_planks (shipped)", "tiled_floor (shipped)"] {
        assert!(text.contains(name), "{text}");
    }
    assert!(text.contains("param  rows: int 8 in [1, 64]"), "{text}");

    // A folder of the user's: its graphs join the library; one of a shipped name wins.
    let dir = scratch("library");
    let mine = r#"(version: 2, doc: "My own rings.", params: {"count": (bind: ["r.frequency"])},
        nodes: {"r": (type: "rings"), "value": (type: "graph_output", inputs: {"value": "r"})})"#;
    std::fs::write(dir.join("my_rings.ron"), mine).unwrap();
    std::fs::write(dir.join("brick_wall.ron"), mine).unwrap();
    let lib = dir.to_str().unwrap();
    let out = patina(&["--library", lib, "library"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("my_rings (") && text.contains("My own rings."), "{text}");
    assert!(!text.contains("brick_wall (shipped)"), "{text}");
    let graph = dir.join("uses.ron");
    std::fs::write(
        &graph,
        r#"(version: 2, nodes: {"a": (type: "subgraph", graph: Library("my_rings"), params: {"count": 3.0}),
            "out": (type: "output", inputs: {"height": "a"})})"#,
    )
    .unwrap();
    let png = dir.join("uses.png");
    let out = patina(&["--library", lib, "bake", graph.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "16"]);
    check_exit(&out, 0, &[]);
    // Without the folder, the graph names a library graph there is not: exit 1, saying so.
    let out = patina(&["bake", graph.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "16"]);
    check_exit(&out, 1, &["node `a`", "there is no library graph `my_rings`"]);
    let out = patina(&["--library", "/no/such/folder", "library"]);
    check_exit(&out, 1, &["--library /no/such/folder: not a folder"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn batch_bakes_several_graphs_and_seeds_with_overrides_and_a_json_manifest() {
    let dir = scratch("batch");
    let out = dir.join("{graph}_{seed}.png");
    let args = [
        "bake",
        "graphs/brick_facade.ron",
        "graphs/rusty_plate.ron",
        "-o",
        out.to_str().unwrap(),
        "--seeds",
        "3..4",
        "--size",
        "24",
        "--json",
    ];
    let o = patina(&args);
    check_exit(&o, 0, &[]);
    let json = String::from_utf8_lossy(&o.stdout);
    for name in ["brick_facade_3.png", "brick_facade_4.png", "rusty_plate_3.png", "rusty_plate_4.png"] {
        let path = dir.join(name);
        assert!(path.is_file(), "{name} missing");
        // The manifest names the file with its real size and hash.
        let bytes = std::fs::read(&path).unwrap();
        assert!(json.contains(&format!(r#""bytes": {}"#, bytes.len())), "{json}");
        assert!(json.contains(name), "{json}");
    }
    assert_eq!(json.matches(r#""sha256": ""#).count(), 4, "{json}");
    assert_ne!(
        std::fs::read(dir.join("brick_facade_3.png")).unwrap(),
        std::fs::read(dir.join("brick_facade_4.png")).unwrap()
    );

    // An override changes the bake like editing the file would.
    let set = dir.join("set.png");
    let o = patina(&[
        "bake",
        "graphs/brick_facade.ron",
        "-o",
        set.to_str().unwrap(),
        "--size",
        "24",
        "--set",
        "wall.rows=5",
        "--seed",
        "3",
    ]);
    check_exit(&o, 0, &[]);
    assert_ne!(std::fs::read(&set).unwrap(), std::fs::read(dir.join("brick_facade_3.png")).unwrap());
    let edited = dir.join("edited.ron");
    let text = std::fs::read_to_string("graphs/brick_facade.ron").unwrap().replace(r#""rows": 12.0"#, r#""rows": 5.0"#);
    std::fs::write(&edited, text).unwrap();
    let by_hand = dir.join("by_hand.png");
    check_exit(
        &patina(&["bake", edited.to_str().unwrap(), "-o", by_hand.to_str().unwrap(), "--size", "24", "--seed", "3"]),
        0,
        &[],
    );
    assert_eq!(
        std::fs::read(&set).unwrap(),
        std::fs::read(&by_hand).unwrap(),
        "--set differs from the same edit in the file"
    );
    // Inside an instance too.
    let o = patina(&[
        "bake",
        "graphs/brick_facade.ron",
        "-o",
        set.to_str().unwrap(),
        "--size",
        "8",
        "--set",
        "wall/shape.edge0=0.02",
    ]);
    check_exit(&o, 0, &[]);

    // Errors name what is wrong; usage errors exit 2.
    let x = dir.join("x.png");
    let x = x.to_str().unwrap();
    let bad = |set: &str, needles: &[&str]| {
        let o = patina(&["bake", "graphs/wood.ron", "-o", x, "--size", "8", "--set", set]);
        check_exit(&o, 1, needles);
    };
    bad("nope.scale=2", &["--set nope.scale=2: there is no node `nope`"]);
    bad("grain.octavez=2", &["node `grain`: unknown parameter `octavez`"]);
    bad("grain.octaves=99", &["node `grain`: parameter `octaves`: 99 is out of range [1, 16]"]);
    bad("grain.octaves=[1, 2]", &["node `grain`: parameter `octaves`"]);
    let o = patina(&["bake", "graphs/wood.ron", "graphs/fbm.ron", "-o", x, "--size", "8"]);
    check_exit(&o, 2, &["put `{graph}` in the output name"]);
    let o = patina(&["bake", "graphs/wood.ron", "-o", x, "--seeds", "1..3"]);
    check_exit(&o, 2, &["put `{seed}` in the output name"]);
    let o = patina(&["bake", "graphs/wood.ron", "-o", x, "--seeds", "5..3"]);
    check_exit(&o, 2, &["5..3 is empty"]);
    let o = patina(&["bake", "graphs/wood.ron", "-o", x, "--set", "grain"]);
    check_exit(&o, 2, &["is not NODE.PARAM=VALUE"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exr_bakes_keep_data_outside_0_1_and_agree_with_16_bit_png() {
    let dir = scratch("exr");
    // A height beyond [0, 1]: 1.5 + the fBm.
    let graph = dir.join("tall.ron");
    std::fs::write(
        &graph,
        r#"(version: 2, nodes: {
            "n": (type: "fbm", params: {"octaves": 3}),
            "tall": (type: "math", params: {"op": "add", "b": 1.5}, inputs: {"a": "n"}),
            "out": (type: "output", inputs: {"height": "tall", "roughness": "n"}),
        })"#,
    )
    .unwrap();
    let exr_path = dir.join("h.exr");
    let o = patina(&[
        "bake",
        graph.to_str().unwrap(),
        "-o",
        exr_path.to_str().unwrap(),
        "--channel",
        "height",
        "--size",
        "16",
    ]);
    check_exit(&o, 0, &["half float"]);
    let read = |p: &Path| {
        let image = exr::prelude::read_first_rgba_layer_from_file(
            p,
            |res, _| vec![0.0f32; res.width() * res.height()],
            |buf, pos, (r, _g, _b, _a): (f32, f32, f32, f32)| buf[pos.y() * 16 + pos.x()] = r,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        image.layer_data.channel_data.pixels
    };
    let heights = read(&exr_path);
    assert!(heights.iter().all(|h| *h > 1.0), "the height keeps its values above 1: {heights:?}");
    // 32 bits: full floats, the same values to within half precision.
    let full = dir.join("f.exr");
    check_exit(
        &patina(&[
            "bake",
            graph.to_str().unwrap(),
            "-o",
            full.to_str().unwrap(),
            "--channel",
            "height",
            "--size",
            "16",
            "--bits",
            "32",
        ]),
        0,
        &["32-bit float"],
    );
    for (a, b) in heights.iter().zip(read(&full)) {
        assert!((a - b).abs() < 2e-3, "{a} vs {b}");
    }
    // Within [0, 1], a 16-bit PNG and the EXR agree.
    let png = dir.join("r.png");
    let exr_r = dir.join("r.exr");
    check_exit(
        &patina(&[
            "bake",
            graph.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--channel",
            "roughness",
            "--size",
            "16",
            "--bits",
            "16",
        ]),
        0,
        &[],
    );
    check_exit(
        &patina(&[
            "bake",
            graph.to_str().unwrap(),
            "-o",
            exr_r.to_str().unwrap(),
            "--channel",
            "roughness",
            "--size",
            "16",
            "--bits",
            "32",
        ]),
        0,
        &[],
    );
    let png16 = image::open(&png).unwrap().into_luma16();
    for (p, e) in png16.pixels().zip(read(&exr_r)) {
        let e = e.clamp(0.0, 1.0);
        assert!((p.0[0] as f32 / 65535.0 - e).abs() < 1.0 / 65535.0 + 1e-6, "{} vs {e}", p.0[0]);
    }
    // 32 bits in a PNG is a usage error.
    let o = patina(&["bake", graph.to_str().unwrap(), "-o", png.to_str().unwrap(), "--bits", "32"]);
    check_exit(&o, 2, &["8 or 16 bits"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_occlusion_channel_and_directx_normals() {
    let dir = scratch("orm");
    let graph = dir.join("ao.ron");
    std::fs::write(
        &graph,
        r#"(version: 2, nodes: {
            "n": (type: "fbm", params: {"octaves": 3}),
            "h": (type: "remap", params: {"from_min": -0.5, "from_max": 0.5}, inputs: {"value": "n"}),
            "ao": (type: "ambient_occlusion", params: {"resolution": 64}, inputs: {"height": "h"}),
            "out": (type: "output", params: {"normal_strength": 0.2}, inputs: {"height": "h", "occlusion": "ao"}),
        })"#,
    )
    .unwrap();
    let g = graph.to_str().unwrap();
    let occ = dir.join("o.png");
    check_exit(&patina(&["bake", g, "-o", occ.to_str().unwrap(), "--channel", "occlusion", "--size", "32"]), 0, &[]);
    let o = image::open(&occ).unwrap().into_luma8();
    assert!(o.pixels().any(|p| p.0[0] < 250), "the wired occlusion is baked");
    // Unwired, occlusion is 1.
    let plain = dir.join("p.png");
    check_exit(
        &patina(&["bake", "graphs/wood.ron", "-o", plain.to_str().unwrap(), "--channel", "occlusion", "--size", "8"]),
        0,
        &[],
    );
    assert!(image::open(&plain).unwrap().into_luma8().pixels().all(|p| p.0[0] == 255));
    // DirectX normals are the OpenGL ones with green inverted.
    let (gl, dx) = (dir.join("gl.png"), dir.join("dx.png"));
    check_exit(&patina(&["bake", g, "-o", gl.to_str().unwrap(), "--channel", "normal", "--size", "32"]), 0, &[]);
    check_exit(
        &patina(&["bake", g, "-o", dx.to_str().unwrap(), "--channel", "normal", "--size", "32", "--normal", "directx"]),
        0,
        &[],
    );
    let (a, b) = (image::open(&gl).unwrap().into_rgb8(), image::open(&dx).unwrap().into_rgb8());
    for (p, q) in a.pixels().zip(b.pixels()) {
        assert_eq!((p.0[0], p.0[2]), (q.0[0], q.0[2]));
        assert!((p.0[1] as i32 + q.0[1] as i32 - 255).abs() <= 1, "{p:?} {q:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_preset_bakes_like_its_values_set_by_hand_and_a_bad_one_is_named() {
    let dir = scratch("presets");
    let graph = "graphs/library/brick_wall.ron";
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (preset, by_hand) = (out("preset.png"), out("by_hand.png"));
    let o = patina(&["bake", graph, "-o", &preset, "--size", "32", "--values", "old worn", "--json"]);
    check_exit(&o, 0, &[]);
    assert!(String::from_utf8_lossy(&o.stdout).contains(r#""values": "old worn""#));
    // The preset's values written into what each exposed parameter binds.
    let text = std::fs::read_to_string(graph).unwrap();
    let graph_file = patina::file::from_str(&text, graph).unwrap();
    let mut sets = Vec::new();
    for (param, value) in &graph_file.presets["old worn"] {
        for target in &graph_file.params[param].bind {
            sets.push(format!("{target}={value}"));
        }
    }
    let mut args = vec!["bake", graph, "-o", &by_hand, "--size", "32"];
    for s in &sets {
        args.extend(["--set", s]);
    }
    check_exit(&patina(&args), 0, &[]);
    assert_eq!(std::fs::read(&preset).unwrap(), std::fs::read(&by_hand).unwrap(), "{sets:?}");
    // --set wins over the preset.
    let o = patina(&["bake", graph, "-o", &by_hand, "--size", "32", "--values", "old worn", "--set", "shade.b=0.1"]);
    check_exit(&o, 0, &[]);
    assert_ne!(std::fs::read(&preset).unwrap(), std::fs::read(&by_hand).unwrap());
    // A preset the graph does not have: exit 1, naming those it has.
    let o = patina(&["bake", graph, "-o", &by_hand, "--size", "32", "--values", "shiny"]);
    check_exit(&o, 1, &["there is no preset `shiny`", "`clean red`"]);
    // The library lists them; check names a broken one.
    let listed = patina(&["library"]);
    assert!(String::from_utf8_lossy(&listed.stdout).contains(r#"preset "old worn": "#));
    let broken = dir.join("broken.ron");
    let text = text
        .replace(r#""clean red": {"rows": 8,"#, r#""clean red": {"rows": 80,"#)
        .replace(r#""long thin": {"#, r#""long thin": {"tilt": 1.0, "#);
    std::fs::write(&broken, text).unwrap();
    let o = patina(&["check", broken.to_str().unwrap()]);
    check_exit(&o, 1, &[]);
    let said = String::from_utf8_lossy(&o.stdout);
    for needle in ["preset `clean red`, parameter `rows`: 80 is above", "preset `long thin` sets `tilt`, which"] {
        assert!(said.contains(needle), "{said}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_draws_a_graph_on_a_lit_sphere() {
    if gpu().is_none() {
        return; // said by `gpu()`; CI has lavapipe and fails instead
    }
    let dir = scratch("render");
    let out = dir.join("{graph}.png");
    let o = patina(&[
        "render",
        "graphs/library/red_brick.ron",
        "graphs/library/slate_roof.ron",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "48",
        "--texture",
        "64",
        "--values",
        "old soot-stained",
    ]);
    // A preset one of the graphs lacks is named before any work.
    check_exit(&o, 1, &["slate_roof.ron", "there is no preset `old soot-stained`"]);
    let o = patina(&[
        "render",
        "graphs/library/red_brick.ron",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "48",
        "--texture",
        "64",
    ]);
    check_exit(&o, 0, &[]);
    let picture = image::open(dir.join("red_brick.png")).unwrap().to_rgba8();
    assert_eq!(picture.dimensions(), (48, 48));
    let (corner, centre) = (picture.get_pixel(0, 0), picture.get_pixel(24, 24));
    assert_ne!(corner, centre, "the sphere covers the middle, the background the corner");
    assert!(centre[0] > centre[2], "brick is red: {centre:?}");
    check_exit(
        &patina(&["render", "graphs/wood.ron", "-o", "x.png", "--mesh", "teapot"]),
        2,
        &["`teapot` is not a mesh"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A manifest's entries without what differs between runs and folders: times, and the
/// files' paths (their names stay in the entry's graph and seed).
fn jobs_of(manifest: &serde_json::Value) -> Vec<serde_json::Value> {
    let mut bakes = manifest["bakes"].as_array().unwrap().clone();
    for bake in &mut bakes {
        bake.as_object_mut().unwrap().remove("seconds");
        for file in bake["files"].as_array_mut().unwrap() {
            file.as_object_mut().unwrap().remove("path");
        }
    }
    bakes
}

#[test]
fn shards_of_a_batch_do_every_job_once_and_merge_into_its_manifest() {
    let dir = scratch("shards");
    let batch = |out: &Path, shard: Option<&str>| {
        let pattern = out.join("{graph}_{seed}.png");
        let mut args =
            vec!["bake", "graphs/wood.ron", "graphs/marble.ron", "-o", pattern.to_str().unwrap(), "--seeds", "1..3"];
        args.extend(["--size", "16", "--json"]);
        args.extend(shard.iter().flat_map(|s| ["--shard", s]));
        let args: Vec<String> = args.into_iter().map(String::from).collect();
        std::thread::spawn(move || patina(&args.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    let (whole, shares) = (dir.join("whole"), dir.join("shares"));
    std::fs::create_dir_all(&whole).unwrap();
    std::fs::create_dir_all(&shares).unwrap();
    let o = batch(&whole, None).join().unwrap();
    check_exit(&o, 0, &[]);
    let manifest: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((manifest["jobs"].as_u64(), manifest["shard"].is_null()), (Some(6), true));
    // Four processes at once, one share each.
    let runs: Vec<_> = ["1/4", "2/4", "3/4", "4/4"].iter().map(|s| batch(&shares, Some(s))).collect();
    let mut paths = Vec::new();
    for (k, run) in runs.into_iter().enumerate() {
        let o = run.join().unwrap();
        check_exit(&o, 0, &[]);
        let share: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let jobs: Vec<u64> = share["bakes"].as_array().unwrap().iter().map(|b| b["job"].as_u64().unwrap()).collect();
        // Share K of 4 takes jobs K and K + 4 of the six.
        assert_eq!(jobs, (k as u64 + 1..=6).step_by(4).collect::<Vec<_>>(), "share {}", k + 1);
        let path = dir.join(format!("share{}.json", k + 1));
        std::fs::write(&path, &o.stdout).unwrap();
        paths.push(path.to_str().unwrap().to_string());
    }
    // No overlap, no gap: the same files, byte for byte, and the same manifest.
    let mut names: Vec<_> = std::fs::read_dir(&whole).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names.len(), 6);
    for name in &names {
        assert_eq!(std::fs::read(whole.join(name)).unwrap(), std::fs::read(shares.join(name)).unwrap(), "{name:?}");
    }
    let merge = |files: &[&str]| patina(&[&["manifest", "merge"][..], files].concat());
    let all: Vec<&str> = paths.iter().map(String::as_str).collect();
    let o = merge(&[all[2], all[0], all[3], all[1]]);
    check_exit(&o, 0, &[]);
    let merged: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(jobs_of(&merged), jobs_of(&manifest));
    // Running a share again rewrites the same bytes.
    let before = std::fs::read(shares.join("marble_2.png")).unwrap();
    check_exit(&batch(&shares, Some("1/4")).join().unwrap(), 0, &[]);
    assert_eq!(std::fs::read(shares.join("marble_2.png")).unwrap(), before);
    // A missing share, the same share twice, and not a manifest are refused, naming why.
    check_exit(&merge(&[all[0], all[1], all[3]]), 1, &["jobs in no manifest (a share missing or failed?): 3 (1 of 6)"]);
    check_exit(&merge(&[all[0], all[0], all[1], all[2], all[3]]), 1, &["job 1 is in both", "overlap"]);
    let png = shares.join("wood_1.png");
    check_exit(&merge(&[png.to_str().unwrap()]), 1, &["wood_1.png: not a Patina manifest"]);
    check_exit(&patina(&["bake", "graphs/wood.ron", "-o", "x.png", "--shard", "5/4"]), 2, &["1 <= K <= N"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_file_is_named_and_its_reason_said_once() {
    for args in [
        &["bake", "graphs/no_such.ron", "-o", "x.png"][..],
        &["bake-mesh", "no_such.obj", "--maps", "ao", "-o", "maps"],
    ] {
        let o = patina(args);
        check_exit(&o, 1, &["cannot read", "no_such", "No such file or directory"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(stderr.matches("No such file or directory").count(), 1, "{stderr}");
    }
}
