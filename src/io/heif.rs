//! HEIF still images (HEIC from phones, and AVIF, which is HEIF with AV1)
//! through the system libheif (Debian's `libheif1`; built against
//! `libheif-dev` ≥ 1.14).
//!
//! Only the primary image is read. Its `irot`/`imir` properties are applied
//! by libheif while decoding: in HEIF they are part of the image's geometry,
//! and the EXIF Orientation tag that phones also write describes the same
//! turn, so it must not be applied a second time (see `io::image`).
//!
//! The size check comes first, as for JPEG and PNG: the file's top-level
//! boxes are walked (a file cut short is refused here, before libheif sees
//! it), then libheif parses the metadata boxes only and reports the primary
//! image's size; the caller refuses an oversized image before
//! [`decode_primary`] allocates any pixel.

use std::sync::OnceLock;

use image::DynamicImage;
use libheif_rs::{
    Chroma, ColorSpace, HeifContext, HeifError, HeifErrorCode, ImageHandle, LibHeif, RgbChroma,
};

use super::error::IoError;

/// Which kind of HEIF a file says it is (its `ftyp` brands).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeifBrand {
    /// HEVC-coded (`heic`, `heix`, `heim`, `heis`, `hevc`, `hevx`…): phones' HEIC.
    Heic,
    /// AV1-coded (`avif`, `avis`).
    Avif,
    /// Another HEIF (only the structural brands `mif1`/`msf1`).
    Heif,
}

const HEVC_BRANDS: [&[u8; 4]; 8] = [
    b"heic", b"heix", b"heim", b"heis", b"hevc", b"hevx", b"hevm", b"hevs",
];
const AVIF_BRANDS: [&[u8; 4]; 2] = [b"avif", b"avis"];
const HEIF_BRANDS: [&[u8; 4]; 2] = [b"mif1", b"msf1"];

/// The HEIF brand of `bytes` from its leading `ftyp` box; `None` when the
/// bytes are not HEIF (another ISO base media file, such as an MP4, included).
pub fn sniff(bytes: &[u8]) -> Option<HeifBrand> {
    if bytes.get(4..8)? != b"ftyp" {
        return None;
    }
    let size = u32::from_be_bytes(bytes.get(0..4)?.try_into().ok()?) as usize;
    let ftyp = bytes.get(8..size.clamp(16, bytes.len().max(16)).min(bytes.len()))?;
    // The major brand, then (after the minor version) the compatible brands.
    let brands: Vec<&[u8]> = std::iter::once(ftyp.get(0..4)?)
        .chain(ftyp.get(8..).unwrap_or_default().chunks_exact(4))
        .collect();
    let any = |set: &[&[u8; 4]]| brands.iter().any(|b| set.iter().any(|s| &s[..] == *b));
    if any(&HEVC_BRANDS) {
        Some(HeifBrand::Heic)
    } else if any(&AVIF_BRANDS) {
        Some(HeifBrand::Avif)
    } else if any(&HEIF_BRANDS) {
        Some(HeifBrand::Heif)
    } else {
        None
    }
}

/// Walks the file's top-level boxes: each must fit in the file, and the last
/// must end at its end. A HEIF cut short loses the end of its `mdat` (the
/// coded image), which only this walk notices before decoding.
pub fn check_boxes(bytes: &[u8]) -> Result<(), IoError> {
    let corrupt = |reason: String| IoError::CorruptImage {
        reason: format!("HEIF: {reason}"),
    };
    let mut at = 0usize;
    let mut seen_meta = false;
    while at < bytes.len() {
        let head = bytes
            .get(at..at + 8)
            .ok_or_else(|| corrupt(format!("truncated box header at byte {at}")))?;
        let kind = &head[4..8];
        let size32 = u32::from_be_bytes(head[0..4].try_into().expect("4 bytes")) as u64;
        let size = match size32 {
            // Runs to the end of the file.
            0 => (bytes.len() - at) as u64,
            1 => {
                let large = bytes
                    .get(at + 8..at + 16)
                    .ok_or_else(|| corrupt(format!("truncated box header at byte {at}")))?;
                u64::from_be_bytes(large.try_into().expect("8 bytes"))
            }
            s => s,
        };
        let header_len = if size32 == 1 { 16 } else { 8 };
        if size < header_len {
            return Err(corrupt(format!(
                "box {:?} at byte {at} claims {size} bytes",
                String::from_utf8_lossy(kind)
            )));
        }
        let end = (at as u64).saturating_add(size);
        if end > bytes.len() as u64 {
            return Err(corrupt(format!(
                "truncated: box {:?} at byte {at} needs {size} bytes, the file ends {} bytes in",
                String::from_utf8_lossy(kind),
                bytes.len() - at
            )));
        }
        seen_meta |= kind == b"meta";
        at = end as usize;
    }
    if !seen_meta {
        return Err(corrupt("no meta box (not a HEIF still image)".into()));
    }
    Ok(())
}

