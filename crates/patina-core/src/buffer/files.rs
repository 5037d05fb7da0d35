//! Files that buffer nodes read (example images), embedded or on disk, and why a
//! buffer could not be computed.

use std::path::{Path, PathBuf};

/// How a file embedded in a path parameter starts (the rest is the PNG file in base64), so
/// that a graph file can carry its example image with it.
pub const EMBEDDED_PREFIX: &str = "data:image/png;base64,";

/// `bytes` (a PNG file) as an embedded path parameter value.
pub fn embed(bytes: &[u8]) -> String {
    use base64::Engine as _;
    format!("{EMBEDDED_PREFIX}{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// Decodes the image a path parameter holds: the file itself when `text` embeds it (see
/// [`embed`]), else the file at `path` (`text` resolved). The error says what is wrong
/// with the image; callers say which one it is.
pub fn read_image(text: &str, path: &Path) -> Result<image::DynamicImage, ImageReadError> {
    match text.strip_prefix(EMBEDDED_PREFIX) {
        Some(data) => Ok(image::load_from_memory(&embedded_bytes(data)?)?),
        None => Ok(image::ImageReader::open(path)?.with_guessed_format()?.decode()?),
    }
}

/// The bytes of a file embedded in a path parameter (`data`: the text after
/// [`EMBEDDED_PREFIX`]).
pub fn embedded_bytes(data: &str) -> Result<Vec<u8>, base64::DecodeError> {
    use base64::Engine as _;
    base64::engine::general_purpose::STANDARD.decode(data.trim())
}

/// Why [`read_image`] cannot decode an image.
#[derive(Debug, thiserror::Error)]
pub enum ImageReadError {
    /// An embedded image whose text is not base64.
    #[error("the embedded image is not valid base64: {0}")]
    Base64(#[from] base64::DecodeError),
    /// The file cannot be read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The bytes are not an image the decoder knows.
    #[error("{0}")]
    Decode(#[from] image::ImageError),
}

/// Why a buffer node's image could not be computed: a diagnostic on the node, which then
/// reads as zero.
#[derive(Debug, thiserror::Error)]
pub enum BufferError {
    /// The caller cancelled the computation.
    #[error("cancelled")]
    Cancelled,
    /// A file the node's parameters name cannot be used.
    #[error("cannot read {what}: {source}")]
    Read {
        /// Which file, for people (`image `bricks.png` (/home/me/bricks.png)`).
        what: String,
        /// What is wrong with it.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An image larger or smaller than the node takes.
    #[error("image `{text}` is {width} x {height} pixels; images may be 1 to {cap} on a side")]
    ImageSize {
        /// The parameter's text.
        text: String,
        /// Its width in pixels.
        width: usize,
        /// Its height in pixels.
        height: usize,
        /// The largest side allowed.
        cap: usize,
    },
}

impl BufferError {
    /// A [`BufferError::Read`] of the file that path parameter text `text` names (at
    /// `path`): `the embedded {noun}` or `{noun} `text` (path)`.
    pub fn read(noun: &str, text: &str, path: &Path, source: impl std::error::Error + Send + Sync + 'static) -> Self {
        let what = match text.starts_with(EMBEDDED_PREFIX) {
            true => format!("the embedded {noun}"),
            false => format!("{noun} `{text}` ({})", path.display()),
        };
        BufferError::Read { what, source: Box::new(source) }
    }
}

/// `text` read relative to `base` (unless absolute).
pub fn resolve_path(base: Option<&Path>, text: &str) -> PathBuf {
    let path = Path::new(text);
    match base {
        Some(dir) if path.is_relative() => dir.join(path),
        _ => path.to_path_buf(),
    }
}
