//! Baking: rasterising a program over the unit square into images, and writing PNGs.
//!
//! Pixel `(x, y)` of a `W x H` bake is evaluated at `u = (x + 0.5) / W`,
//! `v = (y + 0.5) / H` (v grows downwards, like image rows), `p = (u, v, 0)`,
//! `n = (0, 0, 1)`. Bands of rows are spread over rayon's threads; each pixel depends only
//! on its own coordinates, so the bytes do not depend on the thread count.

use crate::compile::Program;
use crate::kernels::clamp01;
use crate::kernels::normal::{normal_from_slopes, slopes};
use crate::value::{Batch, MAX_LANES};
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};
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
    let need = memory_needed(width, height, channels, bits);
    if need > MEMORY_LIMIT {
        return fail(format!("it would need {} of memory; the limit is {}", gib(need), gib(MEMORY_LIMIT)));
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
    let finished = slices.into_par_iter().with_max_len(1).enumerate().all(|(band, out)| {
        let mut out: Vec<&mut [f32]> = out.into_iter().map(zeroed).collect();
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
        // the first `len`, and every band ran (`finished`) and zeroed its slices (`zeroed`).
        unsafe { image.data.set_len(len) };
    }
    Ok(images)
}

/// `values` set to zero, as the floats they now are.
fn zeroed(values: &mut [MaybeUninit<f32>]) -> &mut [f32] {
    for v in values.iter_mut() {
        v.write(0.0);
    }
    // SAFETY: every element was just written, and `MaybeUninit<f32>` has `f32`'s layout.
    unsafe { &mut *(values as *mut [MaybeUninit<f32>] as *mut [f32]) }
}

/// One band of rows into `out` (one slice per channel, its values interleaved; `None`
/// once `cancel` says so). Batches run along rows (a row's `u` values are computed once),
/// at most [`MAX_LANES`] pixels each.
/// `srgb` false leaves the base colour linear (for a writer that encodes it itself).
pub(crate) fn bake_rows(
    program: &Program,
    (width, height): (u32, u32),
    rows: std::ops::Range<u32>,
    channels: &[Channel],
    out: &mut [&mut [f32]],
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
                        px.copy_from_slice(&if srgb {
                            [srgb_encode(r[i]), srgb_encode(g[i]), srgb_encode(b[i])]
                        } else {
                            [r[i], g[i], b[i]]
                        });
                    }
                }
                Channel::Normal => {
                    let (dx, dy) =
                        slopes(batch, eps, |b| program.eval_output_inputs(b, &[1]).swap_remove(0).channel(0).to_vec());
                    for (i, px) in dst.chunks_exact_mut(3).enumerate() {
                        let [nx, ny, nz] = normal_from_slopes(dx[i], dy[i], strength);
                        // v grows down the image; OpenGL normal maps have +y up the image.
                        px.copy_from_slice(&[0.5 + 0.5 * nx, 0.5 - 0.5 * ny, 0.5 + 0.5 * nz]);
                    }
                }
                grey => dst.copy_from_slice(material(grey.material_input()).channel(0)),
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
fn row_batches(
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

/// `v` in [0, 1] to an integer level of `max` (NaN gives 0), rounding halves up: the
/// result of `round` for these non-negative values, written with a truncating conversion
/// and a compare (exact: `x - trunc(x)` is), which vectorises on any x86-64 where `round`
/// and `floor` are library calls.
#[inline(always)]
pub fn quantize(v: f32, max: f32) -> f32 {
    if v.is_nan() {
        return 0.0;
    }
    let x = clamp01(v) * max;
    let i = x as u32;
    (i + (x - i as f32 >= 0.5) as u32) as f32
}

/// 8-bit sRGB levels straight from linear values: `quantize(srgb_encode(c), 255)` for
/// every `c`, without a power per value. The levels' thresholds (the least `f32` giving
/// each level, found by bisection on [`srgb_encode`] itself) and, per bucket of `f32` bit
/// patterns (`bits >> 14`), one word: the level at the bucket's start (bits 15 and up)
/// and where in the bucket the next threshold lies (the low 15 bits; 2^14, past the
/// bucket, when it lies further). A bucket holds at most one threshold, so a lookup is one
/// read and one integer compare: one gather a vector of values.
pub struct Srgb8 {
    buckets: Box<[u32; SRGB_BUCKETS]>,
}

/// The buckets of [`Srgb8`]: the bit patterns of [0, 1] shifted right by 14.
const SRGB_BUCKETS: usize = (0x3f80_0000 >> 14) + 1;
/// The bits of a pattern within its bucket.
const SRGB_IN_BUCKET: u32 = (1 << 14) - 1;

impl Srgb8 {
    /// The table, built on first use (255 bisections).
    pub fn get() -> &'static Srgb8 {
        static TABLE: std::sync::OnceLock<Srgb8> = std::sync::OnceLock::new();
        TABLE.get_or_init(Srgb8::build)
    }

    fn build() -> Srgb8 {
        let level = |bits: u32| quantize(srgb_encode(f32::from_bits(bits)), 255.0) as usize;
        let one = 1.0f32.to_bits();
        // thresholds[k]: the least bit pattern in [0, 1] whose level is at least k.
        let mut thresholds = vec![0u32; 257];
        for (k, t) in thresholds.iter_mut().enumerate().skip(1) {
            let (mut lo, mut hi) = (0u32, one + 1);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if mid <= one && level(mid) >= k {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *t = lo;
        }
        let mut buckets = Box::new([0u32; SRGB_BUCKETS]);
        for (i, word) in buckets.iter_mut().enumerate() {
            let start = (i as u32) << 14;
            let b = level(start.min(one));
            let next = if b < 255 && thresholds[b + 1] <= one { thresholds[b + 1] } else { u32::MAX };
            let offset = next.saturating_sub(start).min(SRGB_IN_BUCKET + 1);
            *word = (b as u32) << 15 | offset;
        }
        Srgb8 { buckets }
    }

    /// The 8-bit sRGB level of linear `v` (NaN gives 0).
    #[inline(always)]
    pub fn level(&self, v: f32) -> u8 {
        let bits = clamp01(v).to_bits();
        // -0.0 (which the clamp may keep) is 0; any other pattern is at most 1.0's, whose
        // bucket is the last: the bound lets the compiler drop the index check.
        let bits = if bits > 0x3f80_0000 { 0 } else { bits };
        let word = self.buckets[((bits >> 14) as usize).min(SRGB_BUCKETS - 1)];
        ((word >> 15) + ((bits & SRGB_IN_BUCKET) >= (word & 0x7fff)) as u32) as u8
    }

    /// [`Srgb8::level`] of every value of `v` into `out`, in SIMD where the CPU has it
    /// (the table read becomes a gather).
    pub fn levels(&self, v: &[f32], out: &mut [u8]) {
        #[inline(always)]
        fn each(table: &Srgb8, v: &[f32], out: &mut [u8]) {
            for (o, &x) in out.iter_mut().zip(v) {
                *o = table.level(x);
            }
        }
        let table = self;
        crate::kernels::simd_call!(each(table: &Srgb8, v: &[f32], out: &mut [u8]))
    }

    /// The thresholds the table holds, as bit patterns (for its tests).
    #[cfg(test)]
    fn thresholds(&self) -> impl Iterator<Item = u32> + '_ {
        self.buckets
            .iter()
            .enumerate()
            .filter(|(_, w)| *w & 0x7fff <= SRGB_IN_BUCKET)
            .map(|(i, w)| ((i as u32) << 14) + (w & 0x7fff))
    }
}