/// One libheif initialisation for the process (it is reference counted and
/// never undone here: the plugins stay loaded).
fn libheif() -> &'static LibHeif {
    static LIB: OnceLock<LibHeif> = OnceLock::new();
    LIB.get_or_init(LibHeif::new)
}

fn heif_error(e: HeifError) -> IoError {
    match e.code {
        // No decoder for the coding (e.g. AV1 without the dav1d/aom plugin).
        HeifErrorCode::UnsupportedFeature | HeifErrorCode::UnsupportedFileType => {
            IoError::UnsupportedImageFormat {
                format: format!("HEIF: {}", e.message),
            }
        }
        _ => IoError::CorruptImage {
            reason: format!("HEIF: {} ({:?}, {:?})", e.message, e.code, e.sub_code),
        },
    }
}

/// A parsed HEIF file: the metadata boxes read, no pixel decoded. It borrows
/// the bytes it was read from (libheif reads them in place).
pub struct HeifFile<'a> {
    // Field order: the handle is released before its context.
    primary: ImageHandle,
    _context: HeifContext,
    _bytes: std::marker::PhantomData<&'a [u8]>,
}

impl<'a> HeifFile<'a> {
    /// Checks the boxes and parses the metadata; the primary image's size is
    /// then known, its pixels are not decoded.
    pub fn read(bytes: &'a [u8]) -> Result<Self, IoError> {
        check_boxes(bytes)?;
        let _ = libheif();
        // `read_from_bytes` reads in place (without a copy): `bytes` outlives
        // the context through this struct's lifetime.
        let context = HeifContext::read_from_bytes(bytes).map_err(heif_error)?;
        let primary = context.primary_image_handle().map_err(heif_error)?;
        Ok(Self {
            primary,
            _context: context,
            _bytes: std::marker::PhantomData,
        })
    }

    /// Width and height of the primary image as it is shown (after `irot`
    /// and any clean-aperture crop).
    pub fn dimensions(&self) -> (u32, u32) {
        (self.primary.width(), self.primary.height())
    }

    /// Width and height of the primary image as coded (its `ispe`, before
    /// the crop): what the decoder allocates.
    pub fn coded_dimensions(&self) -> (u32, u32) {
        let side = |v: i32| u32::try_from(v).unwrap_or(0);
        (side(self.primary.ispe_width()), side(self.primary.ispe_height()))
    }

    /// The primary image's EXIF block (TIFF header first), if it has one.
    /// HEIF stores a 4-byte offset to the TIFF header before it.
    pub fn exif(&self) -> Option<Vec<u8>> {
        let mut ids = [0; 4];
        let n = self.primary.metadata_block_ids(&mut ids, b"Exif");
        let block = ids[..n].iter().find_map(|&id| self.primary.metadata(id).ok())?;
        let offset = u32::from_be_bytes(block.get(0..4)?.try_into().ok()?) as usize;
        block.get(4usize.checked_add(offset)?..).map(<[u8]>::to_vec)
    }

