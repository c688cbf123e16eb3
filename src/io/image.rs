//! Photo intake: decode a JPEG, PNG, WebP (lossy or lossless) or HEIF (HEIC,
//! AVIF; see [`super::heif`]) photo (a file or bytes in memory) into the grey
//! image the engine works on, upright, scaled to a working size, with what
//! its EXIF says: a focal-length prior, the focal length and its 35 mm
//! equivalent, and the GPS fix ([`super::gps`]).
//!
//! The format is taken from the bytes, never from a name or a declared type.
//! Upright means the EXIF orientation applied for JPEG, PNG and WebP; for
//! HEIF, the `irot`/`imir` properties, which libheif applies while decoding
//! (the EXIF tag a phone writes into a HEIC describes the same turn, and is
//! not applied again).
//!
//! Grey is Rec. 601 luma (`0.299 R + 0.587 G + 0.114 B`), what JPEG's Y
//! channel and OpenCV use: a YCbCr or grey JPEG is decoded straight to its
//! Y plane (8 bits); alpha is ignored; 16-bit samples keep their precision
//! in the f32 result. CMYK (and YCCK) JPEGs are converted to RGB by the
//! decoder first.
//!
//! Memory: the full-size image never exists in floats. Rows go from the
//! decoder to a [`RowDownscaler`] that turns them upright and area-averages
//! them to the working size as they come; a PNG is read row by row, a JPEG
//! as its 8-bit luma, WebP and HEIF whole (their decoders have no row
//! interface). [`decode_cost`] says from the header what a photo's decoding
//! will hold at its peak, and [`PhotoOptions::max_decode_bytes`] refuses
//! photos over that budget (`IoError::DecodeOverBudget`).
//!
//! Every bad input is an [`IoError`], never a panic. The header is read first
//! and its dimensions checked against [`PhotoOptions::max_side`] and
//! [`PhotoOptions::max_pixels`] before any pixel buffer exists, so a
//! "decompression bomb" costs nothing; for every format too, a file cut
//! short is refused rather than decoded with grey filling the gap.

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageError, ImageFormat, ImageReader, Limits};

use super::error::IoError;
use super::heif::{HeifBrand, HeifFile};
use crate::engine::features::{GrayImage, Orientation, RowDownscaler};
use crate::engine::geometry::Intrinsics;
use crate::engine::geometry::geo::GpsFix;

/// The formats of photos we decode, as sniffed from their bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhotoFormat {
    Jpeg,
    Png,
    /// Lossy (VP8) or lossless (VP8L), still (the first frame of an animation).
    WebP,
    /// HEIF with HEVC: what iPhones (and some Android phones) write.
    Heic,
    /// HEIF with AV1.
    Avif,
    /// Another HEIF (its brands name no codec).
    Heif,
}

impl PhotoFormat {
    pub fn media_type(self) -> &'static str {
        match self {
            PhotoFormat::Jpeg => "image/jpeg",
            PhotoFormat::Png => "image/png",
            PhotoFormat::WebP => "image/webp",
            PhotoFormat::Heic => "image/heic",
            PhotoFormat::Avif => "image/avif",
            PhotoFormat::Heif => "image/heif",
        }
    }

    /// The usual file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            PhotoFormat::Jpeg => "jpg",
            PhotoFormat::Png => "png",
            PhotoFormat::WebP => "webp",
            PhotoFormat::Heic => "heic",
            PhotoFormat::Avif => "avif",
            PhotoFormat::Heif => "heif",
        }
    }

    /// Decoded by libheif (orientation from `irot`/`imir`, not EXIF).
    pub fn is_heif(self) -> bool {
        matches!(self, PhotoFormat::Heic | PhotoFormat::Avif | PhotoFormat::Heif)
    }

    /// Whether content of this format may be sent as `declared` (a media
    /// type, lower case, without parameters): its own type, and for the
    /// HEIF family also the generic `image/heif` (HEIC and AVIF are HEIF).
    pub fn matches_media_type(self, declared: &str) -> bool {
        declared == self.media_type()
            || (self.is_heif() && declared == "image/heif")
            || (self == PhotoFormat::Heic && declared == "image/heic-sequence")
            || (self == PhotoFormat::Jpeg && declared == "image/jpg")
    }

    fn image_format(self) -> Option<ImageFormat> {
        match self {
            PhotoFormat::Jpeg => Some(ImageFormat::Jpeg),
            PhotoFormat::Png => Some(ImageFormat::Png),
            PhotoFormat::WebP => Some(ImageFormat::WebP),
            _ => None,
        }
    }
}

/// Media types of photos we accept (for upload checks and the API's docs).
pub const PHOTO_MEDIA_TYPES: [&str; 6] = [
    "image/jpeg",
    "image/png",
    "image/webp",
    "image/heic",
    "image/heif",
    "image/avif",
];

/// Options of [`load_photo`] / [`decode_photo`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhotoOptions {
    /// Downscale so that the longer side is at most this many pixels
    /// (never upscales); `None` keeps the decoded size. Default 1600.
    pub max_working_side: Option<u32>,
    /// Refuse images whose header claims a side longer than this. Default 30,000.
    pub max_side: u32,
    /// Refuse images whose header claims more pixels than this. Default
    /// 200 M (a 200 MP phone sensor); memory is bounded by `max_decode_bytes`.
    pub max_pixels: u64,
    /// Apply the EXIF orientation tag. Default true.
    pub apply_orientation: bool,
    /// Refuse photos whose decoding would hold more than this many bytes
    /// ([`decode_cost`], from the header). Default 512 MiB.
    pub max_decode_bytes: u64,
}

impl Default for PhotoOptions {
    fn default() -> Self {
        Self {
            max_working_side: Some(1600),
            max_side: 30_000,
            max_pixels: 200_000_000,
            apply_orientation: true,
            max_decode_bytes: 512 << 20,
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
    /// EXIF FocalLength in millimetres, as recorded (positive), if any.
    pub focal_length_mm: Option<f64>,
    /// EXIF FocalLengthIn35mmFilm in millimetres (positive), if any.
    pub focal_length_35mm: Option<f64>,
    /// Where the phone said it was, from the EXIF GPS tags.
    pub gps: Option<GpsFix>,
    /// Why GPS tags that were present were not used (malformed), if so.
    pub gps_ignored: Option<String>,
    pub format: PhotoFormat,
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

impl Photo {
    /// The pipeline's view of this photo. `focal_px`, a focal length the
    /// caller knows in pixels of the original image, overrides the EXIF prior;
    /// `intrinsics` (at working resolution) replace the 7-parameter camera.
    pub fn as_query(
        &self,
        focal_px: Option<f64>,
        intrinsics: Option<Intrinsics>,
    ) -> crate::engine::pipeline::QueryPhoto<'_> {
        crate::engine::pipeline::QueryPhoto {
            image: &self.image,
            scale: self.scale,
            original_width: self.original_width,
            original_height: self.original_height,
            focal_prior: focal_px
                .map(|f| f * self.scale)
                .or(self.focal_prior.as_ref().map(|p| p.focal_px)),
            intrinsics,
            gps: self.gps,
            hint: None,
        }
    }
}

/// Reads and decodes a photo file. See [`decode_photo`].
pub fn load_photo(path: &Path, options: &PhotoOptions) -> Result<Photo, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    decode_photo(&bytes, options)
}

/// Size of an image from its header alone (no pixel is decoded). WebP and
/// HEIF files are also checked to be complete (their container's sizes).
pub fn probe_dimensions(bytes: &[u8]) -> Result<(u32, u32, PhotoFormat), IoError> {
    let format = detect_format(bytes)?;
    if format.is_heif() {
        let (w, h) = HeifFile::read(bytes)?.dimensions();
        return Ok((w, h, format));
    }
    if format == PhotoFormat::WebP {
        check_webp_complete(bytes)?;
    }
    let decoder = make_decoder(bytes, format)?;
    let (w, h) = decoder.dimensions();
    Ok((w, h, format))
}

fn check_size(w: u32, h: u32, options: &PhotoOptions) -> Result<(), IoError> {
    if w > options.max_side || h > options.max_side || w as u64 * h as u64 > options.max_pixels {
        return Err(IoError::ImageTooLarge {
            width: w,
            height: h,
            max_side: options.max_side,
            max_pixels: options.max_pixels,
        });
    }
    if w == 0 || h == 0 {
        return Err(IoError::CorruptImage {
            reason: format!("header claims {w}×{h} pixels"),
        });
    }
    Ok(())
}

/// What decoding a photo costs in memory, from its header alone: the peak
/// bytes the decoder and our downscaling hold at once (beyond the encoded
/// bytes, which the caller holds anyway), for the grey path
/// ([`decode_photo`]) and the colour one ([`decode_rgb`]). An estimate on the
/// safe side, per format:
/// - PNG: rows only (a few rows and zlib's window), except an interlaced
///   PNG, held whole at its expanded sample size;
/// - JPEG: the output at one byte a pixel (grey from the luma) or three
///   (colour, and CMYK / YCCK or RGB-coded files), plus two bytes per
///   coefficient of every component for progressive files and files whose
///   first scan lacks a component (their coefficients are kept to the end);
/// - WebP: the RGBA frame and the VP8 planes (5.5 bytes a pixel);
/// - HEIF: libheif's decoded planes and the HEVC / AV1 decoder's frames,
///   6 bytes a pixel at 8 bits, 12 above;
///
/// plus the working-size image ([`RowDownscaler::bytes_for`], per channel).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecodeCost {
    pub format: PhotoFormat,
    pub width: u32,
    pub height: u32,
    /// Peak bytes of [`decode_photo`].
    pub grey_bytes: u64,
    /// Peak bytes of [`decode_rgb`].
    pub rgb_bytes: u64,
}

