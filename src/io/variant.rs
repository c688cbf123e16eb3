//! `gail eval --variant`: a photo file turned into what a camera or a
//! phone would have sent ([`crate::engine::variant`] transforms the pixels
//! and the true camera; this module decodes and encodes). The output is a
//! JPEG (quality 95 unless a `jpeg:Q` variant says otherwise) without the
//! input's EXIF, except the orientation tag a `portrait` variant writes.

use image::codecs::jpeg::JpegEncoder;
use image::{ExtendedColorType, ImageEncoder, RgbImage};

use crate::engine::geometry::Camera;
use crate::engine::variant::{PhotoVariant, crop, distort, downscale, portrait_storage};
use crate::io::error::IoError;
use crate::io::image::{PhotoOptions, decode_rgb};

/// The photo `bytes` of `camera` (a camera of the photo's upright size, or
/// of a size it was downscaled from) through `variants` in order: the
/// encoded photo and its true camera.
pub fn apply_variants(
    bytes: &[u8],
    camera: &Camera,
    variants: &[PhotoVariant],
) -> Result<(Vec<u8>, Camera), IoError> {
    // The photo whole, at its own size: a local file of the evaluation, not an upload.
    let full = PhotoOptions {
        max_working_side: None,
        max_decode_bytes: u64::MAX,
        ..PhotoOptions::default()
    };
    let (mut image, _) = decode_rgb(bytes, &full)?;
    let mut camera = *camera;
    let mut quality = 95;
    let mut portrait = false;
    for v in variants {
        match *v {
            PhotoVariant::Distort { k1 } => (image, camera) = distort(&image, &camera, k1),
            PhotoVariant::Crop { share } => (image, camera) = crop(&image, &camera, share),
            PhotoVariant::Small { longer_side } => (image, camera) = downscale(&image, &camera, longer_side),
            PhotoVariant::Portrait => portrait = true,
            PhotoVariant::Jpeg { quality: q } => quality = q,
        }
    }
    let stored = if portrait { portrait_storage(&image) } else { image };
    let jpeg = encode_jpeg(&stored, quality)?;
    Ok((
        if portrait {
            with_orientation(&jpeg, 6)
        } else {
            jpeg
        },
        camera,
    ))
}

fn encode_jpeg(image: &RgbImage, quality: u8) -> Result<Vec<u8>, IoError> {
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, quality)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            ExtendedColorType::Rgb8,
        )
        .map_err(|e| IoError::CorruptImage {
            reason: format!("encoding the variant as JPEG: {e}"),
        })?;
    Ok(out)
}

/// `jpeg` with an APP1 Exif segment holding only the orientation tag,
/// right after the SOI marker (little-endian TIFF, one IFD, one entry).
fn with_orientation(jpeg: &[u8], orientation: u16) -> Vec<u8> {
    let mut tiff = b"II*\0".to_vec();
    tiff.extend_from_slice(&8u32.to_le_bytes()); // IFD0 offset
    tiff.extend_from_slice(&1u16.to_le_bytes()); // one entry
    tiff.extend_from_slice(&0x0112u16.to_le_bytes()); // Orientation
    tiff.extend_from_slice(&3u16.to_le_bytes()); // SHORT
    tiff.extend_from_slice(&1u32.to_le_bytes()); // count
    tiff.extend_from_slice(&orientation.to_le_bytes());
    tiff.extend_from_slice(&[0, 0]);
    tiff.extend_from_slice(&0u32.to_le_bytes()); // no next IFD
    let mut segment = b"Exif\0\0".to_vec();
    segment.extend_from_slice(&tiff);
    let mut out = jpeg[..2].to_vec();
    out.extend_from_slice(&[0xFF, 0xE1]);
    out.extend_from_slice(&((segment.len() + 2) as u16).to_be_bytes());
    out.extend_from_slice(&segment);
    out.extend_from_slice(&jpeg[2..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use crate::io::image::decode_photo;
    use nalgebra::{Point3, Vector3};

    fn photo() -> (Vec<u8>, Camera) {
        let image = RgbImage::from_fn(300, 200, |x, y| {
            image::Rgb([(x % 256) as u8, (y % 256) as u8, 90])
        });
        let k = Intrinsics::centred(300, 200, 280.0);
        let cam = Camera::look_at(k, Point3::new(0.0, -5.0, 0.0), Point3::origin(), Vector3::z());
        (encode_jpeg(&image, 95).unwrap(), cam)
    }

    #[test]
    fn a_portrait_variant_reads_back_upright_with_its_orientation_tag() {
        let (bytes, cam) = photo();
        let (out, vcam) = apply_variants(&bytes, &cam, &[PhotoVariant::Portrait]).unwrap();
        assert_eq!(vcam, cam);
        let options = PhotoOptions {
            max_working_side: None,
            ..PhotoOptions::default()
        };
        let decoded = decode_photo(&out, &options).unwrap();
        assert_eq!(decoded.exif_orientation, 6);
        assert_eq!((decoded.original_width, decoded.original_height), (300, 200));
    }

    #[test]
    fn variants_compose_in_order_and_the_camera_follows() {
        let (bytes, cam) = photo();
        let variants: Vec<PhotoVariant> = ["crop:0.5", "distort:-0.1", "small:100", "jpeg:40"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let (out, vcam) = apply_variants(&bytes, &cam, &variants).unwrap();
        assert_eq!((vcam.intrinsics.width, vcam.intrinsics.height), (100, 67));
        assert_eq!(vcam.intrinsics.distortion.k1, -0.1);
        let decoded = decode_photo(&out, &PhotoOptions::default()).unwrap();
        assert_eq!((decoded.original_width, decoded.original_height), (100, 67));
        assert!(apply_variants(b"not a photo", &cam, &variants).is_err());
    }
}
