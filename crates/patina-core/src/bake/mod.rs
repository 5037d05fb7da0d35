//! Baking: rasterising a program over the unit square into images, and writing PNGs.
//!
//! Pixel `(x, y)` of a `W x H` bake is evaluated at `u = (x + 0.5) / W`,
//! `v = (y + 0.5) / H` (v grows downwards, like image rows), `p = (u, v, 0)`,
//! `n = (0, 0, 1)`. Bands of rows are spread over rayon's threads; each pixel depends only
//! on its own coordinates, so the bytes do not depend on the thread count.

mod files;
mod maps;
pub(crate) mod png_encode;
mod quantize;

pub use files::{
    encode_png, encode_png_pixels, file_paths, srgb_decode, write_exr, write_exr_pixels, write_files, write_pixels,
    write_png, EncodeError, Pixels, Written,
};
pub use maps::{material_maps, MaterialMaps};
pub use quantize::{quantize, Srgb8};
pub(crate) use quantize::{quantize16, quantize8};

use crate::ir::Program;
use crate::kernels::clamp01;
use crate::kernels::normal::normal_from_slopes;
use crate::value::{Batch, MAX_LANES};
use rayon::prelude::*;
use std::mem::MaybeUninit;
use std::path::Path;

/// A material channel a bake can write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Albedo, sRGB-encoded RGB.
    BaseColor,
    /// Height, grey.
    Height,
    /// Tangent-space normal map derived from height, OpenGL convention (+y up the image).
    Normal,
    /// Roughness, grey.
    Roughness,
    /// Metallic, grey.
    Metallic,
    /// Alpha, grey.
    Alpha,
    /// Ambient occlusion, grey (1 where unoccluded): the R of an ORM texture.
    Occlusion,
}

impl Channel {
    /// Every channel, in the order `--channel all` writes them.
    pub const ALL: [Channel; 7] = [
        Channel::BaseColor,
        Channel::Height,
        Channel::Normal,
        Channel::Roughness,
        Channel::Metallic,
        Channel::Alpha,
        Channel::Occlusion,
    ];

    /// The stable name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Channel::BaseColor => "base_color",
            Channel::Height => "height",
            Channel::Normal => "normal",
            Channel::Roughness => "roughness",
            Channel::Metallic => "metallic",
            Channel::Alpha => "alpha",
            Channel::Occlusion => "occlusion",
        }
    }

    /// The channel called `name`.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Which input of the Output node it comes from (0 base colour, 1 height (also for
    /// the normal, derived from it), 2 roughness, 3 metallic, 4 alpha, 5 occlusion).
    pub fn material_input(self) -> usize {
        match self {
            Channel::BaseColor => 0,
            Channel::Height | Channel::Normal => 1,
            Channel::Roughness => 2,
            Channel::Metallic => 3,
            Channel::Alpha => 4,
            Channel::Occlusion => 5,
        }
    }

    /// 3 for colour images, 1 for grey ones.
    pub fn components(self) -> usize {
        match self {
            Channel::BaseColor | Channel::Normal => 3,
            _ => 1,
        }
    }
}

/// Bits per component of a written file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BitDepth {
    /// 0..=255 (PNG); half floats in an EXR.
    Eight,
    /// 0..=65535 (PNG); half floats in an EXR.
    Sixteen,
    /// Full floats (EXR only).
    ThirtyTwo,
}

impl BitDepth {
    /// Bits per component as `format` stores them: an EXR holds half floats for 8 and 16
    /// and full floats for 32.
    pub fn stored(self, format: Format) -> u8 {
        match (self, format) {
            (BitDepth::ThirtyTwo, _) => 32,
            (_, Format::Exr) | (BitDepth::Sixteen, _) => 16,
            (BitDepth::Eight, Format::Png) => 8,
        }
    }

    /// How `format` stores these components, for people: `8-bit`, `16-bit`, `half float`,
    /// `32-bit float`.
    pub fn describe(self, format: Format) -> String {
        match (format, self.stored(format)) {
            (Format::Exr, 16) => "half float".into(),
            (_, 32) => "32-bit float".into(),
            (_, bits) => format!("{bits}-bit"),
        }
    }
}

/// The file formats a bake writes, by the output's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PNG, 8 or 16 bits, base colour sRGB-encoded.
    Png,
    /// OpenEXR, half or full floats, everything linear; data channels keep values
    /// outside [0, 1].
    Exr,
}

