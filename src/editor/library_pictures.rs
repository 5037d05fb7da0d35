//! The add-node menu's pictures of the library: each graph as a lit sphere, shaded on the
//! CPU from a small bake of its channels (base colour, normal, roughness, metallic,
//! occlusion), so it needs no GPU and runs off the UI thread. A picture is made once per
//! graph text: kept for the session and as a PNG in the settings folder
//! (`library-pictures/NAME-HASH.png`), so the next start reads it instead.

use crate::bake::{bake, Channel, Image};
use crate::graph::{Graph, GraphRef};
use crate::subgraph::{Context, Library, LibraryEntry};
use egui::{Color32, ColorImage, TextureHandle, TextureOptions};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::mpsc::{channel, Receiver};

/// Side of a picture, in pixels.
pub const SIDE: usize = 96;

/// Side of the bake a picture is shaded from.
const BAKE: u32 = 128;

/// The pictures made so far, and the worker making the others.
#[derive(Default)]
pub struct LibraryPictures {
    /// By graph name: its picture, and the text it was made from.
    done: BTreeMap<String, (u64, TextureHandle)>,
    /// Names asked for and not back yet.
    pending: BTreeSet<String>,
    results: Option<Receiver<(String, u64, Option<ColorImage>)>>,
}

impl LibraryPictures {
    /// Starts making the pictures `entries` lack (or whose graph changed), off the UI
    /// thread; `ctx` is asked to repaint as each arrives.
    pub fn request(&mut self, ctx: &egui::Context, entries: &[LibraryEntry], library: &Library) {
        let wanted: Vec<(String, u64, Graph)> = entries
            .iter()
            .filter(|e| !self.pending.contains(&e.name))
            .filter_map(|e| {
                let graph = definition(&e.name, library)?;
                let key = fingerprint(&graph);
                let current = self.done.get(&e.name).is_some_and(|(k, _)| *k == key);
                (!current).then(|| (e.name.clone(), key, graph))
            })
            .collect();
        if wanted.is_empty() {
            return;
        }
        let (send, receive) = channel();
        self.results = Some(receive);
        self.pending.extend(wanted.iter().map(|(n, _, _)| n.clone()));
        let (ctx, library) = (ctx.clone(), library.clone());
        std::thread::spawn(move || {
            let folder = crate::file::config_dir().map(|d| d.join("library-pictures"));
            for (name, key, graph) in wanted {
                let file = folder.as_ref().map(|d| d.join(format!("{name}-{key:016x}.png")));
                let picture = file.as_deref().and_then(read_picture).or_else(|| {
                    let made = sphere(&graph, &library)?;
                    if let Some(file) = &file {
                        write_picture(file, &made);
                    }
                    Some(made)
                });
                if send.send((name, key, picture)).is_err() {
                    return;
                }
                ctx.request_repaint();
            }
        });
    }

    /// Takes the pictures the worker has finished; whether any arrived.
    pub fn poll(&mut self, ctx: &egui::Context) -> bool {
        let Some(results) = &self.results else { return false };
        let mut any = false;
        while let Ok((name, key, picture)) = results.try_recv() {
            self.pending.remove(&name);
            if let Some(picture) = picture {
                let texture = ctx.load_texture(format!("library-{name}"), picture, TextureOptions::LINEAR);
                self.done.insert(name, (key, texture));
            }
            any = true;
        }
        any
    }

    /// Graph `name`'s picture, once made.
    pub fn get(&self, name: &str) -> Option<&TextureHandle> {
        self.done.get(name).map(|(_, t)| t)
    }

    /// Whether pictures are still being made.
    pub fn busy(&self) -> bool {
        !self.pending.is_empty()
    }
}

fn definition(name: &str, library: &Library) -> Option<Graph> {
    let cx = Context { library, ..Context::default() };
    crate::subgraph::definition(&GraphRef::Library(name.to_string()), &Graph::default(), &cx).ok()
}

/// What a picture depends on: the graph as written.
fn fingerprint(graph: &Graph) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    crate::file::to_string(graph).hash(&mut h);
    h.finish()
}

/// A picture saved by an earlier session, if `file` holds one of the right size.
fn read_picture(file: &std::path::Path) -> Option<ColorImage> {
    let image = image::open(file).ok()?.to_rgba8();
    if image.dimensions() != (SIDE as u32, SIDE as u32) {
        return None;
    }
    Some(ColorImage::from_rgba_unmultiplied([SIDE, SIDE], image.as_raw()))
}

/// Keeps `picture` at `file` for the next session; a folder that cannot be written only
/// means the picture is made again then.
fn write_picture(file: &std::path::Path, picture: &ColorImage) {
    let Some(dir) = file.parent() else { return };
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let rgba: Vec<u8> = picture.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
    let mut png = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut png);
    if image::ImageEncoder::write_image(encoder, &rgba, SIDE as u32, SIDE as u32, image::ExtendedColorType::Rgba8)
        .is_ok()
    {
        let _ = crate::file::write_atomic(file, &png);
    }
}

