//! Photo intake: decode a JPEG or PNG (a file or bytes in memory) into the
//! grey image the engine works on, upright (EXIF orientation applied), scaled
//! to a working size, with a focal-length prior from EXIF when there is one.
//!
//! Grey is Rec. 601 luma (`0.299 R + 0.587 G + 0.114 B`), what JPEG's Y
//! channel and OpenCV use; alpha is ignored; 16-bit samples keep their
//! precision in the f32 result. CMYK (and YCCK) JPEGs are converted to RGB by
//! the decoder first.
//!
//! Every bad input is an [`IoError`], never a panic. The header is read first
//! and its dimensions checked against [`PhotoOptions::max_side`] and
//! [`PhotoOptions::max_pixels`] before any pixel buffer exists, so a
//! "decompression bomb" costs nothing.

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageError, ImageFormat, ImageReader, Limits};

use super::error::IoError;
use crate::engine::features::GrayImage;
use crate::engine::geometry::Intrinsics;

/// Options of [`load_photo`] / [`decode_photo`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhotoOptions {
    /// Downscale so that the longer side is at most this many pixels
    /// (never upscales); `None` keeps the decoded size. Default 1600.
    pub max_working_side: Option<u32>,
    /// Refuse images whose header claims a side longer than this. Default 30,000.
    pub max_side: u32,
    /// Refuse images whose header claims more pixels than this. Default 100 M.
    pub max_pixels: u64,
    /// Apply the EXIF orientation tag. Default true.
    pub apply_orientation: bool,
}

impl Default for PhotoOptions {
    fn default() -> Self {
        Self {
            max_working_side: Some(1600),
            max_side: 30_000,
            max_pixels: 100_000_000,
            apply_orientation: true,
        }
    }
}

/// Where a focal-length prior came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FocalSource {
    /// EXIF FocalLength with FocalPlaneXResolution and its unit.
    FocalPlaneResolution,
    /// EXIF FocalLengthIn35mmFilm (by the 43.27 mm diagonal of 35 mm film).
    Equivalent35mm,
}

/// A focal length in pixels of the returned (working-size, upright) image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FocalPrior {
    pub focal_px: f64,
    pub source: FocalSource,
}

/// A decoded photo, ready for feature extraction.
#[derive(Clone, Debug)]
pub struct Photo {
    /// Upright grey image at working size, values in `[0, 1]`.
    pub image: GrayImage,
    /// Upright size before downscaling (after the EXIF orientation).
    pub original_width: u32,
    pub original_height: u32,
    /// `working = original * scale` for pixel-corner coordinates (≤ 1); a
    /// camera of the original image becomes `camera.scaled(scale)`.
    pub scale: f64,
    /// The EXIF orientation tag that was found (1 when absent), 1–8.
    pub exif_orientation: u8,
    /// Focal length prior, in pixels of `image`; `None` when EXIF lacks it or
    /// it is absurd (outside 0.3–20 times the longer side).
    pub focal_prior: Option<FocalPrior>,
    pub format: ImageFormat,
}

impl Photo {
    pub fn width(&self) -> u32 {
        self.image.width() as u32
    }

    pub fn height(&self) -> u32 {
        self.image.height() as u32
    }

    /// The paper's camera model for this photo (principal point at the
    /// centre) with the EXIF focal prior, if there is one.
    pub fn intrinsics_prior(&self) -> Option<Intrinsics> {
        self.focal_prior
            .map(|f| Intrinsics::centred(self.width(), self.height(), f.focal_px))
    }
}