impl Format {
    /// The format a file name asks for, if Patina writes it.
    pub fn of(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(Format::Png),
            "exr" => Some(Format::Exr),
            _ => None,
        }
    }

    /// Its name as manifests say it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Exr => "exr",
        }
    }
}

/// A baked channel before quantisation: values in [0, 1] (encoded for display where
/// the channel is), row-major, `components` interleaved.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Which channel this is.
    pub channel: Channel,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * channel.components()` values.
    pub data: Vec<f32>,
}

impl Image {
    /// An image with no pixels yet, with room for all of them.
    pub fn empty(channel: Channel, width: u32, height: u32) -> Image {
        let mut image = Image { channel, width, height, data: Vec::new() };
        image.data.reserve_exact(image.value_count());
        image
    }

    /// How many values the whole image has: `width * height * channel.components()`.
    pub fn value_count(&self) -> usize {
        self.width as usize * self.height as usize * self.channel.components()
    }
}

/// Why a bake could not be done.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// Zero or absurd dimensions.
    #[error("cannot bake {width} x {height}: {reason}")]
    Size {
        /// Requested width.
        width: u64,
        /// Requested height.
        height: u64,
        /// Why not.
        reason: String,
    },
    /// The PNG could not be encoded or written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The output file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The bake was cancelled by its caller.
    #[error("bake cancelled")]
    Cancelled,
    /// A procedural MaterialX export of a graph with a node MaterialX has no counterpart for
    /// (what `materialx::translate::NoCounterpart` becomes).
    #[error("node `{node}` ({kind}) has no MaterialX counterpart: export with --materialx hybrid, which bakes it")]
    NoCounterpart {
        /// The node's id.
        node: String,
        /// Its type.
        kind: &'static str,
    },
}

/// The most memory a bake may plan to use.
pub const MEMORY_LIMIT: u64 = 8 << 30;

/// The memory a bake of these channels needs: the f32 images plus the encoded PNG buffer.
pub fn memory_needed(width: u64, height: u64, channels: &[Channel], bits: BitDepth) -> u64 {
    let bytes = match bits {
        BitDepth::Eight => 1,
        BitDepth::Sixteen => 2,
        BitDepth::ThirtyTwo => 4,
    };
    let comps: u64 = channels.iter().map(|c| c.components() as u64).sum();
    let widest = channels.iter().map(|c| c.components() as u64).max().unwrap_or(0);
    width * height * (comps * 4 + widest * bytes)
}

/// Refuses empty or absurd sizes, saying how much memory they would need.
pub fn check_size(width: u64, height: u64, channels: &[Channel], bits: BitDepth) -> Result<(), BakeError> {
    check_sides(width, height, channels, bits)?;
    let fail = |reason: String| Err(BakeError::Size { width, height, reason });
    let need = memory_needed(width, height, channels, bits);
    if need > MEMORY_LIMIT {
        return fail(format!("it would need {} of memory; the limit is {}", gib(need), gib(MEMORY_LIMIT)));
    }
    Ok(())
}

/// Refuses empty sides or sides over 65536 pixels: all a streamed bake (which holds bands
/// of rows, not whole images) needs checked.
pub fn check_sides(width: u64, height: u64, channels: &[Channel], bits: BitDepth) -> Result<(), BakeError> {
    let fail = |reason: String| Err(BakeError::Size { width, height, reason });
    if width == 0 || height == 0 {
        return fail("width and height must be at least 1".into());
    }
    if width > 65536 || height > 65536 {
        return fail(format!(
            "the largest side is 65536 pixels (and it would need {})",
            gib(memory_needed(width, height, channels, bits))
        ));
    }
    Ok(())
}

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
}

/// sRGB transfer function (IEC 61966-2-1), linear [0, 1] -> encoded [0, 1].
pub fn srgb_encode(c: f32) -> f32 {
    let c = clamp01(c);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Rows per parallel task: small enough to balance cores, large enough to amortise.
pub(crate) const BAND_ROWS: u32 = 8;

/// Bakes `channels` of `program` at `width x height`. `progress(done_rows, total_rows)`
/// is called from worker threads as bands finish; `cancel` is asked before every batch of
/// points (so a cancelled bake stops within one batch's time), and true stops it.
pub fn bake(
    program: &Program,
    width: u32,
    height: u32,
    channels: &[Channel],
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<Image>, BakeError> {
    let bands = height.div_ceil(BAND_ROWS) as usize;
    let done = std::sync::atomic::AtomicU64::new(0);
    // The images are allocated once and each band writes its own rows in place (no band
    // buffers to allocate, fault in and copy), zeroing them first on its own thread: a
    // whole-image `vec![0.0; n]` is one memset on the calling thread once the allocator
    // reuses freed memory (8 % of a noise bake, serial).
    let mut images: Vec<Image> = channels.iter().map(|&c| Image::empty(c, width, height)).collect();
    let mut slices: Vec<Vec<&mut [MaybeUninit<f32>]>> =
        (0..bands).map(|_| Vec::with_capacity(channels.len())).collect();
    for image in images.iter_mut() {
        let band_len = BAND_ROWS as usize * width as usize * image.channel.components();
        let len = image.value_count();
        for (band, rows) in image.data.spare_capacity_mut()[..len].chunks_mut(band_len).enumerate() {
            slices[band].push(rows);
        }
    }
    // One band per task, so that a thread that falls behind (preempted on a shared
    // machine) leaves its remaining bands to the others; rayon's default splitting hands
    // out a few long runs of bands that cannot be shared once started.
    let finished = slices.into_par_iter().with_max_len(1).enumerate().all(|(band, mut out)| {
        let band = band as u32;
        let rows = band * BAND_ROWS..((band + 1) * BAND_ROWS).min(height);
        if bake_rows(program, (width, height), rows.clone(), channels, &mut out, true, cancel).is_none() {
            return false;
        }
        let d = done.fetch_add(rows.len() as u64, std::sync::atomic::Ordering::Relaxed) + rows.len() as u64;
        progress(d, height as u64);
        true
    });
    if !finished {
        return Err(BakeError::Cancelled);
    }
    for image in images.iter_mut() {
        let len = image.value_count();
        // SAFETY: `Image::empty` reserved room for `len` values, the bands' slices cover
        // the first `len`, and every band ran to its end (`finished`), which writes every
        // value of its slices (`bake_rows`).
        unsafe { image.data.set_len(len) };
    }
    Ok(images)
}

/// `dst = src`, element by element (a `memcpy`) into memory that may not be initialised.
fn write_all(dst: &mut [MaybeUninit<f32>], src: &[f32]) {
    // Every slot must be written (the image is then declared initialised).
    assert_eq!(dst.len(), src.len(), "a bake writes every value of its rows");
    for (d, &s) in dst.iter_mut().zip(src) {
        d.write(s);
    }
}

/// `values` seen as slots that may be written (whose old values are never read), as
/// [`bake_rows`] takes its output.
pub(crate) fn as_slots(values: &mut [f32]) -> &mut [MaybeUninit<f32>] {
    // SAFETY: `MaybeUninit<f32>` has `f32`'s layout, and everything written through the
    // slots is an initialised `f32`, so `values` stays initialised.
    unsafe { &mut *(values as *mut [f32] as *mut [MaybeUninit<f32>]) }
}

/// One band of rows into `out` (one slice per channel, its values interleaved; `None`
/// once `cancel` says so). When it returns `Some`, every value of `out` has been written
/// (the slices may start uninitialised: the images are allocated, not zeroed). Batches run along rows (a row's `u` values are computed once),
/// at most [`MAX_LANES`] pixels each.
/// `srgb` false leaves the base colour linear (for a writer that encodes it itself).
pub(crate) fn bake_rows(
    program: &Program,
    (width, height): (u32, u32),
    rows: std::ops::Range<u32>,
    channels: &[Channel],
    out: &mut [&mut [MaybeUninit<f32>]],
    srgb: bool,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<()> {
    let mut at = vec![0usize; channels.len()];
    let eps = 1.0 / width.max(height) as f32;
    let strength = program.nodes[program.output].float("normal_strength").unwrap_or(0.0);
    // The material inputs these channels read (the normal reads height).
    let inputs = material_inputs(channels);
    row_batches(program, (width, height), [0.0, 0.0, 1.0, 1.0], rows, &inputs, cancel, |batch, eval| {
        let n = batch.len();
        let material = |k: usize| eval.input(inputs.iter().position(|&i| i == k).expect("asked for"));
        for ((c, buf), at) in channels.iter().zip(out.iter_mut()).zip(at.iter_mut()) {
            let dst = &mut buf[*at..*at + n * c.components()];
            *at += n * c.components();
            match c {
                Channel::BaseColor => {
                    let (r, g, b) = (material(0).channel(0), material(0).channel(1), material(0).channel(2));
                    for (i, px) in dst.chunks_exact_mut(3).enumerate() {
                        write_all(
                            px,
                            &if srgb {
                                [srgb_encode(r[i]), srgb_encode(g[i]), srgb_encode(b[i])]
                            } else {
                                [r[i], g[i], b[i]]
                            },
                        );
                    }
                }
                Channel::Normal => {
                    let (dx, dy) =
                        batch.slopes(eps, |b| program.eval_output_inputs(b, &[1]).swap_remove(0).channel(0).to_vec());
                    for (i, px) in dst.chunks_exact_mut(3).enumerate() {
                        let [nx, ny, nz] = normal_from_slopes(dx[i], dy[i], strength);
                        // v grows down the image; OpenGL normal maps have +y up the image.
                        write_all(px, &[0.5 + 0.5 * nx, 0.5 - 0.5 * ny, 0.5 + 0.5 * nz]);
                    }
                }
                grey => write_all(dst, material(grey.material_input()).channel(0)),
            }
        }
    })
}

/// Walks `rows` of a `width x height` grid of texel centres over `domain` (`[u0, v0, du,
/// dv]`: `u = u0 + (x + 0.5) / W * du`, `v` likewise) batch by batch, one batch per chunk
/// of a row of at most [`MAX_LANES`] texels (its `u` computed once, its `v` rewritten row
/// after row), and calls `each` with the batch and the Output node's inputs `inputs`
/// evaluated on it (one evaluation, its buffers reused batch after batch). `None` once
/// `cancel` says so, asked before every batch.
pub(crate) fn row_batches(
    program: &Program,
    (width, height): (u32, u32),
    [u0, v0, du, dv]: [f32; 4],
    rows: std::ops::Range<u32>,
    inputs: &[usize],
    cancel: &(dyn Fn() -> bool + Sync),
    mut each: impl FnMut(&Batch, &crate::eval::OutputEval),
) -> Option<()> {
    let (fw, fh) = (width as f32, height as f32);
    let u_row: Vec<f32> = (0..width).map(|x| u0 + (x as f32 + 0.5) / fw * du).collect();
    let mut batches: Vec<Batch> =
        u_row.chunks(MAX_LANES).map(|u| Batch::flat(u.to_vec(), vec![0.0; u.len()])).collect();
    let mut eval = crate::eval::OutputEval::new(program, inputs);
    for y in rows {
        let v = v0 + (y as f32 + 0.5) / fh * dv;
        for batch in batches.iter_mut() {
            if cancel() {
                return None;
            }
            batch.p[1].fill(v);
            batch.uv[1].fill(v);
            eval.run(batch);
            each(batch, &eval);
        }
    }
    Some(())
}

/// The Output node inputs that baking `channels` reads, in order, once each.
fn material_inputs(channels: &[Channel]) -> Vec<usize> {
    let mut inputs: Vec<usize> = channels.iter().map(|c| c.material_input()).collect();
    inputs.sort_unstable();
    inputs.dedup();
    inputs
}

/// Turns the normal maps among `images` from the OpenGL convention (+y up the image, what
/// bakes make) to DirectX's (+y down: Unreal, many engines): the green channel is inverted.
pub fn to_directx(images: &mut [Image]) {
    for image in images.iter_mut().filter(|i| i.channel == Channel::Normal) {
        flip_green(&mut image.data);
    }
}

/// DirectX's green for normal-map values (RGB triples): `g` becomes `1 - g`.
pub(crate) fn flip_green(rgb: &mut [f32]) {
    for g in rgb.iter_mut().skip(1).step_by(3) {
        *g = 1.0 - *g;
    }
}

/// What a bake to files is: the size, the channels and their bit depth, and where.
#[derive(Clone, Debug)]
pub struct BakeRequest {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The channels to write.
    pub channels: Vec<Channel>,
    /// Bits per component.
    pub bits: BitDepth,
    /// The file (with several channels, the name the per-channel files are made from).
    pub out: std::path::PathBuf,
}

/// Bakes `program` (its buffers already prepared) on the CPU and writes the files, as
/// `patina bake` and the editor's bake dialog both do. Returns the paths written.
pub fn bake_to_files(
    program: &Program,
    request: &BakeRequest,
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<std::path::PathBuf>, BakeError> {
    let images = bake(program, request.width, request.height, &request.channels, progress, cancel)?;
    write_files(&images, request.bits, &request.out)
}

/// The file a channel is written to by `--channel all`: `wood.png` -> `wood_height.png`.
pub fn channel_path(out: &Path, channel: Channel) -> std::path::PathBuf {
    let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "bake".into());
    let ext = out.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "png".into());
    out.with_file_name(format!("{stem}_{}.{ext}", channel.name()))
}
