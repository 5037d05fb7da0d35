//! Export presets: the files a bake writes for where the textures go (an engine, a glTF
//! viewer), with channels packed into the red, green, blue and alpha of one file.
//!
//! A preset is data, a RON file (the shipped ones are in `presets/`, documented in
//! `docs/export-presets.md`): a normal map convention, a list of files, each with a name
//! pattern, the sources of its components, a format, bits and a colour space, and for the
//! glTF preset which file plays which part of a glTF material. [`Presets::load`] finds the
//! shipped presets, then the user's folders (a user's preset of the same name wins).

pub use crate::bake::Written;
use crate::bake::{self, BakeError, BitDepth, Channel, Format, Image, Pixels};
use crate::ir::Program;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The presets shipped with Patina, by name.
const BUILT_IN: [(&str, &str); 7] = [
    ("separate", include_str!("../../../presets/separate.ron")),
    ("gltf", include_str!("../../../presets/gltf.ron")),
    ("unreal", include_str!("../../../presets/unreal.ron")),
    ("unity_hdrp", include_str!("../../../presets/unity_hdrp.ron")),
    ("godot", include_str!("../../../presets/godot.ron")),
    ("bevy", include_str!("../../../presets/bevy.ron")),
    ("materialx", include_str!("../../../presets/materialx.ron")),
];

/// Which way a normal map's green channel points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalConvention {
    /// +Y up the image: glTF, Blender, Godot, Unity, Bevy.
    OpenGl,
    /// +Y down the image: Unreal, many DirectX engines.
    DirectX,
}

/// How a file's base colour values are stored (data channels are always linear).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    /// sRGB-encoded, as colour textures usually are (the default for PNG).
    Srgb,
    /// Linear (the default for EXR).
    Linear,
}

/// Where one component of a packed file comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// A component of a channel (0 for grey channels), inverted (`1 - v`) or not.
    Channel {
        /// The channel.
        channel: Channel,
        /// Which of its components.
        component: usize,
        /// Whether the file stores `1 - v` (smoothness from roughness).
        invert: bool,
    },
    /// The same value everywhere.
    Constant(f32),
}

/// One file of a preset, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct PackedFile {
    /// The name pattern: `{graph}`, `{seed}`, `{channel}` are replaced.
    pub name: String,
    /// What the preset file says its components are (for listings).
    pub sources_text: Vec<String>,
    /// One source per component (1 to 4).
    pub sources: Vec<Source>,
    /// The format, from the name's extension.
    pub format: Format,
    /// Bits per component.
    pub bits: BitDepth,
    /// How base colour values are stored.
    pub color_space: ColorSpace,
}

/// Which files a glTF material uses, by their name patterns.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(rename = "gltf", deny_unknown_fields)]
pub struct GltfRoles {
    /// The base colour texture (RGB, sRGB; alpha as A if present).
    #[serde(default)]
    pub base_color: Option<String>,
    /// The metallic-roughness texture (roughness in G, metallic in B).
    #[serde(default)]
    pub metallic_roughness: Option<String>,
    /// The occlusion texture (R).
    #[serde(default)]
    pub occlusion: Option<String>,
    /// The normal texture (OpenGL convention).
    #[serde(default)]
    pub normal: Option<String>,
}

/// Which files a MaterialX material reads, by their name patterns: each holds its
/// channel alone (a grey file, or the three components of the base colour or normal).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(rename = "materialx", deny_unknown_fields)]
pub struct MaterialXRoles {
    /// The base colour.
    #[serde(default)]
    pub base_color: Option<String>,
    /// Roughness.
    #[serde(default)]
    pub roughness: Option<String>,
    /// Metallic.
    #[serde(default)]
    pub metallic: Option<String>,
    /// The normal map (OpenGL convention).
    #[serde(default)]
    pub normal: Option<String>,
    /// Ambient occlusion (glTF PBR reads it; the other shaders have no such input).
    #[serde(default)]
    pub occlusion: Option<String>,
}

