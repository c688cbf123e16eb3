//! Callbacks: a receiver on loopback gets the signed job document, also after
//! first answering 500; hosts not allowed are refused at submission.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use axum::body::Bytes;
use axum::http::{HeaderMap, StatusCode};
use hmac::{Hmac, Mac};
use serde_json::Value;
use sha2::Sha256;

use super::support::*;
use crate::both_backends;

pub(super) const SECRET: &str = "webhook-test-secret";

#[derive(Default)]
pub(super) struct Receiver {
    pub(super) got: Mutex<Vec<(HeaderMap, Bytes)>>,
    fail_first: AtomicUsize,
    pub(super) calls: AtomicUsize,
    /// Answer this many milliseconds late (a slow receiver).
    pub(super) delay_ms: AtomicU64,
}

pub(super) async fn receiver(fail_first: usize) -> (Arc<Receiver>, String) {
    let rec = Arc::new(Receiver::default());
    rec.fail_first.store(fail_first, Ordering::SeqCst);
    let r2 = rec.clone();
    let app = axum::Router::new().route(
        "/hook",
        axum::routing::post(move |headers: HeaderMap, body: Bytes| {
            let rec = r2.clone();
            async move {
                let n = rec.calls.fetch_add(1, Ordering::SeqCst);
                let delay = rec.delay_ms.load(Ordering::SeqCst);
                tokio::time::sleep(std::time::Duration::from_millis(delay)).await;
                if n < rec.fail_first.load(Ordering::SeqCst) {
                    return StatusCode::INTERNAL_SERVER_ERROR;
                }
                rec.got.lock().unwrap().push((headers, body));
                StatusCode::NO_CONTENT
            }
        }),
    );
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
    (rec, format!("http://{addr}/hook"))
}

/// "127.0.0.1:PORT" of a receiver's URL.
pub(super) fn host_port(url: &str) -> String {
    url.trim_start_matches("http://")
        .trim_end_matches("/hook")
        .to_string()
}

both_backends! {
    signed_callbacks_with_retries => signed_callbacks_with_retries;
}

pub(super) fn verify(headers: &HeaderMap, body: &[u8]) {
    let sig = headers["x-gail-signature"].to_str().unwrap();
    let hex = sig.strip_prefix("sha256=").expect("sha256= prefix");
    let bytes: Vec<u8> = (0..hex.len() / 2)
        .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap())
        .collect();
    let mut mac = Hmac::<Sha256>::new_from_slice(SECRET.as_bytes()).unwrap();
    mac.update(body);
    mac.verify_slice(&bytes).expect("a valid HMAC-SHA256 signature");
}

async fn signed_callbacks_with_retries(b: Backend) {
    let (rec, url) = receiver(0).await;
    let (flaky, flaky_url) = receiver(2).await;
    let cfg = format!(
        "[webhooks]\nallowed_hosts = [{:?}, {:?}]\nsecret = \"{SECRET}\"\ninitial_backoff_ms = 50\npoll_interval_ms = 20",
        host_port(&url),
        host_port(&flaky_url)
    );
    let srv = TestServer::start(Opts::new(b).toml(&cfg)).await;

    let r = srv
        .submit(
            40,
            &[
                ("location", "square"),
                ("callback_url", &url),
                ("client_ref", "cb-1"),
            ],
        )
        .await;
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let r2 = srv
        .submit(41, &[("location", "rejecting"), ("callback_url", &flaky_url)])
        .await;
    assert_eq!(r2.status(), 202);
    let id2 = r2.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();

    let (a, b2) = (rec.clone(), flaky.clone());
    eventually(20, "both callbacks", || {
        !a.got.lock().unwrap().is_empty() && !b2.got.lock().unwrap().is_empty()
    })
    .await;
    {
        let got = rec.got.lock().unwrap();
        assert_eq!(got.len(), 1);
        let (headers, body) = &got[0];
        verify(headers, body);
        assert_eq!(headers["x-gail-job"], id.as_str());
        let doc: Value = serde_json::from_slice(body).unwrap();
        assert_eq!(doc["id"], id);
        assert_eq!(doc["state"], "done");
        assert_eq!(doc["client_ref"], "cb-1");
        assert_eq!(doc["result"]["status"], "accepted");
    }
    {
        let got = flaky.got.lock().unwrap();
        assert_eq!(flaky.calls.load(Ordering::SeqCst), 3, "two 500s, then delivered");
        let (headers, body) = &got[0];
        verify(headers, body);
        assert_eq!(headers["x-gail-delivery-attempt"], "3");
        let doc: Value = serde_json::from_slice(body).unwrap();
        assert_eq!(doc["result"]["status"], "rejected");
    }
    // The receiver has the body before the server has recorded the delivery.
    let mut v = Value::Null;
    for _ in 0..100 {
        v = srv.get_json(&format!("/v1/localizations/{id2}")).await.1;
        if v["webhook"]["state"] == "delivered" {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    assert_eq!(v["webhook"]["state"], "delivered", "{v}");
    assert_eq!(v["webhook"]["attempts"], 3);

    // Hosts not allowed, and schemes other than http, are refused at submission.
    for bad in [
        "http://10.1.2.3/hook",
        "http://localhost.evil.example/hook",
        "ftp://127.0.0.1/x",
        "http://127.0.0.1.nip.io/x",
        // An allowed host on a port it was not allowed on.
        "http://127.0.0.1:6379/hook",
    ] {
        let r = srv.submit(42, &[("callback_url", bad)]).await;
        assert_problem(r, 422, "callback-not-allowed").await;
    }
    srv.stop().await;
}

/// A slow receiver holds up only its own callback: another job's callback is
/// delivered while the slow one is still being answered (before, deliveries ran one
/// at a time).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_slow_receiver_does_not_delay_other_callbacks() {
    let (slow, slow_url) = receiver(0).await;
    slow.delay_ms.store(6000, Ordering::SeqCst);
    let (fast, fast_url) = receiver(0).await;
    let cfg = format!(
        "[webhooks]\nallowed_hosts = [{:?}, {:?}]\nsecret = \"{SECRET}\"\npoll_interval_ms = 20\ntimeout_seconds = 20",
        host_port(&slow_url),
        host_port(&fast_url)
    );
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(&cfg)).await;
    let r = srv.submit(50, &[("callback_url", &slow_url)]).await;
    assert_eq!(r.status(), 202);
    let s2 = slow.clone();
    eventually(10, "the slow delivery under way", || {
        s2.calls.load(Ordering::SeqCst) == 1
    })
    .await;
    let r = srv.submit(51, &[("callback_url", &fast_url)]).await;
    assert_eq!(r.status(), 202);
    let f2 = fast.clone();
    eventually(3, "the other callback delivered meanwhile", || {
        !f2.got.lock().unwrap().is_empty()
    })
    .await;
    assert!(
        slow.got.lock().unwrap().is_empty(),
        "the slow one is still being answered"
    );
    srv.stop().await;
}
