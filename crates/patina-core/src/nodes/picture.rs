//! The image node: a picture (a photo, a mask, a logo, a height map) brought into the graph.

use crate::buffer::{read_image, BufferError, BufferImage, BufferJob, MAX_RESOLUTION, SAMPLE_WGSL};
use crate::node::{color_out, flag, int, scalar_out, NodeDef, Options, ParamDef, ParamKind, Slider};
use crate::nodes::quilt::srgb_decode;
use crate::value::LUMINANCE;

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
    kind: ParamKind::Path { extensions: &["png", "jpg", "jpeg"] },
    slider: Slider::PLAIN,
};

/// The image node.
pub static IMAGE: NodeDef = NodeDef {
    id: "image",
    discontinuity: None,
    buffer: Some(compute),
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

/// A decoded picture: `width * height` RGBA pixels (values in [0, 1] as stored), row-major.
struct Picture {
    width: usize,
    height: usize,
    rgba: Vec<[f32; 4]>,
    grey: bool,
}

fn compute(job: &mut BufferJob<'_>) -> Result<BufferImage, BufferError> {
    let picture = read(job)?;
    let data = job.option::<Interpretation>("interpretation") == Interpretation::Data;
    let side = match job.int("resolution") {
        0 => picture.width.max(picture.height),
        r => r as usize,
    }
    .min(job.max_resolution());
    let tile = job.flag("tile");
    let n = side * side;
    let mut image = BufferImage::new(side, 5);
    for y in 0..side {
        for x in 0..side {
            let px = resample(&picture, side, x, y, tile);
            let linear = if data { px } else { [srgb_decode(px[0]), srgb_decode(px[1]), srgb_decode(px[2]), px[3]] };
            let k = y * side + x;
            for (c, v) in linear.iter().enumerate() {
                image.data[c * n + k] = *v;
            }
            let value = if picture.grey { linear[0] } else { (0..3).map(|c| LUMINANCE[c] * linear[c]).sum() };
            image.data[4 * n + k] = value;
        }
    }
    Ok(image.wrapping(tile))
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
    let grey = !decoded.color().has_color();
    let rgba = decoded.to_rgba32f().pixels().map(|p| p.0).collect();
    Ok(Picture { width, height, rgba, grey })
}

/// The picture at texel `(x, y)` of a `side x side` image stretched over it: bilinear
/// between the picture's pixel centres, repeating or clamped. At `side == width == height`
/// every texel centre is a pixel centre, so the pixels come back unchanged.
fn resample(p: &Picture, side: usize, x: usize, y: usize, tile: bool) -> [f32; 4] {
    let fx = (x as f32 + 0.5) / side as f32 * p.width as f32 - 0.5;
    let fy = (y as f32 + 0.5) / side as f32 * p.height as f32 - 0.5;
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    let at = |i: f32, j: f32| -> [f32; 4] {
        let wrap =
            |v: i64, n: usize| if tile { v.rem_euclid(n as i64) as usize } else { v.clamp(0, n as i64 - 1) as usize };
        p.rgba[wrap(j as i64, p.height) * p.width + wrap(i as i64, p.width)]
    };
    let (a, b, c, d) = (at(x0, y0), at(x0 + 1.0, y0), at(x0, y0 + 1.0), at(x0 + 1.0, y0 + 1.0));
    std::array::from_fn(|k| {
        let top = a[k] + tx * (b[k] - a[k]);
        let bottom = c[k] + tx * (d[k] - c[k]);
        top + ty * (bottom - top)
    })
}

/// What an unconfigured image node shows: 64 x 64, red rising along u, green along v,
/// blue a checker of 8 x 8 squares (so orientation and tiling read at a glance).
fn test_card() -> Picture {
    let side = 64;
    let rgba = (0..side * side)
        .map(|k| {
            let (x, y) = (k % side, k / side);
            let check = ((x / 8 + y / 8) % 2) as f32;
            [(x as f32 + 0.5) / side as f32, (y as f32 + 0.5) / side as f32, check, 1.0]
        })
        .collect();
    Picture { width: side, height: side, rgba, grey: false }
}