impl MaterialXRoles {
    /// Each role and the file named for it.
    fn each(&self) -> [(crate::materialx::Role, Channel, &Option<String>); 5] {
        use crate::materialx::Role;
        [
            (Role::BaseColor, Channel::BaseColor, &self.base_color),
            (Role::Roughness, Channel::Roughness, &self.roughness),
            (Role::Metallic, Channel::Metallic, &self.metallic),
            (Role::Normal, Channel::Normal, &self.normal),
            (Role::Occlusion, Channel::Occlusion, &self.occlusion),
        ]
    }
}

/// An export preset, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// Its name (the file's stem).
    pub name: String,
    /// What it is for, for people.
    pub doc: String,
    /// Where it was read from (`None`: shipped with Patina).
    pub origin: Option<PathBuf>,
    /// The normal maps' convention.
    pub normal: NormalConvention,
    /// The files it writes.
    pub files: Vec<PackedFile>,
    /// With a glTF section, it also writes `{graph}.gltf` and `{graph}.bin`.
    pub gltf: Option<GltfRoles>,
    /// With a MaterialX section, it also writes `{graph}.mtlx`.
    pub materialx: Option<MaterialXRoles>,
}

/// A preset file as written.
#[derive(Deserialize)]
#[serde(rename = "preset", deny_unknown_fields)]
struct PresetText {
    #[serde(default)]
    doc: String,
    #[serde(default = "opengl")]
    normal: NormalConvention,
    files: Vec<FileText>,
    #[serde(default)]
    gltf: Option<GltfRoles>,
    #[serde(default)]
    materialx: Option<MaterialXRoles>,
}

fn opengl() -> NormalConvention {
    NormalConvention::OpenGl
}

/// One file of a preset as written.
#[derive(Deserialize)]
#[serde(rename = "file", deny_unknown_fields)]
struct FileText {
    name: String,
    channels: Vec<String>,
    #[serde(default)]
    bits: Option<u8>,
    #[serde(default)]
    color_space: Option<ColorSpace>,
}

/// Why a preset could not be used.
#[derive(Debug, thiserror::Error)]
pub enum PresetError {
    /// The file could not be read or parsed, or says something impossible.
    #[error("{origin}: {message}")]
    Invalid {
        /// The preset file (or the shipped preset's name).
        origin: String,
        /// What is wrong, and where in it.
        message: String,
    },
    /// No preset has this name.
    #[error("there is no export preset `{name}`; the presets are: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
}

impl Preset {
    /// Parses and checks the preset text `text` called `name`, read from `origin`.
    pub fn parse(name: &str, text: &str, origin: Option<&Path>) -> Result<Preset, PresetError> {
        let where_ = origin.map_or_else(|| format!("preset `{name}`"), |p| p.display().to_string());
        let invalid = |message: String| PresetError::Invalid { origin: where_.clone(), message };
        let t: PresetText = crate::file::options()
            .from_str(text)
            .map_err(|e| invalid(format!("{}:{}: {}", e.span.start.line, e.span.start.col, e.code)))?;
        if t.files.is_empty() {
            return Err(invalid("a preset writes at least one file: `files` is empty".into()));
        }
        let files = t.files.iter().map(|f| packed_file(f).map_err(&invalid)).collect::<Result<Vec<_>, _>>()?;
        let preset = Preset {
            name: name.to_string(),
            doc: t.doc,
            origin: origin.map(Path::to_path_buf),
            normal: t.normal,
            files,
            gltf: t.gltf,
            materialx: t.materialx,
        };
        preset.check_gltf().map_err(&invalid)?;
        preset.check_materialx().map_err(invalid)?;
        Ok(preset)
    }

    /// The channels the files need, in [`Channel::ALL`]'s order.
    pub fn channels(&self) -> Vec<Channel> {
        let used = |c: Channel| {
            self.files
                .iter()
                .flat_map(|f| &f.sources)
                .any(|s| matches!(s, Source::Channel { channel, .. } if *channel == c))
        };
        Channel::ALL.into_iter().filter(|&c| used(c)).collect()
    }

    /// The file whose name pattern is `name`.
    fn file(&self, name: &str) -> Option<&PackedFile> {
        self.files.iter().find(|f| f.name == name)
    }

