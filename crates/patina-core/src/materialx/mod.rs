//! MaterialX documents (`.mtlx`, MaterialX 1.39) of a material: a `surfacematerial` whose
//! surface shader (glTF PBR, Autodesk Standard Surface or OpenPBR Surface) reads a
//! nodegraph: the files an export wrote through `tiledimage` nodes (and a `normalmap`),
//! and, in hybrid and procedural mode, the graph's nodes translated ([`translate`]).
//!
//! CI checks every example's document with the MaterialX library itself: it loads with
//! the standard libraries, `validate()` passes and its GLSL generator makes a shader of it
//! (`.ci/validate-mtlx.py`).

use std::fmt::Write as _;

pub mod translate;

pub use translate::{Fidelity, Mode};

/// The surface shader a MaterialX document uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shader {
    /// glTF 2.0's metallic-roughness model (`gltf_pbr`): the only one with an occlusion input.
    #[default]
    GltfPbr,
    /// Autodesk Standard Surface (`standard_surface`).
    StandardSurface,
    /// OpenPBR Surface (`open_pbr_surface`).
    OpenPbrSurface,
}

impl Shader {
    /// Every shader, in the order the command line lists them.
    pub const ALL: [Shader; 3] = [Shader::GltfPbr, Shader::StandardSurface, Shader::OpenPbrSurface];

    /// Its MaterialX node name (what `--shader` takes).
    pub fn name(self) -> &'static str {
        match self {
            Shader::GltfPbr => "gltf_pbr",
            Shader::StandardSurface => "standard_surface",
            Shader::OpenPbrSurface => "open_pbr_surface",
        }
    }

    /// The shader called `name`.
    pub fn from_name(name: &str) -> Option<Shader> {
        Shader::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The shader's input a role feeds, if it has one.
    fn input(self, role: Role) -> Option<&'static str> {
        use Role::*;
        Some(match (self, role) {
            (_, BaseColor) => "base_color",
            (Shader::GltfPbr, Roughness) => "roughness",
            (_, Roughness) => "specular_roughness",
            (Shader::GltfPbr, Metallic) => "metallic",
            (Shader::StandardSurface, Metallic) => "metalness",
            (Shader::OpenPbrSurface, Metallic) => "base_metalness",
            (Shader::OpenPbrSurface, Normal) => "geometry_normal",
            (_, Normal) => "normal",
            (Shader::GltfPbr, Occlusion) => "occlusion",
            (_, Occlusion) => return None,
        })
    }
}

/// What a baked file plays in the material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The base colour (RGB).
    BaseColor,
    /// Roughness (grey).
    Roughness,
    /// Metallic (grey).
    Metallic,
    /// The tangent-space normal, OpenGL convention (RGB, 0.5 for 0).
    Normal,
    /// Ambient occlusion (grey).
    Occlusion,
}

impl Role {
    /// Its name in a preset's `materialx` section and in the document's node names.
    pub fn name(self) -> &'static str {
        match self {
            Role::BaseColor => "base_color",
            Role::Roughness => "roughness",
            Role::Metallic => "metallic",
            Role::Normal => "normal",
            Role::Occlusion => "occlusion",
        }
    }

    /// The MaterialX type of the value it gives.
    fn ty(self) -> &'static str {
        match self {
            Role::BaseColor => "color3",
            Role::Normal => "vector3",
            _ => "float",
        }
    }
}

/// A file the material reads: its role, its name beside the document, and whether its
/// colours are sRGB-encoded (only base colour ones are).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// What it plays.
    pub role: Role,
    /// Its file name, relative to the document.
    pub file: String,
    /// sRGB-encoded colours (`srgb_texture`), else linear.
    pub srgb: bool,
}

/// `name` as a MaterialX element name: letters, digits and underscores, not starting with
/// a digit.
pub fn valid_name(name: &str) -> String {
    let mut out: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out.insert(0, 'M');
    }
    out
}