/// [`quantize`] to 8 bits of every value of `d` into `o`, in SIMD where the CPU has it.
pub(crate) fn quantize8(d: &[f32], o: &mut [u8]) {
    #[inline(always)]
    fn each(d: &[f32], o: &mut [u8]) {
        for (o, &v) in o.iter_mut().zip(d) {
            *o = quantize_lane(v, 255.0) as u8;
        }
    }
    crate::kernels::simd_call!(each(d: &[f32], o: &mut [u8]))
}

/// [`quantize`] to 16 bits of every value of `d` into `o` (native-endian pairs of bytes).
fn quantize16(d: &[f32], o: &mut [u8]) {
    #[inline(always)]
    fn each(d: &[f32], o: &mut [u8]) {
        for (o, &v) in o.chunks_exact_mut(2).zip(d) {
            o.copy_from_slice(&(quantize_lane(v, 65535.0) as u16).to_ne_bytes());
        }
    }
    crate::kernels::simd_call!(each(d: &[f32], o: &mut [u8]))
}

/// [`quantize`] as an integer, written to vectorise: `clamp01` sends NaN to 0, and the
/// clamped value times `max` is exact in an `i32`.
#[inline(always)]
fn quantize_lane(v: f32, max: f32) -> i32 {
    let x = clamp01(v) * max;
    let i = x as i32;
    i + (x - i as f32 >= 0.5) as i32
}

