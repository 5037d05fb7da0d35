//! The shared GPU of the integration tests (this crate's and the application's).
#![allow(dead_code)]

use patina_gpu::Gpu;
use std::sync::OnceLock;

/// The shared GPU device, or `None` (with the reason printed) where there is none outside
/// CI; in CI (which installs lavapipe) a missing adapter is a failure.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("CI").is_some() || std::env::var_os("PATINA_REQUIRE_GPU").is_some() => {
            panic!("CI must have a GPU adapter (lavapipe): {e}")
        }
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}
