//! API keys and roles; anonymous mode only on loopback.

use serde_json::Value;

use super::support::*;
use crate::both_backends;

const ALICE: &str = "alice-client-key-0001";
const BOB: &str = "bob-client-key-000002";
const ADMIN: &str = "the-admin-key-0000003";

both_backends! {
    keys_roles_and_ownership => keys_roles_and_ownership;
}

async fn keys_roles_and_ownership(b: Backend) {
    let keys = format!(
        "[auth]\nkeys = [{{ name = \"alice\", key = \"{ALICE}\", role = \"client\" }}, \
         {{ name = \"bob\", key = \"{BOB}\", role = \"client\" }}, {{ name = \"ops\", key = \"{ADMIN}\", role = \"admin\" }}]"
    );
    let srv = TestServer::start(Opts::new(b).toml(&keys)).await;
    let c = &srv.client;

    // No key, a wrong key.
    let r = srv.submit(30, &[]).await;
    assert!(r.headers().contains_key("www-authenticate"));
    assert_problem(r, 401, "unauthorized").await;
    assert_problem(
        srv.submit_as(Some("wrong-key-wrong-key"), 30, &[]).await,
        401,
        "unauthorized",
    )
    .await;
    let r = c
        .get(srv.url("/v1/locations"))
        .header("x-api-key", "nope")
        .send()
        .await
        .unwrap();
    assert_problem(r, 401, "unauthorized").await;

    // Alice submits; she can read it; Bob cannot see it at all; the admin can.
    let r = srv.submit_as(Some(ALICE), 31, &[("location", "square")]).await;
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let v = srv.wait_final_as(Some(ALICE), &id).await;
    assert_eq!(v["state"], "done");
    let r = c
        .get(srv.url(&format!("/v1/localizations/{id}")))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = c
        .delete(srv.url(&format!("/v1/localizations/{id}")))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = c
        .get(srv.url(&format!("/v1/localizations/{id}/overlay.png")))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = c
        .get(srv.url(&format!("/v1/localizations/{id}")))
        .bearer_auth(ADMIN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let r = c
        .get(srv.url(&format!("/v1/localizations/{id}")))
        .header("x-api-key", ALICE)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);

    // Listings are per owner; the admin sees all.
    let r = srv.submit_as(Some(BOB), 32, &[]).await;
    assert_eq!(r.status(), 202);
    assert_eq!(list(&srv, ALICE).await, 1);
    assert_eq!(list(&srv, BOB).await, 1);
    assert_eq!(list(&srv, ADMIN).await, 2);

    // Client keys on admin endpoints.
    let r = c
        .post(srv.url(&format!("/v1/localizations/{id}/promote")))
        .bearer_auth(ALICE)
        .send()
        .await
        .unwrap();
    assert_problem(r, 403, "forbidden").await;
    let r = c
        .post(srv.url("/v1/locations"))
        .bearer_auth(ALICE)
        .json(&serde_json::json!({"path": "x"}))
        .send()
        .await
        .unwrap();
    assert_problem(r, 403, "forbidden").await;
    let r = c
        .delete(srv.url("/v1/locations/square"))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_problem(r, 403, "forbidden").await;
    let r = c
        .post(srv.url("/v1/locations/square/reload"))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_problem(r, 403, "forbidden").await;
    // Any key reads locations; the admin promotes.
    let r = c
        .get(srv.url("/v1/locations"))
        .bearer_auth(BOB)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let r = c
        .post(srv.url(&format!("/v1/localizations/{id}/promote")))
        .bearer_auth(ADMIN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    // Health and metrics need no key.
    assert_eq!(c.get(srv.url("/healthz")).send().await.unwrap().status(), 200);
    assert_eq!(c.get(srv.url("/metrics")).send().await.unwrap().status(), 200);
    srv.stop().await;
}

/// `gail serve` itself: with no keys it refuses a non-loopback address, whether the
/// address comes from a flag or from a GAIL__ variable (the configuration layers).
#[test]
fn serve_refuses_anonymous_public_listen() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(["serve", "--listen", "0.0.0.0:0", "--data-dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("loopback") && err.contains("0.0.0.0:0"), "{err}");

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(["serve", "--data-dir"])
        .arg(dir.path())
        .env("GAIL__SERVER__LISTEN", "0.0.0.0:1")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("0.0.0.0:1"), "{err}");

    let cfg = dir.path().join("gail.toml");
    std::fs::write(&cfg, "[jobs]\nworkerz = 2\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(["serve", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("workerz"));
}

async fn list(srv: &TestServer, key: &str) -> usize {
    let v: Value = srv
        .client
        .get(srv.url("/v1/localizations"))
        .bearer_auth(key)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    v["items"].as_array().unwrap().len()
}
