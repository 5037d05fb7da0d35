//! `patina bake-mesh` as scripts use it: the files, the manifest, exit codes and messages.
#![allow(clippy::unwrap_used)]

mod common;

use common::{check_exit, patina_with};

fn patina(args: &[&str]) -> std::process::Output {
    patina_with(args, &[])
}

#[test]
fn bake_mesh_writes_each_map_beside_a_manifest() {
    let dir = common::scratch("mesh", "maps");
    let out = dir.join("maps");
    let o = out.to_str().unwrap();
    let args = [
        "bake-mesh",
        "graphs/meshes/crate.obj",
        "--maps",
        "ao,curvature,id,position",
        "-o",
        o,
        "--size",
        "64",
        "--rays",
        "8",
        "--json",
    ];
    let run = patina(&args);
    check_exit(&run, 0, &["wrote"]);
    let manifest = String::from_utf8(run.stdout).unwrap();
    for map in ["ao", "curvature", "id", "position"] {
        let file = out.join(format!("crate_{map}.png"));
        let picture = image::open(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert_eq!((picture.width(), picture.height()), (64, 64));
        assert!(manifest.contains(&format!(r#""map": "{map}""#)), "{manifest}");
    }
    assert!(manifest.contains(r#""triangles": "#) && manifest.contains(r#""overlapping": 0.000000"#), "{manifest}");
    // The same bytes again: the manifest's hashes do not change.
    let again = String::from_utf8(patina(&args).stdout).unwrap();
    let hashes = |m: &str| m.split("sha256").skip(1).map(|s| s[4..68].to_string()).collect::<Vec<_>>();
    assert_eq!(hashes(&manifest), hashes(&again));
    assert_eq!(hashes(&manifest).len(), 4);
}

#[test]
fn bake_mesh_refuses_what_it_cannot_bake_naming_the_file() {
    let dir = common::scratch("mesh", "errors");
    let o = dir.to_str().unwrap();
    let flat = dir.join("flat.obj");
    std::fs::write(&flat, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let f = flat.to_str().unwrap();
    check_exit(&patina(&["bake-mesh", f, "--maps", "ao", "-o", o]), 1, &["flat.obj", "no texture coordinates"]);
    check_exit(&patina(&["bake-mesh", "missing.obj", "--maps", "ao", "-o", o]), 1, &["missing.obj"]);
    check_exit(
        &patina(&["bake-mesh", "graphs/meshes/crate.obj", "--maps", "normal", "-o", o]),
        1,
        &["normal map", "--high"],
    );
    check_exit(
        &patina(&["bake-mesh", "graphs/meshes/crate.obj", "--maps", "shine", "-o", o]),
        2,
        &["`shine` is not a map"],
    );
    check_exit(
        &patina(&[
            "bake-mesh",
            "graphs/meshes/crate.obj",
            "--maps",
            "ao",
            "-o",
            o,
            "--size",
            "8192",
            "--max-memory",
            "10MB",
        ]),
        1,
        &["crate.obj", "over the limit"],
    );
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| e.unwrap().path().extension().is_some_and(|x| x == "obj")));
}