/// Pixels on their way to a file: `comps` values per pixel, interleaved, row-major
/// (1 grey, 2 grey and alpha, 3 RGB, 4 RGBA), written as they are (no colour conversion).
#[derive(Clone, Copy, Debug)]
pub struct Pixels<'a> {
    /// `width * height * comps` values.
    pub data: &'a [f32],
    /// Values per pixel, 1 to 4.
    pub comps: usize,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Image {
    /// This image's values as they are (the base colour sRGB-encoded).
    pub fn pixels(&self) -> Pixels<'_> {
        Pixels { data: &self.data, comps: self.channel.components(), width: self.width, height: self.height }
    }
}

/// The PNG file bytes of `image`, with fast compression (a 2048^2 RGBA8 image encodes in
/// tens of milliseconds rather than seconds).
pub fn encode_png(image: &Image, bits: BitDepth) -> Result<Vec<u8>, String> {
    encode_png_pixels(image.pixels(), bits)
}

/// The PNG file bytes of `pixels` (values in [0, 1], quantised to `bits`: in parallel;
/// the encoder itself runs on one thread, fast: a 2048 x 2048 RGB image in about 30 ms).
pub fn encode_png_pixels(pixels: Pixels<'_>, bits: BitDepth) -> Result<Vec<u8>, String> {
    if bits == BitDepth::ThirtyTwo {
        return Err("a PNG holds 8 or 16 bits per component; 32-bit floats need an .exr".into());
    }
    let eight = bits == BitDepth::Eight;
    let color = match pixels.comps {
        1 if eight => ExtendedColorType::L8,
        1 => ExtendedColorType::L16,
        2 if eight => ExtendedColorType::La8,
        2 => ExtendedColorType::La16,
        3 if eight => ExtendedColorType::Rgb8,
        3 => ExtendedColorType::Rgb16,
        4 if eight => ExtendedColorType::Rgba8,
        4 => ExtendedColorType::Rgba16,
        n => return Err(format!("a PNG has 1 to 4 components per pixel, not {n}")),
    };
    let raw: Vec<u8> = if eight {
        let mut raw = vec![0u8; pixels.data.len()];
        raw.par_chunks_mut(1 << 16).zip(pixels.data.par_chunks(1 << 16)).for_each(|(o, d)| quantize8(d, o));
        raw
    } else {
        // The encoder takes native-endian 16-bit samples and writes them big-endian.
        let mut raw = vec![0u8; pixels.data.len() * 2];
        raw.par_chunks_mut(1 << 17).zip(pixels.data.par_chunks(1 << 16)).for_each(|(o, d)| quantize16(d, o));
        raw
    };
    let mut png = Vec::new();
    PngEncoder::new_with_quality(&mut png, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&raw, pixels.width, pixels.height, color)
        .map_err(|e| e.to_string())?;
    Ok(png)
}

/// Encodes and writes `image` to `path` atomically (temporary file, then rename).
pub fn write_png(image: &Image, bits: BitDepth, path: &Path) -> Result<(), BakeError> {
    write_pixels(image.pixels(), Format::Png, bits, path)
}

/// Writes `pixels` to `path` in `format`, atomically (temporary file, then rename).
pub fn write_pixels(pixels: Pixels<'_>, format: Format, bits: BitDepth, path: &Path) -> Result<(), BakeError> {
    let err = |message: String| BakeError::Write { path: path.display().to_string(), message };
    match format {
        Format::Png => {
            let png = encode_png_pixels(pixels, bits).map_err(err)?;
            crate::file::write_atomic(path, &png).map_err(|e| err(e.to_string()))
        }
        Format::Exr => write_exr_pixels(pixels, bits, path),
    }
}