/// Reads and decodes a photo file. See [`decode_photo`].
pub fn load_photo(path: &Path, options: &PhotoOptions) -> Result<Photo, IoError> {
    let bytes = std::fs::read(path).map_err(|source| IoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    decode_photo(&bytes, options)
}

/// Size of an image from its header alone (no pixel is decoded).
pub fn probe_dimensions(bytes: &[u8]) -> Result<(u32, u32, ImageFormat), IoError> {
    let format = detect_format(bytes)?;
    let decoder = make_decoder(bytes, format)?;
    let (w, h) = decoder.dimensions();
    Ok((w, h, format))
}

/// Decodes a photo held in memory (an upload, a file's bytes).
pub fn decode_photo(bytes: &[u8], options: &PhotoOptions) -> Result<Photo, IoError> {
    let format = detect_format(bytes)?;
    let mut decoder = make_decoder(bytes, format)?;
    let (w, h) = decoder.dimensions();
    if w == 0 || h == 0 {
        return Err(IoError::CorruptImage {
            reason: format!("header claims {w}×{h} pixels"),
        });
    }
    let too_large = || IoError::ImageTooLarge {
        width: w,
        height: h,
        max_side: options.max_side,
        max_pixels: options.max_pixels,
    };
    if w > options.max_side || h > options.max_side || w as u64 * h as u64 > options.max_pixels {
        return Err(too_large());
    }
    // Belt and braces: the decoder itself refuses to allocate past this.
    let mut limits = Limits::default();
    limits.max_image_width = Some(options.max_side);
    limits.max_image_height = Some(options.max_side);
    limits.max_alloc = Some(options.max_pixels.saturating_mul(16).max(1 << 20));
    decoder
        .set_limits(limits)
        .map_err(|e| map_image_error(e, format, too_large))?;
    if format == ImageFormat::Jpeg {
        check_jpeg_complete(bytes)?;
    }
    let decoded = DynamicImage::from_decoder(decoder).map_err(|e| map_image_error(e, format, too_large))?;

    let exif = exif::Reader::new()
        .read_from_container(&mut Cursor::new(bytes))
        .ok();
    let exif_orientation = exif
        .as_ref()
        .and_then(|e| field_uint(e, exif::Tag::Orientation))
        .filter(|o| (1..=8).contains(o))
        .unwrap_or(1) as u8;

    let stored = to_gray(&decoded);
    drop(decoded);
    let (stored_w, stored_h) = (stored.width(), stored.height());
    let upright = if options.apply_orientation {
        orient(stored, exif_orientation)
    } else {
        stored
    };
    let (ow, oh) = (upright.width() as u32, upright.height() as u32);
    let focal_original = exif
        .as_ref()
        .and_then(|e| focal_prior_px(e, stored_w as u32, stored_h as u32));

    let longest = ow.max(oh);
    let scale = match options.max_working_side {
        Some(m) if m > 0 && longest > m => m as f64 / longest as f64,
        _ => 1.0,
    };
    let image = if scale < 1.0 {
        upright.downscale(scale)
    } else {
        upright
    };
    Ok(Photo {
        image,
        original_width: ow,
        original_height: oh,
        scale,
        exif_orientation,
        focal_prior: focal_original.map(|f| FocalPrior {
            focal_px: f.focal_px * scale,
            source: f.source,
        }),
        format,
    })
}

fn detect_format(bytes: &[u8]) -> Result<ImageFormat, IoError> {
    if bytes.is_empty() {
        return Err(IoError::EmptyImage);
    }
    let format = image::guess_format(bytes).map_err(|_| IoError::NotAnImage)?;
    match format {
        ImageFormat::Jpeg | ImageFormat::Png => Ok(format),
        other => Err(IoError::UnsupportedImageFormat {
            format: format!("{other:?}"),
        }),
    }
}

fn make_decoder(bytes: &[u8], format: ImageFormat) -> Result<impl ImageDecoder + '_, IoError> {
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
    // Header parsing only; the size check comes before any pixel buffer.
    let mut limits = Limits::default();
    limits.max_alloc = Some(64 << 20);
    reader.limits(limits);
    reader.into_decoder().map_err(|e| match e {
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => IoError::CorruptImage {
            reason: "truncated header".into(),
        },
        other => IoError::CorruptImage {
            reason: other.to_string(),
        },
    })
}

