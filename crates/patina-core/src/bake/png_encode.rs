//! The PNG encoder of bakes: rows filtered and deflated in bands of [`BAND`] rows on every
//! thread, the bands joined into one zlib stream, each band its own `IDAT` chunk.
//!
//! Each row takes the filter (none, sub, up, average or Paeth) whose bytes have the smallest
//! sum of magnitudes, the usual heuristic; a band's first row takes none or sub, which do
//! not read the row above, so a band is compressed from its own rows alone (by the worker
//! that baked them, in a streamed bake). Each band is one deflate block with a fixed Huffman
//! code tuned for filtered image bytes and runs of zeros as matches at distance 1: the
//! method and the code of `fdeflate`'s fast mode (its code lengths are copied below). A band
//! ends with an empty stored block (a "sync flush"), which brings the stream to a byte
//! boundary so the next band's block can follow it; the Adler-32 checksums of the bands
//! are combined. The bands are the same whatever the thread count, so are the bytes.

use crate::bake::quantize::{quantize16, quantize8};
use crate::bake::Pixels;
use rayon::prelude::*;
use std::cell::RefCell;

/// Rows per band: a band is quantised, filtered, compressed, checksummed and made a chunk
/// on one thread, from its own rows.
pub(crate) const BAND: usize = 32;

/// The PNG file of `pixels` (values in [0, 1], 1 to 4 components) at 8 or 16 bits, in
/// pieces to be written one after the other: the signature and header, a chunk per band,
/// the end.
pub(crate) fn encode(pixels: Pixels<'_>, eight: bool) -> Vec<Vec<u8>> {
    let layout = Layout::new(pixels.width, pixels.height, pixels.comps, eight);
    let bands: Vec<Band> =
        (0..layout.bands()).into_par_iter().map(|band| quantised_band(pixels, layout, band)).collect();
    assemble(layout, bands)
}

/// The file's pieces from its bands' chunks, in order.
pub(crate) fn assemble(layout: Layout, bands: Vec<Band>) -> Vec<Vec<u8>> {
    debug_assert_eq!(bands.len(), layout.bands());
    let mut pieces = Vec::with_capacity(bands.len() + 2);
    pieces.push(layout.start());
    let mut adler = 1u32;
    for band in bands {
        adler = adler32_combine(adler, band.adler, band.filtered);
        pieces.push(band.chunk);
    }
    // The zlib stream's checksum of the whole (its own chunk), then the end.
    let mut end = Vec::with_capacity(28);
    chunk(&mut end, b"IDAT", &adler.to_be_bytes());
    chunk(&mut end, b"IEND", &[]);
    pieces.push(end);
    pieces
}

/// A file's size and samples.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    width: u32,
    height: u32,
    /// 1 grey, 2 grey and alpha, 3 RGB, 4 RGBA.
    comps: usize,
    eight: bool,
}

impl Layout {
    pub(crate) fn new(width: u32, height: u32, comps: usize, eight: bool) -> Self {
        Self { width, height, comps, eight }
    }

    fn pixel_bytes(self) -> usize {
        self.comps * if self.eight { 1 } else { 2 }
    }

    fn row_bytes(self) -> usize {
        self.width as usize * self.pixel_bytes()
    }

    pub(crate) fn bands(self) -> usize {
        (self.height as usize).div_ceil(BAND)
    }

    fn band_rows(self, band: usize) -> usize {
        BAND.min(self.height as usize - band * BAND)
    }

    /// The signature and the header chunk.
    fn start(self) -> Vec<u8> {
        let mut start = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut header = Vec::with_capacity(13);
        header.extend_from_slice(&self.width.to_be_bytes());
        header.extend_from_slice(&self.height.to_be_bytes());
        header.extend_from_slice(&[if self.eight { 8 } else { 16 }, color_type(self.comps), 0, 0, 0]);
        chunk(&mut start, b"IHDR", &header);
        start
    }
}

/// PNG's colour type for `comps` components: grey, grey and alpha, RGB, RGBA.
fn color_type(comps: usize) -> u8 {
    match comps {
        1 => 0,
        2 => 4,
        3 => 2,
        _ => 6,
    }
}