/// [`DecodeCost`] of `bytes` under `options` (working size), from the header;
/// the size limits of `options` are checked too (no pixel is decoded).
pub fn decode_cost(bytes: &[u8], options: &PhotoOptions) -> Result<DecodeCost, IoError> {
    let format = detect_format(bytes)?;
    let (w, h) = if format.is_heif() {
        let file = HeifFile::read(bytes)?;
        let (w, h) = file.dimensions();
        let (cw, ch) = file.coded_dimensions();
        check_size(cw.max(w), ch.max(h), options)?;
        (w, h)
    } else {
        match header_dimensions(bytes, format) {
            Some(size) => size,
            None => {
                if format == PhotoFormat::WebP {
                    check_webp_complete(bytes)?;
                }
                make_decoder(bytes, format)?.dimensions()
            }
        }
    };
    check_size(w, h, options)?;
    let px = w as u64 * h as u64;
    let (wu, hu) = (w as usize, h as usize);
    let longest = w.max(h);
    let scale = match options.max_working_side {
        Some(m) if m > 0 && longest > m => m as f64 / longest as f64,
        _ => 1.0,
    };
    let working = RowDownscaler::bytes_for(wu, hu, scale);
    let (grey_decoder, rgb_decoder) = match format {
        PhotoFormat::Png => {
            let color = *bytes.get(25).unwrap_or(&6);
            let depth = *bytes.get(24).unwrap_or(&16);
            let interlaced = bytes.get(28).is_some_and(|&i| i != 0);
            // After EXPAND: palette and tRNS become RGBA or grey + alpha.
            let channels: u64 = match color {
                0 | 4 => 2,
                _ => 4,
            };
            let sample: u64 = if depth == 16 { 2 } else { 1 };
            let row = w as u64 * channels * sample;
            let held = if interlaced { px * channels * sample } else { 0 };
            (held + 4 * row + (1 << 20), held + 4 * row + (1 << 20))
        }
        PhotoFormat::Jpeg => {
            // A header our walk cannot follow (the decoder is more lenient):
            // the worst case, four full components kept as coefficients.
            let frame = jpeg_frame(bytes).unwrap_or(JpegFrame {
                components: 4,
                keeps_coefficients: true,
                padded_samples: 4 * (w as u64).div_ceil(16) * 16 * (h as u64).div_ceil(16) * 16,
                rgb_coded: true,
            });
            let coefficients = if frame.keeps_coefficients {
                2 * frame.padded_samples
            } else {
                0
            };
            // A colour file is decoded to RGB, even for grey (see `jpeg_rows`).
            let grey_out = if frame.components == 1 { px } else { 3 * px };
            (coefficients + grey_out, coefficients + 3 * px)
        }
        PhotoFormat::WebP => (px * 11 / 2, px * 11 / 2),
        _ => {
            let deep = HeifFile::read(bytes).map(|f| f.is_deep()).unwrap_or(true);
            let per = if deep { 12 } else { 6 };
            (px * per, px * per)
        }
    };
    Ok(DecodeCost {
        format,
        width: w,
        height: h,
        grey_bytes: grey_decoder + working,
        rgb_bytes: rgb_decoder + 3 * working,
    })
}

/// What a JPEG's frame header (the first SOF, the one decoders use) and
/// first scan say about its decoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct JpegFrame {
    components: u8,
    /// Progressive, or a first scan without every component: the decoder
    /// keeps every coefficient until the end.
    keeps_coefficients: bool,
    /// Samples of all components, padded to whole blocks and MCUs.
    padded_samples: u64,
    /// Three components named 'R', 'G', 'B' (or an Adobe marker saying
    /// "no transform"): colour without a luma plane.
    rgb_coded: bool,
}

/// One marker segment of a JPEG: its marker, the offset of its two length
/// bytes (the segment's data follows them) and that length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct JpegSegment {
    marker: u8,
    at: usize,
    len: usize,
}

/// A start-of-frame marker (SOF0–SOF15 but DHT, JPG and DAC, which share the range).
fn is_jpeg_sof(marker: u8) -> bool {
    matches!(marker, 0xC0..=0xCF) && !matches!(marker, 0xC4 | 0xC8 | 0xCC)
}

/// The marker segments of a JPEG after its SOI, in order, the standalone
/// markers (SOI, TEM, RSTn) skipped. Ends at EOI, at a byte that is not a
/// marker, or where the bytes end; callers stop at SOS (entropy-coded data
/// follows it). The one walker of the headers ([`jpeg_frame`],
/// [`header_dimensions`]).
fn jpeg_segments(bytes: &[u8]) -> impl Iterator<Item = JpegSegment> + '_ {
    let mut next = Some(2usize);
    std::iter::from_fn(move || {
        let mut i = next.take()?;
        loop {
            if *bytes.get(i)? != 0xFF {
                return None;
            }
            while *bytes.get(i)? == 0xFF {
                i += 1;
            }
            let marker = *bytes.get(i)?;
            i += 1;
            match marker {
                0xD8 | 0x01 | 0xD0..=0xD7 => continue,
                0xD9 => return None,
                _ => {}
            }
            let len = u16::from_be_bytes(bytes.get(i..i + 2)?.try_into().ok()?) as usize;
            next = Some(i + len);
            return Some(JpegSegment { marker, at: i, len });
        }
    })
}

fn jpeg_frame(bytes: &[u8]) -> Option<JpegFrame> {
    let mut frame: Option<(JpegFrame, u8)> = None;
    let mut adobe_no_transform = false;
    for JpegSegment {
        marker: m,
        at: i,
        len,
    } in jpeg_segments(bytes)
    {
        let seg = bytes.get(i + 2..i + len.max(2))?;
        match m {
            0xEE if seg.starts_with(b"Adobe") && seg.len() >= 12 => adobe_no_transform = seg[11] == 0,
            _ if is_jpeg_sof(m) && frame.is_none() => {
                let h = u16::from_be_bytes([*seg.get(1)?, *seg.get(2)?]) as u64;
                let w = u16::from_be_bytes([*seg.get(3)?, *seg.get(4)?]) as u64;
                let n = *seg.get(5)?;
                let comps: Vec<(u8, u64, u64)> = (0..n as usize)
                    .map(|c| {
                        let s = *seg.get(7 + 3 * c)?;
                        Some((
                            *seg.get(6 + 3 * c)?,
                            ((s >> 4) as u64).max(1),
                            ((s & 15) as u64).max(1),
                        ))
                    })
                    .collect::<Option<_>>()?;
                let hmax = comps.iter().map(|c| c.1).max().unwrap_or(1);
                let vmax = comps.iter().map(|c| c.2).max().unwrap_or(1);
                let mcu_x = w.div_ceil(8 * hmax);
                let mcu_y = h.div_ceil(8 * vmax);
                let padded_samples = comps.iter().map(|c| mcu_x * 8 * c.1 * mcu_y * 8 * c.2).sum();
                let ids: Vec<u8> = comps.iter().map(|c| c.0).collect();
                let progressive = matches!(m, 0xC2 | 0xC6 | 0xCA | 0xCE);
                frame = Some((
                    JpegFrame {
                        components: n,
                        keeps_coefficients: progressive,
                        padded_samples,
                        rgb_coded: n == 3 && (ids == b"RGB" || adobe_no_transform),
                    },
                    n,
                ));
            }
            0xDA => {
                let (mut f, n) = frame?;
                let in_scan = *seg.first()?;
                f.keeps_coefficients |= in_scan < n;
                f.rgb_coded |= n == 3 && adobe_no_transform;
                return Some(f);
            }
            _ => {}
        }
    }
    None
}

/// The stored image's rows, downscaled (and turned upright) as they come:
/// one [`RowDownscaler`] per output channel (grey, or R, G and B).
struct Sink {
    width: usize,
    grey: bool,
    scalers: Vec<RowDownscaler>,
    rows: [Vec<f32>; 3],
}

/// How the samples of a row are grouped into pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layout {
    L,
    La,
    Rgb,
    Rgba,
}

impl Layout {
    fn channels(self) -> usize {
        match self {
            Layout::L => 1,
            Layout::La => 2,
            Layout::Rgb => 3,
            Layout::Rgba => 4,
        }
    }
}

impl Sink {
    fn new(width: u32, height: u32, grey: bool, factor: f64, orientation: Orientation) -> Sink {
        let (w, h) = (width as usize, height as usize);
        let n = if grey { 1 } else { 3 };
        Sink {
            width: w,
            grey,
            scalers: (0..n)
                .map(|_| RowDownscaler::new(w, h, factor, orientation))
                .collect(),
            rows: [
                vec![0.0; w],
                if grey { Vec::new() } else { vec![0.0; w] },
                if grey { Vec::new() } else { vec![0.0; w] },
            ],
        }
    }