fn map_image_error(e: ImageError, format: ImageFormat, too_large: impl Fn() -> IoError) -> IoError {
    match e {
        ImageError::Limits(_) => too_large(),
        ImageError::Unsupported(u) => IoError::UnsupportedImageFormat {
            format: format!("{format:?}: {u}"),
        },
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => IoError::CorruptImage {
            reason: "truncated file".into(),
        },
        other => IoError::CorruptImage {
            reason: other.to_string(),
        },
    }
}

/// The JPEG decoder conceals missing entropy data as grey; a file cut short
/// must be refused instead. The last start-of-scan marker (FF DA) must be
/// followed by an end-of-image marker (FF D9): inside entropy-coded data an
/// FF byte is only ever followed by 00 or a restart marker (D0–D7).
fn check_jpeg_complete(bytes: &[u8]) -> Result<(), IoError> {
    let last_sos = bytes.windows(2).rposition(|w| w == [0xFF, 0xDA]);
    let last_eoi = bytes.windows(2).rposition(|w| w == [0xFF, 0xD9]);
    match (last_sos, last_eoi) {
        (Some(s), Some(e)) if e > s => Ok(()),
        (None, _) => Err(IoError::CorruptImage {
            reason: "JPEG without image data (no start of scan)".into(),
        }),
        _ => Err(IoError::CorruptImage {
            reason: "truncated JPEG (no end-of-image marker after the last scan)".into(),
        }),
    }
}

fn to_gray(img: &DynamicImage) -> GrayImage {
    let (w, h) = (img.width() as usize, img.height() as usize);
    const R: f32 = 0.299;
    const G: f32 = 0.587;
    const B: f32 = 0.114;
    let data: Vec<f32> = match img {
        DynamicImage::ImageLuma8(b) => b.as_raw().iter().map(|&v| v as f32 / 255.0).collect(),
        DynamicImage::ImageLumaA8(b) => b.as_raw().chunks_exact(2).map(|p| p[0] as f32 / 255.0).collect(),
        DynamicImage::ImageRgb8(b) => b
            .as_raw()
            .chunks_exact(3)
            .map(|p| (R * p[0] as f32 + G * p[1] as f32 + B * p[2] as f32) / 255.0)
            .collect(),
        DynamicImage::ImageRgba8(b) => b
            .as_raw()
            .chunks_exact(4)
            .map(|p| (R * p[0] as f32 + G * p[1] as f32 + B * p[2] as f32) / 255.0)
            .collect(),
        DynamicImage::ImageLuma16(b) => b.as_raw().iter().map(|&v| v as f32 / 65535.0).collect(),
        DynamicImage::ImageLumaA16(b) => b
            .as_raw()
            .chunks_exact(2)
            .map(|p| p[0] as f32 / 65535.0)
            .collect(),
        DynamicImage::ImageRgb16(b) => b
            .as_raw()
            .chunks_exact(3)
            .map(|p| (R * p[0] as f32 + G * p[1] as f32 + B * p[2] as f32) / 65535.0)
            .collect(),
        DynamicImage::ImageRgba16(b) => b
            .as_raw()
            .chunks_exact(4)
            .map(|p| (R * p[0] as f32 + G * p[1] as f32 + B * p[2] as f32) / 65535.0)
            .collect(),
        other => other
            .to_rgb32f()
            .as_raw()
            .chunks_exact(3)
            .map(|p| R * p[0] + G * p[1] + B * p[2])
            .collect(),
    };
    GrayImage::from_vec(w, h, data).expect("decoder returned a consistent buffer")
}

/// Applies an EXIF orientation (1–8) so that the image is upright.
fn orient(img: GrayImage, exif_orientation: u8) -> GrayImage {
    match exif_orientation {
        2 => img.flip_horizontal(),
        3 => img.rotate180(),
        4 => img.flip_vertical(),
        5 => img.rotate90().flip_horizontal(),
        6 => img.rotate90(),
        7 => img.rotate270().flip_horizontal(),
        8 => img.rotate270(),
        _ => img,
    }
}

fn field_uint(exif: &exif::Exif, tag: exif::Tag) -> Option<u32> {
    exif.get_field(tag, exif::In::PRIMARY)?.value.get_uint(0)
}