/// Appends a chunk: its length, type, data and CRC.
fn chunk(file: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    file.extend_from_slice(&(data.len() as u32).to_be_bytes());
    file.extend_from_slice(kind);
    file.extend_from_slice(data);
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    file.extend_from_slice(&crc.finalize().to_be_bytes());
}

/// A thread's quantised rows, filtered bytes and a row's filter candidate.
struct Scratch {
    samples: Vec<u8>,
    filtered: Vec<u8>,
    row: Vec<u8>,
}

thread_local! {
    /// A thread's buffers, kept from band to band.
    static SCRATCH: RefCell<Scratch> = const { RefCell::new(Scratch { samples: Vec::new(), filtered: Vec::new(), row: Vec::new() }) };
}

/// A band compressed: its whole `IDAT` chunk (the first with the zlib header), with the
/// Adler-32 of its filtered bytes and their count.
pub(crate) struct Band {
    chunk: Vec<u8>,
    adler: u32,
    filtered: usize,
}

/// Band `band` of `pixels`, quantised then compressed.
fn quantised_band(pixels: Pixels<'_>, layout: Layout, band: usize) -> Band {
    let values = pixels.width as usize * pixels.comps;
    let rows = band * BAND..band * BAND + layout.band_rows(band);
    SCRATCH.with_borrow_mut(|Scratch { samples, filtered, row }| {
        samples.resize(rows.len() * layout.row_bytes(), 0);
        let data = &pixels.data[rows.start * values..rows.end * values];
        if layout.eight {
            quantize8(data, samples);
        } else {
            quantize16(data, samples);
        }
        compress(samples, layout, band, filtered, row)
    })
}

/// Band `band` compressed from its rows of `samples`, as the file holds them (16 bits
/// big-endian).
pub(crate) fn compress_band(samples: &[u8], layout: Layout, band: usize) -> Band {
    SCRATCH.with_borrow_mut(|Scratch { filtered, row, .. }| compress(samples, layout, band, filtered, row))
}

/// Band `band` from its `samples`, filtered into `filtered` (with `spare` for a row) then
/// deflated.
fn compress(samples: &[u8], layout: Layout, band: usize, filtered: &mut Vec<u8>, spare: &mut Vec<u8>) -> Band {
    debug_assert_eq!(samples.len(), layout.band_rows(band) * layout.row_bytes());
    filtered.clear();
    let mut above = None;
    for line in samples.chunks_exact(layout.row_bytes()) {
        filter_row(line, above, layout.pixel_bytes(), filtered, spare);
        above = Some(line);
    }
    let mut adler = simd_adler32::Adler32::new();
    adler.write(filtered);
    // Length and type, filled in below; the first band starts the zlib stream: deflate,
    // 32 KiB window, fastest.
    let prefix: &[u8] = if band == 0 { b"\0\0\0\0IDAT\x78\x01" } else { b"\0\0\0\0IDAT" };
    let mut chunk = deflate(filtered, band + 1 == layout.bands(), prefix);
    let len = (chunk.len() - 8) as u32;
    chunk[..4].copy_from_slice(&len.to_be_bytes());
    let crc = crc32fast::hash(&chunk[4..]);
    chunk.extend_from_slice(&crc.to_be_bytes());
    Band { chunk, adler: adler.finish(), filtered: filtered.len() }
}

/// Appends the filter byte and the filtered bytes of `line`, the filter whose bytes sum
/// to the least: of none and sub without `above` (a band's first row), of all five with it.
/// Each candidate is written where the best so far is not, `out` or `spare`, so the best
/// is copied once at most.
fn filter_row(line: &[u8], above: Option<&[u8]>, bpp: usize, out: &mut Vec<u8>, spare: &mut Vec<u8>) {
    let (candidates, above): (&[Filter], &[u8]) = match above {
        Some(a) => (&Filter::ALL, a),
        None => (&Filter::ALL[..2], &[]),
    };
    out.push(0);
    let start = out.len();
    out.resize(start + line.len(), 0);
    spare.resize(line.len(), 0);
    let (mut least, mut best, mut best_in_out) = (u64::MAX, Filter::None, false);
    for &filter in candidates {
        let into_out = !best_in_out;
        let target = if into_out { &mut out[start..] } else { &mut spare[..] };
        filter.apply(line, above, bpp, target);
        let cost = magnitudes(target);
        if cost < least {
            (least, best, best_in_out) = (cost, filter, into_out);
        }
    }
    if !best_in_out {
        out[start..].copy_from_slice(spare);
    }
    out[start - 1] = best as u8;
}