/// Writes `image` as an OpenEXR file, atomically: half floats, or full floats for 32 bits.
/// Everything is linear (the base colour is decoded from the sRGB it was baked in); a grey
/// channel is written to R, G and B alike.
pub fn write_exr(image: &Image, bits: BitDepth, path: &Path) -> Result<(), BakeError> {
    if image.channel != Channel::BaseColor {
        return write_exr_pixels(image.pixels(), bits, path);
    }
    let linear: Vec<f32> = image.data.iter().map(|&c| srgb_decode(c)).collect();
    write_exr_pixels(Pixels { data: &linear, ..image.pixels() }, bits, path)
}

/// Writes `pixels` as an OpenEXR file, atomically, values as they are: half floats, or
/// full floats for 32 bits. Grey goes to R, G and B alike; 2 and 4 components add alpha.
pub fn write_exr_pixels(pixels: Pixels<'_>, bits: BitDepth, path: &Path) -> Result<(), BakeError> {
    let err = |message: String| BakeError::Write { path: path.display().to_string(), message };
    let (comps, w, d) = (pixels.comps, pixels.width as usize, pixels.data);
    let texel = |x: usize, y: usize| -> (f32, f32, f32, f32) {
        let i = (y * w + x) * comps;
        match comps {
            1 => (d[i], d[i], d[i], 1.0),
            2 => (d[i], d[i], d[i], d[i + 1]),
            3 => (d[i], d[i + 1], d[i + 2], 1.0),
            _ => (d[i], d[i + 1], d[i + 2], d[i + 3]),
        }
    };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let (wd, ht) = (w, pixels.height as usize);
    let alpha = comps == 2 || comps == 4;
    use exr::prelude::f16;
    let half = |v: f32| f16::from_f32(v);
    let written = match (bits, alpha) {
        (BitDepth::ThirtyTwo, false) => exr::prelude::write_rgb_file(&tmp, wd, ht, |x, y| {
            let (r, g, b, _) = texel(x, y);
            (r, g, b)
        }),
        (BitDepth::ThirtyTwo, true) => exr::prelude::write_rgba_file(&tmp, wd, ht, texel),
        (_, false) => exr::prelude::write_rgb_file(&tmp, wd, ht, |x, y| {
            let (r, g, b, _) = texel(x, y);
            (half(r), half(g), half(b))
        }),
        (_, true) => exr::prelude::write_rgba_file(&tmp, wd, ht, |x, y| {
            let (r, g, b, a) = texel(x, y);
            (half(r), half(g), half(b), half(a))
        }),
    };
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e.to_string())
    })?;
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}