    /// Decodes the primary image's luma (its Y plane, as coded), upright:
    /// the grey image without libheif's conversion to RGB and ours back to
    /// grey (a third of the decoding time of a 12 MP photo). Limited-range
    /// samples (`nclx` full_range_flag 0) are stretched to the full range.
    /// `None` when the coded image has no Y plane (RGB-coded HEIF).
    pub fn decode_luma(&self) -> Result<Option<DynamicImage>, IoError> {
        let (w, h) = self.dimensions();
        // 4:2:0, what phones write: libheif then hands over the decoder's
        // planes as they are (another chroma is converted to it first).
        let decoded = libheif()
            .decode(&self.primary, ColorSpace::YCbCr(Chroma::C420), None)
            .map_err(heif_error)?;
        let planes = decoded.planes();
        let Some(y) = planes.y else {
            return Ok(None);
        };
        if (y.width, y.height) != (w, h) {
            return Err(IoError::CorruptImage {
                reason: format!(
                    "HEIF: the header claims {w}×{h} pixels, the coded image is {}×{}",
                    y.width, y.height
                ),
            });
        }
        let bits = y.bits_per_pixel as u32;
        if !(8..=16).contains(&bits) {
            return Ok(None);
        }
        let full_range = self
            .primary
            .color_profile_nclx()
            .is_none_or(|p| p.full_range_flag() != 0);
        let (lo, span) = if full_range {
            (0.0f32, ((1u32 << bits) - 1) as f32)
        } else {
            let unit = (1u32 << (bits - 8)) as f32;
            (16.0 * unit, 219.0 * unit)
        };
        let (wu, hu) = (w as usize, h as usize);
        let short = || IoError::CorruptImage {
            reason: "HEIF: the decoded plane is shorter than its size".into(),
        };
        let wide = y.storage_bits_per_pixel > 8;
        let row_bytes = wu * if wide { 2 } else { 1 };
        let row_of = |i: usize| {
            y.data
                .get(i * y.stride..i * y.stride + row_bytes)
                .ok_or_else(short)
        };
        if !wide && full_range {
            // 8-bit full range: the samples are the grey values.
            let mut data = Vec::with_capacity(wu * hu);
            for i in 0..hu {
                data.extend_from_slice(row_of(i)?);
            }
            let buf = image::GrayImage::from_raw(w, h, data).ok_or_else(short)?;
            return Ok(Some(DynamicImage::ImageLuma8(buf)));
        }
        let mut data = Vec::with_capacity(wu * hu);
        for i in 0..hu {
            let row = row_of(i)?;
            let sample = |j: usize| -> f32 {
                if wide {
                    u16::from_le_bytes([row[2 * j], row[2 * j + 1]]) as f32
                } else {
                    row[j] as f32
                }
            };
            data.extend(
                (0..wu).map(|j| (((sample(j) - lo) / span).clamp(0.0, 1.0) * 65535.0).round() as u16),
            );
        }
        let buf = image::ImageBuffer::from_raw(w, h, data).ok_or_else(short)?;
        Ok(Some(DynamicImage::ImageLuma16(buf)))
    }

    /// Whether the primary image has more than 8 bits a sample.
    pub fn is_deep(&self) -> bool {
        self.primary.luma_bits_per_pixel() > 8
    }

