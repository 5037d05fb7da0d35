//! Allocating the large planes of images (buffers, blurs, distances, flood fills): on
//! Linux a plane of several megabytes asks for transparent huge pages before it is first
//! written, so that the kernel faults it in 2 MiB at a time rather than 4 KiB. At 4096 x
//! 4096 that is 32 faults instead of 16,384 a plane, and writing a fresh plane runs at the
//! memory's speed (0.5 ns a texel here instead of 2.5: page faults were half the time of a
//! Gaussian blur at sigma 2). The contents are the same either way.

/// Planes smaller than this keep ordinary pages: two huge pages.
const HUGE_FROM: usize = 4 << 20;

/// `len` zeros (for `f32`, `u8`, `i16`...: all bits zero), on huge pages where large.
pub fn zeroed<T: Copy + Default>(len: usize) -> Vec<T> {
    // `vec!` of a zero asks the allocator for zeroed memory, which a large allocation gets
    // straight from the system, untouched: the advice comes before any page is faulted.
    let mut plane = vec![T::default(); len];
    advise(plane.as_mut_ptr(), len);
    plane
}

/// A copy of `source`, on huge pages where large.
pub fn copied<T: Copy>(source: &[T]) -> Vec<T> {
    let mut plane = with_capacity(source.len());
    plane.extend_from_slice(source);
    plane
}

/// An empty vector with room for `len` values, on huge pages where large: for planes
/// filled by pushing (several planes one after the other, say).
pub fn with_capacity<T>(len: usize) -> Vec<T> {
    let mut plane = Vec::with_capacity(len);
    advise(plane.as_mut_ptr(), len);
    plane
}

/// Asks for huge pages for the whole pages within `len` values from `start`.
#[cfg(target_os = "linux")]
fn advise<T>(start: *mut T, len: usize) {
    let bytes = len * std::mem::size_of::<T>();
    if bytes < HUGE_FROM {
        return;
    }
    const PAGE: usize = 4096;
    let first = (start as usize).next_multiple_of(PAGE);
    let end = (start as usize + bytes) / PAGE * PAGE;
    // SAFETY: the range lies within an allocation this function's caller owns, and
    // MADV_HUGEPAGE is advice only: it neither frees nor changes memory. A refusal (a
    // kernel without transparent huge pages) leaves ordinary pages, so it is ignored.
    unsafe {
        libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
    }
}

#[cfg(not(target_os = "linux"))]
fn advise<T>(_start: *mut T, _len: usize) {}

#[cfg(test)]
mod tests {
    #[test]
    fn planes_hold_zeros_or_the_copy_at_any_size() {
        for len in [0, 1, 1000, (5 << 20) / 4 + 3] {
            assert!(super::zeroed::<f32>(len).iter().all(|&v| v == 0.0));
            assert_eq!(super::zeroed::<i16>(len).len(), len);
            let source: Vec<u32> = (0..len as u32).collect();
            assert_eq!(super::copied(&source), source);
        }
    }
}
