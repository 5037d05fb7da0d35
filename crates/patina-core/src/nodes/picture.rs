//! The image node: a picture (a photo, a mask, a logo, a height map) brought into the graph.

use crate::buffer::{read_image, BufferError, BufferImage, BufferJob, Levels, Stored, MAX_RESOLUTION, SAMPLE_WGSL};
use crate::node::{color_out, flag, int, scalar_out, NodeDef, Options, ParamDef, ParamKind, Slider};

crate::options! {
    /// How the file's numbers are read.
    pub enum Interpretation {
        /// A picture: sRGB-encoded colour, decoded to linear (what colour nodes work in).
        Color = "color",
        /// Data as stored: a height map, a mask, a normal map (no decoding).
        Data = "data",
    }
}

/// The image file parameter.
const FILE: ParamDef = ParamDef {
    name: "file",
    doc: "The image (PNG or JPEG; grey, RGB or RGBA; 8 or 16 bits), relative to the graph file, or embedded in \
          it. Empty shows a built-in test card.",
    kind: ParamKind::Path { extensions: &["png", "jpg", "jpeg"], empty: "built-in" },
    slider: Slider::PLAIN,
};

/// The image node.
pub static IMAGE: NodeDef = NodeDef {
    id: "image",
    discontinuity: None,
    buffer: Some(compute),
    work: crate::node::Work::BUFFER,
    label: "Image",
    category: crate::node::Category::Input,
    doc: "A picture placed over the texture's unit square (stretched to it), read bilinearly: \
          repeating when `tile` is on, else clamped at its edges. `color` images are decoded \
          from sRGB to linear; `data` images (heights, masks, normal maps) are read as stored. \
          `color` is the picture with its alpha (1 where it has none), `value` its grey level \
          (grey images) or luminance. At the image's own size a bake gives back its pixels.",
    params: &[
        FILE,
        crate::node::choice(
            "interpretation",
            "`color` for pictures, `data` for heights and masks.",
            "color",
            Interpretation::NAMES,
        ),
        flag("tile", "Repeat the image beyond its edges (else the edge pixels continue).", true),
        int(
            "resolution",
            "Side of the image the texture reads, in pixels; 0 keeps the file's own (its larger side).",
            0,
            0,
            MAX_RESOLUTION as i32,
        ),
    ],
    inputs: &[],
    outputs: &[color_out("color", "The picture, alpha included."), scalar_out("value", "Its grey level or luminance.")],
    wgsl: SAMPLE_WGSL,
    eval: crate::buffer::sample,
};

/// A decoded picture: `width * height` texels of `comps` interleaved components, as stored.
struct Picture {
    width: usize,
    height: usize,
    comps: usize,
    levels: Levels,
}

fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let picture = read(job)?;
    let srgb = job.option::<Interpretation>("interpretation") == Interpretation::Color;
    let side = match job.int("resolution") {
        0 => picture.width.max(picture.height),
        r => r as usize,
    }
    .min(job.max_resolution());
    let tile = job.flag("tile");
    let levels = match side == picture.width && side == picture.height {
        // At its own size the picture is kept as stored: 8-bit stays 8-bit, grey one channel.
        true => picture.levels,
        false => resampled(&picture, side, tile),
    };
    Ok(BufferImage::from_stored(side, Stored::new(levels, picture.comps, srgb)).wrapping(tile))
}

/// The file the node names (or the built-in test card), decoded.
fn read(job: &BufferJob<'_>) -> Result<Picture, BufferError> {
    let (text, path) = job.path("file");
    if text.is_empty() {
        return Ok(test_card());
    }
    let decoded = read_image(text, &path).map_err(|e| BufferError::read("image", text, &path, e))?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);
    let cap = MAX_RESOLUTION as usize;
    if width > cap || height > cap || width == 0 || height == 0 {
        return Err(BufferError::ImageSize { text: text.to_string(), width, height, cap });
    }
    let comps = decoded.color().channel_count() as usize;
    use image::DynamicImage as D;
    let levels = match decoded {
        D::ImageLuma8(p) => Levels::U8(p.into_raw()),
        D::ImageLumaA8(p) => Levels::U8(p.into_raw()),
        D::ImageRgb8(p) => Levels::U8(p.into_raw()),
        D::ImageRgba8(p) => Levels::U8(p.into_raw()),
        D::ImageLuma16(p) => Levels::U16(p.into_raw()),
        D::ImageLumaA16(p) => Levels::U16(p.into_raw()),
        D::ImageRgb16(p) => Levels::U16(p.into_raw()),
        D::ImageRgba16(p) => Levels::U16(p.into_raw()),
        D::ImageRgb32F(p) => Levels::F32(p.into_raw()),
        other => return Ok(Picture { width, height, comps: 4, levels: Levels::F32(other.into_rgba32f().into_raw()) }),
    };
    Ok(Picture { width, height, comps, levels })
}

/// The picture resampled to `side x side`, its components still as stored (not decoded).
fn resampled(p: &Picture, side: usize, tile: bool) -> Levels {
    let value = |i: usize| -> f32 {
        match &p.levels {
            Levels::U8(v) => v[i] as f32 / u8::MAX as f32,
            Levels::U16(v) => v[i] as f32 / u16::MAX as f32,
            Levels::F32(v) => v[i],
        }
    };
    let mut out = Vec::with_capacity(side * side * p.comps);
    for y in 0..side {
        for x in 0..side {
            resample(p, side, [x, y], tile, &value, &mut out);
        }
    }
    Levels::F32(out)
}

/// Pushes the picture's components at texel `(x, y)` of a `side x side` image stretched
/// over it: bilinear between the picture's pixel centres, repeating or clamped.
fn resample(
    p: &Picture,
    side: usize,
    [x, y]: [usize; 2],
    tile: bool,
    value: &impl Fn(usize) -> f32,
    out: &mut Vec<f32>,
) {
    let fx = (x as f32 + 0.5) / side as f32 * p.width as f32 - 0.5;
    let fy = (y as f32 + 0.5) / side as f32 * p.height as f32 - 0.5;
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    let wrap =
        move |v: i64, n: usize| if tile { v.rem_euclid(n as i64) as usize } else { v.clamp(0, n as i64 - 1) as usize };
    let at = move |i: f32, j: f32| (wrap(j as i64, p.height) * p.width + wrap(i as i64, p.width)) * p.comps;
    let (a, b, c, d) = (at(x0, y0), at(x0 + 1.0, y0), at(x0, y0 + 1.0), at(x0 + 1.0, y0 + 1.0));
    out.extend((0..p.comps).map(|k| {
        let top = value(a + k) + tx * (value(b + k) - value(a + k));
        let bottom = value(c + k) + tx * (value(d + k) - value(c + k));
        top + ty * (bottom - top)
    }));
}

/// What an unconfigured image node shows: 64 x 64, red rising along u, green along v,
/// blue a checker of 8 x 8 squares (so orientation and tiling read at a glance).
fn test_card() -> Picture {
    let side = 64;
    let levels = (0..side * side)
        .flat_map(|k| {
            let (x, y) = (k % side, k / side);
            let check = ((x / 8 + y / 8) % 2) as f32;
            [(x as f32 + 0.5) / side as f32, (y as f32 + 0.5) / side as f32, check, 1.0]
        })
        .collect();
    Picture { width: side, height: side, comps: 4, levels: Levels::F32(levels) }
}