/// The sum of the magnitudes of `bytes` taken as signed, 32 at a time (a sum of absolute
/// differences on x86).
fn magnitudes(bytes: &[u8]) -> u64 {
    let mut chunks = bytes.chunks_exact(32);
    let mut sum = 0u64;
    for chunk in &mut chunks {
        sum += chunk.iter().map(|&b| (b as i8).unsigned_abs() as u64).sum::<u64>();
    }
    sum + chunks.remainder().iter().map(|&b| (b as i8).unsigned_abs() as u64).sum::<u64>()
}

/// PNG's row filters, numbered as the file numbers them.
#[derive(Clone, Copy, Debug)]
enum Filter {
    None = 0,
    Sub = 1,
    Up = 2,
    Average = 3,
    Paeth = 4,
}

impl Filter {
    const ALL: [Filter; 5] = [Filter::None, Filter::Sub, Filter::Up, Filter::Average, Filter::Paeth];

    /// Writes the filtered bytes of `line` to `out` (as long).
    fn apply(self, line: &[u8], above: &[u8], bpp: usize, out: &mut [u8]) {
        let n = bpp.min(line.len());
        // The first pixel has no left neighbour (taken as zero).
        for i in 0..n {
            out[i] = match self {
                Filter::None | Filter::Sub => line[i],
                Filter::Up | Filter::Paeth => line[i].wrapping_sub(above[i]),
                Filter::Average => line[i].wrapping_sub(above[i] >> 1),
            };
        }
        let (x, o) = (&line[n..], &mut out[n..line.len()]);
        let len = x.len();
        let a = &line[..len];
        // None and sub do not read the row above (which a band's first row may not have).
        let (b, c) =
            if matches!(self, Filter::None | Filter::Sub) { (a, a) } else { (&above[n..n + len], &above[..len]) };
        match self {
            Filter::None => o.copy_from_slice(x),
            Filter::Sub => (0..len).for_each(|i| o[i] = x[i].wrapping_sub(a[i])),
            Filter::Up => (0..len).for_each(|i| o[i] = x[i].wrapping_sub(b[i])),
            Filter::Average => {
                (0..len).for_each(|i| o[i] = x[i].wrapping_sub(((a[i] as u16 + b[i] as u16) >> 1) as u8))
            }
            Filter::Paeth => (0..len).for_each(|i| o[i] = x[i].wrapping_sub(paeth(a[i], b[i], c[i]))),
        }
    }
}

/// Paeth's predictor: of the left, upper and upper-left bytes, the one nearest
/// `left + up - corner` (ties in that order).
#[inline(always)]
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (a16, b16, c16) = (a as i16, b as i16, c as i16);
    let pa = (b16 - c16).abs();
    let pb = (a16 - c16).abs();
    let pc = (a16 + b16 - 2 * c16).abs();
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// The Adler-32 of two byte strings end to end, from each one's checksum and the second's
/// length (zlib's `adler32_combine`).
fn adler32_combine(first: u32, second: u32, second_len: usize) -> u32 {
    const BASE: u64 = 65_521;
    let rem = second_len as u64 % BASE;
    let (a1, b1) = ((first & 0xffff) as u64, (first >> 16) as u64);
    let (a2, b2) = ((second & 0xffff) as u64, (second >> 16) as u64);
    let a = (a1 + a2 + BASE - 1) % BASE;
    let b = (rem * a1 % BASE + b1 + b2 + BASE - rem) % BASE;
    (a | (b << 16)) as u32
}

