//! Pictures kept as their files store them: the image node's texels, 8 or 16 bits, one to
//! four components, decoded (sRGB to linear, levels to `[0, 1]`) only as they are read.
//!
//! A 4096 x 4096 grey 8-bit mask so takes 16 MB, where the node's five planes of `f32`
//! (colour, alpha, value) would take 335 MB. Reading a texel gives the bits that decoding the
//! whole picture to `f32` first would have given: the level tables hold exactly those
//! values, and the luminance sums the same products in the same order.

use crate::kernels::srgb_decode;
use crate::value::LUMINANCE;

/// The numbers of a stored picture, interleaved by texel.
#[derive(Clone, PartialEq)]
pub enum Levels {
    /// 8-bit levels (`v / 255`).
    U8(Vec<u8>),
    /// 16-bit levels (`v / 65535`).
    U16(Vec<u16>),
    /// Values as they are (a float file, or a picture resampled to another size).
    F32(Vec<f32>),
}

impl Levels {
    /// Bytes the numbers take.
    pub fn bytes(&self) -> usize {
        match self {
            Levels::U8(v) => v.len(),
            Levels::U16(v) => v.len() * 2,
            Levels::F32(v) => v.len() * 4,
        }
    }

    fn len(&self) -> usize {
        match self {
            Levels::U8(v) => v.len(),
            Levels::U16(v) => v.len(),
            Levels::F32(v) => v.len(),
        }
    }
}

/// A square picture as stored, read as the image node's five planes: red, green, blue,
/// alpha (1 where the file has none) and value (the grey level, or the luminance of the
/// decoded colour).
#[derive(Clone, PartialEq)]
pub struct Stored {
    levels: Levels,
    /// Components per texel: 1 grey, 2 grey and alpha, 3 RGB, 4 RGBA.
    comps: usize,
    /// Whether colour components are sRGB-encoded (decoded to linear when read).
    srgb: bool,
    /// A colour component's value for each level (8 and 16 bits).
    colour: Vec<f32>,
    /// An alpha component's value for each level (8 and 16 bits).
    alpha: Vec<f32>,
}

/// What one of the five planes reads from a texel's components.
#[derive(Clone, Copy)]
enum PlaneRead {
    /// Component `i` (colour when `colour`, else alpha).
    Component { i: usize, colour: bool },
    /// 1: the file has no alpha.
    Opaque,
    /// The luminance of the three colour components.
    Luminance,
}

impl Stored {
    /// `levels` holding `comps` components per texel (1 to 4), sRGB-decoded when `srgb`.
    pub fn new(levels: Levels, comps: usize, srgb: bool) -> Stored {
        debug_assert!((1..=4).contains(&comps) && levels.len() % comps == 0);
        let table = |max: usize| -> (Vec<f32>, Vec<f32>) {
            let alpha: Vec<f32> = (0..=max).map(|v| v as f32 / max as f32).collect();
            let colour = if srgb { alpha.iter().map(|&a| srgb_decode(a)).collect() } else { alpha.clone() };
            (colour, alpha)
        };
        let (colour, alpha) = match &levels {
            Levels::U8(_) => table(u8::MAX as usize),
            Levels::U16(_) => table(u16::MAX as usize),
            Levels::F32(_) => (Vec::new(), Vec::new()),
        };
        Stored { levels, comps, srgb, colour, alpha }
    }

    /// Bytes the picture takes (its levels and their tables).
    pub fn bytes(&self) -> usize {
        self.levels.bytes() + (self.colour.len() + self.alpha.len()) * 4
    }

    /// Whether every plane's texels are finite, at least zero and never `-0.0` (levels
    /// read through their tables): then a bilinear sample whose weights are zero gives its
    /// first texel exactly (`a + 0 (b - a) = a`), and a run of texel centres reads one
    /// texel a lane.
    pub fn exact_at_centres(&self) -> bool {
        !matches!(self.levels, Levels::F32(_))
    }