    /// One stored row: `row` holds `width` pixels of `layout`, each sample
    /// `value(s) / max` in `[0, 1]`. Grey is Rec. 601 luma (`0.299 R + 0.587 G + 0.114 B`,
    /// the 8-bit or 16-bit samples' own precision kept in the floats).
    fn push<T: Copy>(&mut self, row: &[T], layout: Layout, value: impl Fn(T) -> f32, max: f32) {
        const R: f32 = 0.299;
        const G: f32 = 0.587;
        const B: f32 = 0.114;
        let c = layout.channels();
        let pixels = row.chunks_exact(c).take(self.width);
        if self.grey {
            let out = &mut self.rows[0];
            for (d, p) in out.iter_mut().zip(pixels) {
                *d = match layout {
                    Layout::L | Layout::La => value(p[0]) / max,
                    Layout::Rgb | Layout::Rgba => (R * value(p[0]) + G * value(p[1]) + B * value(p[2])) / max,
                };
            }
            self.scalers[0].push_row(&self.rows[0]);
        } else {
            let [r, g, b] = &mut self.rows;
            for (x, p) in pixels.enumerate() {
                let (vr, vg, vb) = match layout {
                    Layout::L | Layout::La => (p[0], p[0], p[0]),
                    Layout::Rgb | Layout::Rgba => (p[0], p[1], p[2]),
                };
                r[x] = value(vr) / max;
                g[x] = value(vg) / max;
                b[x] = value(vb) / max;
            }
            for (s, row) in self.scalers.iter_mut().zip(&self.rows) {
                s.push_row(row);
            }
        }
    }

    fn rows_seen(&self) -> usize {
        self.scalers[0].rows_seen()
    }

    /// Rows of a decoded image, whatever its sample type.
    fn push_image(&mut self, img: &DynamicImage) {
        let w = img.width() as usize;
        let id8 = |v: u8| v as f32;
        let id16 = |v: u16| v as f32;
        macro_rules! rows {
            ($buf:expr, $layout:expr, $value:expr, $max:expr) => {
                for row in $buf.as_raw().chunks_exact(w * $layout.channels()) {
                    self.push(row, $layout, $value, $max);
                }
            };
        }
        match img {
            DynamicImage::ImageLuma8(b) => rows!(b, Layout::L, id8, 255.0),
            DynamicImage::ImageLumaA8(b) => rows!(b, Layout::La, id8, 255.0),
            DynamicImage::ImageRgb8(b) => rows!(b, Layout::Rgb, id8, 255.0),
            DynamicImage::ImageRgba8(b) => rows!(b, Layout::Rgba, id8, 255.0),
            DynamicImage::ImageLuma16(b) => rows!(b, Layout::L, id16, 65535.0),
            DynamicImage::ImageLumaA16(b) => rows!(b, Layout::La, id16, 65535.0),
            DynamicImage::ImageRgb16(b) => rows!(b, Layout::Rgb, id16, 65535.0),
            DynamicImage::ImageRgba16(b) => rows!(b, Layout::Rgba, id16, 65535.0),
            other => {
                let f = other.to_rgb32f();
                rows!(f, Layout::Rgb, |v: f32| v, 1.0)
            }
        }
    }
}

/// The working-size scale of an image `width × height` once upright.
fn working_scale(width: u32, height: u32, options: &PhotoOptions) -> f64 {
    let longest = width.max(height);
    match options.max_working_side {
        Some(m) if m > 0 && longest > m => m as f64 / longest as f64,
        _ => 1.0,
    }
}

/// What [`decode_scaled`] returns: the channels, the stored size and the scale.
type Scaled = (Vec<GrayImage>, (u32, u32), f64);

/// The photo decoded, turned upright by `orientation` (HEIF: by libheif
/// itself) and downscaled to the working size row by row: one channel
/// (grey) or three (R, G, B). The size limits and the memory budget
/// ([`PhotoOptions::max_decode_bytes`], against [`decode_cost`]) are
/// checked from the header before any pixel buffer exists. Returns the
/// channels, the stored size and the scale.
fn decode_scaled(
    bytes: &[u8],
    format: PhotoFormat,
    options: &PhotoOptions,
    grey: bool,
    orientation: Orientation,
) -> Result<Scaled, IoError> {
    let cost = decode_cost(bytes, options)?;
    let needed = if grey { cost.grey_bytes } else { cost.rgb_bytes };
    if needed > options.max_decode_bytes {
        return Err(IoError::DecodeOverBudget {
            width: cost.width,
            height: cost.height,
            needed_bytes: needed,
            budget_bytes: options.max_decode_bytes,
        });
    }
    let (w, h) = (cost.width, cost.height);
    let orientation = if format.is_heif() {
        Orientation::IDENTITY
    } else {
        orientation
    };
    let (uw, uh) = orientation.upright_size(w as usize, h as usize);
    let scale = working_scale(uw as u32, uh as u32, options);
    let mut sink = Sink::new(w, h, grey, scale, orientation);
    match format {
        PhotoFormat::Png => png_rows(bytes, w, h, &mut sink)?,
        PhotoFormat::Jpeg => {
            check_jpeg_complete(bytes)?;
            jpeg_rows(bytes, w, h, grey, options, &mut sink)?
        }
        PhotoFormat::WebP => {
            check_webp_complete(bytes)?;
            let decoded = decode_with_image_crate(bytes, format, options)?;
            check_decoded_size(&decoded, w, h)?;
            sink.push_image(&decoded);
        }
        _ => {
            let file = HeifFile::read(bytes)?;
            let decoded = match if grey { file.decode_luma()? } else { None } {
                Some(luma) => luma,
                None => file.decode_primary()?,
            };
            check_decoded_size(&decoded, w, h)?;
            sink.push_image(&decoded);
        }
    }
    if sink.rows_seen() != h as usize {
        return Err(IoError::CorruptImage {
            reason: format!("the decoder gave {} rows of {h}", sink.rows_seen()),
        });
    }
    let channels = sink.scalers.into_iter().map(RowDownscaler::finish).collect();
    Ok((channels, (w, h), scale))
}

fn check_decoded_size(img: &DynamicImage, w: u32, h: u32) -> Result<(), IoError> {
    if (img.width(), img.height()) != (w, h) {
        return Err(IoError::CorruptImage {
            reason: format!(
                "the header claims {w}×{h} pixels, the decoded image is {}×{}",
                img.width(),
                img.height()
            ),
        });
    }
    Ok(())
}

/// WebP through the image crate, whole (its decoder has no row interface),
/// under limits that match the budget's estimate.
fn decode_with_image_crate(
    bytes: &[u8],
    format: PhotoFormat,
    options: &PhotoOptions,
) -> Result<DynamicImage, IoError> {
    let mut decoder = make_decoder(bytes, format)?;
    let (w, h) = decoder.dimensions();
    let too_large = || IoError::ImageTooLarge {
        width: w,
        height: h,
        max_side: options.max_side,
        max_pixels: options.max_pixels,
    };
    check_size(w, h, options)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(options.max_side);
    limits.max_image_height = Some(options.max_side);
    limits.max_alloc = Some(options.max_pixels.saturating_mul(8).max(1 << 20));
    decoder
        .set_limits(limits)
        .map_err(|e| map_image_error(e, format, too_large))?;
    DynamicImage::from_decoder(decoder).map_err(|e| map_image_error(e, format, too_large))
}

fn png_error(e: png::DecodingError) -> IoError {
    match e {
        png::DecodingError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            IoError::CorruptImage {
                reason: "truncated file".into(),
            }
        }
        png::DecodingError::LimitsExceeded => IoError::CorruptImage {
            reason: "PNG: metadata over the decoder's limits".into(),
        },
        other => IoError::CorruptImage {
            reason: format!("PNG: {other}"),
        },
    }
}

/// PNG row by row (palette and low bit depths expanded, 16-bit kept);
/// an interlaced PNG is assembled whole first (its cost says so).
fn png_rows(bytes: &[u8], w: u32, h: u32, sink: &mut Sink) -> Result<(), IoError> {
    // Metadata chunks (text, ICC) are bounded; pixel rows are ours.
    let mut decoder = png::Decoder::new_with_limits(Cursor::new(bytes), png::Limits { bytes: 64 << 20 });
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(png_error)?;
    if reader.info().size() != (w, h) {
        return Err(IoError::CorruptImage {
            reason: "PNG: the header read twice disagrees".into(),
        });
    }
    let (color, depth) = reader.output_color_type();
    let layout = match color {
        png::ColorType::Grayscale => Layout::L,
        png::ColorType::GrayscaleAlpha => Layout::La,
        png::ColorType::Rgb => Layout::Rgb,
        png::ColorType::Rgba => Layout::Rgba,
        png::ColorType::Indexed => {
            return Err(IoError::UnsupportedImageFormat {
                format: "PNG with an unexpanded palette".into(),
            });
        }
    };
    let sixteen = depth == png::BitDepth::Sixteen;
    let mut wide: Vec<u16> = Vec::new();
    let mut push = |sink: &mut Sink, row: &[u8]| {
        if sixteen {
            wide.clear();
            wide.extend(row.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])));
            sink.push(&wide, layout, |v: u16| v as f32, 65535.0);
        } else {
            sink.push(row, layout, |v: u8| v as f32, 255.0);
        }
    };
    if reader.info().interlaced {
        let size = reader.output_buffer_size().ok_or_else(|| IoError::CorruptImage {
            reason: "PNG: frame too large".into(),
        })?;
        let mut buf = vec![0u8; size];
        let info = reader.next_frame(&mut buf).map_err(png_error)?;
        for row in buf.chunks_exact(info.line_size).take(h as usize) {
            push(sink, row);
        }
    } else {
        while let Some(row) = reader.next_row().map_err(png_error)? {
            if sink.rows_seen() == h as usize {
                break;
            }
            push(sink, row.data());
        }
    }
    Ok(())
}