    /// A glTF section must name files of this preset laid out as glTF reads them.
    fn check_gltf(&self) -> Result<(), String> {
        let Some(roles) = &self.gltf else { return Ok(()) };
        let comp = |channel, component| Source::Channel { channel, component, invert: false };
        let wants: [Role<'_>; 4] = [
            (
                "base_color",
                &roles.base_color,
                (0..3).map(|i| (i, comp(Channel::BaseColor, i))).collect(),
                "the base colour in R, G and B",
            ),
            (
                "metallic_roughness",
                &roles.metallic_roughness,
                vec![(1, comp(Channel::Roughness, 0)), (2, comp(Channel::Metallic, 0))],
                "roughness in G and metallic in B",
            ),
            ("occlusion", &roles.occlusion, vec![(0, comp(Channel::Occlusion, 0))], "occlusion in R"),
            ("normal", &roles.normal, (0..3).map(|i| (i, comp(Channel::Normal, i))).collect(), "the normal in R, G, B"),
        ];
        for (role, name, layout, said) in wants {
            let Some(name) = name else { continue };
            let file =
                self.file(name).ok_or_else(|| format!("gltf.{role}: `{name}` is not one of the preset's files"))?;
            if file.format != Format::Png {
                return Err(format!("gltf.{role}: `{name}`: glTF textures are PNG or JPEG files"));
            }
            if layout.iter().any(|(i, s)| file.sources.get(*i) != Some(s)) {
                return Err(format!("gltf.{role}: `{name}` must hold {said}"));
            }
            if role == "base_color" && file.color_space != ColorSpace::Srgb {
                return Err(format!("gltf.base_color: `{name}`: glTF base colour textures are sRGB"));
            }
        }
        if roles.normal.is_some() && self.normal != NormalConvention::OpenGl {
            return Err("gltf.normal: glTF normal maps are OpenGL (+Y up): set `normal: opengl`".into());
        }
        Ok(())
    }
}

impl Preset {
    /// A MaterialX section must name files of this preset that each hold their channel
    /// alone, in order.
    fn check_materialx(&self) -> Result<(), String> {
        let Some(roles) = &self.materialx else { return Ok(()) };
        for (role, channel, name) in roles.each() {
            let Some(name) = name else { continue };
            let at = |m: &str| format!("materialx.{}: `{name}` {m}", role.name());
            let file = self.file(name).ok_or_else(|| at("is not one of the preset's files"))?;
            let alone =
                (0..channel.components()).map(|component| Source::Channel { channel, component, invert: false });
            if !file.sources.iter().copied().eq(alone) {
                return Err(at(&format!("must hold {} alone", channel.name())));
            }
        }
        if roles.normal.is_some() && self.normal != NormalConvention::OpenGl {
            return Err("materialx.normal: MaterialX normal maps are OpenGL (+Y up): set `normal: opengl`".into());
        }
        Ok(())
    }
}

/// A glTF role: its name, the file named for it, the components it reads (index and
/// source) and how to say them.
type Role<'a> = (&'static str, &'a Option<String>, Vec<(usize, Source)>, &'static str);

/// Checks one file of a preset.
fn packed_file(f: &FileText) -> Result<PackedFile, String> {
    let at = |m: String| format!("file `{}`: {m}", f.name);
    let format = Format::of(Path::new(&f.name))
        .ok_or_else(|| at("the name must end in .png or .exr (the format follows the extension)".into()))?;
    let bits = match (f.bits, format) {
        (None | Some(8), _) => BitDepth::Eight,
        (Some(16), _) => BitDepth::Sixteen,
        (Some(32), Format::Exr) => BitDepth::ThirtyTwo,
        (Some(32), Format::Png) => return Err(at("a PNG holds 8 or 16 bits; 32-bit floats need an .exr".into())),
        (Some(b), _) => return Err(at(format!("`bits: {b}`: bits are 8, 16 or 32 (EXR only)"))),
    };
    let mut sources = Vec::new();
    for text in &f.channels {
        sources.extend(parse_sources(text).map_err(|e| at(e.to_string()))?);
    }
    if sources.is_empty() || sources.len() > 4 {
        return Err(at(format!(
            "{} components: a file holds 1 (grey), 2 (grey and alpha), 3 (RGB) or 4 (RGBA)",
            sources.len()
        )));
    }
    let default_space = if format == Format::Exr { ColorSpace::Linear } else { ColorSpace::Srgb };
    Ok(PackedFile {
        name: f.name.clone(),
        sources_text: f.channels.clone(),
        sources,
        format,
        bits,
        color_space: f.color_space.unwrap_or(default_space),
    })
}