/// The channels a picture is shaded from, in this order.
const CHANNELS: [Channel; 5] =
    [Channel::BaseColor, Channel::Normal, Channel::Roughness, Channel::Metallic, Channel::Occlusion];

/// `graph` baked small and shaded as a lit sphere; `None` when it does not compile.
pub fn sphere(graph: &Graph, library: &Library) -> Option<ColorImage> {
    let cx = Context { library, ..Context::default() };
    let mut program = crate::compile::compile_in(graph, &cx).ok()?;
    let cache = crate::buffer::BufferCache::new();
    let env = crate::buffer::BufferEnv::new(&cache).with_output_size(BAKE).with_limits(BAKE, 40);
    program.prepare_buffers(&env, None).ok()?;
    let maps = bake(&program, BAKE, BAKE, &CHANNELS, &|_, _| {}, &|| false).ok()?;
    Some(shade(&maps))
}

/// A sphere lit from the upper left, its surface read from `maps` (the [`CHANNELS`] at
/// `BAKE` texels) through a spherical mapping, around it transparent.
fn shade(maps: &[Image]) -> ColorImage {
    let light = glam::Vec3::new(-0.5, 0.6, 0.65).normalize();
    let half = (light + glam::Vec3::Z).normalize();
    let mut pixels = vec![Color32::TRANSPARENT; SIDE * SIDE];
    for (k, pixel) in pixels.iter_mut().enumerate() {
        let x = ((k % SIDE) as f32 + 0.5) / SIDE as f32 * 2.0 - 1.0;
        let y = 1.0 - ((k / SIDE) as f32 + 0.5) / SIDE as f32 * 2.0;
        let r2 = x * x + y * y;
        if r2 >= 1.0 {
            continue;
        }
        let n = glam::Vec3::new(x, y, (1.0 - r2).sqrt());
        // Twice around the equator and once pole to pole: the texture's texels stay square.
        let u = (x.atan2(n.z) / std::f32::consts::PI + 1.0).fract();
        let v = 1.0 - (y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI);
        let at = |c: usize| texel(&maps[c], u, 1.0 - v);
        let (albedo, tangent_normal, rough, metal, occlusion) = (at(0), at(1), at(2)[0], at(3)[0], at(4)[0]);
        let tangent = glam::Vec3::new(n.z, 0.0, -n.x).normalize_or(glam::Vec3::X);
        let bitangent = n.cross(tangent);
        let t = glam::Vec3::new(tangent_normal[0], tangent_normal[1], tangent_normal[2]) * 2.0 - 1.0;
        let shading = (tangent * t.x + bitangent * t.y + n * t.z.max(0.05)).normalize();
        let base = glam::Vec3::new(albedo[0], albedo[1], albedo[2]).powf(2.2);
        let diffuse = shading.dot(light).max(0.0);
        let power = (2.0 / (rough * rough * rough * rough + 1e-3) - 2.0).clamp(1.0, 2000.0);
        let specular = shading.dot(half).max(0.0).powf(power) * (power + 2.0) / 8.0;
        let f0 = glam::Vec3::splat(0.04).lerp(base, metal);
        // A sky brighter above than below, mirrored: metals are not black.
        let mirrored = shading * 2.0 * shading.z - glam::Vec3::Z;
        let sky = (0.25 + 0.55 * (0.5 + 0.5 * mirrored.y)) * (1.0 - 0.6 * rough) * occlusion;
        let lit = base * (1.0 - metal) * (0.12 * occlusion + 0.88 * diffuse) + f0 * (specular * diffuse.sqrt() + sky);
        let encode = |c: f32| (c.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8;
        *pixel = Color32::from_rgb(encode(lit.x), encode(lit.y), encode(lit.z));
    }
    ColorImage { size: [SIDE, SIDE], source_size: egui::Vec2::splat(SIDE as f32), pixels }
}

/// `image`'s texel nearest `(u, v)` (wrapping), its components padded to four.
fn texel(image: &Image, u: f32, v: f32) -> [f32; 4] {
    let (w, h) = (image.width as usize, image.height as usize);
    let c = image.data.len() / (w * h).max(1);
    let x = ((u * w as f32) as usize).min(w - 1);
    let y = ((v * h as f32) as usize).min(h - 1);
    let mut out = [1.0; 4];
    for (k, o) in out.iter_mut().enumerate().take(c) {
        *o = image.data[(y * w + x) * c + k];
    }
    if c == 1 {
        out = [out[0]; 4];
    }
    out
}
