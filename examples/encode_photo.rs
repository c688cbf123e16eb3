//! Writes a photo (any format we read) again as HEIC (libheif's x265
//! encoder) and as lossless WebP (the image crate), for `bench/intake`:
//! the same pixels in the formats phones send.
//!
//! `cargo run --example encode_photo -- PHOTO OUT_STEM [HEIC_QUALITY]`
//! writes OUT_STEM.heic and OUT_STEM.webp.

use anyhow::{Context, Result};
use gail::io::heif::{HeifEncoding, encode_heif};
use gail::io::image::{PhotoOptions, load_rgb};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() >= 3,
        "usage: encode_photo PHOTO OUT_STEM [HEIC_QUALITY]"
    );
    let quality: u8 = args.get(3).map(|q| q.parse()).transpose()?.unwrap_or(90);
    let options = PhotoOptions {
        max_working_side: None,
        ..Default::default()
    };
    let (rgb, _) = load_rgb(args[1].as_ref(), &options).with_context(|| args[1].clone())?;
    let heic = encode_heif(
        &rgb,
        &HeifEncoding {
            quality,
            ..Default::default()
        },
    )?;
    std::fs::write(format!("{}.heic", args[2]), heic)?;
    let mut webp = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut webp).encode(
        rgb.as_raw(),
        rgb.width(),
        rgb.height(),
        image::ExtendedColorType::Rgb8,
    )?;
    std::fs::write(format!("{}.webp", args[2]), webp)?;
    Ok(())
}