    /// Decodes the primary image to RGB (8 or 16 bits a sample), upright
    /// (`irot`/`imir` applied). The caller has checked [`Self::dimensions`].
    pub fn decode_primary(&self) -> Result<DynamicImage, IoError> {
        let (w, h) = self.dimensions();
        let deep = self.primary.luma_bits_per_pixel() > 8;
        let chroma = if deep { RgbChroma::HdrRgbLe } else { RgbChroma::Rgb };
        let decoded = libheif()
            .decode(&self.primary, ColorSpace::Rgb(chroma), None)
            .map_err(heif_error)?;
        let planes = decoded.planes();
        let plane = planes.interleaved.ok_or_else(|| IoError::CorruptImage {
            reason: "HEIF: the decoder returned no RGB plane".into(),
        })?;
        // The coded stream could disagree with the size the header claimed
        // (and was checked against the limits): refuse rather than trust it.
        if (plane.width, plane.height) != (w, h) {
            return Err(IoError::CorruptImage {
                reason: format!(
                    "HEIF: the header claims {w}×{h} pixels, the coded image is {}×{}",
                    plane.width, plane.height
                ),
            });
        }
        let (wu, hu) = (w as usize, h as usize);
        let row_bytes = wu * 3 * if deep { 2 } else { 1 };
        let rows = (0..hu).map(|y| plane.data.get(y * plane.stride..y * plane.stride + row_bytes));
        let short = || IoError::CorruptImage {
            reason: "HEIF: the decoded plane is shorter than its size".into(),
        };
        if deep {
            // Samples of `bits` bits in 16-bit little-endian words: widen to 16 bits.
            let bits = plane.bits_per_pixel.clamp(9, 16) as u32;
            let max = ((1u32 << bits) - 1) as f32;
            let mut data = Vec::with_capacity(wu * hu * 3);
            for row in rows {
                let row = row.ok_or_else(short)?;
                data.extend(row.chunks_exact(2).map(|s| {
                    let v = u16::from_le_bytes([s[0], s[1]]) as f32;
                    ((v / max).min(1.0) * 65535.0).round() as u16
                }));
            }
            let buf = image::ImageBuffer::from_raw(w, h, data).ok_or_else(short)?;
            Ok(DynamicImage::ImageRgb16(buf))
        } else {
            let mut data = Vec::with_capacity(wu * hu * 3);
            for row in rows {
                data.extend_from_slice(row.ok_or_else(short)?);
            }
            let buf = image::RgbImage::from_raw(w, h, data).ok_or_else(short)?;
            Ok(DynamicImage::ImageRgb8(buf))
        }
    }
}

/// How [`encode_heif`] writes a file.
#[derive(Clone, Debug)]
pub struct HeifEncoding {
    /// HEVC (HEIC, the phones' format) or AV1 (AVIF).
    pub codec: HeifBrand,
    /// Lossy quality, 0–100.
    pub quality: u8,
    /// The EXIF orientation (1–8) the file's `irot`/`imir` should express:
    /// the pixels given are stored as they are, and a reader turns them by it.
    pub orientation: u8,
    /// An EXIF block (TIFF header first) to attach to the image.
    pub exif: Option<Vec<u8>>,
    /// x265's speed preset ("ultrafast"… "placebo"); `None`: libheif's default.
    pub preset: Option<String>,
}

impl Default for HeifEncoding {
    fn default() -> Self {
        Self {
            codec: HeifBrand::Heic,
            quality: 90,
            orientation: 1,
            exif: None,
            preset: None,
        }
    }
}

/// A copy of the HEIF file `bytes` with every `ispe` (image spatial
/// extent) box edited to claim `width × height`, for tests of the size
/// checks: libheif writes one for the coded image and, when it crops to an
/// odd size, one more.
pub fn with_claimed_size(bytes: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut edited = bytes.to_vec();
    let spots: Vec<usize> = edited
        .windows(4)
        .enumerate()
        .filter(|(_, b)| *b == b"ispe")
        .map(|(i, _)| i)
        .collect();
    let len = edited.len();
    for at in spots.into_iter().filter(|at| at + 16 <= len) {
        edited[at + 8..at + 12].copy_from_slice(&width.to_be_bytes());
        edited[at + 12..at + 16].copy_from_slice(&height.to_be_bytes());
    }
    edited
}

