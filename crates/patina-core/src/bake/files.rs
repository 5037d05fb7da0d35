//! Writing images: PNG (8 and 16 bits, fast compression) and OpenEXR (half and full
//! floats), atomically, and the file names of a bake's channels.

use crate::bake::png_encode;
use crate::bake::{channel_path, BakeError, BitDepth, Channel, Format, Image};
use std::path::{Path, PathBuf};

/// Why pixels cannot be encoded as a PNG.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    /// 32-bit floats, which PNG cannot hold.
    #[error("a PNG holds 8 or 16 bits per component; 32-bit floats need an .exr")]
    FloatPng,
    /// Not 1 to 4 components per pixel.
    #[error("a PNG has 1 to 4 components per pixel, not {0}")]
    Components(usize),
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
pub fn encode_png(image: &Image, bits: BitDepth) -> Result<Vec<u8>, EncodeError> {
    encode_png_pixels(image.pixels(), bits)
}

/// The PNG file bytes of `pixels` (values in [0, 1], quantised to `bits`), quantised,
/// filtered and deflated in bands on every thread (the same bytes on any number).
pub fn encode_png_pixels(pixels: Pixels<'_>, bits: BitDepth) -> Result<Vec<u8>, EncodeError> {
    Ok(encode_png_pieces(pixels, bits)?.concat())
}

/// [`encode_png_pixels`] in the pieces that are written one after the other (with no
/// copy into one buffer).
fn encode_png_pieces(pixels: Pixels<'_>, bits: BitDepth) -> Result<Vec<Vec<u8>>, EncodeError> {
    if bits == BitDepth::ThirtyTwo {
        return Err(EncodeError::FloatPng);
    }
    if !(1..=4).contains(&pixels.comps) {
        return Err(EncodeError::Components(pixels.comps));
    }
    Ok(png_encode::encode(pixels, bits == BitDepth::Eight))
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
            let png = encode_png_pieces(pixels, bits).map_err(|e| err(e.to_string()))?;
            crate::atomic::write_pieces(path, &png).map_err(|e| err(e.to_string()))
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
    let (wd, ht) = (w, pixels.height as usize);
    let alpha = comps == 2 || comps == 4;
    use exr::prelude::{f16, Image, SpecificChannels, Vec2, WritableImage};
    let half = |v: f32| f16::from_f32(v);
    let mut file = crate::atomic::AtomicFile::create(path).map_err(|e| err(e.to_string()))?;
    let mut buffered = std::io::BufWriter::new(file.file());
    let out = &mut buffered;
    let size = (wd, ht);
    let written = match (bits, alpha) {
        (BitDepth::ThirtyTwo, false) => {
            let rgb = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
                let (r, g, b, _) = texel(x, y);
                (r, g, b)
            });
            Image::from_channels(size, rgb).write().to_buffered(out)
        }
        (BitDepth::ThirtyTwo, true) => {
            let rgba = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| texel(x, y));
            Image::from_channels(size, rgba).write().to_buffered(out)
        }
        (_, false) => {
            let rgb = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
                let (r, g, b, _) = texel(x, y);
                (half(r), half(g), half(b))
            });
            Image::from_channels(size, rgb).write().to_buffered(out)
        }
        (_, true) => {
            let rgba = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
                let (r, g, b, a) = texel(x, y);
                (half(r), half(g), half(b), half(a))
            });
            Image::from_channels(size, rgba).write().to_buffered(out)
        }
    };
    // An unfinished file is dropped, and leaves nothing; the last buffered bytes are
    // flushed here, where a full disk is an error.
    written.map_err(|e| err(e.to_string()))?;
    std::io::Write::flush(&mut buffered).map_err(|e| err(e.to_string()))?;
    drop(buffered);
    file.commit().map_err(|e| err(e.to_string()))
}

pub use crate::kernels::srgb_decode;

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

/// One file a bake or an export wrote, as its manifest lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// Where.
    pub path: PathBuf,
    /// What it holds, for people: `occlusion, roughness, metallic`, `glTF scene`.
    pub holds: String,
    /// Its format: `png`, `exr`, `gltf`, `bin`.
    pub format: &'static str,
    /// Bits per component (0 for the glTF files).
    pub bits: u8,
}