/// `text` as the value of an XML attribute.
fn attribute(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The document of material `name` (the graph's name) using `shader`, reading `textures`.
/// A role the shader has no input for (occlusion outside glTF PBR) is left out.
pub fn document(name: &str, shader: Shader, textures: &[Texture]) -> String {
    graph_document(name, shader, textures, &translate::Translation::default(), &[])
}

/// [`document`] whose nodegraph also holds `translation`, its node `node` giving role
/// `role` for each of `roles` (a colour as Patina's RGBA, a number as a float).
pub fn graph_document(
    name: &str,
    shader: Shader,
    textures: &[Texture],
    translation: &translate::Translation,
    roles: &[(Role, String)],
) -> String {
    let id = valid_name(name);
    let used: Vec<(&Texture, &str)> = textures.iter().filter_map(|t| Some((t, shader.input(t.role)?))).collect();
    let roles: Vec<&(Role, String)> = roles.iter().filter(|(r, _)| shader.input(*r).is_some()).collect();
    let mut x = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(x, r#"<?xml version="1.0"?>"#);
    let what = if roles.is_empty() { "Patina's baked maps" } else { "Patina's graph" };
    let _ = writeln!(x, r#"<!-- {}: {what} as a MaterialX material. -->"#, attribute(name));
    let _ = writeln!(x, r#"<materialx version="1.39" colorspace="lin_rec709">"#);
    x.push_str(&translation.definitions);
    let _ = writeln!(x, r#"  <nodegraph name="NG_{id}">"#);
    for i in &translation.interface {
        let doc = if i.doc.is_empty() { String::new() } else { format!(r#" doc="{}""#, attribute(&i.doc)) };
        let _ = writeln!(x, r#"    <input name="{}" type="{}" value="{}"{doc} />"#, i.name, i.ty, i.value);
    }
    for (t, _) in &used {
        let (role, ty) = (t.role.name(), t.role.ty());
        let space = if t.srgb { r#" colorspace="srgb_texture""# } else { "" };
        let _ = writeln!(x, r#"    <tiledimage name="{role}_image" type="{ty}">"#);
        let _ = writeln!(x, r#"      <input name="file" type="filename" value="{}"{space} />"#, attribute(&t.file));
        let _ = writeln!(x, r#"    </tiledimage>"#);
        if t.role == Role::Normal {
            let _ = writeln!(x, r#"    <normalmap name="normal_map" type="vector3">"#);
            let _ = writeln!(x, r#"      <input name="in" type="vector3" nodename="normal_image" />"#);
            let _ = writeln!(x, r#"    </normalmap>"#);
        }
    }
    x.push_str(&translation.xml);
    let mut outputs: Vec<(Role, String)> = used
        .iter()
        .map(|(t, _)| {
            (t.role, if t.role == Role::Normal { "normal_map".into() } else { format!("{}_image", t.role.name()) })
        })
        .collect();
    for (role, node) in &roles {
        let node = if *role == Role::BaseColor {
            // Patina's colours are RGBA; the shaders take RGB.
            let _ = writeln!(x, r#"    <convert name="base_color_rgb" type="color3">"#);
            let _ = writeln!(x, r#"      <input name="in" type="color4" nodename="{node}" />"#);
            let _ = writeln!(x, r#"    </convert>"#);
            "base_color_rgb".to_string()
        } else {
            node.clone()
        };
        outputs.push((*role, node));
    }
    for (role, node) in &outputs {
        let _ = writeln!(x, r#"    <output name="{}_out" type="{}" nodename="{node}" />"#, role.name(), role.ty());
    }
    let _ = writeln!(x, r#"  </nodegraph>"#);
    let _ = writeln!(x, r#"  <{} name="SR_{id}" type="surfaceshader">"#, shader.name());
    for (role, _) in &outputs {
        let (input, ty) = (shader.input(*role).expect("a used role"), role.ty());
        let _ =
            writeln!(x, r#"    <input name="{input}" type="{ty}" nodegraph="NG_{id}" output="{}_out" />"#, role.name());
    }
    let _ = writeln!(x, r#"  </{}>"#, shader.name());
    let _ = writeln!(x, r#"  <surfacematerial name="M_{id}" type="material">"#);
    let _ = writeln!(x, r#"    <input name="surfaceshader" type="surfaceshader" nodename="SR_{id}" />"#);
    let _ = writeln!(x, r#"  </surfacematerial>"#);
    let _ = writeln!(x, r#"</materialx>"#);
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maps() -> Vec<Texture> {
        let t = |role, file: &str, srgb| Texture { role, file: file.into(), srgb };
        vec![
            t(Role::BaseColor, "a & b_base_color.png", true),
            t(Role::Roughness, "r.png", false),
            t(Role::Metallic, "m.png", false),
            t(Role::Normal, "n.png", false),
            t(Role::Occlusion, "o.png", false),
        ]
    }

    #[test]
    fn each_shader_gets_its_own_inputs() {
        let gltf = document("3 planks", Shader::GltfPbr, &maps());
        assert!(gltf.contains(r#"<gltf_pbr name="SR_M3_planks" type="surfaceshader">"#), "{gltf}");
        assert!(gltf.contains(r#"<input name="occlusion" type="float" nodegraph="NG_M3_planks""#));
        assert!(gltf.contains(r#"value="a &amp; b_base_color.png" colorspace="srgb_texture""#));
        assert!(gltf.contains(r#"<output name="normal_out" type="vector3" nodename="normal_map" />"#));
        let standard = document("wood", Shader::StandardSurface, &maps());
        assert!(standard.contains(r#"<input name="metalness" type="float""#));
        assert!(standard.contains(r#"<input name="specular_roughness" type="float""#));
        assert!(!standard.contains("occlusion"), "Standard Surface has no occlusion input");
        let open = document("wood", Shader::OpenPbrSurface, &maps());
        assert!(open.contains(r#"<input name="geometry_normal" type="vector3""#));
        assert!(open.contains(r#"<input name="base_metalness" type="float""#));
    }

    #[test]
    fn names_are_valid_materialx_names() {
        assert_eq!(valid_name("brick wall-2"), "brick_wall_2");
        assert_eq!(valid_name("_x"), "M_x");
        assert_eq!(Shader::from_name("open_pbr_surface"), Some(Shader::OpenPbrSurface));
        assert_eq!(Shader::from_name("phong"), None);
    }
}
