//! Bakes written to PNG files as they are computed: each band of rows is quantised by the
//! worker that computed it, while it is still in cache, and one encoder thread per file
//! filters and deflates the rows in order while later bands are still being evaluated.
//! The same file bytes as [`crate::bake::bake`] followed by [`crate::bake::write_files`],
//! with no full-size float image in between.

use crate::bake::{bake_rows, flip_green, quantize16, quantize8, BakeError, BitDepth, Channel, Rows, Srgb8, BAND_ROWS};
use crate::ir::Program;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver};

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
    let encoded = std::thread::scope(|scope| {
        let (senders, encoders): (Vec<_>, Vec<_>) = channels
            .iter()
            .map(|&c| {
                let (tx, rx) = channel::<(u32, Vec<u8>)>();
                (tx, scope.spawn(move || encode(rx, width, height, c.components(), eight)))
            })
            .collect();
        let done = AtomicU64::new(0);
        let bands = height.div_ceil(BAND_ROWS);
        // Workers take the bands in order from a counter (not rayon's halving), so they
        // finish nearly in order and the encoders keep pace instead of waiting on the
        // first half while the second piles up.
        let next = AtomicU32::new(0);
        let band_task = |band: u32| {
            let rows = band * BAND_ROWS..((band + 1) * BAND_ROWS).min(height);
            let pixels = rows.len() * width as usize;
            let mut out: Vec<Vec<f32>> = channels.iter().map(|c| vec![0.0; pixels * c.components()]).collect();
            let mut slices: Vec<_> = out.iter_mut().map(|v| crate::bake::as_slots(v)).collect();
            // At 8 bits the base colour stays linear and is encoded by table (the same levels).
            if bake_rows(program, (width, height), rows.clone(), &channels, &mut slices, !eight, cancel).is_none() {
                return false;
            }
            for ((c, data), tx) in channels.iter().zip(&mut out).zip(&senders) {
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
                // A send fails only once the encoder has stopped on an error, said below.
                let _ = tx.send((band, bytes));
            }
            let d = done.fetch_add(rows.len() as u64, Ordering::Relaxed) + rows.len() as u64;
            progress(d, height as u64);
            true
        };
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
        drop(senders);
        let encoded: Vec<Result<Vec<Vec<u8>>, String>> =
            encoders.into_iter().map(|h| h.join().map_err(|_| "the PNG encoder panicked".to_string())).collect();
        (finished, encoded)
    });
    let (finished, encoded) = encoded;
    if !finished {
        return Err(BakeError::Cancelled);
    }
    for ((_, path), png) in request.files.iter().zip(encoded) {
        let err = |message: String| BakeError::Write { path: path.display().to_string(), message };
        let png = png.map_err(err)?;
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

/// Encodes the bands `rx` brings, in any order, as one PNG of `comps` components (the
/// bytes [`crate::bake::encode_png_pixels`] gives), in pieces to write one after another.
fn encode(rx: Receiver<(u32, Vec<u8>)>, width: u32, height: u32, comps: usize, eight: bool) -> Vec<Vec<u8>> {
    let mut png = Rows::new(width, height, comps, eight);
    let (mut pending, mut next) = (BTreeMap::new(), 0u32);
    for (band, bytes) in rx {
        pending.insert(band, bytes);
        while let Some(bytes) = pending.remove(&next) {
            png.push(&bytes);
            next += 1;
        }
    }
    png.finish()
}