/// The code lengths of the literal/length alphabet, from `fdeflate` (MIT or Apache-2.0):
/// short codes for small filtered bytes (either sign), 2 bits for zero.
const LENGTHS: [u8; 286] = [
    2, 3, 4, 5, 5, 6, 6, 7, 7, 7, 8, 8, 8, 8, 8, 9, 9, 9, 9, 9, 9, 9, 10, 10, 10, 10, 10, 10, 10, 10, 10, 11, 11, 11,
    11, 11, 11, 11, 11, 11, 11, 11, 11, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12,
    12, 12, 12, 12, 12, 12, 11, 11, 11, 11, 11, 11, 11, 11, 11, 11, 10, 11, 10, 10, 10, 10, 10, 10, 10, 10, 10, 9, 9,
    9, 9, 9, 8, 9, 8, 8, 8, 8, 8, 7, 7, 7, 6, 6, 6, 5, 4, 3, 12, 12, 12, 9, 9, 11, 10, 11, 11, 10, 11, 11, 11, 11, 11,
    11, 12, 11, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 9,
];

/// The block header that declares [`LENGTHS`] (and one distance code, distance 1, of one
/// bit), from `fdeflate`: 51 bytes and 5 bits, the first bit (final block) set.
const HEADER: [u8; 52] = [
    237, 192, 3, 160, 36, 89, 150, 198, 241, 255, 119, 238, 141, 200, 204, 167, 114, 75, 99, 174, 109, 219, 182, 109,
    219, 182, 109, 219, 182, 109, 105, 140, 158, 150, 74, 175, 158, 50, 51, 34, 238, 249, 118, 183, 106, 122, 166, 135,
    59, 107, 213, 15,
];

/// Each symbol's canonical code, bits reversed as deflate writes them, with its length
/// above bit 16.
const CODES: [u32; 286] = codes();

const fn codes() -> [u32; 286] {
    let mut count = [0u16; 16];
    let mut i = 0;
    while i < 286 {
        count[LENGTHS[i] as usize] += 1;
        i += 1;
    }
    count[0] = 0;
    let mut next = [0u16; 16];
    let mut bits = 1;
    while bits < 16 {
        next[bits] = (next[bits - 1] + count[bits - 1]) << 1;
        bits += 1;
    }
    let mut codes = [0u32; 286];
    let mut i = 0;
    while i < 286 {
        let l = LENGTHS[i] as usize;
        codes[i] = ((next[l].reverse_bits() >> (16 - l)) as u32) | (l as u32) << 16;
        next[l] += 1;
        i += 1;
    }
    codes
}

/// Match lengths 3 to 258: deflate's length symbols, their base lengths and extra bits.
const LENGTH_BASES: [u16; 29] =
    [3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258];
const LENGTH_EXTRA: [u8; 29] = [0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0];

/// `prefix`, then `data` as one deflate block, ending on a byte boundary (see
/// [`Bits::finish`]).
fn deflate(data: &[u8], last: bool, prefix: &[u8]) -> Vec<u8> {
    // A local, all inlined, so the bit buffer stays in registers.
    let mut bits = Bits::for_block(data.len(), prefix);
    bits.deflate_block(data, last);
    bits.finish(last)
}

/// A deflate bit stream being written, least significant bit first, into a buffer sized
/// for the worst case: each write stores the whole bit buffer (8 bytes) and moves on by
/// the bytes it completed, with no branch.
struct Bits {
    out: Vec<u8>,
    /// Bytes completed.
    len: usize,
    buffer: u64,
    /// Bits in `buffer` not yet completing a byte, 0 to 7.
    count: u32,
}

impl Bits {
    /// A stream for a block of `bytes` bytes, after `prefix`.
    fn for_block(bytes: usize, prefix: &[u8]) -> Self {
        // Codes are at most 12 bits, and a run of zeros costs less than its literals; room
        // for the checksum after.
        let mut out = vec![0; prefix.len() + HEADER.len() + bytes * 3 / 2 + 32];
        out[..prefix.len()].copy_from_slice(prefix);
        Self { out, len: prefix.len(), buffer: 0, count: 0 }
    }

