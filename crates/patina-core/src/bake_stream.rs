//! Bakes written to PNG files as they are computed: each band of rows is baked, quantised
//! and compressed into its PNG chunk by the worker that computed it, while it is still in
//! cache ([`crate::bake::png_encode`]'s bands compress alone), and the chunks are joined
//! once all are done. The same file bytes as [`crate::bake::bake`] followed by
//! [`crate::bake::write_files`], with no full-size float image in between.

use crate::bake::png_encode::{self, Band, Layout, BAND};
use crate::bake::{bake_rows, flip_green, quantize16, quantize8, BakeError, BitDepth, Channel, Srgb8};
use crate::ir::Program;
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;

/// What a streamed bake writes: the size, each channel with its PNG file, the bits, and
/// whether normal maps get DirectX's green (`1 - g`).
pub struct PngBake {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The channels and the PNG file each is written to.
    pub files: Vec<(Channel, PathBuf)>,
    /// 8 or 16 bits per component.
    pub bits: BitDepth,
    /// Normal maps with the green channel flipped (DirectX convention).
    pub directx: bool,
}

/// Bakes `request` with `program` into its PNG files (each written atomically once
/// complete). `progress` and `cancel` as for [`crate::bake::bake`]; a cancelled bake writes
/// nothing.
pub fn bake_pngs(
    program: &Program,
    request: &PngBake,
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<(), BakeError> {
    let (width, height) = (request.width, request.height);
    let channels: Vec<Channel> = request.files.iter().map(|f| f.0).collect();
    let eight = request.bits == BitDepth::Eight;
    let layouts: Vec<Layout> = channels.iter().map(|c| Layout::new(width, height, c.components(), eight)).collect();
    let bands = (height as usize).div_ceil(BAND);
    let chunks: Vec<Mutex<Vec<Option<Band>>>> =
        channels.iter().map(|_| Mutex::new((0..bands).map(|_| None).collect())).collect();
    let done = AtomicU64::new(0);
    let band_task = |band: usize| {
        let rows = (band * BAND) as u32..(((band + 1) * BAND) as u32).min(height);
        let pixels = rows.len() * width as usize;
        let mut out: Vec<Vec<f32>> = channels.iter().map(|c| vec![0.0; pixels * c.components()]).collect();
        let mut slices: Vec<_> = out.iter_mut().map(|v| crate::bake::as_slots(v)).collect();
        // At 8 bits the base colour stays linear and is encoded by table (the same levels).
        if bake_rows(program, (width, height), rows.clone(), &channels, &mut slices, !eight, cancel).is_none() {
            return false;
        }
        for (k, (c, data)) in channels.iter().zip(&mut out).enumerate() {
            if request.directx && *c == Channel::Normal {
                flip_green(data);
            }
            let bytes = if eight && *c == Channel::BaseColor {
                let mut bytes = vec![0u8; data.len()];
                Srgb8::get().levels(data, &mut bytes);
                bytes
            } else {
                levels(data, eight)
            };
            let chunk = png_encode::compress_band(&bytes, layouts[k], band);
            if let Ok(mut slots) = chunks[k].lock() {
                slots[band] = Some(chunk);
            }
        }
        let d = done.fetch_add(rows.len() as u64, Ordering::Relaxed) + rows.len() as u64;
        progress(d, height as u64);
        true
    };
    // Workers take the bands in order from a counter (not rayon's halving), so progress
    // moves down the image and a preempted worker leaves its bands to the others.
    let next = AtomicUsize::new(0);
    let finished = (0..rayon::current_num_threads()).into_par_iter().all(|_| loop {
        let band = next.fetch_add(1, Ordering::Relaxed);
        if band >= bands {
            break true;
        }
        if !band_task(band) {
            // Cancelled: the other workers stop at their next band.
            next.store(bands, Ordering::Relaxed);
            break false;
        }
    });
    if !finished {
        return Err(BakeError::Cancelled);
    }
    for (((_, path), slots), layout) in request.files.iter().zip(chunks).zip(layouts) {
        let err = |message: String| BakeError::Write { path: path.display().to_string(), message };
        let slots = slots.into_inner().map_err(|_| err("a worker panicked while compressing".into()))?;
        let bands: Option<Vec<Band>> = slots.into_iter().collect();
        let bands = bands.ok_or_else(|| err("a band of the file was not compressed".into()))?;
        let png = png_encode::assemble(layout, bands);
        crate::atomic::write_pieces(path, &png).map_err(|e| err(e.to_string()))?;
    }
    Ok(())
}

/// A band's values as PNG samples: 8-bit levels, or 16-bit ones big-endian.
fn levels(data: &[f32], eight: bool) -> Vec<u8> {
    if eight {
        let mut bytes = vec![0u8; data.len()];
        quantize8(data, &mut bytes);
        bytes
    } else {
        let mut bytes = vec![0u8; 2 * data.len()];
        quantize16(data, &mut bytes);
        bytes
    }
}