/// Why an entry of a preset's `channels` names no component.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SourceError {
    /// A number outside [0, 1].
    #[error("`{0}`: a constant component is a number in [0, 1]")]
    Constant(String),
    /// Neither a channel, a component of one, nor a number.
    #[error(
        "`{0}` is not a source: write a channel ({names}), one component of a colour one (base_color.r, \
         normal.g), `1 - ` before either to invert it, or a number in [0, 1]",
        names = channel_names()
    )]
    Unknown(String),
    /// A component of a grey channel.
    #[error("`{text}`: {} is grey, it has no `.{part}`", .channel.name())]
    Grey {
        /// The entry.
        text: String,
        /// Its channel.
        channel: Channel,
        /// The component asked for.
        part: String,
    },
}

fn channel_names() -> String {
    Channel::ALL.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
}

/// The components one entry of `channels` gives: `roughness`, `base_color` (3),
/// `base_color.g`, `1 - roughness`, or a number in [0, 1].
pub fn parse_sources(text: &str) -> Result<Vec<Source>, SourceError> {
    let t = text.trim();
    let (invert, rest) = match t.strip_prefix('1').map(str::trim_start).and_then(|r| r.strip_prefix('-')) {
        Some(rest) => (true, rest.trim()),
        None => (false, t),
    };
    if !invert {
        if let Ok(v) = t.parse::<f32>() {
            return if (0.0..=1.0).contains(&v) {
                Ok(vec![Source::Constant(v)])
            } else {
                Err(SourceError::Constant(t.to_string()))
            };
        }
    }
    let (name, part) = match rest.split_once('.') {
        Some((n, p)) => (n, Some(p)),
        None => (rest, None),
    };
    let bad = || SourceError::Unknown(t.to_string());
    let channel = Channel::from_name(name).ok_or_else(bad)?;
    let components: Vec<usize> = match part {
        None => (0..channel.components()).collect(),
        Some(p) => {
            let i = ["r", "g", "b"].iter().position(|c| *c == p).ok_or_else(bad)?;
            if i >= channel.components() {
                return Err(SourceError::Grey { text: t.to_string(), channel, part: p.to_string() });
            }
            vec![i]
        }
    };
    Ok(components.into_iter().map(|component| Source::Channel { channel, component, invert }).collect())
}

/// The shipped presets and the user's, found once.
#[derive(Clone, Debug, Default)]
pub struct Presets {
    /// Every preset, shipped ones first, by name; a user's preset replaces a shipped one.
    pub all: Vec<Preset>,
}

impl Presets {
    /// The shipped presets, then every `*.ron` in `dirs` (missing folders are skipped:
    /// the user's folder need not exist). A broken user preset is an error naming it.
    pub fn load(dirs: &[PathBuf]) -> Result<Presets, PresetError> {
        let mut all = Vec::new();
        for (name, text) in BUILT_IN {
            all.push(Preset::parse(name, text, None)?);
        }
        for dir in dirs {
            let Ok(entries) = std::fs::read_dir(dir) else { continue };
            let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
            paths.retain(|p| p.extension().is_some_and(|e| e == "ron"));
            paths.sort();
            for path in paths {
                let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| PresetError::Invalid { origin: path.display().to_string(), message: e.to_string() })?;
                let preset = Preset::parse(&name, &text, Some(&path))?;
                all.retain(|p| p.name != name);
                all.push(preset);
            }
        }
        Ok(Presets { all })
    }

    /// The preset called `name`.
    pub fn get(&self, name: &str) -> Result<&Preset, PresetError> {
        self.all.iter().find(|p| p.name == name).ok_or_else(|| PresetError::Unknown {
            name: name.to_string(),
            known: self.all.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
        })
    }
}

