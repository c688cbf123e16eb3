//! The io layer's error type.

use std::path::PathBuf;

/// Errors of the io layer. Each variant carries what is needed to act on it.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be read at all.
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An empty file or upload.
    #[error("the image is empty (0 bytes)")]
    EmptyImage,
    /// The bytes are not an image in any format we recognise.
    #[error("not an image (unrecognised content)")]
    NotAnImage,
    /// A recognised image format we do not decode.
    #[error("unsupported image format: {format} (JPEG and PNG are supported)")]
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
    /// The data is an image of a supported format but is damaged or cut short.
    #[error("corrupt or truncated image: {reason}")]
    CorruptImage { reason: String },
}