fn jpeg_error(e: zune_jpeg::errors::DecodeErrors) -> IoError {
    IoError::CorruptImage {
        reason: format!("JPEG: {e}"),
    }
}

/// JPEG through zune-jpeg (the image crate's decoder): a grey file as its
/// luma, a colour file as RGB (its grey then Rec. 601 luma in floats).
fn jpeg_rows(
    bytes: &[u8],
    w: u32,
    h: u32,
    grey: bool,
    options: &PhotoOptions,
    sink: &mut Sink,
) -> Result<(), IoError> {
    use zune_core::colorspace::ColorSpace;
    let zopts = zune_core::options::DecoderOptions::default()
        .set_strict_mode(false)
        .set_max_width(options.max_side as usize)
        .set_max_height(options.max_side as usize);
    let mut decoder =
        zune_jpeg::JpegDecoder::new_with_options(zune_core::bytestream::ZCursor::new(bytes), zopts);
    decoder.decode_headers().map_err(jpeg_error)?;
    let (dw, dh) = decoder.dimensions().ok_or_else(|| IoError::CorruptImage {
        reason: "JPEG without a frame header".into(),
    })?;
    if (dw as u32, dh as u32) != (w, h) {
        return Err(IoError::CorruptImage {
            reason: format!("JPEG: the header claims {w}×{h} pixels, the decoder reads {dw}×{dh}"),
        });
    }
    let input = decoder.input_colorspace().unwrap_or(ColorSpace::YCbCr);
    // Colour files through RGB, their grey the Rec. 601 combination in
    // floats as before: taken straight from the 8-bit Y plane instead, the
    // grey moved by rounding and chroma upsampling, and `gail eval` on
    // fountain (640×480 JPEGs) went from 1 to 3 wrongly accepted cameras.
    // Only a grey file is read as luma.
    let out = if grey && input == ColorSpace::Luma {
        ColorSpace::Luma
    } else {
        ColorSpace::RGB
    };
    decoder.set_options(zopts.jpeg_set_out_colorspace(out));
    let pixels = decoder.decode().map_err(jpeg_error)?;
    let layout = if out == ColorSpace::Luma {
        Layout::L
    } else {
        Layout::Rgb
    };
    let row_len = w as usize * layout.channels();
    if pixels.len() < row_len * h as usize {
        return Err(IoError::CorruptImage {
            reason: "JPEG: the decoder returned fewer pixels than the header claims".into(),
        });
    }
    for row in pixels.chunks_exact(row_len).take(h as usize) {
        sink.push(row, layout, |v: u8| v as f32, 255.0);
    }
    Ok(())
}

/// The EXIF of a photo of any of our formats, if it has a readable one.
fn read_exif(bytes: &[u8], format: PhotoFormat) -> Option<exif::Exif> {
    if format.is_heif() {
        // libheif finds the block the primary image refers to.
        let block = HeifFile::read(bytes).ok()?.exif()?;
        return exif::Reader::new().read_raw(block).ok();
    }
    exif::Reader::new()
        .read_from_container(&mut Cursor::new(bytes))
        .ok()
}

/// Decodes a photo held in memory (an upload, a file's bytes): grey,
/// upright and at the working size, decoded row by row where the format
/// allows, so that the full-size image never exists in floats (nor, for a
/// PNG or a JPEG, in colour); see [`decode_cost`] for what it holds.
pub fn decode_photo(bytes: &[u8], options: &PhotoOptions) -> Result<Photo, IoError> {
    let format = detect_format(bytes)?;
    let exif = read_exif(bytes, format);
    let exif_orientation = exif
        .as_ref()
        .and_then(|e| field_uint(e, exif::Tag::Orientation))
        .filter(|o| (1..=8).contains(o))
        .unwrap_or(1) as u8;
    // HEIF comes out of libheif upright already.
    let to_apply = if format.is_heif() || !options.apply_orientation {
        1
    } else {
        exif_orientation
    };
    let orientation = Orientation::from_exif(to_apply);
    let (mut channels, (stored_w, stored_h), scale) =
        decode_scaled(bytes, format, options, true, orientation)?;
    let image = channels.pop().expect("one channel");
    let (ow, oh) = orientation.upright_size(stored_w as usize, stored_h as usize);
    let (ow, oh) = (ow as u32, oh as u32);
    let (gps, gps_ignored) = match exif.as_ref().map(super::gps::gps_fix) {
        Some(Ok(fix)) => (fix, None),
        Some(Err(why)) => (None, Some(why)),
        None => (None, None),
    };
    // The prior of the image as stored (the 35 mm rule uses the diagonal,
    // the same either way up).
    let focal_original = exif.as_ref().and_then(|e| focal_prior_px(e, stored_w, stored_h));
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
        focal_length_mm: exif
            .as_ref()
            .and_then(|e| field_f64(e, exif::Tag::FocalLength))
            .filter(|&f| f > 0.0),
        focal_length_35mm: exif
            .as_ref()
            .and_then(|e| field_f64(e, exif::Tag::FocalLengthIn35mmFilm))
            .filter(|&f| f > 0.0),
        gps,
        gps_ignored,
        format,
    })
}

/// Width and height from a PNG's IHDR or a JPEG's start-of-frame segment,
/// read directly from the bytes; `None` if not found.
fn header_dimensions(bytes: &[u8], format: PhotoFormat) -> Option<(u32, u32)> {
    let be16 =
        |i: usize| -> Option<u32> { Some(u16::from_be_bytes(bytes.get(i..i + 2)?.try_into().ok()?) as u32) };
    let be32 = |i: usize| -> Option<u32> { Some(u32::from_be_bytes(bytes.get(i..i + 4)?.try_into().ok()?)) };
    match format {
        PhotoFormat::Png => (bytes.get(12..16)? == b"IHDR").then_some((be32(16)?, be32(20)?)),
        PhotoFormat::WebP => webp_dimensions(bytes),
        PhotoFormat::Jpeg => {
            for JpegSegment { marker, at, .. } in jpeg_segments(bytes) {
                if marker == 0xDA {
                    return None;
                }
                if is_jpeg_sof(marker) {
                    return Some((be16(at + 5)?, be16(at + 3)?));
                }
            }
            None
        }
        _ => None,
    }
}

/// Width and height from a WebP's first chunk (VP8X canvas, VP8 key frame
/// or VP8L header); `None` if not found.
fn webp_dimensions(bytes: &[u8]) -> Option<(u32, u32)> {
    let le16 =
        |i: usize| -> Option<u32> { Some(u16::from_le_bytes(bytes.get(i..i + 2)?.try_into().ok()?) as u32) };
    let le24 = |i: usize| -> Option<u32> {
        let b = bytes.get(i..i + 3)?;
        Some(b[0] as u32 | (b[1] as u32) << 8 | (b[2] as u32) << 16)
    };
    // RIFF header (12 bytes), then the chunk: 4 bytes of type, 4 of size, data at 20.
    match bytes.get(12..16)? {
        b"VP8X" => Some((le24(24)? + 1, le24(27)? + 1)),
        b"VP8 " => {
            // Frame tag (3 bytes), start code 9D 01 2A, then 14-bit width and height.
            (bytes.get(23..26)? == [0x9D, 0x01, 0x2A]).then_some((le16(26)? & 0x3FFF, le16(28)? & 0x3FFF))
        }
        b"VP8L" => {
            if *bytes.get(20)? != 0x2F {
                return None;
            }
            let bits = u32::from_le_bytes(bytes.get(21..25)?.try_into().ok()?);
            Some(((bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1))
        }
        _ => None,
    }
}

/// A WebP cut short must be refused: its RIFF header says how long it is,
/// and every chunk inside must fit.
fn check_webp_complete(bytes: &[u8]) -> Result<(), IoError> {
    let corrupt = |reason: String| IoError::CorruptImage {
        reason: format!("WebP: {reason}"),
    };
    let riff = bytes
        .get(4..8)
        .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize)
        .ok_or_else(|| corrupt("truncated header".into()))?;
    let end = riff.saturating_add(8);
    if end > bytes.len() {
        return Err(corrupt(format!(
            "truncated: the RIFF header says {end} bytes, the file has {}",
            bytes.len()
        )));
    }
    let mut at = 12;
    let mut chunks = 0;
    while at < end {
        let head = bytes
            .get(at..at + 8)
            .filter(|_| at + 8 <= end)
            .ok_or_else(|| corrupt(format!("truncated chunk header at byte {at}")))?;
        let size = u32::from_le_bytes(head[4..8].try_into().expect("4 bytes")) as usize;
        let next = (at + 8).saturating_add(size).saturating_add(size & 1);
        // The last chunk's padding byte is sometimes left out.
        if next > end + 1 {
            return Err(corrupt(format!(
                "truncated: chunk {:?} at byte {at} runs past the end",
                String::from_utf8_lossy(&head[0..4])
            )));
        }
        chunks += 1;
        at = next;
    }
    if chunks == 0 {
        return Err(corrupt("no image data".into()));
    }
    Ok(())
}