    /// Texels in the picture.
    pub fn texels(&self) -> usize {
        self.levels.len() / self.comps
    }

    fn plane_read(&self, plane: usize) -> PlaneRead {
        let alpha = matches!(self.comps, 2 | 4);
        match plane {
            3 if alpha => PlaneRead::Component { i: self.comps - 1, colour: false },
            3 => PlaneRead::Opaque,
            4 if self.comps >= 3 => PlaneRead::Luminance,
            _ if self.comps <= 2 => PlaneRead::Component { i: 0, colour: true },
            c => PlaneRead::Component { i: c, colour: true },
        }
    }

    /// Calls `read` with a function giving plane `plane` at texel `k` (resolved once per
    /// plane, so that the caller's loop over texels is monomorphic).
    pub fn with_plane<R>(&self, plane: usize, read: impl PlaneUser<R>) -> R {
        let how = self.plane_read(plane);
        match &self.levels {
            Levels::U8(v) => read.run(
                #[inline(always)]
                |k| self.texel(how, k, |i| self.colour[v[i] as usize], |i| self.alpha[v[i] as usize]),
            ),
            Levels::U16(v) => read.run(
                #[inline(always)]
                |k| self.texel(how, k, |i| self.colour[v[i] as usize], |i| self.alpha[v[i] as usize]),
            ),
            Levels::F32(v) if self.srgb => read.run(
                #[inline(always)]
                |k| self.texel(how, k, |i| srgb_decode(v[i]), |i| v[i]),
            ),
            Levels::F32(v) => read.run(
                #[inline(always)]
                |k| self.texel(how, k, |i| v[i], |i| v[i]),
            ),
        }
    }

    /// The five planes one after the other, as `f32` (what the GPU's atlas holds).
    pub fn planes(&self) -> Vec<f32> {
        struct Collect(usize);
        impl PlaneUser<Vec<f32>> for Collect {
            fn run(self, texel: impl Fn(usize) -> f32) -> Vec<f32> {
                (0..self.0).map(texel).collect()
            }
        }
        (0..5).flat_map(|c| self.with_plane(c, Collect(self.texels()))).collect()
    }

    #[inline(always)]
    fn texel(&self, how: PlaneRead, k: usize, colour: impl Fn(usize) -> f32, alpha: impl Fn(usize) -> f32) -> f32 {
        let at = k * self.comps;
        match how {
            PlaneRead::Component { i, colour: true } => colour(at + i),
            PlaneRead::Component { i, colour: false } => alpha(at + i),
            PlaneRead::Opaque => 1.0,
            PlaneRead::Luminance => {
                LUMINANCE[0] * colour(at) + LUMINANCE[1] * colour(at + 1) + LUMINANCE[2] * colour(at + 2)
            }
        }
    }
}

/// What [`Stored::with_plane`] hands a plane's texel reader to.
pub trait PlaneUser<R> {
    /// Runs with `texel(k)`, plane's value at texel `k`.
    fn run(self, texel: impl Fn(usize) -> f32) -> R;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the image node computed before pictures were stored: every texel decoded to
    /// RGBA `f32` by the `image` crate, then to linear, then the value. A grey level reads
    /// as the same level of an RGB picture does (the crate's own grey conversion rounds
    /// differently, by up to an ulp).
    fn decoded_first(picture: &image::DynamicImage, srgb: bool) -> Vec<f32> {
        let grey = !picture.color().has_color();
        let as_colour: image::DynamicImage = match picture {
            image::DynamicImage::ImageLuma8(p) => {
                image::RgbImage::from_fn(p.width(), p.height(), |x, y| image::Rgb([p.get_pixel(x, y).0[0]; 3])).into()
            }
            image::DynamicImage::ImageLumaA8(p) => image::RgbaImage::from_fn(p.width(), p.height(), |x, y| {
                let [l, a] = p.get_pixel(x, y).0;
                image::Rgba([l, l, l, a])
            })
            .into(),
            p => p.clone(),
        };
        let rgba: Vec<[f32; 4]> = as_colour.to_rgba32f().pixels().map(|p| p.0).collect();
        let n = rgba.len();
        let mut planes = vec![0.0; 5 * n];
        for (k, px) in rgba.iter().enumerate() {
            let linear = if srgb { [srgb_decode(px[0]), srgb_decode(px[1]), srgb_decode(px[2]), px[3]] } else { *px };
            for c in 0..4 {
                planes[c * n + k] = linear[c];
            }
            planes[4 * n + k] = if grey { linear[0] } else { (0..3).map(|c| LUMINANCE[c] * linear[c]).sum() };
        }
        planes
    }

