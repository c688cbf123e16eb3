//! The web page and the data its 3D view draws (issue 9): served by a real
//! server with a generated location registered.

use gail::engine::synth::{SynthOptions, generate};
use gail::io::read_mesh_bytes;
use gail::io::synth::write_synthetic_location;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use super::support::{Backend, Opts, TestServer};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn page_assets_and_location_data() {
    let root = tempfile::tempdir().unwrap();
    let site = generate(&SynthOptions::tiny(), &mut ChaCha8Rng::seed_from_u64(9));
    // The test localizer names a location after its folder.
    let dir = write_synthetic_location(&site, "plaza", &root.path().join("plaza"), false).unwrap();
    let srv = TestServer::start(
        Opts::new(Backend::Sqlite).toml(&format!("[locations]\npaths = [{:?}]\n", dir.to_string_lossy())),
    )
    .await;

    // The page and its bundle, embedded in the binary.
    let r = srv.client.get(srv.url("/")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(
        r.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/html")
    );
    assert!(
        r.headers()["content-security-policy"]
            .to_str()
            .unwrap()
            .contains("default-src 'self'")
    );
    let html = r.text().await.unwrap();
    assert!(html.contains("accept=\"image/*,.heic,.heif,.avif,.webp\""));
    // The page links its bundle by content-hashed names, cached for good; the plain
    // names still answer, the same bytes, revalidated.
    for (stem, ext) in [("app", "js"), ("app", "css")] {
        let linked = html
            .match_indices(&format!("/assets/{stem}."))
            .map(|(at, _)| &html[at..at + html[at..].find('"').unwrap()])
            .find(|link| link.ends_with(&format!(".{ext}")))
            .unwrap_or_else(|| panic!("{stem}.{ext} not linked: {html}"));
        let hash = linked
            .strip_prefix(&format!("/assets/{stem}."))
            .and_then(|r| r.strip_suffix(&format!(".{ext}")))
            .unwrap_or_else(|| panic!("{linked}"));
        assert!(
            hash.len() == 12 && hash.bytes().all(|b| b.is_ascii_hexdigit()),
            "{linked}"
        );
        let hashed = srv.client.get(srv.url(linked)).send().await.unwrap();
        assert_eq!(hashed.status(), 200, "{linked}");
        assert_eq!(
            hashed.headers()["cache-control"],
            "public, max-age=31536000, immutable",
            "{linked}"
        );
        let plain = srv
            .client
            .get(srv.url(&format!("/assets/{stem}.{ext}")))
            .send()
            .await
            .unwrap();
        assert_eq!(plain.headers()["cache-control"], "no-cache");
        assert_eq!(hashed.headers()["etag"], plain.headers()["etag"]);
        assert_eq!(hashed.bytes().await.unwrap(), plain.bytes().await.unwrap());
        // Another hash is no asset.
        let wrong = srv
            .client
            .get(srv.url(&format!("/assets/{stem}.000000000000.{ext}")))
            .send()
            .await
            .unwrap();
        assert_eq!(wrong.status(), 404, "{stem}.000000000000.{ext}");
    }
    for (file, ty) in [("app.js", "text/javascript"), ("app.css", "text/css")] {
        let r = srv
            .client
            .get(srv.url(&format!("/assets/{file}")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "{file}");
        assert!(r.headers()["content-type"].to_str().unwrap().starts_with(ty));
        assert!(r.bytes().await.unwrap().len() > 1000);
    }
    let r = srv
        .client
        .get(srv.url("/assets/secret.txt"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);

    // The scene: support cameras and mesh sizes.
    let (s, scene) = srv.get_json("/v1/locations/plaza/scene").await;
    assert_eq!(s, 200, "{scene}");
    let cameras = scene["cameras"].as_array().unwrap();
    assert_eq!(cameras.len(), site.support.len());
    for (c, truth) in cameras.iter().zip(&site.support) {
        let p = truth.camera.position();
        for i in 0..3 {
            assert!((c["position"][i].as_f64().unwrap() - p[i]).abs() < 1e-9);
        }
        assert_eq!(c["width"], truth.camera.intrinsics.width);
    }
    assert_eq!(scene["up"], serde_json::json!([0.0, 0.0, 1.0]));
    assert_eq!(scene["up_source"], "location");
    let triangles = scene["mesh"]["triangles"].as_u64().unwrap();
    assert_eq!(triangles as usize, site.scene.mesh.num_triangles());
    let display = scene["mesh"]["display_triangles"].as_u64().unwrap();
    assert!(display > 0 && display <= 150_000 && display <= triangles);

    // The mesh for the browser: standard binary PLY, about the origin.
    let r = srv
        .client
        .get(srv.url("/v1/locations/plaza/mesh.ply"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let bytes = r.bytes().await.unwrap();
    assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
    let mesh = read_mesh_bytes(&bytes, gail::io::MeshFormat::Ply, "mesh.ply".as_ref()).unwrap();
    assert_eq!(mesh.num_triangles() as u64, display);
    let origin: Vec<f64> = scene["origin"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let full = site.scene.mesh.bounds();
    let b = mesh.bounds();
    for (i, o) in origin.iter().enumerate() {
        assert!((b.min[i] + o - full.min[i]).abs() < 1e-3 * full.diagonal());
        assert!((b.max[i] + o - full.max[i]).abs() < 1e-3 * full.diagonal());
    }

    // The thumbnail: the first support photo, small.
    let r = srv
        .client
        .get(srv.url("/v1/locations/plaza/thumbnail.jpg"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["content-type"], "image/jpeg");
    let t = image::load_from_memory(&r.bytes().await.unwrap()).unwrap();
    assert!(t.width() <= 320 && t.height() <= 320);
    assert_eq!(t.width() * 3, t.height() * 4, "aspect of the 4:3 photo kept");

    // Documented in the OpenAPI document.
    let (_, doc) = srv.get_json("/openapi.json").await;
    for path in [
        "/",
        "/v1/locations/{name}/scene",
        "/v1/locations/{name}/mesh.ply",
        "/v1/locations/{name}/thumbnail.jpg",
    ] {
        assert!(
            doc["paths"][path]["get"].is_object(),
            "{path} not in the OpenAPI document"
        );
    }
    assert!(doc["components"]["schemas"]["SceneDoc"].is_object());

    // Revalidation: each download has a strong ETag, and If-None-Match is 304 with no body.
    for path in [
        "/",
        "/assets/app.js",
        "/v1/locations/plaza/scene",
        "/v1/locations/plaza/mesh.ply",
        "/v1/locations/plaza/thumbnail.jpg",
    ] {
        let r = srv.client.get(srv.url(path)).send().await.unwrap();
        assert_eq!(r.status(), 200, "{path}");
        let etag = r.headers()["etag"].to_str().unwrap().to_string();
        assert!(etag.starts_with('"') && !etag.starts_with("W/"), "{path}: {etag}");
        assert_eq!(r.headers()["cache-control"], "no-cache", "{path}");
        let again = srv.client.get(srv.url(path)).send().await.unwrap();
        assert_eq!(
            again.headers()["etag"].to_str().unwrap(),
            etag,
            "{path}: the same ETag twice"
        );
        let r = srv
            .client
            .get(srv.url(path))
            .header("if-none-match", format!("\"0000\", {etag}"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 304, "{path}");
        assert_eq!(r.headers()["etag"].to_str().unwrap(), etag);
        assert!(r.bytes().await.unwrap().is_empty(), "{path}: a 304 has no body");
        let r = srv
            .client
            .get(srv.url(path))
            .header("if-none-match", "\"0000\"")
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "{path}: another ETag is not a match");
    }

    // gzip for a client that asks, none for one that does not, never for a JPEG.
    let plain = srv
        .client
        .get(srv.url("/v1/locations/plaza/mesh.ply"))
        .send()
        .await
        .unwrap();
    assert!(plain.headers().get("content-encoding").is_none());
    let plain_etag = plain
        .headers()
        .get("etag")
        .map(|v| v.to_str().unwrap().to_string());
    let plain = plain.bytes().await.unwrap();
    for path in [
        "/assets/app.js",
        "/v1/locations/plaza/mesh.ply",
        "/v1/locations/plaza/scene",
    ] {
        let r = srv
            .client
            .get(srv.url(path))
            .header("accept-encoding", "gzip")
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
        assert_eq!(r.headers()["content-encoding"], "gzip", "{path}");
        let r_etag = r.headers().get("etag").map(|v| v.to_str().unwrap().to_string());
        let r_vary = r
            .headers()
            .get("vary")
            .map_or(String::new(), |v| v.to_str().unwrap().to_string());
        let zipped = r.bytes().await.unwrap();
        let mut unzipped = Vec::new();
        std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&zipped[..]), &mut unzipped).unwrap();
        assert!(
            zipped.len() < unzipped.len(),
            "{path}: {} >= {}",
            zipped.len(),
            unzipped.len()
        );
        if path.ends_with("mesh.ply") {
            assert_eq!(unzipped, plain.to_vec(), "the same mesh, compressed");
            // Compressed once, not at each request: its own strong ETag, and Vary.
            assert_eq!(r_vary, "accept-encoding");
            assert_ne!(r_etag, plain_etag, "each encoding has its own ETag");
        }
    }
    let r = srv
        .client
        .get(srv.url("/v1/locations/plaza/thumbnail.jpg"))
        .header("accept-encoding", "gzip")
        .send()
        .await
        .unwrap();
    assert!(
        r.headers().get("content-encoding").is_none(),
        "a JPEG is not compressed again"
    );

    // The OpenAPI document under /v1 too.
    let (s, v1doc) = srv.get_json("/v1/openapi.json").await;
    assert_eq!(s, 200);
    assert_eq!(v1doc, doc);

    // Unknown locations are 404 problems, not the route fallback.
    for path in ["scene", "mesh.ply", "thumbnail.jpg"] {
        let (s, v): (u16, Value) = srv.get_json(&format!("/v1/locations/nowhere/{path}")).await;
        assert_eq!(s, 404);
        assert!(v["detail"].as_str().unwrap().contains("nowhere"), "{v}");
    }
    srv.stop().await;
}

/// The page undistorts the query's pixels itself (web/src/camera.js) to draw
/// the photo through its lens; its unit test (web/test/camera.test.mjs) checks
/// it against these pairs, and this checks the pairs against the engine.
#[test]
fn the_pages_undistortion_pairs_are_the_engines() {
    use gail::engine::geometry::camera::{Distortion, Intrinsics};
    use nalgebra::Point2;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("web/test/radial-pairs.json");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let k = &doc["intrinsics"];
    let f = |name: &str| k[name].as_f64().unwrap();
    let intrinsics = Intrinsics {
        width: k["width"].as_u64().unwrap() as u32,
        height: k["height"].as_u64().unwrap() as u32,
        fx: f("fx"),
        fy: f("fy"),
        cx: f("cx"),
        cy: f("cy"),
        distortion: Distortion {
            k1: f("k1"),
            k2: f("k2"),
            ..Default::default()
        },
    };
    assert!(intrinsics.fx != intrinsics.fy && intrinsics.distortion.k1 == -0.12);
    let pairs = doc["pairs"].as_array().unwrap();
    assert!(pairs.len() >= 8);
    for pair in pairs {
        let xy = |key: &str, i: usize| pair[key][i].as_f64().unwrap();
        let pixel = Point2::new(xy("pixel", 0), xy("pixel", 1));
        let n = intrinsics.normalise(&pixel).unwrap();
        assert!(
            (n.x - xy("normalised", 0)).abs() < 1e-12 && (n.y - xy("normalised", 1)).abs() < 1e-12,
            "{pixel}: the engine gives {n:?}, the page's pairs {:?}",
            pair["normalised"]
        );
    }
}