/// Encodes an RGB image as a HEIF file (HEIC or AVIF), for test fixtures and
/// benchmarks: the service only reads HEIF.
///
/// Written against libheif's C API directly: libheif-rs 0.19 frees the
/// encoding options (which carry the orientation) before libheif reads them.
pub fn encode_heif(image: &image::RgbImage, options: &HeifEncoding) -> Result<Vec<u8>, IoError> {
    use libheif_sys as lh;
    use std::ffi::CString;
    let fail = |what: &str, e: lh::heif_error| -> IoError {
        let message = if e.message.is_null() {
            String::new()
        } else {
            // SAFETY: libheif's messages are static NUL-terminated strings.
            unsafe { std::ffi::CStr::from_ptr(e.message) }
                .to_string_lossy()
                .into_owned()
        };
        IoError::EncodeImage {
            reason: format!("HEIF {what}: {message} (code {})", e.code),
        }
    };
    let ok = |e: &lh::heif_error| e.code == lh::heif_error_code_heif_error_Ok;
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 || w > 16_384 || h > 16_384 {
        return Err(IoError::EncodeImage {
            reason: format!("HEIF: cannot encode {w}×{h} pixels"),
        });
    }
    let format = match options.codec {
        HeifBrand::Avif => lh::heif_compression_format_heif_compression_AV1,
        _ => lh::heif_compression_format_heif_compression_HEVC,
    };
    let _ = libheif();
    let dir = tempfile_dir()?;
    let path = dir.join("out.heif");
    let c_path = CString::new(path.to_string_lossy().as_bytes()).expect("no NUL in a temp path");
    // SAFETY: every pointer below comes from libheif, is checked for errors
    // before use, and is released exactly once on every path (the guards).
    unsafe {
        struct Guard<T>(*mut T, unsafe extern "C" fn(*mut T));
        impl<T> Drop for Guard<T> {
            fn drop(&mut self) {
                if !self.0.is_null() {
                    unsafe { (self.1)(self.0) }
                }
            }
        }
        unsafe extern "C" fn release_image(p: *mut lh::heif_image) {
            unsafe { lh::heif_image_release(p) }
        }
        unsafe extern "C" fn release_handle(p: *mut lh::heif_image_handle) {
            unsafe { lh::heif_image_handle_release(p) }
        }
        let ctx = Guard(lh::heif_context_alloc(), lh::heif_context_free);
        if ctx.0.is_null() {
            return Err(IoError::EncodeImage {
                reason: "HEIF: cannot allocate a context".into(),
            });
        }
        let mut img: *mut lh::heif_image = std::ptr::null_mut();
        let e = lh::heif_image_create(
            w as i32,
            h as i32,
            lh::heif_colorspace_heif_colorspace_RGB,
            lh::heif_chroma_heif_chroma_interleaved_RGB,
            &mut img,
        );
        let img = Guard(img, release_image);
        if !ok(&e) {
            return Err(fail("image", e));
        }
        let e = lh::heif_image_add_plane(
            img.0,
            lh::heif_channel_heif_channel_interleaved,
            w as i32,
            h as i32,
            8,
        );
        if !ok(&e) {
            return Err(fail("plane", e));
        }
        let mut stride: i32 = 0;
        let plane = lh::heif_image_get_plane(img.0, lh::heif_channel_heif_channel_interleaved, &mut stride);
        if plane.is_null() || (stride as usize) < w as usize * 3 {
            return Err(IoError::EncodeImage {
                reason: "HEIF: no plane to write to".into(),
            });
        }
        for (y, row) in image.as_raw().chunks_exact(w as usize * 3).enumerate() {
            std::ptr::copy_nonoverlapping(row.as_ptr(), plane.add(y * stride as usize), row.len());
        }
        let mut encoder: *mut lh::heif_encoder = std::ptr::null_mut();
        let e = lh::heif_context_get_encoder_for_format(ctx.0, format, &mut encoder);
        let encoder = Guard(encoder, lh::heif_encoder_release);
        if !ok(&e) {
            return Err(fail("encoder", e));
        }
        let e = lh::heif_encoder_set_lossy_quality(encoder.0, options.quality.min(100) as i32);
        if !ok(&e) {
            return Err(fail("quality", e));
        }
        if let Some(preset) = &options.preset {
            let name = CString::new("preset").expect("no NUL");
            let value = CString::new(preset.as_str()).map_err(|_| IoError::EncodeImage {
                reason: "HEIF: bad preset".into(),
            })?;
            let e = lh::heif_encoder_set_parameter_string(encoder.0, name.as_ptr(), value.as_ptr());
            if !ok(&e) {
                return Err(fail("preset", e));
            }
        }
        let opts = Guard(lh::heif_encoding_options_alloc(), lh::heif_encoding_options_free);
        if opts.0.is_null() {
            return Err(IoError::EncodeImage {
                reason: "HEIF: cannot allocate encoding options".into(),
            });
        }
        // The orientation values of libheif are EXIF's.
        (*opts.0).image_orientation = options.orientation.clamp(1, 8) as lh::heif_orientation;
        let mut handle: *mut lh::heif_image_handle = std::ptr::null_mut();
        let e = lh::heif_context_encode_image(ctx.0, img.0, encoder.0, opts.0, &mut handle);
        let handle = Guard(handle, release_handle);
        if !ok(&e) {
            return Err(fail("encode", e));
        }
        if let Some(exif) = &options.exif {
            let e =
                lh::heif_context_add_exif_metadata(ctx.0, handle.0, exif.as_ptr().cast(), exif.len() as i32);
            if !ok(&e) {
                return Err(fail("EXIF", e));
            }
        }
        let e = lh::heif_context_write_to_file(ctx.0, c_path.as_ptr());
        if !ok(&e) {
            return Err(fail("write", e));
        }
    }
    let bytes = std::fs::read(&path).map_err(|e| IoError::file(&path, e));
    let _ = std::fs::remove_dir_all(&dir);
    bytes
}

