//! PNG in and out as a bake does them, beside the crates a user would pick instead, on the
//! same files: decoding an 8-bit grey 4096 x 4096 PNG (a mask of discs, and grey noise, as
//! an artist's tool writes them) and encoding a 16-bit grey PNG of a height (smooth with
//! fine detail). `cargo bench --bench png`; `PATINA_BENCH_PNG_SIZE=N` for another side.
//!
//! Patina decodes with `buffer::read_image` (what the `image` node reads a file with) and
//! encodes with `bake::encode_png_pixels` (what a bake writes a file with, from its f32
//! values: the quantisation to 16 bits is in its time, not in the others'). The others get
//! the bytes of the file in memory, or the 16-bit samples ready. Each is the best of 5. The
//! crates' encoders and decoders are single-threaded; Patina's encoder quantises, filters
//! and deflates bands of rows on every core, so it is timed on one thread and on all.

use std::time::Instant;

fn best(runs: usize, work: &mut dyn FnMut() -> usize) -> (f64, usize) {
    let mut fastest = f64::INFINITY;
    let mut bytes = 0;
    for _ in 0..runs {
        let t = Instant::now();
        bytes = std::hint::black_box(work());
        fastest = fastest.min(t.elapsed().as_secs_f64());
    }
    (fastest * 1e3, bytes)
}

/// A little hash, for the pictures' noise: the same every run.
fn hash(x: u32, y: u32) -> u32 {
    let mut h = x.wrapping_mul(0x9E37_79B1) ^ y.wrapping_mul(0x85EB_CA77);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^ (h >> 12)
}

/// Forty discs with anti-aliased edges, white on black.
fn discs(side: u32) -> image::GrayImage {
    let centres: Vec<(f32, f32, f32)> = (0..40)
        .map(|i| {
            let h = hash(i, 7);
            let (x, y) = ((h & 0xffff) as f32 / 65535.0, (h >> 16) as f32 / 65535.0);
            (x * side as f32, y * side as f32, side as f32 * (0.0125 + 0.0875 * (hash(i, 9) & 0xff) as f32 / 255.0))
        })
        .collect();
    image::GrayImage::from_fn(side, side, |x, y| {
        let cover = centres
            .iter()
            .map(|&(cx, cy, r)| (r - ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt() + 0.5).clamp(0.0, 1.0))
            .fold(0.0f32, f32::max);
        image::Luma([(cover * 255.0).round() as u8])
    })
}

/// Grey noise: a smooth wave and a little per-texel grain.
fn grain(side: u32) -> image::GrayImage {
    image::GrayImage::from_fn(side, side, |x, y| {
        let wave = 0.5 + 0.35 * ((x as f32 * 0.011).sin() * (y as f32 * 0.007).cos());
        let noise = (hash(x, y) & 0xff) as f32 / 255.0 - 0.5;
        image::Luma([((wave + 0.1 * noise) * 255.0).round().clamp(0.0, 255.0) as u8])
    })
}

/// A height in [0, 1]: rolling hills with fine detail, as a bake writes one.
fn height(side: u32) -> Vec<f32> {
    let s = side as f32;
    (0..side * side)
        .map(|i| {
            let (x, y) = ((i % side) as f32 / s, (i / side) as f32 / s);
            let hills = 0.5 + 0.3 * (x * 19.0).sin() * (y * 13.0).cos();
            let fine =
                0.05 * ((x * 400.0).sin() + (y * 350.0).cos()) + ((hash(i, 3) & 0xff) as f32 / 255.0 - 0.5) / 512.0;
            (hills + fine).clamp(0.0, 1.0)
        })
        .collect()
}

fn decode(name: &str, picture: &image::GrayImage, folder: &std::path::Path) {
    let path = folder.join(format!("{name}.png"));
    picture.save(&path).expect("the picture written");
    let bytes = std::fs::read(&path).expect("the picture read");
    let side = picture.width();
    println!("  decode 8-bit grey {side}^2, {name} ({:.1} MB file):", bytes.len() as f64 / 1e6);
    let text = path.to_string_lossy().into_owned();
    let patina = best(5, &mut || patina::buffer::read_image(&text, &path).expect("decoded").as_bytes().len());
    let image = best(5, &mut || {
        let file = std::fs::read(&path).expect("read");
        image::load_from_memory_with_format(&file, image::ImageFormat::Png).expect("decoded").as_bytes().len()
    });
    let png = best(5, &mut || {
        let file = std::fs::read(&path).expect("read");
        let mut reader = png::Decoder::new(std::io::Cursor::new(&file[..])).read_info().expect("a PNG");
        let mut out = vec![0u8; reader.output_buffer_size().expect("a size")];
        reader.next_frame(&mut out).expect("decoded");
        out.len()
    });
    let zune = best(5, &mut || {
        let file = std::fs::read(&path).expect("read");
        let mut decoder = zune_png::PngDecoder::new(zune_png::zune_core::bytestream::ZCursor::new(&file[..]));
        decoder.decode_raw().expect("decoded").len()
    });
    let fastest = [image.0, png.0, zune.0].into_iter().fold(f64::INFINITY, f64::min);
    for (who, (ms, _)) in [("Patina", patina), ("image", image), ("png", png), ("zune-png", zune)] {
        println!("    {who:<9} {ms:7.1} ms  ({:.2}x the fastest crate)", ms / fastest);
    }
}