fn field_f64(exif: &exif::Exif, tag: exif::Tag) -> Option<f64> {
    let v = &exif.get_field(tag, exif::In::PRIMARY)?.value;
    let x = match v {
        exif::Value::Rational(r) => r.first().filter(|r| r.denom != 0)?.to_f64(),
        exif::Value::SRational(r) => r.first().filter(|r| r.denom != 0)?.to_f64(),
        exif::Value::Float(f) => *f.first()? as f64,
        exif::Value::Double(f) => *f.first()?,
        other => other.get_uint(0)? as f64,
    };
    x.is_finite().then_some(x)
}

/// The focal length in pixels of the image as stored (before orientation),
/// from EXIF; `None` when missing or absurd.
fn focal_prior_px(exif: &exif::Exif, width: u32, height: u32) -> Option<FocalPrior> {
    let longest = width.max(height) as f64;
    let plausible = |f: f64| f.is_finite() && f >= 0.3 * longest && f <= 20.0 * longest;
    let focal_mm = field_f64(exif, exif::Tag::FocalLength).filter(|&f| f > 0.0);
    if let (Some(f_mm), Some(xres)) = (focal_mm, field_f64(exif, exif::Tag::FocalPlaneXResolution)) {
        let unit_mm = match field_uint(exif, exif::Tag::FocalPlaneResolutionUnit).unwrap_or(2) {
            1 | 2 => Some(25.4), // 1 = "no unit" is taken as inch, as writers mean it
            3 => Some(10.0),
            4 => Some(1.0),
            5 => Some(1e-3),
            _ => None,
        };
        if let Some(unit_mm) = unit_mm.filter(|_| xres > 0.0) {
            let mut f = f_mm * xres / unit_mm;
            // The resolution refers to the image as the camera wrote it; a
            // resized copy that kept its EXIF says so in PixelXDimension.
            if let Some(px) = field_uint(exif, exif::Tag::PixelXDimension).filter(|&p| p > 0) {
                let (a, b) = (px as f64, width as f64);
                if (a - b).abs() > 1.0 && (a - height as f64).abs() > 1.0 {
                    f *= b / a;
                }
            }
            if plausible(f) {
                return Some(FocalPrior {
                    focal_px: f,
                    source: FocalSource::FocalPlaneResolution,
                });
            }
        }
    }
    let f35 = field_f64(exif, exif::Tag::FocalLengthIn35mmFilm).filter(|&f| f > 0.0)?;
    let diagonal_px = (width as f64).hypot(height as f64);
    let f = f35 * diagonal_px / 36f64.hypot(24.0);
    plausible(f).then_some(FocalPrior {
        focal_px: f,
        source: FocalSource::Equivalent35mm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jpeg_completeness_rule() {
        assert!(check_jpeg_complete(&[0xFF, 0xD8, 0xFF, 0xDA, 1, 2, 0xFF, 0xD9]).is_ok());
        assert!(check_jpeg_complete(&[0xFF, 0xD8, 0xFF, 0xDA, 1, 2, 3]).is_err());
        // A thumbnail's end marker before the main scan does not count.
        assert!(check_jpeg_complete(&[0xFF, 0xD8, 0xFF, 0xD9, 0xFF, 0xDA, 1]).is_err());
    }

    #[test]
    fn orientations_make_the_image_upright() {
        // A 3×2 image with a distinct value per pixel, "upright" form.
        let upright = GrayImage::from_fn(3, 2, |x, y| (x + 3 * y) as f32);
        // What a camera stores for each tag, so that applying the tag undoes it.
        let stored = [
            (1, upright.clone()),
            (2, upright.flip_horizontal()),
            (3, upright.rotate180()),
            (4, upright.flip_vertical()),
            (5, upright.flip_horizontal().rotate270()),
            (6, upright.rotate270()),
            (7, upright.flip_horizontal().rotate90()),
            (8, upright.rotate90()),
        ];
        for (tag, img) in stored {
            assert_eq!(orient(img, tag), upright, "orientation {tag}");
        }
    }
}
