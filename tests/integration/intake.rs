//! Photo intake as phones send it (issue 23): HEIC and WebP beside JPEG and
//! PNG over HTTP (accepted, or refused with the right problem document when
//! truncated, oversized or mislabelled) and through `gail localize` (a clear
//! error per unreadable photo). The fixtures are made here: HEIC by libheif's
//! encoder (`io::heif::encode_heif`), WebP by the image crate's.

use gail::io::heif::{HeifEncoding, encode_heif, with_claimed_size};
use serde_json::Value;

use crate::both_backends;
use crate::service::support::*;

fn pattern(w: u32, h: u32) -> image::RgbImage {
    image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 4) as u8, (y * 5) as u8, 90]))
}

fn heic(w: u32, h: u32) -> Vec<u8> {
    encode_heif(&pattern(w, h), &HeifEncoding::default()).unwrap()
}

fn webp(w: u32, h: u32) -> Vec<u8> {
    let img = pattern(w, h);
    let mut out = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut out)
        .encode(img.as_raw(), w, h, image::ExtendedColorType::Rgb8)
        .unwrap();
    out
}

/// The HEIC with every `ispe` (image size) box edited to claim `w × h`.
fn heic_claiming(w: u32, h: u32) -> Vec<u8> {
    with_claimed_size(&heic(64, 48), w, h)
}

async fn raw(srv: &TestServer, ctype: &str, body: Vec<u8>) -> reqwest::Response {
    srv.client
        .post(srv.url("/v1/localizations"))
        .header("content-type", ctype)
        .body(body)
        .send()
        .await
        .unwrap()
}

async fn part(srv: &TestServer, mime: &str, name: &str, body: Vec<u8>) -> reqwest::Response {
    let form = reqwest::multipart::Form::new().part(
        "image",
        reqwest::multipart::Part::bytes(body)
            .file_name(name.to_string())
            .mime_str(mime)
            .unwrap(),
    );
    srv.client
        .post(srv.url("/v1/localizations"))
        .multipart(form)
        .send()
        .await
        .unwrap()
}

async fn accepted(r: reqwest::Response, media_type: &str) {
    let status = r.status().as_u16();
    let v: Value = r.json().await.unwrap();
    assert!(status == 202 || status == 200, "{status}: {v}");
    assert_eq!(v["media_type"], media_type, "{v}");
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(64), Some(48)),
        "{v}"
    );
}

both_backends! {
    phones_photos_are_accepted_and_bad_ones_refused => phones_photos_are_accepted_and_bad_ones_refused;
}

async fn phones_photos_are_accepted_and_bad_ones_refused(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    let (heic, webp) = (heic(64, 48), webp(64, 48));

    // Raw bodies and multipart parts, under their own types, HEIC also as
    // the generic HEIF type, and parts that declare nothing useful.
    accepted(raw(&srv, "image/heic", heic.clone()).await, "image/heic").await;
    accepted(raw(&srv, "image/heif", heic.clone()).await, "image/heic").await;
    accepted(raw(&srv, "image/webp", webp.clone()).await, "image/webp").await;
    accepted(
        part(&srv, "image/heic", "IMG_0001.HEIC", heic.clone()).await,
        "image/heic",
    )
    .await;
    accepted(
        part(&srv, "application/octet-stream", "IMG_0001.HEIC", heic.clone()).await,
        "image/heic",
    )
    .await;
    accepted(
        part(&srv, "image/webp", "photo.webp", webp.clone()).await,
        "image/webp",
    )
    .await;

    // Mislabelled: the bytes decide, a declared photo type that disagrees is 415.
    for (ctype, body, content) in [
        ("image/jpeg", heic.clone(), "image/heic"),
        ("image/heic", webp.clone(), "image/webp"),
        ("image/webp", jpeg(3), "image/jpeg"),
        ("image/png", webp.clone(), "image/webp"),
    ] {
        let v = assert_problem(raw(&srv, ctype, body.clone()).await, 415, "media-type-mismatch").await;
        assert!(v["detail"].as_str().unwrap().contains(content), "{ctype}: {v}");
        assert_problem(part(&srv, ctype, "photo", body).await, 415, "media-type-mismatch").await;
    }

    // Truncated: refused from the container's sizes, with where it ends.
    for cut in [heic.len() - 1, heic.len() / 2, 40] {
        let v = assert_problem(
            raw(&srv, "image/heic", heic[..cut].to_vec()).await,
            422,
            "invalid-image",
        )
        .await;
        assert!(v["detail"].as_str().unwrap().contains("HEIF"), "{v}");
    }
    for cut in [webp.len() - 1, webp.len() / 2, 16] {
        let v = assert_problem(
            raw(&srv, "image/webp", webp[..cut].to_vec()).await,
            422,
            "invalid-image",
        )
        .await;
        assert!(v["detail"].as_str().unwrap().contains("WebP"), "{v}");
    }

    // Oversized: the header's claim is refused, nothing decoded.
    let v = assert_problem(
        raw(&srv, "image/heic", heic_claiming(20_000, 20_000)).await,
        422,
        "image-too-large",
    )
    .await;
    assert!(v["detail"].as_str().unwrap().contains("20000"), "{v}");
    assert_problem(
        raw(&srv, "image/heic", heic_claiming(60_000, 60_000)).await,
        422,
        "invalid-image",
    )
    .await;

    // The OpenAPI lists the new types.
    let (status, api) = srv.get_json("/openapi.json").await;
    assert_eq!(status, 200);
    let content = &api["paths"]["/v1/localizations"]["post"]["requestBody"]["content"];
    for t in [
        "multipart/form-data",
        "image/jpeg",
        "image/png",
        "image/webp",
        "image/heic",
        "image/heif",
        "image/avif",
    ] {
        assert!(content.get(t).is_some(), "{t} missing from {content}");
    }
    srv.stop().await;
}

/// What `gail localize` reports for an unreadable photo (its `load_photo`
/// error, one JSON line per photo): what is wrong, in words.
#[test]
fn unreadable_photos_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let heic = heic(64, 48);
    let cut = dir.path().join("cut.heic");
    std::fs::write(&cut, &heic[..heic.len() / 2]).unwrap();
    let webp = webp(64, 48);
    let cut_webp = dir.path().join("cut.webp");
    std::fs::write(&cut_webp, &webp[..webp.len() - 3]).unwrap();
    let big = dir.path().join("big.heic");
    std::fs::write(&big, heic_claiming(30_001, 100)).unwrap();

    // Through the io layer as the CLI calls it: clear errors naming the problem.
    let o = gail::io::image::PhotoOptions::default();
    let e = gail::io::image::load_photo(&cut, &o).unwrap_err().to_string();
    assert!(e.contains("HEIF") && e.contains("truncated"), "{e}");
    let e = gail::io::image::load_photo(&cut_webp, &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("WebP") && e.contains("truncated"), "{e}");
    let e = gail::io::image::load_photo(&big, &o).unwrap_err().to_string();
    assert!(e.contains("30001×100") && e.contains("exceeds"), "{e}");
}