/// The format of `bytes`, from their content.
pub fn detect_format(bytes: &[u8]) -> Result<PhotoFormat, IoError> {
    if bytes.is_empty() {
        return Err(IoError::EmptyImage);
    }
    // Before `guess_format`, which calls every AVIF (and no HEIC) "Avif".
    if let Some(brand) = super::heif::sniff(bytes) {
        return Ok(match brand {
            HeifBrand::Heic => PhotoFormat::Heic,
            HeifBrand::Avif => PhotoFormat::Avif,
            HeifBrand::Heif => PhotoFormat::Heif,
        });
    }
    let format = image::guess_format(bytes).map_err(|_| IoError::NotAnImage)?;
    match format {
        ImageFormat::Jpeg => Ok(PhotoFormat::Jpeg),
        ImageFormat::Png => Ok(PhotoFormat::Png),
        ImageFormat::WebP => Ok(PhotoFormat::WebP),
        other => Err(IoError::UnsupportedImageFormat {
            format: format!("{other:?}"),
        }),
    }
}

fn make_decoder(bytes: &[u8], format: PhotoFormat) -> Result<impl ImageDecoder + '_, IoError> {
    let image_format = format
        .image_format()
        .ok_or_else(|| IoError::UnsupportedImageFormat {
            format: format!("{format:?} through the image crate"),
        })?;
    let mut reader = ImageReader::with_format(Cursor::new(bytes), image_format);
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

fn map_image_error(e: ImageError, format: PhotoFormat, too_large: impl Fn() -> IoError) -> IoError {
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

/// Decodes a photo in colour, upright (EXIF orientation applied when
/// `options.apply_orientation`), downscaled like [`decode_photo`] (area
/// averaging, row by row) so that a camera of the original becomes
/// `camera.scaled(scale)`: for overlays. The same header checks as
/// [`decode_photo`] run first, and its budget ([`DecodeCost::rgb_bytes`]).
pub fn decode_rgb(bytes: &[u8], options: &PhotoOptions) -> Result<(image::RgbImage, f64), IoError> {
    let format = detect_format(bytes)?;
    let orientation = match exif_orientation(bytes) {
        Some(o) if options.apply_orientation => Orientation::from_exif(o.to_exif()),
        _ => Orientation::IDENTITY,
    };
    let (channels, _, scale) = decode_scaled(bytes, format, options, false, orientation)?;
    let (w, h) = (channels[0].width(), channels[0].height());
    let to_u8 = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
    let mut data = Vec::with_capacity(w * h * 3);
    for ((r, g), b) in channels[0]
        .data()
        .iter()
        .zip(channels[1].data())
        .zip(channels[2].data())
    {
        data.extend_from_slice(&[to_u8(*r), to_u8(*g), to_u8(*b)]);
    }
    let rgb = image::RgbImage::from_raw(w as u32, h as u32, data).expect("w × h × 3 bytes");
    Ok((rgb, scale))
}

/// The EXIF orientation to apply to an encoded photo, if it has a valid
/// one; never for HEIF, which libheif turns upright by its own properties.
pub(crate) fn exif_orientation(bytes: &[u8]) -> Option<image::metadata::Orientation> {
    if super::heif::sniff(bytes).is_some() {
        return None;
    }
    exif::Reader::new()
        .read_from_container(&mut Cursor::new(bytes))
        .ok()
        .and_then(|e| field_uint(&e, exif::Tag::Orientation))
        .and_then(|o| image::metadata::Orientation::from_exif(o as u8))
}

/// Reads a photo file in colour. See [`decode_rgb`].
pub fn load_rgb(path: &Path, options: &PhotoOptions) -> Result<(image::RgbImage, f64), IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    decode_rgb(&bytes, options)
}