    /// Writes the low `n` bits of `bits` (n <= 56).
    #[inline(always)]
    fn put(&mut self, bits: u64, n: u32) {
        self.buffer |= bits << self.count;
        self.count += n;
        self.out[self.len..self.len + 8].copy_from_slice(&self.buffer.to_le_bytes());
        let done = self.count >> 3;
        self.len += done as usize;
        // `done` is at most 7: the buffer keeps at least the bits of the byte begun.
        self.buffer >>= done * 8;
        self.count &= 7;
    }

    /// Writes a symbol's code.
    #[inline(always)]
    fn symbol(&mut self, symbol: usize) {
        let code = CODES[symbol];
        self.put((code & 0xffff) as u64, code >> 16);
    }

    /// One block of `data`: its header, the bytes (runs of zeros as matches), its end.
    #[inline(always)]
    fn deflate_block(&mut self, data: &[u8], last: bool) {
        debug_assert_eq!(self.count, 0);
        let at = self.len;
        self.out[at..at + 51].copy_from_slice(&HEADER[..51]);
        self.out[at] = if last { HEADER[0] } else { HEADER[0] & !1 };
        self.len += 51;
        self.put(HEADER[51] as u64, 5);
        // Eight bytes at a time: a run of zeros is carried from word to word and written
        // when a byte that is not zero ends it.
        const ONES: u64 = 0x0101_0101_0101_0101;
        let mut run = 0;
        let mut words = data.chunks_exact(8);
        for word in &mut words {
            let w = u64::from_le_bytes([word[0], word[1], word[2], word[3], word[4], word[5], word[6], word[7]]);
            if w == 0 {
                run += 8;
                continue;
            }
            if run == 0 && w.wrapping_sub(ONES) & !w & (ONES << 7) == 0 {
                // No zero byte (most words): eight literals in two writes.
                self.quad(w as u32);
                self.quad((w >> 32) as u32);
                continue;
            }
            let (head, tail) = (w.trailing_zeros() as usize / 8, w.leading_zeros() as usize / 8);
            let mut from = 0;
            if run > 0 {
                self.zeros(run + head);
                from = head;
            }
            run = tail;
            self.literals(&word[from..8 - tail]);
        }
        if run > 0 {
            self.zeros(run);
        }
        self.literals(words.remainder());
        self.symbol(256);
    }

    /// Four bytes (little-endian in `bytes`) as literals, in one write of at most 48 bits.
    #[inline(always)]
    fn quad(&mut self, bytes: u32) {
        let [a, b, c, d] = bytes.to_le_bytes().map(|x| CODES[x as usize]);
        let (la, lb, lc) = (a >> 16, b >> 16, c >> 16);
        let bits = (a & 0xffff) as u64
            | ((b & 0xffff) as u64) << la
            | ((c & 0xffff) as u64) << (la + lb)
            | ((d & 0xffff) as u64) << (la + lb + lc);
        self.put(bits, la + lb + lc + (d >> 16));
    }

