//! Bad input over HTTP: the right 4xx problem document each time, and the
//! server keeps serving.

use serde_json::Value;

use super::support::*;
use crate::both_backends;

both_backends! {
    bad_uploads_get_problems => bad_uploads_get_problems;
}

/// A valid PNG header chunk claiming `w × h` pixels, then an IDAT and IEND (CRCs correct).
fn huge_png(w: u32, h: u32) -> Vec<u8> {
    fn chunk(out: &mut Vec<u8>, kind: &[u8], data: &[u8]) {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let mut crc = crc32fast::Hasher::new();
        crc.update(kind);
        crc.update(data);
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.extend_from_slice(&crc.finalize().to_be_bytes());
    }
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(
        &mut out,
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    );
    chunk(&mut out, b"IEND", &[]);
    out
}

async fn raw(srv: &TestServer, ctype: Option<&str>, body: Vec<u8>) -> reqwest::Response {
    let mut req = srv.client.post(srv.url("/v1/localizations")).body(body);
    if let Some(c) = ctype {
        req = req.header("content-type", c);
    }
    req.send().await.unwrap()
}

fn form_with(name: &str, bytes: Vec<u8>, mime: &str) -> reqwest::multipart::Form {
    reqwest::multipart::Form::new().part(
        name.to_string(),
        reqwest::multipart::Part::bytes(bytes).mime_str(mime).unwrap(),
    )
}