/// A fresh private directory under the system's temporary directory.
fn tempfile_dir() -> Result<std::path::PathBuf, IoError> {
    let dir = std::env::temp_dir().join(format!(
        "gail-heif-{}-{}",
        std::process::id(),
        rand::random::<u64>()
    ));
    std::fs::create_dir(&dir).map_err(|e| IoError::file(&dir, e))?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brands_are_sniffed_from_ftyp() {
        let ftyp = |major: &[u8; 4], compat: &[&[u8; 4]]| {
            let mut b = ((16 + 4 * compat.len()) as u32).to_be_bytes().to_vec();
            b.extend_from_slice(b"ftyp");
            b.extend_from_slice(major);
            b.extend_from_slice(&[0; 4]);
            for c in compat {
                b.extend_from_slice(*c);
            }
            b
        };
        assert_eq!(sniff(&ftyp(b"heic", &[b"mif1", b"heic"])), Some(HeifBrand::Heic));
        assert_eq!(sniff(&ftyp(b"mif1", &[b"heic"])), Some(HeifBrand::Heic));
        assert_eq!(sniff(&ftyp(b"avif", &[b"mif1"])), Some(HeifBrand::Avif));
        assert_eq!(sniff(&ftyp(b"mif1", &[b"mif1"])), Some(HeifBrand::Heif));
        assert_eq!(sniff(&ftyp(b"isom", &[b"mp41"])), None);
        assert_eq!(sniff(b"\0\0\0\x08ftyp"), None);
        assert_eq!(sniff(b""), None);
        // A size that runs past the end reads what there is.
        let mut big = ftyp(b"heic", &[]);
        big[3] = 200;
        assert_eq!(sniff(&big), Some(HeifBrand::Heic));
    }

    #[test]
    fn box_walk_catches_truncation() {
        let heic = encode_heif(
            &image::RgbImage::from_fn(64, 48, |x, y| image::Rgb([(x * 4) as u8, (y * 5) as u8, 90])),
            &HeifEncoding::default(),
        )
        .unwrap();
        assert_eq!(sniff(&heic), Some(HeifBrand::Heic));
        check_boxes(&heic).unwrap();
        for cut in [heic.len() - 1, heic.len() / 2, 30, 7] {
            assert!(
                matches!(check_boxes(&heic[..cut]), Err(IoError::CorruptImage { .. })),
                "cut at {cut}"
            );
        }
        let file = HeifFile::read(&heic).unwrap();
        assert_eq!(file.dimensions(), (64, 48));
        // The grey path takes the luma plane as decoded (no RGB round trip).
        let luma = file.decode_luma().unwrap().expect("a Y plane").to_luma8();
        assert_eq!(luma.dimensions(), (64, 48));
        let img = file.decode_primary().unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (64, 48));
        // Lossy, but close: the blue channel is flat 90.
        assert!((img.get_pixel(30, 20)[2] as i32 - 90).abs() < 8);
    }
}
