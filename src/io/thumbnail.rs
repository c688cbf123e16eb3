//! Small colour previews of photos (the web page's location thumbnails).

use std::io::Cursor;
use std::path::Path;

use image::ImageReader;
use image::codecs::jpeg::JpegEncoder;

use crate::io::IoError;

/// Largest input decoded for a preview (pixels), so a bogus header cannot make
/// the server allocate gigabytes: well above any camera's photo.
const MAX_PIXELS: u64 = 200_000_000;

/// The photo at `path` (JPEG or PNG) downscaled to fit in `max_side`×`max_side`
/// (never enlarged), upright (EXIF orientation applied), as a JPEG of quality 80.
pub fn thumbnail_jpeg(path: &Path, max_side: u32) -> Result<Vec<u8>, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    let corrupt = |e: image::ImageError| IoError::invalid(path, format!("cannot decode the photo: {e}"));
    let mut reader = ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| IoError::file(path, e))?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(MAX_PIXELS * 4);
    reader.limits(limits);
    let mut img = reader.decode().map_err(corrupt)?;
    // Upright, as the photo is shown everywhere else.
    if let Some(o) = crate::io::image::exif_orientation(&bytes) {
        img.apply_orientation(o);
    }
    let side = max_side.max(1);
    let small = if img.width() > side || img.height() > side {
        img.thumbnail(side, side)
    } else {
        img
    };
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, 80)
        .encode_image(&small.to_rgb8())
        .map_err(corrupt)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downscales_keeping_the_aspect_and_never_enlarges() {
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.png");
        image::RgbImage::from_fn(400, 200, |x, y| {
            image::Rgb([(x % 256) as u8, (y % 256) as u8, 90])
        })
        .save(&big)
        .unwrap();
        let jpeg = thumbnail_jpeg(&big, 100).unwrap();
        let t = image::load_from_memory(&jpeg).unwrap();
        assert_eq!((t.width(), t.height()), (100, 50));
        assert_eq!(&jpeg[..2], &[0xff, 0xd8]);

        let small = dir.path().join("small.png");
        image::RgbImage::new(40, 30).save(&small).unwrap();
        let t = image::load_from_memory(&thumbnail_jpeg(&small, 100).unwrap()).unwrap();
        assert_eq!((t.width(), t.height()), (40, 30));

        let junk = dir.path().join("junk.jpg");
        std::fs::write(&junk, b"not an image").unwrap();
        assert!(thumbnail_jpeg(&junk, 100).is_err());
        assert!(matches!(
            thumbnail_jpeg(&dir.path().join("missing.jpg"), 100),
            Err(IoError::File { .. })
        ));
    }
}