/// The user's preset folder: `presets` in Patina's settings folder.
pub fn user_dir() -> Option<PathBuf> {
    crate::file::config_dir().map(|d| d.join("presets"))
}

/// What an export is: the size, the graph's name and seed (for the file names), where,
/// and the mesh of a glTF file.
#[derive(Clone, Debug, Default)]
pub struct ExportRequest {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `{graph}` in the names.
    pub graph: String,
    /// `{seed}` in the names.
    pub seed: u32,
    /// The folder the files go to (it must exist).
    pub dir: PathBuf,
    /// The glTF file's mesh.
    pub mesh: crate::gltf::GltfMesh,
    /// The MaterialX document's surface shader.
    pub shader: crate::materialx::Shader,
    /// How the MaterialX document writes the graph: baked maps, translated nodes with the
    /// rest baked (the default), or translated nodes only.
    pub materialx: crate::materialx::Mode,
    /// The graph's exposed parameters: those translated nodes read become the MaterialX
    /// nodegraph's interface inputs.
    pub exposed: std::collections::BTreeMap<String, crate::graph::Exposed>,
}

/// `pattern` with the placeholders filled in.
pub fn file_name(pattern: &str, file: &PackedFile, request: &ExportRequest) -> String {
    let mut names: Vec<&str> = Vec::new();
    for s in &file.sources {
        if let Source::Channel { channel, .. } = s {
            if !names.contains(&channel.name()) {
                names.push(channel.name());
            }
        }
    }
    pattern
        .replace("{graph}", &request.graph)
        .replace("{seed}", &request.seed.to_string())
        .replace("{channel}", &names.join("_"))
}