async fn bad_uploads_get_problems(b: Backend) {
    let srv = TestServer::start(Opts::new(b).toml("[server]\nmax_body_bytes = 200000")).await;
    let jpg = jpeg(20);

    assert_problem(raw(&srv, Some("image/jpeg"), vec![]).await, 400, "empty-image").await;
    assert_problem(
        raw(&srv, Some("image/jpeg"), b"definitely not a photo".to_vec()).await,
        422,
        "invalid-image",
    )
    .await;
    let v = assert_problem(
        raw(&srv, Some("image/jpeg"), jpg[..jpg.len() / 2].to_vec()).await,
        422,
        "invalid-image",
    )
    .await;
    assert!(v["detail"].as_str().unwrap().contains("truncated"), "{v}");
    let v = assert_problem(
        raw(&srv, Some("image/png"), huge_png(30_000, 30_000)).await,
        422,
        "image-too-large",
    )
    .await;
    assert!(v["detail"].as_str().unwrap().contains("30000"), "{v}");
    assert_problem(
        raw(&srv, Some("image/png"), jpg.clone()).await,
        415,
        "media-type-mismatch",
    )
    .await;
    assert_problem(
        raw(&srv, Some("image/jpeg"), vec![0xFF; 300_000]).await,
        413,
        "body-too-large",
    )
    .await;
    assert_problem(
        raw(&srv, Some("text/plain"), jpg.clone()).await,
        415,
        "unsupported-media-type",
    )
    .await;
    assert_problem(raw(&srv, None, jpg.clone()).await, 415, "unsupported-media-type").await;
    assert_problem(
        raw(&srv, Some("multipart/form-data"), jpg.clone()).await,
        400,
        "invalid-multipart",
    )
    .await;

    // Multipart: missing image, unknown field, bad focal, unknown location, over the limit.
    let send = |form: reqwest::multipart::Form| {
        srv.client
            .post(srv.url("/v1/localizations"))
            .multipart(form)
            .send()
    };
    let f = reqwest::multipart::Form::new().text("location", "square");
    assert_problem(send(f).await.unwrap(), 400, "missing-field").await;
    let f = form_with("image", jpg.clone(), "image/jpeg").text("colour", "blue");
    assert_problem(send(f).await.unwrap(), 400, "unknown-field").await;
    let f = form_with("image", jpg.clone(), "image/jpeg").text("focal_px", "-3");
    assert_problem(send(f).await.unwrap(), 400, "invalid-field").await;
    // Position hints: the three fields together, numbers, within range.
    let f = form_with("image", jpg.clone(), "image/jpeg").text("hint_latitude", "43.7");
    let p = assert_problem(send(f).await.unwrap(), 400, "invalid-hint").await;
    assert!(p["detail"].as_str().unwrap().contains("hint_radius_m"), "{p}");
    let f = form_with("image", jpg.clone(), "image/jpeg")
        .text("hint_latitude", "north")
        .text("hint_longitude", "10.4")
        .text("hint_radius_m", "50");
    let p = assert_problem(send(f).await.unwrap(), 400, "invalid-field").await;
    assert!(p["detail"].as_str().unwrap().contains("hint_latitude"), "{p}");
    let f = form_with("image", jpg.clone(), "image/jpeg")
        .text("hint_latitude", "95")
        .text("hint_longitude", "10.4")
        .text("hint_radius_m", "50");
    let p = assert_problem(send(f).await.unwrap(), 400, "invalid-hint").await;
    assert!(p["detail"].as_str().unwrap().contains("latitude"), "{p}");
    let f = form_with("image", jpg.clone(), "image/jpeg")
        .text("hint_latitude", "43.7")
        .text("hint_longitude", "10.4")
        .text("hint_radius_m", "0");
    assert_problem(send(f).await.unwrap(), 400, "invalid-hint").await;
    let f = form_with("image", jpg.clone(), "image/jpeg").text("location", "atlantis");
    assert_problem(send(f).await.unwrap(), 422, "unknown-location").await;
    let f = form_with("image", vec![0xFF; 300_000], "image/jpeg");
    assert_problem(send(f).await.unwrap(), 413, "body-too-large").await;
    let f = form_with("image", b"GIF89a....".to_vec(), "image/gif");
    assert_problem(send(f).await.unwrap(), 422, "invalid-image").await;
    let f = form_with("image", jpg.clone(), "image/jpeg").text("callback_url", "http://127.0.0.1:9/hook");
    assert_problem(send(f).await.unwrap(), 422, "callback-not-allowed").await;

    // Query and id errors.
    let r = srv
        .client
        .post(srv.url("/v1/localizations?wait=soon"))
        .header("content-type", "image/jpeg")
        .body(jpg.clone())
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    let r = srv
        .client
        .post(srv.url("/v1/localizations?bogus=1"))
        .header("content-type", "image/jpeg")
        .body(jpg.clone())
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations/not-an-id"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-id").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations/0123456789abcdef0123456789abcdef"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = srv
        .client
        .delete(srv.url("/v1/localizations/0123456789abcdef0123456789abcdef"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations?state=sleeping"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations?limit=100000"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations?cursor=zzz"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    let r = srv.client.get(srv.url("/v2/anything")).send().await.unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = srv.client.put(srv.url("/v1/localizations")).send().await.unwrap();
    assert_problem(r, 405, "method-not-allowed").await;
    let r = srv
        .client
        .post(srv.url("/v1/localizations"))
        .header("idempotency-key", "")
        .header("content-type", "image/jpeg")
        .body(jpg.clone())
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-idempotency-key").await;

    // The client's request id is echoed back, in the header and the problem.
    let r = srv
        .client
        .get(srv.url("/v1/localizations/nope"))
        .header("x-request-id", "trace-abc-123")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], "trace-abc-123");
    assert_eq!(r.json::<Value>().await.unwrap()["request_id"], "trace-abc-123");

    // Nothing was queued, and the server still works.
    assert_eq!(srv.fake.total_calls(), 0);
    let (_, v) = srv.get_json("/v1/localizations").await;
    assert!(v["items"].as_array().unwrap().is_empty(), "{v}");
    let r = srv.submit(21, &[("location", "square")]).await;
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(srv.wait_final(&id).await["state"], "done");
    srv.stop().await;
}