    /// Bytes as literals.
    #[inline(always)]
    fn literals(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.symbol(b as usize);
        }
    }

    /// `run` zeros: one literal, then matches of the byte before (distance 1, whose code is
    /// one 0 bit); a run of 4 or less is cheaper as literals.
    #[inline(always)]
    fn zeros(&mut self, run: usize) {
        self.symbol(0);
        let mut rest = run - 1;
        while rest >= 258 {
            let code = CODES[285];
            self.put((code & 0xffff) as u64, (code >> 16) + 1);
            rest -= 258;
        }
        if rest > 4 {
            let sym = LENGTH_BASES.partition_point(|&b| b as usize <= rest) - 1;
            let extra = (rest - LENGTH_BASES[sym] as usize) as u64;
            self.symbol(257 + sym);
            self.put(extra, LENGTH_EXTRA[sym] as u32 + 1);
        } else {
            (0..rest).for_each(|_| self.symbol(0));
        }
    }

    /// The bytes, brought to a byte boundary: by an empty stored block (which the next
    /// band's block follows) unless this is the last band.
    fn finish(mut self, last: bool) -> Vec<u8> {
        if !last {
            self.put(0, 3);
        }
        // The last write stored the bits of the byte begun.
        let mut len = self.len + usize::from(self.count > 0);
        if !last {
            self.out[len..len + 4].copy_from_slice(&[0, 0, 0xff, 0xff]);
            len += 4;
        }
        self.out.truncate(len);
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(file: &[u8]) -> (png::OutputInfo, Vec<u8>) {
        let mut reader = png::Decoder::new(std::io::Cursor::new(file)).read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
        let info = reader.next_frame(&mut buf).expect("decoded");
        buf.truncate(info.buffer_size());
        (info, buf)
    }

    /// Rows with runs of zeros of every length, ramps, noise: every filter and match case.
    fn samples(len: usize, seed: u32) -> Vec<u8> {
        let mut s = seed.wrapping_mul(2_654_435_761) | 1;
        (0..len)
            .map(|i| {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                match (i / 700) % 4 {
                    0 => 0,
                    1 => (i / 3) as u8,
                    2 => (s % 7) as u8,
                    _ => s as u8,
                }
            })
            .collect()
    }

    /// Values that quantise to `levels` (of `max`), and the file's bytes for them.
    fn values(levels: &[u16], max: u16) -> (Vec<f32>, Vec<u8>) {
        let values = levels.iter().map(|&l| l as f32 / max as f32).collect();
        let bytes = if max == 255 {
            levels.iter().map(|&l| l as u8).collect()
        } else {
            levels.iter().flat_map(|l| l.to_be_bytes()).collect()
        };
        (values, bytes)
    }

    #[test]
    fn files_decode_to_their_samples() {
        for (width, height, comps, eight) in
            [(1, 1, 1, true), (70, 37, 3, true), (33, 100, 1, false), (300, 65, 4, false), (5, 64, 2, true)]
        {
            let n = (width * height) as usize * comps;
            let max = if eight { 255 } else { 65_535 };
            let levels: Vec<u16> = samples(2 * n, width * height)
                .chunks_exact(2)
                .map(|p| if eight { p[0] as u16 } else { u16::from_be_bytes([p[0], p[1]]) })
                .collect();
            let (data, bytes) = values(&levels, max);
            let file = encode(Pixels { data: &data, comps, width, height }, eight).concat();
            let (info, back) = decode(&file);
            assert_eq!((info.width, info.height), (width, height));
            assert_eq!(info.bit_depth as u8, if eight { 8 } else { 16 });
            assert_eq!(info.color_type as u8, color_type(comps));
            assert!(back == bytes, "{width} x {height} x {comps}, eight {eight}");
        }
    }

    #[test]
    fn bands_compressed_alone_in_any_order_give_the_same_file() {
        let (width, height, comps) = (45, 101, 3);
        let levels: Vec<u16> = samples(width * height * comps, 3).iter().map(|&b| b as u16).collect();
        let (data, bytes) = values(&levels, 255);
        let whole = encode(Pixels { data: &data, comps, width: width as u32, height: height as u32 }, true).concat();
        let layout = Layout::new(width as u32, height as u32, comps, true);
        let band_bytes = BAND * width * comps;
        let mut bands: Vec<(usize, Band)> = (0..layout.bands())
            .rev()
            .map(|k| (k, compress_band(&bytes[k * band_bytes..((k + 1) * band_bytes).min(bytes.len())], layout, k)))
            .collect();
        bands.sort_by_key(|b| b.0);
        assert!(assemble(layout, bands.into_iter().map(|b| b.1).collect()).concat() == whole);
    }

    #[test]
    fn long_runs_of_zeros_are_matches() {
        let data = vec![0.0; 4096 * 64];
        let file = encode(Pixels { data: &data, comps: 1, width: 4096, height: 64 }, false).concat();
        assert!(file.len() < 8192, "{} bytes", file.len());
        assert!(decode(&file).1 == vec![0u8; 2 * data.len()]);
    }

    #[test]
    fn checksums_combine_as_one() {
        let data = samples(100_000, 7);
        let whole = |d: &[u8]| {
            let mut a = simd_adler32::Adler32::new();
            a.write(d);
            a.finish()
        };
        let (x, y) = data.split_at(37_123);
        assert_eq!(adler32_combine(whole(x), whole(y), y.len()), whole(&data));
    }
}