    #[test]
    fn stored_pictures_read_as_the_decoded_ones_bit_for_bit() {
        let level = |x: u32, y: u32, c: u32| ((x * 37 + y * 11 + c * 101) % 256) as u8;
        let wide = |x: u32, y: u32, c: u32| ((x * 4099 + y * 1031 + c * 20011) % 65536) as u16;
        let pictures: Vec<(image::DynamicImage, usize)> = vec![
            (image::GrayImage::from_fn(16, 16, |x, y| image::Luma([level(x, y, 0)])).into(), 1),
            (image::GrayAlphaImage::from_fn(16, 16, |x, y| image::LumaA([level(x, y, 0), level(x, y, 1)])).into(), 2),
            (image::RgbImage::from_fn(16, 16, |x, y| image::Rgb([0, 1, 2].map(|c| level(x, y, c)))).into(), 3),
            (image::RgbaImage::from_fn(16, 16, |x, y| image::Rgba([0, 1, 2, 3].map(|c| level(x, y, c)))).into(), 4),
            (
                image::ImageBuffer::<image::Rgb<u16>, _>::from_fn(16, 16, |x, y| {
                    image::Rgb([0, 1, 2].map(|c| wide(x, y, c)))
                })
                .into(),
                3,
            ),
        ];
        for (picture, comps) in &pictures {
            for srgb in [false, true] {
                let levels = match picture {
                    image::DynamicImage::ImageRgb16(p) => Levels::U16(p.as_raw().clone()),
                    p => Levels::U8(p.as_bytes().to_vec()),
                };
                let stored = Stored::new(levels, *comps, srgb);
                let (want, got) = (decoded_first(picture, srgb), stored.planes());
                assert!(
                    want.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{comps} components, srgb {srgb}"
                );
            }
        }
    }

    /// What [`Stored::exact_at_centres`] promises: every value a plane can read is finite,
    /// at least zero and not `-0.0`, so that `a + 0 (b - a)` is `a` for any two of them.
    #[test]
    fn levels_read_exactly_at_texel_centres() {
        let all8: Vec<u8> = (0..=u8::MAX).flat_map(|v| [v, u8::MAX - v, v / 2, v]).collect();
        let all16: Vec<u16> = (0..=u16::MAX).flat_map(|v| [v, u16::MAX - v, v / 3, v]).collect();
        for srgb in [false, true] {
            for stored in
                [Stored::new(Levels::U8(all8.clone()), 4, srgb), Stored::new(Levels::U16(all16.clone()), 4, srgb)]
            {
                assert!(stored.exact_at_centres());
                let planes = stored.planes();
                for &a in &planes {
                    assert!(a.is_finite() && a >= 0.0 && a.to_bits() != (-0.0f32).to_bits(), "{a}");
                }
                // And so the bilinear sum with zero weights gives its first texel.
                for pair in planes.windows(2).step_by(97) {
                    let (a, b) = (pair[0], pair[1]);
                    assert_eq!(crate::kernels::lerp(a, b, 0.0).to_bits(), a.to_bits());
                }
            }
        }
        assert!(!Stored::new(Levels::F32(vec![-0.0, f32::NAN]), 1, false).exact_at_centres());
    }
}