/// Bakes the channels `preset` needs and writes its files (and its glTF scene) into
/// `request.dir`. `progress` and `cancel` are as for [`bake::bake`].
pub fn export(
    program: &Program,
    preset: &Preset,
    request: &ExportRequest,
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<Written>, BakeError> {
    // Translated first: a procedural export of a graph that cannot be is refused before
    // any work.
    let translated = match (&preset.materialx, request.materialx) {
        (Some(_), mode) if mode != crate::materialx::Mode::Baked => {
            let inputs = TRANSLATED.map(|(_, k)| k);
            Some(crate::materialx::translate::translate(program, mode, &request.graph, &inputs, &request.exposed)?)
        }
        _ => None,
    };
    let channels = preset.channels();
    let mut images = bake::bake(program, request.width, request.height, &channels, progress, cancel)?;
    if preset.normal == NormalConvention::DirectX {
        bake::to_directx(&mut images);
    }
    let mut written = write_preset(&images, preset, request)?;
    if let (Some(roles), Some((translation, nodes))) = (&preset.materialx, translated) {
        written.extend(write_graph_materialx(program, preset, roles, request, translation, &nodes)?);
    }
    Ok(written)
}

/// The roles a hybrid or procedural MaterialX document translates, and the Output node's
/// input each comes from (the normal map stays a baked file: Patina's is its own).
const TRANSLATED: [(crate::materialx::Role, usize); 4] = [
    (crate::materialx::Role::BaseColor, 0),
    (crate::materialx::Role::Roughness, 2),
    (crate::materialx::Role::Metallic, 3),
    (crate::materialx::Role::Occlusion, 5),
];

/// Writes `{graph}.mtlx` holding `translation` (its nodes `nodes` giving the [`TRANSLATED`]
/// roles), the normal map read from the preset's file, and the images the translation
/// reads, baked beside it as 16-bit PNGs.
fn write_graph_materialx(
    program: &Program,
    preset: &Preset,
    roles: &MaterialXRoles,
    request: &ExportRequest,
    mut translation: crate::materialx::translate::Translation,
    nodes: &[String],
) -> Result<Vec<Written>, BakeError> {
    let mut written = Vec::new();
    for k in 0..translation.images.len() {
        let image = &translation.images[k].clone();
        let path = request.dir.join(&image.file);
        let mut data = crate::materialx::translate::bake_image(program, image, request.width, request.height);
        crate::materialx::translate::finish(&mut translation, k, &mut data);
        let comps = image.ty.channels();
        let pixels = Pixels { data: &data, comps, width: request.width, height: request.height };
        bake::write_pixels(pixels, Format::Png, BitDepth::Sixteen, &path)?;
        let node = &program.nodes[image.node];
        let holds = format!("node `{}` ({}), output `{}`", node.id, node.def.id, node.def.outputs[image.output].name);
        written.push(Written { path, holds, format: "png", bits: 16 });
    }
    let mut textures = Vec::new();
    for (role, _, name) in roles.each() {
        let Some(file) = name.as_deref().and_then(|n| preset.file(n)) else { continue };
        if role == crate::materialx::Role::Normal {
            textures.push(crate::materialx::Texture { role, file: file_name(&file.name, file, request), srgb: false });
        }
    }
    let translated: Vec<(crate::materialx::Role, String)> =
        TRANSLATED.iter().zip(nodes).map(|((role, _), node)| (*role, node.clone())).collect();
    let text = crate::materialx::graph_document(&request.graph, request.shader, &textures, &translation, &translated);
    let path = request.dir.join(format!("{}.mtlx", request.graph));
    crate::file::write_atomic(&path, text.as_bytes())
        .map_err(|e| BakeError::Write { path: path.display().to_string(), message: e.to_string() })?;
    let holds = format!("MaterialX material ({}, {})", request.shader.name(), request.materialx.name());
    written.push(Written { path, holds, format: "mtlx", bits: 0 });
    Ok(written)
}

/// Writes `preset`'s files from baked `images` (which hold every channel it needs).
pub fn write_preset(images: &[Image], preset: &Preset, request: &ExportRequest) -> Result<Vec<Written>, BakeError> {
    let mut written = Vec::new();
    for file in &preset.files {
        let path = request.dir.join(file_name(&file.name, file, request));
        let data = pack(images, file, request.width, request.height);
        let pixels = Pixels { data: &data, comps: file.sources.len(), width: request.width, height: request.height };
        bake::write_pixels(pixels, file.format, file.bits, &path)?;
        let bits = file.bits.stored(file.format);
        written.push(Written { path, holds: file.sources_text.join(", "), format: file.format.name(), bits });
    }
    if let Some(roles) = &preset.gltf {
        let uri = |name: &Option<String>| {
            let file = preset.file(name.as_deref()?)?;
            Some(file_name(&file.name, file, request))
        };
        let textures = crate::gltf::Textures {
            base_color: uri(&roles.base_color),
            metallic_roughness: uri(&roles.metallic_roughness),
            occlusion: uri(&roles.occlusion),
            normal: uri(&roles.normal),
        };
        written.extend(crate::gltf::write(&request.dir, &request.graph, request.mesh, &textures)?);
    }
    // In hybrid and procedural mode `export` writes the graph's document instead.
    if let (Some(roles), crate::materialx::Mode::Baked) = (&preset.materialx, request.materialx) {
        written.push(write_materialx(preset, roles, request)?);
    }
    Ok(written)
}

/// Writes `{graph}.mtlx`, the material reading the files of `roles`.
fn write_materialx(preset: &Preset, roles: &MaterialXRoles, request: &ExportRequest) -> Result<Written, BakeError> {
    let mut textures = Vec::new();
    for (role, channel, name) in roles.each() {
        let Some(file) = name.as_deref().and_then(|n| preset.file(n)) else { continue };
        let srgb = channel == Channel::BaseColor && file.color_space == ColorSpace::Srgb;
        textures.push(crate::materialx::Texture { role, file: file_name(&file.name, file, request), srgb });
    }
    let text = crate::materialx::document(&request.graph, request.shader, &textures);
    let path = request.dir.join(format!("{}.mtlx", request.graph));
    crate::file::write_atomic(&path, text.as_bytes())
        .map_err(|e| BakeError::Write { path: path.display().to_string(), message: e.to_string() })?;
    let holds = format!("MaterialX material ({})", request.shader.name());
    Ok(Written { path, holds, format: "mtlx", bits: 0 })
}

/// The values of `file`'s components, interleaved.
fn pack(images: &[Image], file: &PackedFile, width: u32, height: u32) -> Vec<f32> {
    let pixels = width as usize * height as usize;
    let comps = file.sources.len();
    let mut out = vec![0.0; pixels * comps];
    for (k, source) in file.sources.iter().enumerate() {
        match *source {
            Source::Constant(v) => out.iter_mut().skip(k).step_by(comps).for_each(|o| *o = v),
            Source::Channel { channel, component, invert } => {
                let Some(image) = images.iter().find(|i| i.channel == channel) else { continue };
                let stride = channel.components();
                let decode = channel == Channel::BaseColor && file.color_space == ColorSpace::Linear;
                let values = image.data.iter().skip(component).step_by(stride);
                for (o, &v) in out.iter_mut().skip(k).step_by(comps).zip(values) {
                    let v = if decode { bake::srgb_decode(v) } else { v };
                    *o = if invert { 1.0 - v } else { v };
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_parse_and_expand() {
        let one = |channel, component, invert| Source::Channel { channel, component, invert };
        assert_eq!(parse_sources("roughness").unwrap(), vec![one(Channel::Roughness, 0, false)]);
        assert_eq!(parse_sources("1 - roughness").unwrap(), vec![one(Channel::Roughness, 0, true)]);
        assert_eq!(parse_sources("1-normal.g").unwrap(), vec![one(Channel::Normal, 1, true)]);
        assert_eq!(parse_sources("base_color").unwrap().len(), 3);
        assert_eq!(parse_sources("0.5").unwrap(), vec![Source::Constant(0.5)]);
        assert_eq!(parse_sources("1").unwrap(), vec![Source::Constant(1.0)]);
        assert!(parse_sources("roughnes").unwrap_err().to_string().contains("`roughnes` is not a source"));
        assert!(parse_sources("height.g").unwrap_err().to_string().contains("height is grey"));
        assert!(parse_sources("2").unwrap_err().to_string().contains("[0, 1]"));
    }

    #[test]
    fn every_shipped_preset_is_valid() {
        let presets = Presets::load(&[]).unwrap();
        let names: Vec<&str> = presets.all.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["separate", "gltf", "unreal", "unity_hdrp", "godot", "bevy", "materialx"]);
        assert!(presets.get("materialx").unwrap().materialx.is_some());
        assert_eq!(presets.get("separate").unwrap().channels(), Channel::ALL.to_vec());
        assert!(presets.get("gltf").unwrap().gltf.is_some());
        assert!(presets.get("nope").unwrap_err().to_string().contains("separate, gltf"));
    }

    #[test]
    fn broken_presets_say_where() {
        let err = |text: &str| Preset::parse("p", text, None).unwrap_err().to_string();
        assert!(err("(files: [(name: \"a.tga\", channels: [\"height\"])])").contains("must end in .png or .exr"));
        assert!(err("(files: [(name: \"a.png\", channels: [\"base_color\", \"height\", \"alpha\"])])")
            .contains("5 components"));
        assert!(err("(files: [(name: \"a.png\", bits: 32, channels: [\"height\"])])").contains("need an .exr"));
        assert!(err("(files: [(name: \"a.png\", channel: [\"height\"])])").contains("1:"));
        assert!(err("(files: [(name: \"a.png\", channels: [\"height\"])], gltf: (normal: \"b.png\"))")
            .contains("`b.png` is not one of the preset's files"));
        assert!(err("(files: [(name: \"a.png\", channels: [\"roughness\"])], gltf: (metallic_roughness: \"a.png\"))")
            .contains("roughness in G and metallic in B"));
        assert!(err(
            "(normal: directx, files: [(name: \"n.png\", channels: [\"normal\"])], gltf: (normal: \"n.png\"))"
        )
        .contains("OpenGL"));
        assert!(err(
            "(files: [(name: \"a.png\", channels: [\"roughness\", \"metallic\"])], materialx: (roughness: \"a.png\"))"
        )
        .contains("materialx.roughness: `a.png` must hold roughness alone"));
        assert!(err("(files: [(name: \"a.png\", channels: [\"height\"])], materialx: (normal: \"n.png\"))")
            .contains("materialx.normal: `n.png` is not one of the preset's files"));
    }
}