/// An RGB image (an overlay, a rendering) as PNG bytes, for a file or an
/// HTTP response. Fast compression with adaptive filters: overlays are
/// looked at once, not archived, so speed matters more than size.
pub fn encode_png(image: &image::RgbImage) -> Result<Vec<u8>, IoError> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| IoError::EncodeImage {
            reason: e.to_string(),
        })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{ImageEncoder, codecs::jpeg::JpegEncoder, codecs::png::PngEncoder};

    fn png(w: u32, h: u32, color: image::ExtendedColorType, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        PngEncoder::new(&mut out).write_image(data, w, h, color).unwrap();
        out
    }

    fn jpeg_rgb(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
        let mut data = Vec::new();
        for y in 0..h {
            for x in 0..w {
                data.extend_from_slice(&f(x, y));
            }
        }
        let mut out = Vec::new();
        JpegEncoder::new_with_quality(&mut out, 95)
            .write_image(&data, w, h, image::ExtendedColorType::Rgb8)
            .unwrap();
        out
    }

    /// A minimal little-endian TIFF/EXIF block: IFD0 with Orientation and
    /// a pointer to an Exif IFD holding the given focal tags.
    fn exif_block(
        orientation: u16,
        focal_mm: Option<(u32, u32)>,
        plane_xres: Option<(u32, u32)>,
        unit: u16,
        f35: Option<u16>,
    ) -> Vec<u8> {
        // Entries: (tag, type, count, value-or-offset payload)
        enum V {
            Short(u16),
            Long(u32),
            Rational(u32, u32),
        }
        let ifd0 = vec![(0x0112u16, V::Short(orientation)), (0x8769, V::Long(0))];
        let mut exif: Vec<(u16, V)> = Vec::new();
        if let Some((n, d)) = focal_mm {
            exif.push((0x920A, V::Rational(n, d)));
        }
        if let Some((n, d)) = plane_xres {
            exif.push((0xA20E, V::Rational(n, d)));
            exif.push((0xA210, V::Short(unit)));
        }
        if let Some(f) = f35 {
            exif.push((0xA405, V::Short(f)));
        }
        let ifd_len = |n: usize| 2 + 12 * n + 4;
        let ifd0_off = 8u32;
        let exif_off = ifd0_off + ifd_len(ifd0.len()) as u32;
        let data_off = exif_off + ifd_len(exif.len()) as u32;
        let mut tiff = b"II*\0".to_vec();
        tiff.extend_from_slice(&ifd0_off.to_le_bytes());
        let mut extra: Vec<u8> = Vec::new();
        let write_ifd = |tiff: &mut Vec<u8>, entries: &[(u16, V)], extra: &mut Vec<u8>| {
            tiff.extend_from_slice(&(entries.len() as u16).to_le_bytes());
            for (tag, v) in entries {
                tiff.extend_from_slice(&tag.to_le_bytes());
                match v {
                    V::Short(x) => {
                        tiff.extend_from_slice(&3u16.to_le_bytes());
                        tiff.extend_from_slice(&1u32.to_le_bytes());
                        tiff.extend_from_slice(&x.to_le_bytes());
                        tiff.extend_from_slice(&[0, 0]);
                    }
                    V::Long(x) => {
                        let x = if *tag == 0x8769 { exif_off } else { *x };
                        tiff.extend_from_slice(&4u16.to_le_bytes());
                        tiff.extend_from_slice(&1u32.to_le_bytes());
                        tiff.extend_from_slice(&x.to_le_bytes());
                    }
                    V::Rational(n, d) => {
                        tiff.extend_from_slice(&5u16.to_le_bytes());
                        tiff.extend_from_slice(&1u32.to_le_bytes());
                        let off = data_off + extra.len() as u32;
                        tiff.extend_from_slice(&off.to_le_bytes());
                        extra.extend_from_slice(&n.to_le_bytes());
                        extra.extend_from_slice(&d.to_le_bytes());
                    }
                }
            }
            tiff.extend_from_slice(&0u32.to_le_bytes());
        };
        write_ifd(&mut tiff, &ifd0, &mut extra);
        write_ifd(&mut tiff, &exif, &mut extra);
        tiff.extend_from_slice(&extra);
        tiff
    }

    /// Inserts an APP1 Exif segment right after the JPEG's SOI marker.
    fn with_exif(jpeg: &[u8], tiff: &[u8]) -> Vec<u8> {
        let mut seg = b"Exif\0\0".to_vec();
        seg.extend_from_slice(tiff);
        let mut out = jpeg[..2].to_vec();
        out.extend_from_slice(&[0xFF, 0xE1]);
        out.extend_from_slice(&((seg.len() + 2) as u16).to_be_bytes());
        out.extend_from_slice(&seg);
        out.extend_from_slice(&jpeg[2..]);
        out
    }

    fn no_resize() -> PhotoOptions {
        PhotoOptions {
            max_working_side: None,
            ..Default::default()
        }
    }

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
            let mut r = RowDownscaler::new(img.width(), img.height(), 1.0, Orientation::from_exif(tag));
            for y in 0..img.height() {
                r.push_row(img.row(y));
            }
            assert_eq!(r.finish(), upright, "orientation {tag}");
        }
    }

    #[test]
    fn png_depths_and_channels_decode_to_grey() {
        use image::ExtendedColorType as C;
        let cases: Vec<(C, Vec<u8>, f32)> = vec![
            (C::L8, vec![51; 6], 0.2),
            (C::La8, [51, 255].repeat(6), 0.2),
            (C::Rgb8, [255, 0, 0].repeat(6), 0.299),
            (C::Rgba8, [0, 255, 0, 10].repeat(6), 0.587),
            (C::L16, 13107u16.to_be_bytes().repeat(6), 0.2),
            (
                C::Rgb16,
                [0u16, 0, 65535]
                    .iter()
                    .flat_map(|v| v.to_be_bytes())
                    .collect::<Vec<_>>()
                    .repeat(6),
                0.114,
            ),
            (
                C::Rgba16,
                [65535u16, 65535, 65535, 0]
                    .iter()
                    .flat_map(|v| v.to_be_bytes())
                    .collect::<Vec<_>>()
                    .repeat(6),
                1.0,
            ),
        ];
        for (color, data, grey) in cases {
            // The encoder takes native-endian 16-bit samples.
            let data = if matches!(color, C::L16 | C::Rgb16 | C::Rgba16) {
                data.chunks_exact(2)
                    .flat_map(|c| u16::from_be_bytes([c[0], c[1]]).to_ne_bytes())
                    .collect()
            } else {
                data
            };
            let p = decode_photo(&png(3, 2, color, &data), &no_resize()).unwrap();
            assert_eq!((p.width(), p.height()), (3, 2));
            assert!(
                p.image.data().iter().all(|&v| (v - grey).abs() < 1e-3),
                "{color:?}: {:?}",
                p.image.data()
            );
            assert_eq!(p.format, PhotoFormat::Png);
            assert!(p.focal_prior.is_none());
        }
        // 16-bit keeps precision beyond 8 bits.
        let data: Vec<u8> = [1000u16, 1001].iter().flat_map(|v| v.to_ne_bytes()).collect();
        let p = decode_photo(&png(2, 1, C::L16, &data), &no_resize()).unwrap();
        assert!((p.image.get(1, 0) - p.image.get(0, 0) - 1.0 / 65535.0).abs() < 1e-7);
    }

    #[test]
    fn cmyk_jpeg_decodes() {
        let bytes = include_bytes!("testdata/cmyk-16x8.jpg");
        let p = decode_photo(bytes, &no_resize()).unwrap();
        assert_eq!((p.width(), p.height()), (16, 8));
        // Cyan = (0, 255, 255) in RGB, white, black.
        assert!((p.image.get(2, 2) - 0.701).abs() < 0.03, "{}", p.image.get(2, 2));
        assert!((p.image.get(13, 2) - 1.0).abs() < 0.03);
        assert!(p.image.get(5, 7) < 0.05);
    }

    #[test]
    fn thumbnails_are_upright_too() {
        // Stored 64×32 with orientation 6: shown 32 wide, 64 high.
        let jpeg = jpeg_rgb(64, 32, |x, _| if x < 8 { [255; 3] } else { [0; 3] });
        let bytes = with_exif(&jpeg, &exif_block(6, None, None, 2, None));
        assert_eq!(
            exif_orientation(&bytes),
            Some(image::metadata::Orientation::Rotate90)
        );
        assert_eq!(exif_orientation(&jpeg), None);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("turned.jpg");
        std::fs::write(&path, &bytes).unwrap();
        let t = image::load_from_memory(&crate::io::thumbnail::thumbnail_jpeg(&path, 16).unwrap())
            .unwrap()
            .to_luma8();
        assert_eq!((t.width(), t.height()), (8, 16));
        // The stored bright left edge is now the top.
        assert!(t.get_pixel(4, 0)[0] > 200 && t.get_pixel(4, 12)[0] < 60);
    }

    #[test]
    fn exif_orientation_and_focal_prior() {
        // 64×32 stored; the left 8 columns are bright.
        let jpeg = jpeg_rgb(64, 32, |x, _| if x < 8 { [255; 3] } else { [0; 3] });
        // FocalLength 6.3 mm, 1000 px per cm on the focal plane: 630 px.
        let tiff = exif_block(6, Some((63, 10)), Some((1000, 1)), 3, None);
        let bytes = with_exif(&jpeg, &tiff);
        let p = decode_photo(&bytes, &no_resize()).unwrap();
        assert_eq!(p.exif_orientation, 6);
        // Orientation 6: rotate 90° clockwise; the stored left edge is now the top.
        assert_eq!((p.width(), p.height()), (32, 64));
        assert!(p.image.get(16, 2) > 0.9 && p.image.get(16, 40) < 0.1);
        let f = p.focal_prior.unwrap();
        assert_eq!(f.source, FocalSource::FocalPlaneResolution);
        assert!((f.focal_px - 630.0).abs() < 1e-9);
        let k = p.intrinsics_prior().unwrap();
        assert_eq!((k.width, k.height, k.cx, k.cy), (32, 64, 16.0, 32.0));
        // Unit inch (2): 6.3 mm × 2540 px/inch / 25.4 = 630 px as well.
        let bytes = with_exif(&jpeg, &exif_block(1, Some((63, 10)), Some((2540, 1)), 2, None));
        let p = decode_photo(&bytes, &no_resize()).unwrap();
        assert!((p.focal_prior.unwrap().focal_px - 630.0).abs() < 1e-9);
        assert_eq!((p.width(), p.height()), (64, 32));
        // Downscaling halves the prior with the image.
        let half = PhotoOptions {
            max_working_side: Some(32),
            ..Default::default()
        };
        let p = decode_photo(&bytes, &half).unwrap();
        assert_eq!((p.width(), p.height(), p.scale), (32, 16, 0.5));
        assert!((p.focal_prior.unwrap().focal_px - 315.0).abs() < 1e-9);
        // 35 mm equivalent only: 43.27 mm diagonal ↔ image diagonal.
        let bytes = with_exif(&jpeg, &exif_block(1, None, None, 2, Some(50)));
        let f = decode_photo(&bytes, &no_resize()).unwrap().focal_prior.unwrap();
        assert_eq!(f.source, FocalSource::Equivalent35mm);
        assert!((f.focal_px - 50.0 * 64f64.hypot(32.0) / 36f64.hypot(24.0)).abs() < 1e-9);
        // Absurd (a 6000 mm lens on this sensor), zero, or missing: no prior.
        for tiff in [
            exif_block(1, Some((6000, 1)), Some((1000, 1)), 3, None),
            exif_block(1, Some((0, 1)), Some((1000, 1)), 3, None),
            exif_block(1, Some((63, 0)), Some((1000, 1)), 3, None),
            exif_block(1, None, None, 2, None),
        ] {
            let p = decode_photo(&with_exif(&jpeg, &tiff), &no_resize()).unwrap();
            assert!(p.focal_prior.is_none());
        }
        // apply_orientation = false keeps the stored layout.
        let bytes = with_exif(&jpeg, &exif_block(6, None, None, 2, None));
        let keep = PhotoOptions {
            apply_orientation: false,
            ..no_resize()
        };
        assert_eq!(decode_photo(&bytes, &keep).unwrap().width(), 64);
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, bytes: &[u8]| {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        };
        let o = PhotoOptions::default();
        // Zero bytes.
        let p = write("empty.jpg", &[]);
        assert!(matches!(load_photo(&p, &o), Err(IoError::EmptyImage)));
        // Not an image.
        let p = write("notes.jpg", b"this is not a photograph, just text\n");
        assert!(matches!(load_photo(&p, &o), Err(IoError::NotAnImage)));
        // Missing file.
        assert!(matches!(
            load_photo(&dir.path().join("missing.jpg"), &o),
            Err(IoError::File { .. })
        ));
        // Truncated JPEG and PNG, cut at several places.
        let jpeg = jpeg_rgb(64, 48, |x, y| [(x * 4) as u8, (y * 5) as u8, 99]);
        for cut in [jpeg.len() / 3, jpeg.len() / 2, jpeg.len() - 10, 4, 30] {
            let p = write("cut.jpg", &jpeg[..cut]);
            assert!(
                matches!(load_photo(&p, &o), Err(IoError::CorruptImage { .. })),
                "JPEG cut at {cut}: {:?}",
                load_photo(&p, &o).map(|p| p.width())
            );
        }
        let pngb = png(
            64,
            48,
            image::ExtendedColorType::L8,
            &(0..64 * 48).map(|i| (i * 7) as u8).collect::<Vec<_>>(),
        );
        for cut in [pngb.len() / 2, pngb.len() - 5, 20, 10] {
            let p = write("cut.png", &pngb[..cut]);
            assert!(
                matches!(load_photo(&p, &o), Err(IoError::CorruptImage { .. })),
                "PNG cut at {cut}"
            );
        }
        // Unsupported formats (recognised, not decoded).
        let p = write("a.gif", b"GIF89a\x10\x00\x10\x00\x00\x00\x00;");
        assert!(matches!(
            load_photo(&p, &o),
            Err(IoError::UnsupportedImageFormat { .. })
        ));
        let p = write(
            "a.bmp",
            b"BM\x3e\x00\x00\x00\x00\x00\x00\x00\x3e\x00\x00\x00\x28\x00",
        );
        assert!(matches!(
            load_photo(&p, &o),
            Err(IoError::UnsupportedImageFormat { .. })
        ));
        // Valid files still decode.
        assert!(load_photo(&write("ok.jpg", &jpeg), &o).is_ok());
        assert!(load_photo(&write("ok.png", &pngb), &o).is_ok());
    }

    /// A PNG that is only a signature and an IHDR claiming `w × h`.
    fn png_header_only(w: u32, h: u32) -> Vec<u8> {
        let mut ihdr = b"IHDR".to_vec();
        ihdr.extend_from_slice(&w.to_be_bytes());
        ihdr.extend_from_slice(&h.to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit RGB
        let crc = crc32(&ihdr);
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        out.extend_from_slice(&13u32.to_be_bytes());
        out.extend_from_slice(&ihdr);
        out.extend_from_slice(&crc.to_be_bytes());
        out
    }

    fn crc32(data: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in data {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }

    /// Rewrites the dimensions in a JPEG's SOF0 segment.
    fn jpeg_with_dims(jpeg: &[u8], w: u16, h: u16) -> Vec<u8> {
        let mut out = jpeg.to_vec();
        let i = out
            .windows(2)
            .position(|m| m == [0xFF, 0xC0])
            .expect("baseline JPEG");
        out[i + 5..i + 7].copy_from_slice(&h.to_be_bytes());
        out[i + 7..i + 9].copy_from_slice(&w.to_be_bytes());
        out
    }

    /// The one marker walker serves both header readers, and both give up
    /// on a header cut short.
    #[test]
    fn one_jpeg_marker_walker_reads_the_frame_and_the_dimensions() {
        let jpeg = jpeg_rgb(24, 16, |x, y| [(x * 10) as u8, (y * 10) as u8, 7]);
        let before_scan: Vec<JpegSegment> = jpeg_segments(&jpeg).take_while(|s| s.marker != 0xDA).collect();
        let sof = before_scan
            .iter()
            .find(|s| is_jpeg_sof(s.marker))
            .expect("a frame header");
        assert_eq!(sof.marker, 0xC0, "baseline");
        assert!(
            before_scan
                .iter()
                .any(|s| s.marker == 0xC4 && !is_jpeg_sof(s.marker))
        );
        // Each segment starts where the one before it ends.
        for w in before_scan.windows(2) {
            assert!(w[1].at > w[0].at + w[0].len, "{w:?}");
        }
        assert_eq!(header_dimensions(&jpeg, PhotoFormat::Jpeg), Some((24, 16)));
        let frame = jpeg_frame(&jpeg).expect("frame and scan");
        assert_eq!(frame.components, 3);
        assert!(!frame.keeps_coefficients && !frame.rgb_coded);
        assert!(frame.padded_samples >= 24 * 16, "{frame:?}");
        // Cut inside the frame header: neither reads it.
        let cut = &jpeg[..sof.at + 4];
        assert_eq!(header_dimensions(cut, PhotoFormat::Jpeg), None);
        assert_eq!(jpeg_frame(cut), None);
        // Cut after the frame header but before the scan: the size is known,
        // the frame (which needs the first scan) is not.
        let cut = &jpeg[..sof.at + sof.len];
        assert_eq!(header_dimensions(cut, PhotoFormat::Jpeg), Some((24, 16)));
        assert_eq!(jpeg_frame(cut), None);
    }

    #[test]
    fn decompression_bombs_are_refused_from_the_header() {
        let o = PhotoOptions::default();
        let started = std::time::Instant::now();
        // 100,000 × 100,000 RGB would be 30 GB.
        let bomb = png_header_only(100_000, 100_000);
        assert!(matches!(
            decode_photo(&bomb, &o),
            Err(IoError::ImageTooLarge {
                width: 100_000,
                height: 100_000,
                ..
            })
        ));
        // Within the side limit but over the pixel limit: 20,000 × 20,000.
        assert!(matches!(
            decode_photo(&png_header_only(20_000, 20_000), &o),
            Err(IoError::ImageTooLarge { .. })
        ));
        // A real JPEG whose header was edited to claim 60,000 × 60,000.
        let jpeg = jpeg_rgb(16, 16, |_, _| [10, 20, 30]);
        let bomb = jpeg_with_dims(&jpeg, 60_000, 60_000);
        assert!(matches!(
            decode_photo(&bomb, &o),
            Err(IoError::ImageTooLarge { .. })
        ));
        // A configured limit applies too.
        let small = PhotoOptions {
            max_side: 8,
            ..Default::default()
        };
        assert!(matches!(
            decode_photo(&jpeg, &small),
            Err(IoError::ImageTooLarge {
                width: 16,
                height: 16,
                ..
            })
        ));
        assert_eq!(
            header_dimensions(&bomb, PhotoFormat::Jpeg),
            Some((60_000, 60_000))
        );
        assert_eq!(header_dimensions(&jpeg, PhotoFormat::Jpeg), Some((16, 16)));
        assert_eq!(probe_dimensions(&jpeg).unwrap().0, 16);
        // Refused at once: nothing was allocated or decoded.
        assert!(started.elapsed().as_secs_f64() < 1.0);
    }

    fn rgb(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> image::RgbImage {
        image::RgbImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
    }

    /// The left 8 columns bright, the rest dark: where the bright edge ends
    /// up says how the image was turned.
    fn left_edge(w: u32, h: u32) -> image::RgbImage {
        rgb(w, h, |x, _| if x < 8 { [255; 3] } else { [0; 3] })
    }

    fn webp_lossless(img: &image::RgbImage) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut out)
            .encode(
                img.as_raw(),
                img.width(),
                img.height(),
                image::ExtendedColorType::Rgb8,
            )
            .unwrap();
        out
    }

    /// A simple WebP (one VP8/VP8L chunk) rewrapped as an extended one
    /// (VP8X) with an EXIF chunk, as phones write it.
    fn webp_with_exif(simple: &[u8], w: u32, h: u32, tiff: &[u8]) -> Vec<u8> {
        let chunk = |kind: &[u8], data: &[u8]| {
            let mut c = kind.to_vec();
            c.extend_from_slice(&(data.len() as u32).to_le_bytes());
            c.extend_from_slice(data);
            if data.len() % 2 == 1 {
                c.push(0);
            }
            c
        };
        let mut vp8x = vec![0x08, 0, 0, 0]; // flags: EXIF
        vp8x.extend_from_slice(&(w - 1).to_le_bytes()[..3]);
        vp8x.extend_from_slice(&(h - 1).to_le_bytes()[..3]);
        let mut body = b"WEBP".to_vec();
        body.extend(chunk(b"VP8X", &vp8x));
        body.extend_from_slice(&simple[12..]); // the image chunk as it was
        body.extend(chunk(b"EXIF", tiff));
        let mut out = b"RIFF".to_vec();
        out.extend_from_slice(&(body.len() as u32).to_le_bytes());
        out.extend(body);
        out
    }

    /// EXIF with an orientation, a 35 mm focal length of 26 mm (a phone's
    /// main camera) and a GPS fix at 48.5° N, 2.25° E.
    fn phone_exif(orientation: u16) -> Vec<u8> {
        use exif::{Field, In, Tag, Value};
        let mut fields =
            crate::io::gps::tests::gps_fields([(97, 2), (0, 1), (0, 1)], "N", [(9, 4), (0, 1), (0, 1)], "E");
        let f = |tag, value| Field {
            tag,
            ifd_num: In::PRIMARY,
            value,
        };
        fields.push(f(Tag::Orientation, Value::Short(vec![orientation])));
        fields.push(f(Tag::FocalLength, Value::Rational(vec![(57u32, 10u32).into()])));
        fields.push(f(Tag::FocalLengthIn35mmFilm, Value::Short(vec![26])));
        crate::io::gps::tests::exif_with(&fields)
    }

    #[test]
    fn webp_lossless_and_lossy_decode() {
        let img = rgb(40, 30, |x, y| [(x * 6) as u8, (y * 8) as u8, 77]);
        let lossless = webp_lossless(&img);
        let p = decode_photo(&lossless, &no_resize()).unwrap();
        assert_eq!(p.format, PhotoFormat::WebP);
        let q = decode_photo(
            &png(40, 30, image::ExtendedColorType::Rgb8, img.as_raw()),
            &no_resize(),
        )
        .unwrap();
        assert_eq!(p.image, q.image, "lossless WebP is the PNG's pixels");
        assert_eq!(probe_dimensions(&lossless).unwrap(), (40, 30, PhotoFormat::WebP));
        assert_eq!(webp_dimensions(&lossless), Some((40, 30)));

        let lossy = include_bytes!("testdata/lossy-64x48.webp");
        assert_eq!(webp_dimensions(lossy), Some((64, 48)));
        let p = decode_photo(lossy, &no_resize()).unwrap();
        assert_eq!((p.width(), p.height(), p.format), (64, 48, PhotoFormat::WebP));
        assert!(p.image.get(3, 20) > 0.9 && p.image.get(40, 20) < 0.9);
        let (rgb, _) = decode_rgb(lossy, &no_resize()).unwrap();
        // R = 4x, G = 5y, B = 60 away from the bright edge.
        let px = rgb.get_pixel(40, 20);
        assert!(
            (px[0] as i32 - 160).abs() < 16 && (px[1] as i32 - 100).abs() < 16,
            "{px:?}"
        );
    }

    #[test]
    fn webp_exif_orientation_focal_and_gps() {
        let stored = webp_lossless(&left_edge(64, 32));
        let bytes = webp_with_exif(&stored, 64, 32, &phone_exif(6));
        assert_eq!(webp_dimensions(&bytes), Some((64, 32)));
        let p = decode_photo(&bytes, &no_resize()).unwrap();
        assert_eq!((p.exif_orientation, p.width(), p.height()), (6, 32, 64));
        assert!(p.image.get(16, 2) > 0.9 && p.image.get(16, 40) < 0.1);
        let gps = p.gps.unwrap();
        assert_eq!((gps.latitude_deg, gps.longitude_deg), (48.5, 2.25));
        assert_eq!((p.focal_length_mm, p.focal_length_35mm), (Some(5.7), Some(26.0)));
        assert_eq!(p.focal_prior.unwrap().source, FocalSource::Equivalent35mm);
        assert_eq!(p.as_query(None, None).gps, Some(gps));
    }

    #[test]
    fn webp_damage_and_bombs_are_refused() {
        let o = PhotoOptions::default();
        let lossy = include_bytes!("testdata/lossy-64x48.webp");
        let lossless = webp_lossless(&rgb(64, 48, |x, y| [(x * 3) as u8, (y * 2) as u8, 9]));
        for bytes in [&lossy[..], &lossless[..]] {
            for cut in [bytes.len() - 1, bytes.len() / 2, 20, 13] {
                let err = decode_photo(&bytes[..cut], &o).map(|p| p.width());
                assert!(
                    matches!(err, Err(IoError::CorruptImage { .. })),
                    "cut at {cut}: {err:?}"
                );
                assert!(probe_dimensions(&bytes[..cut]).is_err());
            }
        }
        // An extended header claiming a 60,000 × 60,000 canvas.
        let bomb = webp_with_exif(&lossless, 60_000, 60_000, &phone_exif(1));
        let started = std::time::Instant::now();
        assert!(matches!(
            decode_photo(&bomb, &o),
            Err(IoError::ImageTooLarge { width: 60_000, .. })
        ));
        assert!(started.elapsed().as_secs_f64() < 1.0);
    }

    fn heic(img: &image::RgbImage, orientation: u8, exif: Option<Vec<u8>>) -> Vec<u8> {
        crate::io::heif::encode_heif(
            img,
            &crate::io::heif::HeifEncoding {
                orientation,
                exif,
                quality: 95,
                ..Default::default()
            },
        )
        .unwrap()
    }

    #[test]
    fn heic_portrait_is_turned_upright_once() {
        // Stored 64 × 32 landscape, `irot` says turn 90° clockwise, and the
        // EXIF repeats it (as iPhones write): shown 32 wide, 64 high.
        let bytes = heic(&left_edge(64, 32), 6, Some(phone_exif(6)));
        assert_eq!(detect_format(&bytes).unwrap(), PhotoFormat::Heic);
        assert_eq!(probe_dimensions(&bytes).unwrap(), (32, 64, PhotoFormat::Heic));
        let p = decode_photo(&bytes, &no_resize()).unwrap();
        assert_eq!((p.width(), p.height()), (32, 64));
        assert_eq!((p.original_width, p.original_height), (32, 64));
        // The stored bright left edge is now the top, and only once turned.
        assert!(
            p.image.get(16, 2) > 0.85 && p.image.get(16, 40) < 0.15,
            "{}",
            p.image.get(16, 2)
        );
        assert_eq!(p.exif_orientation, 6);
        let gps = p.gps.unwrap();
        assert_eq!((gps.latitude_deg, gps.longitude_deg), (48.5, 2.25));
        assert_eq!(p.focal_length_35mm, Some(26.0));
        let f = p.focal_prior.unwrap();
        assert!((f.focal_px - 26.0 * 32f64.hypot(64.0) / 36f64.hypot(24.0)).abs() < 1e-9);
        // The colour path agrees.
        let (rgb, _) = decode_rgb(&bytes, &no_resize()).unwrap();
        assert_eq!(rgb.dimensions(), (32, 64));
        assert!(rgb.get_pixel(16, 2)[0] > 200 && rgb.get_pixel(16, 40)[0] < 60);
        // Half a turn and a mirror image.
        let p = decode_photo(&heic(&left_edge(64, 32), 3, None), &no_resize()).unwrap();
        assert_eq!((p.width(), p.height()), (64, 32));
        assert!(p.image.get(60, 16) > 0.85 && p.image.get(3, 16) < 0.15);
        let p = decode_photo(&heic(&left_edge(64, 32), 2, None), &no_resize()).unwrap();
        assert!(p.image.get(60, 16) > 0.85 && p.image.get(3, 16) < 0.15);
        // No orientation: as stored, and no GPS without EXIF.
        let p = decode_photo(&heic(&left_edge(64, 32), 1, None), &no_resize()).unwrap();
        assert_eq!((p.width(), p.height(), p.exif_orientation), (64, 32, 1));
        assert!(p.image.get(3, 16) > 0.85 && p.gps.is_none() && p.gps_ignored.is_none());
    }

    #[test]
    fn heic_damage_and_bombs_are_refused() {
        let o = PhotoOptions::default();
        let bytes = heic(&rgb(64, 48, |x, y| [(x * 4) as u8, (y * 5) as u8, 60]), 1, None);
        assert!(decode_photo(&bytes, &o).is_ok());
        for cut in [bytes.len() - 1, bytes.len() - 40, bytes.len() / 2, 40, 12] {
            let err = decode_photo(&bytes[..cut], &o).map(|p| p.width());
            assert!(
                matches!(err, Err(IoError::CorruptImage { .. })),
                "cut at {cut}: {err:?}"
            );
        }
        // A configured limit, and a header (ispe) edited to claim 60,000 × 60,000.
        let small = PhotoOptions {
            max_side: 32,
            ..Default::default()
        };
        assert!(matches!(
            decode_photo(&bytes, &small),
            Err(IoError::ImageTooLarge {
                width: 64,
                height: 48,
                ..
            })
        ));
        let claiming = |w: u32, h: u32| crate::io::heif::with_claimed_size(&bytes, w, h);
        let started = std::time::Instant::now();
        // Over our side limit, and over our pixel limit: refused by us.
        for (w, h) in [(30_001, 100), (20_000, 20_000)] {
            let err = decode_photo(&claiming(w, h), &o).map(|p| p.width());
            assert!(
                matches!(err, Err(IoError::ImageTooLarge { width, height, .. }) if (width, height) == (w, h)),
                "{err:?}"
            );
            assert!(decode_rgb(&claiming(w, h), &o).is_err());
        }
        // Past libheif's own limit (32,768 a side): refused while parsing.
        let err = decode_photo(&claiming(60_000, 60_000), &o).map(|p| p.width());
        assert!(
            matches!(err, Err(IoError::CorruptImage { ref reason }) if reason.contains("limit")),
            "{err:?}"
        );
        assert!(started.elapsed().as_secs_f64() < 1.0);
        // An MP4 is not a photo, an ftyp with nothing after it is damaged.
        let mut mp4 = b"\0\0\0\x14ftypisom\0\0\0\0mp41".to_vec();
        mp4.extend_from_slice(&[0; 16]);
        assert!(decode_photo(&mp4, &o).is_err());
        let err = decode_photo(b"\0\0\0\x14ftypheic\0\0\0\0mif1", &o).map(|p| p.width());
        assert!(matches!(err, Err(IoError::CorruptImage { .. })), "{err:?}");
    }

    #[test]
    fn encode_png_round_trips_rgb() {
        let img = image::RgbImage::from_fn(37, 21, |x, y| {
            image::Rgb([x as u8 * 7, y as u8 * 11, (x * y) as u8])
        });
        let bytes = encode_png(&img).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let back = image::load_from_memory_with_format(&bytes, ImageFormat::Png)
            .unwrap()
            .to_rgb8();
        assert_eq!(back, img);
        assert!(matches!(
            encode_png(&image::RgbImage::new(0, 3)),
            Err(IoError::EncodeImage { .. })
        ));
    }
}
