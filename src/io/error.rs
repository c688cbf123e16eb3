//! The io layer's one error type. Every variant names the file (and where it
//! helps, the line, record or byte offset) so a user can act on it.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum IoError {
    // The OS error is part of the message, not a `source`: chained, it would
    // print twice under anyhow.
    #[error("{path}: {error}")]
    File { path: PathBuf, error: std::io::Error },
    /// A file whose content is malformed; `at` says where ("line 12", "byte 4096", "vertex 7").
    #[error("{path}: {at}: {message}")]
    Malformed {
        path: PathBuf,
        at: String,
        message: String,
    },
    #[error("{path}: {message}")]
    Unsupported { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    /// Several independent problems found in one pass (e.g. every missing
    /// photo of an import), so a user can fix them all at once.
    #[error("{}", several(.0))]
    Several(Vec<IoError>),
    /// An empty file or upload.
    #[error("the image is empty (0 bytes)")]
    EmptyImage,
    /// The bytes are not an image in any format we recognise.
    #[error("not an image (unrecognised content)")]
    NotAnImage,
    /// A recognised image format we do not decode.
    #[error("unsupported image format: {format} (JPEG, PNG, WebP and HEIF (HEIC, AVIF) are supported)")]
    UnsupportedImageFormat { format: String },
    /// The header claims dimensions over the configured limits; refused
    /// before any pixel buffer is allocated.
    #[error("image of {width}×{height} pixels exceeds the limit ({max_side} px a side, {max_pixels} pixels)")]
    ImageTooLarge {
        width: u32,
        height: u32,
        max_side: u32,
        max_pixels: u64,
    },
    /// Decoding the image would hold more memory than the budget allows
    /// (`PhotoOptions::max_decode_bytes`), judged from its header.
    #[error(
        "image of {width}×{height} pixels would need about {} MB to decode, over the budget of {} MB",
        needed_bytes.div_ceil(1 << 20),
        budget_bytes >> 20
    )]
    DecodeOverBudget {
        width: u32,
        height: u32,
        needed_bytes: u64,
        budget_bytes: u64,
    },
    /// The data is an image of a supported format but is damaged or cut short.
    #[error("corrupt or truncated image: {reason}")]
    CorruptImage { reason: String },
    /// An image could not be encoded (e.g. it has no pixels).
    #[error("cannot encode the image: {reason}")]
    EncodeImage { reason: String },
}

fn several(errors: &[IoError]) -> String {
    let mut s = format!("{} problems:", errors.len());
    for e in errors {
        s.push_str("\n  - ");
        s.push_str(&e.to_string());
    }
    s
}

impl IoError {
    pub fn file(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::File {
            path: path.into(),
            error: source,
        }
    }

    pub fn malformed(path: impl Into<PathBuf>, at: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Malformed {
            path: path.into(),
            at: at.into(),
            message: message.into(),
        }
    }

    pub fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.into(),
            message: message.into(),
        }
    }

    /// One error as itself, several as [`IoError::Several`]; `None` for none.
    pub fn from_many(mut errors: Vec<IoError>) -> Option<Self> {
        match errors.len() {
            0 => None,
            1 => errors.pop(),
            _ => Some(Self::Several(errors)),
        }
    }

    pub fn unsupported(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Unsupported {
            path: path.into(),
            message: message.into(),
        }
    }
}

pub type Result<T, E = IoError> = std::result::Result<T, E>;