/// sRGB-encoded [0, 1] back to linear.
pub fn srgb_decode(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Writes `images`: the one image to `out`, or each channel beside it
/// ([`channel_path`]: `wood.png` -> `wood_height.png`) when there are several; a `{channel}`
/// in `out` is replaced by each channel's name instead. Returns the paths written, in order.
pub fn write_files(images: &[Image], bits: BitDepth, out: &Path) -> Result<Vec<std::path::PathBuf>, BakeError> {
    let channels: Vec<Channel> = images.iter().map(|i| i.channel).collect();
    let paths = file_paths(&channels, out);
    for (image, path) in images.iter().zip(&paths) {
        match Format::of(path) {
            Some(Format::Exr) => write_exr(image, bits, path)?,
            _ => write_png(image, bits, path)?,
        }
    }
    Ok(paths)
}

/// The files [`write_files`] writes `channels` to for the output `out`: `{channel}` in
/// it replaced, else one channel to `out` itself and several beside it
/// ([`channel_path`]).
pub fn file_paths(channels: &[Channel], out: &Path) -> Vec<std::path::PathBuf> {
    let pattern = out.to_string_lossy();
    channels
        .iter()
        .map(|&c| {
            if pattern.contains("{channel}") {
                std::path::PathBuf::from(pattern.replace("{channel}", c.name()))
            } else if channels.len() > 1 {
                channel_path(out, c)
            } else {
                out.to_path_buf()
            }
        })
        .collect()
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

/// A material on a grid of texels, for the 3D preview to sample instead of evaluating
/// the graph per fragment: what the graph gives at texel centres
/// `u = u0 + (x + 0.5) / W * du`, `v = v0 + (y + 0.5) / H * dv` for the domain
/// `[u0, v0, du, dv]` (the unit square `[0, 0, 1, 1]` is what a bake sees), already in
/// the texture formats the preview uploads, so that nothing is converted on the thread
/// that draws.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialMaps {
    /// The uv rectangle covered: `[u0, v0, du, dv]`.
    pub domain: [f32; 4],
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Base colour (8-bit sRGB levels, as a bake writes them) and alpha (linear): 4
    /// bytes a texel.
    pub color: Vec<u8>,
    /// The tangent-space normal from height (x along +u, y along +v; z, out of the
    /// surface, is `sqrt(1 - x^2 - y^2)`) as the 8-bit levels of `0.5 + 0.5 n`, then
    /// roughness and metallic as 8-bit levels: 4 bytes a texel. The normal is the bake's
    /// normal channel: the surface `z = normal_strength * height` over uv, by central
    /// differences on the texels. (Two maps, not three: a software adapter pays for every
    /// texture read of every pixel. The preview does not shade occlusion.)
    pub surface: Vec<u8>,
    /// The height, one value a texel.
    pub heights: Vec<f32>,
}

/// The Output node's inputs a [`MaterialMaps`] holds (base colour, height, roughness,
/// metallic, alpha), in their declaration order.
const MAP_INPUTS: [usize; 5] = [0, 1, 2, 3, 4];

/// Evaluates `program`'s material at `width x height` texels over `domain` (see
/// [`MaterialMaps`]; in bands over rayon, like a bake, each band writing its own rows);
/// `None` once `cancel` says so (asked before every batch).
pub fn material_maps(
    program: &Program,
    width: u32,
    height: u32,
    domain: [f32; 4],
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<MaterialMaps> {
    let texels = width as usize * height as usize;
    let mut maps = MaterialMaps {
        domain,
        width,
        height,
        color: vec![0; texels * 4],
        surface: vec![0; texels * 4],
        heights: vec![0.0; texels],
    };
    let band = BAND_ROWS as usize * width as usize;
    let finished = maps
        .color
        .par_chunks_mut(band * 4)
        .zip(maps.surface.par_chunks_mut(band * 4))
        .zip(maps.heights.par_chunks_mut(band))
        .with_max_len(1) // One band per task, as in `bake`.
        .enumerate()
        .all(|(k, ((color, surface), heights))| {
            let first = k as u32 * BAND_ROWS;
            let rows = first..(first + BAND_ROWS).min(height);
            map_rows(program, (width, height), domain, rows, (color, surface, heights), cancel).is_some()
        });
    if !finished {
        return None;
    }
    let strength = program.nodes[program.output].float("normal_strength").unwrap_or(0.0);
    normals_of_heights(&mut maps, strength);
    Some(maps)
}

/// The texels of `rows` into a band's slices of [`MaterialMaps::color`], `surface`
/// (roughness and metallic; the normal is written once every height is known) and
/// `heights` (`None` once `cancel` says so): one batch per chunk of a row, its `v`
/// rewritten row after row.
fn map_rows(
    program: &Program,
    (width, height): (u32, u32),
    domain: [f32; 4],
    rows: std::ops::Range<u32>,
    (color, surface, heights): (&mut [u8], &mut [u8], &mut [f32]),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<()> {
    let srgb = Srgb8::get();
    let mut at = 0;
    row_batches(program, (width, height), domain, rows, &MAP_INPUTS, cancel, |batch, eval| {
        let m = |k: usize| eval.input(k);
        let (r, g, b) = (m(0).channel(0), m(0).channel(1), m(0).channel(2));
        let (h, ro, me, a) = (m(1).channel(0), m(2).channel(0), m(3).channel(0), m(4).channel(0));
        let n = batch.len();
        let mut levels = [[0u8; MAX_LANES]; 3];
        for (l, c) in levels.iter_mut().zip([r, g, b]) {
            srgb.levels(c, &mut l[..n]);
        }
        let texels =
            color[at * 4..(at + n) * 4].chunks_exact_mut(4).zip(surface[at * 4..(at + n) * 4].chunks_exact_mut(4));
        for (i, (c, s)) in texels.enumerate() {
            c.copy_from_slice(&[levels[0][i], levels[1][i], levels[2][i], unorm(a[i])]);
            s[2..].copy_from_slice(&[unorm(ro[i]), unorm(me[i])]);
        }
        heights[at..at + n].copy_from_slice(h);
        at += n;
    })
}

/// `v` in [0, 1] as an 8-bit level ([`quantize`]).
fn unorm(v: f32) -> u8 {
    quantize(v, 255.0) as u8
}

/// The normals of [`MaterialMaps::surface`] from `maps.heights`: central differences,
/// wrapping around the unit square (a tiling bake) and clamped at the edges of a larger
/// domain; rows over rayon.
fn normals_of_heights(maps: &mut MaterialMaps, strength: f32) {
    let (w, h) = (maps.width as usize, maps.height as usize);
    let wrap = maps.domain == [0.0, 0.0, 1.0, 1.0];
    let at = |x: isize, y: isize| {
        let (x, y) = if wrap {
            (x.rem_euclid(w as isize) as usize, y.rem_euclid(h as isize) as usize)
        } else {
            (x.clamp(0, w as isize - 1) as usize, y.clamp(0, h as isize - 1) as usize)
        };
        maps.heights[y * w + x]
    };
    // Two texels apart, in uv units.
    let (step_u, step_v) = (2.0 * maps.domain[2] / w as f32, 2.0 * maps.domain[3] / h as f32);
    maps.surface.par_chunks_mut((w * 4).max(1)).enumerate().for_each(|(y, row)| {
        let y = y as isize;
        for (x, texel) in row.chunks_exact_mut(4).enumerate() {
            let x = x as isize;
            let dx = (at(x + 1, y) - at(x - 1, y)) / step_u;
            let dy = (at(x, y + 1) - at(x, y - 1)) / step_v;
            let [nx, ny, _] = normal_from_slopes(dx, dy, strength);
            texel[..2].copy_from_slice(&[unorm(0.5 + 0.5 * nx), unorm(0.5 + 0.5 * ny)]);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sRGB table gives `quantize(srgb_encode(c), 255)` for a dense sweep of every
    /// `f32` in [0, 1], every value within 300 steps of each level's threshold, and values
    /// outside [0, 1].
    #[test]
    fn srgb_table_levels_equal_encoding_then_quantising() {
        let table = Srgb8::get();
        let exact = |c: f32| quantize(srgb_encode(c), 255.0) as u8;
        let one = 1.0f32.to_bits();
        let mut near: Vec<u32> =
            table.thresholds().flat_map(|t| t.saturating_sub(300)..(t + 300).min(one + 1)).collect();
        near.dedup();
        assert!(near.len() > 255 * 500, "every level has its threshold");
        for bits in (0..=one).step_by(61).chain(near) {
            let c = f32::from_bits(bits);
            assert_eq!(table.level(c), exact(c), "{c:e}");
        }
        for c in [f32::NAN, -1.0, -0.0, 1.5, f32::INFINITY, f32::NEG_INFINITY, f32::MIN_POSITIVE] {
            assert_eq!(table.level(c), exact(c), "{c}");
        }
        // The SIMD pass over a slice gives the same levels (odd length: a tail too).
        let values: Vec<f32> =
            (0..=one).step_by(4099).map(f32::from_bits).chain([f32::NAN, -1.0, -0.0, 2.0, f32::INFINITY]).collect();
        let mut levels = vec![0u8; values.len()];
        table.levels(&values, &mut levels);
        for (c, l) in values.iter().zip(&levels) {
            assert_eq!(*l, exact(*c), "{c:e}");
        }
    }

    /// The SIMD quantisation of file writing gives `quantize`'s levels for every kind of
    /// value, halfway points and out-of-range ones included.
    #[test]
    fn batch_quantisation_equals_quantize() {
        let mut d: Vec<f32> = (0..=70_000).map(|k| k as f32 / 65_535.0 - 0.01).collect();
        d.extend((0..=512).map(|k| k as f32 / 510.0));
        d.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0, 1.5, 0.5 / 255.0, 254.5 / 255.0]);
        let mut eight = vec![0u8; d.len()];
        quantize8(&d, &mut eight);
        let mut sixteen = vec![0u8; 2 * d.len()];
        quantize16(&d, &mut sixteen);
        for (k, &v) in d.iter().enumerate() {
            assert_eq!(eight[k] as f32, quantize(v, 255.0), "{v}");
            let level = u16::from_ne_bytes([sixteen[2 * k], sixteen[2 * k + 1]]);
            assert_eq!(level as f32, quantize(v, 65_535.0), "{v}");
        }
    }
}