/// One HTTP/1.1 exchange on `conn`: the request written whole, then the answer's status
/// and head read back (the body is read by its `content-length`). `None` when the server
/// closed the connection instead of answering.
async fn exchange(conn: &mut tokio::net::TcpStream, request: &[u8]) -> Option<(u16, String)> {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    conn.write_all(request).await.ok()?;
    let mut got = Vec::new();
    let mut buf = [0u8; 8192];
    let head_end = loop {
        if let Some(i) = got.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        let n = tokio::time::timeout(std::time::Duration::from_secs(20), conn.read(&mut buf))
            .await
            .expect("the server neither answered nor closed within 20 s")
            .ok()?;
        if n == 0 {
            return None;
        }
        got.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8_lossy(&got[..head_end]).to_ascii_lowercase();
    let status = head.split(' ').nth(1)?.parse().ok()?;
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .map(|v| v.trim().parse().unwrap())
        .unwrap_or(0);
    while got.len() < head_end + length {
        let n = conn.read(&mut buf).await.ok()?;
        if n == 0 {
            return None;
        }
        got.extend_from_slice(&buf[..n]);
    }
    Some((status, head))
}

/// A request refused before its body's end (a bad form field first, a big photo after it)
/// leaves its connection usable: the server reads the rest before answering, so a client
/// reusing the connection gets its next answer instead of a reset. (hyper alone closes
/// such a connection, and a pooled client's next request on it fails; seen in CI.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_request_refused_early_leaves_its_connection_usable() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml("[server]\nmax_body_bytes = 2000000")).await;
    let boundary = "gailboundary";
    let mut form = format!(
        "--{boundary}\r\ncontent-disposition: form-data; name=\"colour\"\r\n\r\nblue\r\n\
         --{boundary}\r\ncontent-disposition: form-data; name=\"image\"; filename=\"p.jpg\"\r\n\
         content-type: image/jpeg\r\n\r\n"
    )
    .into_bytes();
    form.extend(std::iter::repeat_n(0xA5u8, 1_500_000));
    form.extend_from_slice(format!("\r\n--{boundary}--\r\n").as_bytes());
    let mut first = format!(
        "POST /v1/localizations HTTP/1.1\r\nhost: 127.0.0.1\r\ncontent-type: multipart/form-data; boundary={boundary}\r\n\
         content-length: {}\r\n\r\n",
        form.len()
    )
    .into_bytes();
    first.extend_from_slice(&form);
    // The same for a raw body refused for its query, before a byte of it is read.
    let photo = jpeg(20);
    let mut query = format!(
        "POST /v1/localizations?wait=soon HTTP/1.1\r\nhost: 127.0.0.1\r\ncontent-type: image/jpeg\r\ncontent-length: {}\r\n\r\n",
        photo.len()
    )
    .into_bytes();
    query.extend_from_slice(&photo);
    let next = b"GET /healthz HTTP/1.1\r\nhost: 127.0.0.1\r\n\r\n";

    let mut conn = tokio::net::TcpStream::connect(srv.addr).await.unwrap();
    let (status, head) = exchange(&mut conn, &first).await.expect("an answer to the form");
    assert_eq!(status, 400, "{head}");
    assert!(!head.contains("connection: close"), "{head}");
    let (status, head) = exchange(&mut conn, &query)
        .await
        .expect("an answer on the same connection");
    assert_eq!(status, 400, "{head}");
    let (status, head) = exchange(&mut conn, next)
        .await
        .expect("an answer on the same connection");
    assert_eq!(status, 200, "{head}");
}

/// The origin an answer grants (`Access-Control-Allow-Origin`), if any.
fn granted(r: &reqwest::Response) -> Option<&str> {
    r.headers()
        .get("access-control-allow-origin")
        .map(|v| v.to_str().unwrap())
}

/// The middleware's own answers (413 on the declared length, anonymous mode's 403)
/// carry CORS headers like the handlers' do: a page on an allowed origin can read why.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refusals_before_the_handler_carry_cors_headers() {
    let origin = "https://app.example";
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(&format!(
        "[server]\nmax_body_bytes = 1000\n[cors]\nallowed_origins = [{origin:?}]\n"
    )))
    .await;
    let r = srv
        .client
        .post(srv.url("/v1/localizations"))
        .header("origin", origin)
        .header("content-type", "image/jpeg")
        .body(vec![0xFFu8; 5000])
        .send()
        .await
        .unwrap();
    assert_eq!(granted(&r), Some(origin));
    assert_problem(r, 413, "body-too-large").await;
    let r = srv
        .client
        .get(srv.url("/v1/localizations"))
        .header("origin", origin)
        .header("host", "gail.example")
        .send()
        .await
        .unwrap();
    assert_eq!(granted(&r), Some(origin));
    assert_problem(r, 403, "forbidden").await;
    // Another origin gets no grant, on a refusal as on an answer.
    let r = srv
        .client
        .post(srv.url("/v1/localizations"))
        .header("origin", "https://elsewhere.example")
        .header("content-type", "image/jpeg")
        .body(vec![0xFFu8; 5000])
        .send()
        .await
        .unwrap();
    assert_eq!(granted(&r), None);
}
