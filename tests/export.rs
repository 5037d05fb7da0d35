//! `patina export`: presets, packed channels against the separate bakes, the glTF scene
//! loaded back, the MaterialX material's files, user presets and the errors.
// Test code: a panic is a failed test, so its helpers may unwrap (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used)]

mod common;

use common::check_exit;
use std::path::{Path, PathBuf};
use std::process::Output;

/// `patina ARGS` with the user's preset folder in this test's own `config`.
fn patina_in(config: &Path, args: &[&str]) -> Output {
    common::patina_with(args, &[("PATINA_CONFIG_DIR", config)])
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("export", name)
}

/// The 8-bit components of a PNG, and how many there are per pixel.
fn pixels(path: &Path) -> (Vec<u8>, usize) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let comps = img.color().channel_count() as usize;
    (img.into_bytes(), comps)
}

/// Component `k` of every pixel of `path`.
fn component(path: &Path, k: usize) -> Vec<u8> {
    let (data, comps) = pixels(path);
    data.into_iter().skip(k).step_by(comps).collect()
}

fn max_difference(a: &[u8], b: &[u8]) -> u8 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

#[test]
fn packed_channels_hold_the_values_of_the_separate_bakes() {
    let dir = scratch("packed");
    let cfg = dir.join("config");
    let separate = dir.join("sep");
    std::fs::create_dir_all(&separate).unwrap();
    let graph = "graphs/brick_wall.ron";
    let base = separate.join("b.png");
    let o = patina_in(&cfg, &["bake", graph, "-o", base.to_str().unwrap(), "--size", "48", "--channel", "all"]);
    check_exit(&o, 0, &[]);
    let sep = |c: &str| separate.join(format!("b_{c}.png"));
    for preset in ["gltf", "unreal", "unity_hdrp", "godot", "bevy", "separate"] {
        let out = dir.join(preset);
        let o = patina_in(&cfg, &["export", graph, "--preset", preset, "-o", out.to_str().unwrap(), "--size", "48"]);
        check_exit(&o, 0, &["wrote"]);
    }
    let roughness = component(&sep("roughness"), 0);
    let occlusion = component(&sep("occlusion"), 0);
    assert!(occlusion.iter().any(|&v| v < 200), "the example's occlusion is wired");
    // ORM: exactly the grey bakes.
    for orm in ["gltf/brick_wall_orm.png", "unreal/T_brick_wall_ORM.png", "godot/brick_wall_orm.png"] {
        let orm = dir.join(orm);
        assert_eq!(component(&orm, 0), occlusion, "{}: R", orm.display());
        assert_eq!(component(&orm, 1), roughness, "{}: G", orm.display());
        assert_eq!(component(&orm, 2), component(&sep("metallic"), 0), "{}: B", orm.display());
    }
    // Base colour: the same sRGB bytes.
    assert_eq!(pixels(&dir.join("gltf/brick_wall_base_color.png")), pixels(&sep("base_color")));
    let hdrp_base = dir.join("unity_hdrp/brick_wall_BaseMap.png");
    assert_eq!(pixels(&hdrp_base).1, 4);
    for k in 0..3 {
        assert_eq!(component(&hdrp_base, k), component(&sep("base_color"), k));
    }
    assert_eq!(component(&hdrp_base, 3), component(&sep("alpha"), 0));
    // HDRP mask map: smoothness = 1 - roughness (to one level: rounding), a white detail mask.
    let mask = dir.join("unity_hdrp/brick_wall_MaskMap.png");
    assert_eq!(component(&mask, 0), component(&sep("metallic"), 0));
    assert_eq!(component(&mask, 1), occlusion);
    assert!(component(&mask, 2).iter().all(|&v| v == 255));
    let smooth: Vec<u8> = roughness.iter().map(|r| 255 - r).collect();
    assert!(max_difference(&component(&mask, 3), &smooth) <= 1);
    // Unreal's normal map: DirectX, green inverted; red and blue unchanged.
    let (gl, dx) = (sep("normal"), dir.join("unreal/T_brick_wall_N.png"));
    let flipped: Vec<u8> = component(&gl, 1).iter().map(|g| 255 - g).collect();
    assert!(max_difference(&component(&dx, 1), &flipped) <= 1);
    assert_eq!(component(&dx, 0), component(&gl, 0));
    assert_eq!(component(&dx, 2), component(&gl, 2));
    // 16-bit height where the preset says so; Bevy's depth is 1 - height.
    let height = image::open(dir.join("godot/brick_wall_height.png")).unwrap();
    assert_eq!(height.color(), image::ColorType::L16);
    let depth = image::open(dir.join("bevy/brick_wall_depth.png")).unwrap().into_luma16().into_raw();
    let h = height.into_luma16().into_raw();
    assert!(h.iter().zip(&depth).all(|(a, b)| (*a as i32 + *b as i32 - 65535).abs() <= 1));
    // `separate` writes what `bake --channel all` does (height at 16 bits).
    assert_eq!(pixels(&dir.join("separate/brick_wall_roughness.png")), pixels(&sep("roughness")));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_gltf_scene_loads_back_with_its_textures_and_mesh() {
    let dir = scratch("gltf");
    let cfg = dir.join("config");
    for mesh in ["plane", "sphere"] {
        let out = dir.join(mesh);
        let o = patina_in(
            &cfg,
            &[
                "export",
                "graphs/wood.ron",
                "--preset",
                "gltf",
                "-o",
                out.to_str().unwrap(),
                "--size",
                "16",
                "--mesh",
                mesh,
            ],
        );
        check_exit(&o, 0, &["wood.gltf"]);
        let doc = gltf::Gltf::open(out.join("wood.gltf")).expect("valid glTF");
        let bin = std::fs::read(out.join("wood.bin")).unwrap();
        assert_eq!(doc.buffers().next().unwrap().length(), bin.len());
        let material = doc.materials().next().unwrap();
        let uri = |t: gltf::texture::Texture| match t.source().source() {
            gltf::image::Source::Uri { uri, .. } => uri.to_string(),
            _ => panic!("textures are files beside the scene"),
        };
        let pbr = material.pbr_metallic_roughness();
        assert_eq!(uri(pbr.base_color_texture().unwrap().texture()), "wood_base_color.png");
        assert_eq!(uri(pbr.metallic_roughness_texture().unwrap().texture()), "wood_orm.png");
        assert_eq!(uri(material.occlusion_texture().unwrap().texture()), "wood_orm.png");
        assert_eq!(uri(material.normal_texture().unwrap().texture()), "wood_normal.png");
        for image in doc.images() {
            if let gltf::image::Source::Uri { uri, .. } = image.source() {
                assert!(out.join(uri).is_file(), "{uri} is written");
            }
        }
        let primitive = doc.meshes().next().unwrap().primitives().next().unwrap();
        let reader = primitive.reader(|_| Some(&bin[..]));
        let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
        let tangents: Vec<[f32; 4]> = reader.read_tangents().unwrap().collect();
        let uvs: Vec<[f32; 2]> = reader.read_tex_coords(0).unwrap().into_f32().collect();
        let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
        assert_eq!(tangents.len(), positions.len());
        assert_eq!(uvs.len(), positions.len());
        assert!(indices.iter().all(|&i| (i as usize) < positions.len()));
        match mesh {
            "plane" => assert_eq!((positions.len(), indices.len()), (4, 6)),
            _ => {
                assert!(positions.len() > 1000);
                let radius = |p: &[f32; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                assert!(positions.iter().all(|p| (radius(p) - 1.0).abs() < 1e-4));
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn user_presets_batches_manifests_and_errors() {
    let dir = scratch("user");
    let cfg = dir.join("config");
    std::fs::create_dir_all(cfg.join("presets")).unwrap();
    // A user's preset: grey and alpha in one PNG, and a linear 32-bit EXR of the colour.
    std::fs::write(
        cfg.join("presets/mine.ron"),
        r#"(doc: "Mine.", normal: directx, files: [
            (name: "{graph}_{seed}_{channel}.png", channels: ["roughness", "1 - roughness"]),
            (name: "{graph}_{seed}_color.exr", channels: ["base_color"], bits: 32),
        ])"#,
    )
    .unwrap();
    let o = patina_in(&cfg, &["export", "--list-presets"]);
    check_exit(&o, 0, &[]);
    let listing = String::from_utf8_lossy(&o.stdout);
    assert!(listing.contains("mine ("), "{listing}");
    assert!(listing.contains("[roughness, 1 - roughness]"), "{listing}");
    assert!(listing.contains("gltf (shipped)") && listing.contains("{graph}_orm.png"), "{listing}");

    let out = dir.join("out/deeper");
    let o = patina_in(
        &cfg,
        &[
            "export",
            "graphs/wood.ron",
            "graphs/marble.ron",
            "--preset",
            "mine",
            "-o",
            out.to_str().unwrap(),
            "--size",
            "8",
            "--seeds",
            "1..2",
            "--json",
        ],
    );
    check_exit(&o, 0, &[]);
    let la = image::open(out.join("wood_2_roughness.png")).unwrap();
    assert_eq!(la.color(), image::ColorType::La8, "the missing folder was created and the file has two components");
    assert!(out.join("marble_1_color.exr").is_file());
    let json = String::from_utf8_lossy(&o.stdout);
    assert_eq!(json.matches(r#""sha256": ""#).count(), 8, "{json}");
    assert!(json.contains(r#""preset": "mine""#) && json.contains(r#""holds": "roughness, 1 - roughness""#));

    // Errors.
    let x = dir.join("x");
    let x = x.to_str().unwrap();
    let o = patina_in(&cfg, &["export", "graphs/wood.ron", "--preset", "gltff", "-o", x]);
    check_exit(&o, 2, &["there is no export preset `gltff`", "separate, gltf, unreal"]);
    std::fs::write(cfg.join("presets/flat.ron"), r#"(files: [(name: "height.png", channels: ["height"])])"#).unwrap();
    let o = patina_in(&cfg, &["export", "graphs/wood.ron", "graphs/fbm.ron", "--preset", "flat", "-o", x]);
    check_exit(&o, 2, &["put `{graph}` in the folder"]);
    let o = patina_in(&cfg, &["export", "graphs/wood.ron", "--preset", "gltf", "-o", x, "--seeds", "1..2"]);
    check_exit(&o, 2, &["put `{seed}` in the folder"]);
    let o = patina_in(&cfg, &["export", "graphs/wood.ron", "--preset", "gltf"]);
    check_exit(&o, 2, &["--output"]);
    let o = patina_in(&cfg, &["export", "graphs/wood.ron", "--preset", "gltf", "-o", x, "--set", "grain.octaves=99"]);
    check_exit(&o, 1, &["parameter `octaves`: 99 is out of range"]);
    std::fs::write(cfg.join("presets/broken.ron"), "(files: [(name: \"a.png\", chanels: [])])").unwrap();
    let o = patina_in(&cfg, &["export", "--list-presets"]);
    check_exit(&o, 1, &["broken.ron: 1:"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_materialx_material_reads_the_files_written_beside_it() {
    let dir = scratch("materialx");
    let cfg = dir.join("config");
    for shader in ["gltf_pbr", "standard_surface", "open_pbr_surface"] {
        let out = dir.join(shader);
        let o = patina_in(
            &cfg,
            &[
                "export",
                "graphs/parquet.ron",
                "--preset",
                "materialx",
                "--shader",
                shader,
                "--materialx",
                "baked",
                "-o",
                out.to_str().unwrap(),
                "--size",
                "16",
            ],
        );
        check_exit(&o, 0, &[]);
        let text = std::fs::read_to_string(out.join("parquet.mtlx")).unwrap();
        assert!(text.contains(&format!("<{shader} name=\"SR_parquet\" type=\"surfaceshader\">")), "{text}");
        assert!(text.contains("<surfacematerial name=\"M_parquet\" type=\"material\">"), "{text}");
        // Every file the material reads is there, and holds what its role needs.
        let files: Vec<&str> =
            text.split("type=\"filename\" value=\"").skip(1).filter_map(|rest| rest.split('"').next()).collect();
        assert_eq!(files.len(), if shader == "gltf_pbr" { 5 } else { 4 }, "{text}");
        for file in files {
            let (_, comps) = pixels(&out.join(file));
            let colour = file.ends_with("base_color.png") || file.ends_with("normal.png");
            assert_eq!(comps, if colour { 3 } else { 1 }, "{file}");
        }
        assert!(text.contains("value=\"parquet_base_color.png\" colorspace=\"srgb_texture\""), "{text}");
    }
    // `--shader` belongs to a MaterialX preset.
    let o = patina_in(
        &cfg,
        &[
            "export",
            "graphs/parquet.ron",
            "--preset",
            "gltf",
            "--shader",
            "open_pbr_surface",
            "-o",
            dir.join("x").to_str().unwrap(),
        ],
    );
    check_exit(&o, 2, &["--shader: preset `gltf` writes no MaterialX material"]);
}

#[test]
fn the_materialx_graph_is_translated_with_what_has_no_counterpart_baked_beside_it() {
    let dir = scratch("materialx-graph");
    let cfg = dir.join("config");
    let export = |graph: &str, mode: &str| {
        let out = dir.join(format!("{mode}-{graph}"));
        let args = [
            "export",
            graph,
            "--preset",
            "materialx",
            "--materialx",
            mode,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "16",
        ];
        (patina_in(&cfg, &args), out)
    };
    // Hybrid: the ramps and maths translated, the fBm baked once as a 16-bit grey PNG.
    let (o, out) = export("graphs/fbm.ron", "hybrid");
    check_exit(&o, 0, &[]);
    let text = std::fs::read_to_string(out.join("fbm.mtlx")).unwrap();
    assert!(text.contains("<!-- fbm: Patina's graph as a MaterialX material. -->"), "{text}");
    assert!(text.contains("<mix ") && text.contains(r#"<convert name="base_color_rgb" type="color3">"#), "{text}");
    assert_eq!(text.matches("type=\"filename\"").count(), 2, "the fBm and the normal map: {text}");
    let (_, comps) = pixels(&out.join("fbm_node_fbm_value.png"));
    assert_eq!(comps, 1);
    // Procedural: MaterialX's own noise, nothing baked but the normal map.
    let (o, out) = export("graphs/fbm.ron", "procedural");
    check_exit(&o, 0, &[]);
    let text = std::fs::read_to_string(out.join("fbm.mtlx")).unwrap();
    assert!(text.contains("<fractal3d ") && !text.contains("fbm_node_fbm_value.png"), "{text}");
    // A node without a counterpart refuses procedural mode before any work.
    let (o, out) = export("graphs/reaction_diffusion.ron", "procedural");
    check_exit(&o, 1, &["node `rd` (reaction_diffusion) has no MaterialX counterpart: export with --materialx hybrid"]);
    assert!(!out.join("reaction_diffusion.mtlx").exists() && !out.join("reaction_diffusion_base_color.png").exists());
    let (o, _) = export("graphs/wood.ron", "painted");
    check_exit(&o, 2, &["`painted` is not a MaterialX mode: hybrid, baked, procedural"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
