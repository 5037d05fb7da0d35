//! The cache of computed buffer images, shared by the editor's threads.

use super::BufferImage;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Computed images by the hash of what they depend on, bounded in memory (oldest out
/// first). Shared between the editor's threads; a bake uses its own.
pub struct BufferCache {
    inner: Mutex<CacheInner>,
    pub(super) computed: AtomicUsize,
    generation: AtomicU64,
    limit: usize,
}

#[derive(Default)]
struct CacheInner {
    images: HashMap<u64, Arc<BufferImage>>,
    order: VecDeque<u64>,
    bytes: usize,
}

impl Default for BufferCache {
    fn default() -> Self {
        BufferCache::new()
    }
}

impl BufferCache {
    /// An empty cache holding up to 1 GiB of texels.
    pub fn new() -> BufferCache {
        BufferCache::with_limit(1 << 30)
    }

    /// An empty cache holding up to `bytes` of texels (the newest image is always kept).
    pub fn with_limit(bytes: usize) -> BufferCache {
        BufferCache {
            inner: Mutex::new(CacheInner::default()),
            computed: AtomicUsize::new(0),
            generation: AtomicU64::new(0),
            limit: bytes,
        }
    }

    /// The image stored under `key`.
    pub fn get(&self, key: u64) -> Option<Arc<BufferImage>> {
        self.inner.lock().ok()?.images.get(&key).cloned()
    }

    pub(super) fn insert(&self, key: u64, image: Arc<BufferImage>) {
        let Ok(mut inner) = self.inner.lock() else { return };
        inner.bytes += image.bytes();
        if let Some(old) = inner.images.insert(key, image) {
            inner.bytes -= old.bytes();
        } else {
            inner.order.push_back(key);
        }
        while inner.bytes > self.limit && inner.order.len() > 1 {
            let Some(oldest) = inner.order.pop_front() else { break };
            if let Some(old) = inner.images.remove(&oldest) {
                inner.bytes -= old.bytes();
            }
        }
        self.generation.fetch_add(1, Ordering::Relaxed);
    }

    /// How many images have been computed (not found) through this cache: what the
    /// tests read to see that an unrelated edit recomputes nothing.
    pub fn computed(&self) -> usize {
        self.computed.load(Ordering::Relaxed)
    }

    /// Changes whenever an image is added, so a reader knows to look again.
    pub fn generation(&self) -> u64 {
        self.generation.load(Ordering::Relaxed)
    }
}