fn encode(side: u32) {
    let values = height(side);
    // The others' input: the same 16-bit levels Patina quantises to.
    let levels: Vec<u16> = values.iter().map(|v| (v * 65535.0 + 0.5) as u16).collect();
    let native: Vec<u8> = levels.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let big: Vec<u8> = levels.iter().flat_map(|v| v.to_be_bytes()).collect();
    println!("  encode 16-bit grey {side}^2 (a height):");
    let pixels = patina::bake::Pixels { data: &values, comps: 1, width: side, height: side };
    let mut patina_encode =
        || patina::bake::encode_png_pixels(pixels, patina::bake::BitDepth::Sixteen).expect("encoded").len();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
    let patina_one = one.install(|| best(5, &mut patina_encode));
    let patina = best(5, &mut patina_encode);
    let image_with = |compression, filter| {
        let native = &native;
        move || {
            use image::ImageEncoder as _;
            let mut out = Vec::new();
            image::codecs::png::PngEncoder::new_with_quality(&mut out, compression, filter)
                .write_image(native, side, side, image::ExtendedColorType::L16)
                .expect("encoded");
            out.len()
        }
    };
    use image::codecs::png::{CompressionType, FilterType};
    let image_default = best(5, &mut image_with(CompressionType::Default, FilterType::Adaptive));
    let image_fast = best(5, &mut image_with(CompressionType::Fast, FilterType::Adaptive));
    let png_with = |compression| {
        let big = &big;
        move || {
            let mut out = Vec::new();
            let mut encoder = png::Encoder::new(&mut out, side, side);
            encoder.set_color(png::ColorType::Grayscale);
            encoder.set_depth(png::BitDepth::Sixteen);
            encoder.set_compression(compression);
            let mut writer = encoder.write_header().expect("a header");
            writer.write_image_data(big).expect("encoded");
            writer.finish().expect("finished");
            out.len()
        }
    };
    let png_fast = best(5, &mut png_with(png::Compression::Fast));
    let png_fastest = best(5, &mut png_with(png::Compression::Fastest));
    let zune = best(5, &mut || {
        use zune_png::zune_core::{bit_depth::BitDepth, colorspace::ColorSpace, options::EncoderOptions};
        let options = EncoderOptions::new(side as usize, side as usize, ColorSpace::Luma, BitDepth::Sixteen);
        let mut out = Vec::new();
        zune_png::PngEncoder::new(&big, options).encode(&mut out).expect("encoded");
        out.len()
    });
    let all = [
        ("Patina, 1 thread", patina_one),
        ("Patina, all", patina),
        ("image (default)", image_default),
        ("image (fast)", image_fast),
        ("png (fast)", png_fast),
        ("png (fastest)", png_fastest),
        ("zune-png", zune),
    ];
    let fastest = all[2..].iter().map(|(_, (ms, _))| *ms).fold(f64::INFINITY, f64::min);
    for (who, (ms, bytes)) in all {
        let mb = bytes as f64 / 1e6;
        println!("    {who:<16} {ms:7.1} ms  {mb:5.1} MB  ({:.2}x the fastest crate)", ms / fastest);
    }
}

fn main() {
    let side: u32 = std::env::var("PATINA_BENCH_PNG_SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(4096);
    let folder = std::env::temp_dir().join(format!("patina-bench-png-{}", std::process::id()));
    std::fs::create_dir_all(&folder).expect("a temporary folder");
    println!("PNG in and out, best of 5 (kernels at {:?})", patina::kernels::simd_level());
    decode("discs", &discs(side), &folder);
    decode("grain", &grain(side), &folder);
    encode(side);
    let _ = std::fs::remove_dir_all(&folder);
}
