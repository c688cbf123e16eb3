//! The /v1 API end to end on a real server (SQLite, and PostgreSQL when configured).

use std::time::Duration;

use serde_json::Value;

use super::support::*;
use crate::both_backends;

both_backends! {
    submit_poll_and_read => submit_poll_and_read;
    list_filters_and_pagination => list_filters_and_pagination;
    wait_idempotency_and_raw_bodies => wait_idempotency_and_raw_bodies;
    cancel_overlay_promote => cancel_overlay_promote;
    panics_and_time_limits_fail_the_job_only => panics_and_time_limits_fail_the_job_only;
    queue_bounds => queue_bounds;
    locations_admin => locations_admin;
}

async fn submit_poll_and_read(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    let (s, v) = srv.get_json("/healthz").await;
    assert_eq!((s, v["status"].as_str()), (200, Some("ok")));
    let (s, v) = srv.get_json("/readyz").await;
    assert_eq!(s, 200, "{v}");
    assert_eq!(v["database"], true);

    let r = srv
        .submit(1, &[("location", "square"), ("client_ref", "photo-1")])
        .await;
    assert_eq!(r.status(), 202);
    let loc = r.headers()["location"].to_str().unwrap().to_string();
    let v: Value = r.json().await.unwrap();
    let id = v["id"].as_str().unwrap().to_string();
    assert_eq!(loc, format!("/v1/localizations/{id}"));
    assert!(matches!(v["state"].as_str(), Some("queued" | "running" | "done")));
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(64), Some(48)));

    let done = srv.wait_final(&id).await;
    assert_eq!(done["state"], "done", "{done}");
    assert_eq!(done["client_ref"], "photo-1");
    assert_eq!(done["attempts"], 1);
    let res = &done["result"];
    assert_eq!(res["status"], "accepted");
    assert_eq!(res["location"], "square");
    assert!(res["stage"].is_null() && res["reason"].is_null());
    assert_eq!(res["camera"]["width"], 64);
    assert_eq!(res["camera"]["cam_from_world"]["rotation_wxyz"][0], 1.0);
    assert_eq!(res["validation"]["passed"], true);
    assert_eq!(res["timings_ms"]["total"], 7);
    assert_eq!(
        (res["units"].as_str(), res["frame"].as_str()),
        (Some("m"), Some("local"))
    );
    assert_eq!(done["requested_location"], "square");
    assert_eq!(
        done["links"]["overlay"],
        format!("/v1/localizations/{id}/overlay.png")
    );
    assert_eq!(srv.fake.calls_of(&id), 1);

    // A rejection is a result, with its stage and reason.
    let r = srv.submit(2, &[("location", "rejecting")]).await;
    let id2 = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let v = srv.wait_final(&id2).await;
    assert_eq!(v["state"], "done");
    assert_eq!(v["stage"], "validation");
    assert_eq!(v["result"]["status"], "rejected");
    assert_eq!(v["result"]["stage"], "validation");
    assert_eq!(v["result"]["code"], "range-maps-disagree");
    assert!(v["result"]["camera"].is_null());
    assert!(v["links"]["overlay"].is_null());

    // No location asked for: the job names the one the result found.
    let r = srv.submit(3, &[]).await;
    let id3 = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let v = srv.wait_final(&id3).await;
    assert_eq!(v["result"]["location"], "square", "{v}");
    assert_eq!(v["location"], "square");
    assert!(v["requested_location"].is_null(), "{v}");

    // Metrics count them.
    let text = srv
        .client
        .get(srv.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(text.contains("gail_queue_depth"), "{text}");
    assert!(text.contains("gail_jobs_total"), "{text}");
    assert!(text.contains("gail_stage_seconds"), "{text}");
    assert!(text.contains("gail_http_requests_total"), "{text}");
    srv.stop().await;
}

async fn list_filters_and_pagination(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    let mut ids = Vec::new();
    for i in 0..5u8 {
        let loc = if i % 2 == 0 { "square" } else { "rejecting" };
        let r = srv
            .submit(10 + i, &[("location", loc), ("client_ref", &format!("ref-{i}"))])
            .await;
        assert_eq!(r.status(), 202);
        ids.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    for id in &ids {
        srv.wait_final(id).await;
    }
    // Walk pages of 2: newest first, every job once.
    let mut seen = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let q = match &cursor {
            Some(c) => format!("/v1/localizations?limit=2&cursor={c}"),
            None => "/v1/localizations?limit=2".into(),
        };
        let (s, v) = srv.get_json(&q).await;
        assert_eq!(s, 200, "{v}");
        let items = v["items"].as_array().unwrap();
        assert!(items.len() <= 2);
        seen.extend(items.iter().map(|j| j["id"].as_str().unwrap().to_string()));
        match v["next_cursor"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => break,
        }
    }
    let mut expected = ids.clone();
    expected.reverse();
    assert_eq!(seen, expected);

    let (_, v) = srv.get_json("/v1/localizations?outcome=rejected").await;
    assert_eq!(v["items"].as_array().unwrap().len(), 2);
    let (_, v) = srv.get_json("/v1/localizations?state=done&location=square").await;
    assert_eq!(v["items"].as_array().unwrap().len(), 3);
    let (_, v) = srv.get_json("/v1/localizations?client_ref=ref-3").await;
    assert_eq!(v["items"][0]["id"], ids[3]);
    let (_, v) = srv.get_json("/v1/localizations?state=queued").await;
    assert!(v["items"].as_array().unwrap().is_empty());
    srv.stop().await;
}

async fn wait_idempotency_and_raw_bodies(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    // ?wait= answers 200 with the result when ready in time.
    let form = reqwest::multipart::Form::new().part(
        "image",
        reqwest::multipart::Part::bytes(jpeg(3))
            .mime_str("image/jpeg")
            .unwrap(),
    );
    let r = srv
        .client
        .post(srv.url("/v1/localizations?wait=10"))
        .multipart(form)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["state"], "done");
    assert_eq!(v["result"]["status"], "accepted");

    // A raw PNG body with the fields in the query.
    let r = srv
        .client
        .post(srv.url("/v1/localizations?wait=10&location=rejecting&focal_px=812.5&client_ref=raw"))
        .header("content-type", "image/png")
        .body(png(20, 10))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["media_type"], "image/png");
    assert_eq!(v["focal_px"], 812.5);
    assert_eq!(v["client_ref"], "raw");
    assert_eq!(v["result"]["status"], "rejected");
    assert_eq!(v["hint"], Value::Null);

    // A position hint, in the query and as form fields: stored, shown, and
    // handed to the localizer as the caller's.
    let r =
        srv.client
            .post(srv.url(
                "/v1/localizations?wait=10&hint_latitude=43.7228&hint_longitude=10.3966&hint_radius_m=40",
            ))
            .header("content-type", "image/png")
            .body(png(20, 12))
            .send()
            .await
            .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(
        v["hint"],
        serde_json::json!({"latitude": 43.7228, "longitude": 10.3966, "radius_m": 40.0})
    );
    let given = srv.fake.hints.lock().unwrap()[v["id"].as_str().unwrap()].expect("a hint");
    assert_eq!(
        (
            given.latitude_deg,
            given.longitude_deg,
            given.radius_m,
            given.from_gps
        ),
        (43.7228, 10.3966, 40.0, false)
    );
    let form = reqwest::multipart::Form::new()
        .part(
            "image",
            reqwest::multipart::Part::bytes(jpeg(9))
                .mime_str("image/jpeg")
                .unwrap(),
        )
        .text("hint_latitude", "-33.8568")
        .text("hint_longitude", "151.2153")
        .text("hint_radius_m", "25");
    let r = srv
        .client
        .post(srv.url("/v1/localizations?wait=10"))
        .multipart(form)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["hint"]["latitude"], -33.8568);
    assert_eq!(v["hint"]["radius_m"], 25.0);
    let given = srv.fake.hints.lock().unwrap()[v["id"].as_str().unwrap()].expect("a hint");
    assert_eq!(given.longitude_deg, 151.2153);

    // Idempotency-Key: a retry returns the same job and queues nothing.
    let send = |seed: u8, key: &'static str| {
        let form = reqwest::multipart::Form::new().part(
            "image",
            reqwest::multipart::Part::bytes(jpeg(seed))
                .mime_str("image/jpeg")
                .unwrap(),
        );
        srv.client
            .post(srv.url("/v1/localizations"))
            .header("idempotency-key", key)
            .multipart(form)
            .send()
    };
    let first: Value = send(4, "retry-me").await.unwrap().json().await.unwrap();
    let id = first["id"].as_str().unwrap().to_string();
    srv.wait_final(&id).await;
    let again = send(4, "retry-me").await.unwrap();
    assert_eq!(again.status(), 200);
    assert_eq!(again.headers()["idempotent-replayed"], "true");
    let again: Value = again.json().await.unwrap();
    assert_eq!(again["id"], id);
    assert_eq!(srv.fake.calls_of(&id), 1);
    // The same key for another photo is refused.
    let other = send(5, "retry-me").await.unwrap();
    assert_problem(other, 422, "idempotency-key-reused").await;
    srv.stop().await;
}

async fn cancel_overlay_promote(b: Backend) {
    let srv = TestServer::start(Opts::new(b).toml("[jobs]\nworkers = 1")).await;
    srv.fake.gate.close();
    // The one worker is busy with a slow job; the next one waits in the queue.
    let slow: Value = srv.submit(6, &[("location", "slow")]).await.json().await.unwrap();
    let slow_id = slow["id"].as_str().unwrap().to_string();
    let fake = srv.fake.clone();
    eventually(10, "the slow job to run", || {
        fake.running.load(std::sync::atomic::Ordering::SeqCst) == 1
    })
    .await;
    let queued: Value = srv
        .submit(7, &[("location", "square")])
        .await
        .json()
        .await
        .unwrap();
    let queued_id = queued["id"].as_str().unwrap().to_string();
    // Progress is reported while it runs.
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    loop {
        let (_, v) = srv.get_json(&format!("/v1/localizations/{slow_id}")).await;
        assert_eq!(v["state"], "running");
        if v["stage"] == "calibration" {
            break;
        }
        assert!(std::time::Instant::now() < deadline, "no progress reported: {v}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }

    let r = srv
        .client
        .delete(srv.url(&format!("/v1/localizations/{queued_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap()["state"], "cancelled");
    let r = srv
        .client
        .delete(srv.url(&format!("/v1/localizations/{slow_id}")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "not-cancellable").await;
    let r = srv
        .client
        .get(srv.url(&format!("/v1/localizations/{slow_id}/overlay.png")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "not-ready").await;

    srv.fake.gate.open();
    let v = srv.wait_final(&slow_id).await;
    assert_eq!(v["state"], "done");
    assert_eq!(srv.fake.calls_of(&queued_id), 0, "a cancelled job never runs");

    let r = srv
        .client
        .get(srv.url(&format!("/v1/localizations/{slow_id}/overlay.png")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["content-type"], "image/png");
    let bytes = r.bytes().await.unwrap();
    assert!(bytes.starts_with(b"\x89PNG"));

    let r = srv
        .client
        .post(srv.url(&format!("/v1/localizations/{slow_id}/promote")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap()["items"][0]["name"], "slow");
    let r = srv
        .client
        .post(srv.url(&format!("/v1/localizations/{slow_id}/promote")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "already-promoted").await;
    let (_, v) = srv.get_json(&format!("/v1/localizations/{slow_id}")).await;
    assert_eq!(v["promoted"], true);

    // A rejected photo has no overlay and cannot be promoted.
    let rej: Value = srv
        .submit(8, &[("location", "rejecting")])
        .await
        .json()
        .await
        .unwrap();
    let rej_id = rej["id"].as_str().unwrap();
    srv.wait_final(rej_id).await;
    let r = srv
        .client
        .get(srv.url(&format!("/v1/localizations/{rej_id}/overlay.png")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "not-accepted").await;
    let r = srv
        .client
        .post(srv.url(&format!("/v1/localizations/{rej_id}/promote")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "not-accepted").await;
    srv.stop().await;
}

async fn panics_and_time_limits_fail_the_job_only(b: Backend) {
    let srv = TestServer::start(Opts::new(b).toml("[jobs]\nworkers = 1\ntimeout_seconds = 1")).await;
    let p: Value = srv
        .submit(9, &[("location", "panicky")])
        .await
        .json()
        .await
        .unwrap();
    let v = srv.wait_final(p["id"].as_str().unwrap()).await;
    assert_eq!(v["state"], "failed");
    let err = v["error"].as_str().unwrap();
    assert!(err.contains("panicked") && err.contains("boom"), "{err}");
    assert!(v["result"].is_null());

    srv.fake.gate.close();
    let t: Value = srv
        .submit(10, &[("location", "slow")])
        .await
        .json()
        .await
        .unwrap();
    let v = srv.wait_final(t["id"].as_str().unwrap()).await;
    assert_eq!(v["state"], "failed");
    assert!(v["error"].as_str().unwrap().contains("time limit"), "{v}");

    // The same single worker goes on.
    let ok: Value = srv.submit(11, &[]).await.json().await.unwrap();
    let v = srv.wait_final(ok["id"].as_str().unwrap()).await;
    assert_eq!(v["state"], "done");
    srv.stop().await;
}

async fn queue_bounds(b: Backend) {
    let srv = TestServer::start(
        Opts::new(b)
            .toml("[jobs]\nworkers = 1\nmax_queued = 3\nmax_queued_per_client = 2\nretry_after_seconds = 7"),
    )
    .await;
    srv.fake.gate.close();
    let first: Value = srv
        .submit(12, &[("location", "slow")])
        .await
        .json()
        .await
        .unwrap();
    let fake = srv.fake.clone();
    eventually(10, "the worker to be busy", || {
        fake.running.load(std::sync::atomic::Ordering::SeqCst) == 1
    })
    .await;
    let mut accepted = vec![first["id"].as_str().unwrap().to_string()];
    for seed in 13..15 {
        let r = srv.submit(seed, &[("location", "square")]).await;
        assert_eq!(r.status(), 202);
        accepted.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    // Two queued for this (anonymous) client: the per-client bound answers 429.
    let r = srv.submit(15, &[]).await;
    assert_eq!(r.headers()["retry-after"], "7");
    assert_problem(r, 429, "too-many-jobs").await;
    srv.fake.gate.open();
    for id in &accepted {
        assert_eq!(
            srv.wait_final(id).await["state"],
            "done",
            "nothing accepted is dropped"
        );
    }
    srv.stop().await;

    // The global bound answers 503.
    let srv =
        TestServer::start(Opts::new(b).toml("[jobs]\nworkers = 1\nmax_queued = 1\nretry_after_seconds = 3"))
            .await;
    srv.fake.gate.close();
    srv.submit(16, &[("location", "slow")]).await;
    let fake = srv.fake.clone();
    eventually(10, "the worker to be busy", || {
        fake.running.load(std::sync::atomic::Ordering::SeqCst) == 1
    })
    .await;
    assert_eq!(srv.submit(17, &[]).await.status(), 202);
    let r = srv.submit(18, &[]).await;
    assert_eq!(r.headers()["retry-after"], "3");
    assert_problem(r, 503, "queue-full").await;
    srv.fake.gate.open();
    srv.stop().await;
}

async fn locations_admin(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    let (s, v) = srv.get_json("/v1/locations").await;
    assert_eq!(s, 200);
    assert_eq!(v["items"].as_array().unwrap().len(), 4);
    let (s, v) = srv.get_json("/v1/locations/square").await;
    assert_eq!((s, v["name"].as_str()), (200, Some("square")));
    let r = srv
        .client
        .get(srv.url("/v1/locations/atlantis"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;

    let root = srv.shared.data_dir.join("locations");
    std::fs::create_dir_all(root.join("sites/piazza")).unwrap();
    std::fs::create_dir_all(root.join("sites/broken-one")).unwrap();
    let post = |path: &str| {
        srv.client
            .post(srv.url("/v1/locations"))
            .json(&serde_json::json!({ "path": path }))
            .send()
    };
    for bad in ["../../etc", "/etc", "sites/../../x"] {
        assert_problem(post(bad).await.unwrap(), 400, "path-outside-root").await;
    }
    assert_problem(post("sites/broken-one").await.unwrap(), 422, "invalid-location").await;
    assert_problem(post("sites/nowhere").await.unwrap(), 422, "invalid-location").await;
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .body("{")
        .header("content-type", "application/json")
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-json").await;

    let r = post("sites/piazza").await.unwrap();
    assert_eq!(r.status(), 201);
    assert_eq!(r.json::<Value>().await.unwrap()["name"], "piazza");
    let r = srv
        .client
        .post(srv.url("/v1/locations/piazza/reload"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    // A job may now name it.
    let r = srv.submit(19, &[("location", "piazza")]).await;
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    srv.wait_final(&id).await;
    let r = srv
        .client
        .delete(srv.url("/v1/locations/piazza"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let r = srv
        .client
        .get(srv.url("/v1/locations/piazza"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    let r = srv
        .client
        .post(srv.url("/v1/locations/piazza/reload"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 404, "not-found").await;
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn registered_locations_survive_a_restart() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let root = srv.shared.data_dir.join("locations");
    std::fs::create_dir_all(root.join("duomo")).unwrap();
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .json(&serde_json::json!({ "path": "duomo" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let shared = srv.shared.clone();
    srv.stop().await;
    let srv = TestServer::start(Opts::new(Backend::Sqlite).share(&shared)).await;
    let (s, _) = srv.get_json("/v1/locations/duomo").await;
    assert_eq!(s, 200);
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn openapi_document_covers_every_route() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let (s, doc) = srv.get_json("/openapi.json").await;
    assert_eq!(s, 200);
    assert!(
        doc["openapi"].as_str().unwrap().starts_with("3.1"),
        "{}",
        doc["openapi"]
    );
    let paths = doc["paths"].as_object().unwrap();
    for (path, methods) in [
        ("/v1/localizations", &["post", "get"][..]),
        ("/v1/localizations/{id}", &["get", "delete"]),
        ("/v1/localizations/{id}/overlay.png", &["get"]),
        ("/v1/localizations/{id}/promote", &["post"]),
        ("/v1/locations", &["get", "post"]),
        ("/v1/locations/{name}", &["get", "delete"]),
        ("/v1/locations/{name}/reload", &["post"]),
        ("/healthz", &["get"]),
        ("/readyz", &["get"]),
        ("/metrics", &["get"]),
    ] {
        for m in methods {
            assert!(
                paths[path].get(*m).is_some(),
                "{m} {path} missing from the OpenAPI document"
            );
        }
    }
    // Registering a location takes a folder path (JSON) or an uploaded archive.
    let register = &paths["/v1/locations"]["post"];
    for ct in ["application/json", "application/x-tar", "application/gzip"] {
        assert!(
            register["requestBody"]["content"].get(ct).is_some(),
            "POST /v1/locations does not document {ct}: {register}"
        );
    }
    for status in ["201", "400", "409", "413", "422"] {
        assert!(
            register["responses"].get(status).is_some(),
            "{status}: {register}"
        );
    }
    assert!(
        register["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == "replace")
    );
    let schemas = doc["components"]["schemas"].as_object().unwrap();
    for s in [
        "JobDoc",
        "LocalizationResult",
        "ProblemDoc",
        "LocationInfo",
        "CameraResult",
    ] {
        assert!(schemas.contains_key(s), "schema {s} missing");
    }
    // Anonymous: no operation asks for a key, and every one may answer the 403 of what
    // anonymous mode refuses.
    assert!(
        doc["components"].get("securitySchemes").is_none(),
        "{}",
        doc["components"]
    );
    for (path, item) in paths {
        for (method, op) in item.as_object().unwrap() {
            assert!(op.get("security").is_none(), "{method} {path} asks for a key");
            assert!(op["responses"].get("401").is_none(), "{method} {path}");
            assert!(op["responses"].get("403").is_some(), "{method} {path}");
        }
    }
    // Each operation has its own operationId, prefixed with what it acts on (a
    // generated client's method names).
    let mut ids = std::collections::BTreeSet::new();
    for (path, item) in paths {
        for (method, op) in item.as_object().unwrap() {
            let id = op["operationId"]
                .as_str()
                .unwrap_or_else(|| panic!("{method} {path}: no operationId"));
            let resource = path.trim_start_matches("/v1/").trim_start_matches('/');
            let prefix = match resource.split('/').next().unwrap_or_default() {
                "" => "web",
                "healthz" | "readyz" | "metrics" => "operations",
                r => r,
            };
            assert!(
                id.starts_with(&format!("{prefix}_")),
                "{method} {path}: operationId {id} is not prefixed {prefix}_"
            );
            assert!(ids.insert(id.to_string()), "operationId {id} twice");
        }
    }
    // What the handlers check, the document says.
    let list = &paths["/v1/localizations"]["get"];
    let param = |op: &Value, name: &str| {
        op["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap_or_else(|| panic!("no parameter {name}: {op}"))["schema"]
            .clone()
    };
    assert_eq!(
        param(list, "outcome")["enum"],
        serde_json::json!(["accepted", "rejected"])
    );
    assert_eq!(param(list, "state")["enum"].as_array().unwrap().len(), 5);
    assert_eq!(
        (
            param(list, "limit")["minimum"].as_u64(),
            param(list, "limit")["maximum"].as_u64()
        ),
        (Some(1), Some(200)),
    );
    assert_eq!(param(list, "cursor")["pattern"], "^[0-9a-f]{32}$");
    for (path, method) in [
        ("/v1/localizations/{id}", "get"),
        ("/v1/localizations/{id}", "delete"),
        ("/v1/localizations/{id}/overlay.png", "get"),
        ("/v1/localizations/{id}/promote", "post"),
    ] {
        let op = &paths[path][method];
        assert_eq!(param(op, "id")["pattern"], "^[0-9a-f]{32}$", "{method} {path}");
        assert!(
            op["responses"].get("400").is_some(),
            "invalid-id: {method} {path}"
        );
        assert!(op["responses"].get("503").is_some(), "{method} {path}");
    }
    let ready = &paths["/readyz"]["get"]["responses"];
    assert!(ready.get("503").is_some(), "{ready}");
    let submit = &paths["/v1/localizations"]["post"];
    assert_eq!(submit["requestBody"]["required"], true);
    assert_eq!(
        submit["requestBody"]["content"]["multipart/form-data"]["schema"]["required"],
        serde_json::json!(["image"])
    );
    assert!(
        submit["responses"]["507"]["headers"].get("Retry-After").is_some(),
        "{submit}"
    );
    // Every documented path answers something other than the 404 fallback.
    for path in paths.keys() {
        let concrete = path
            .replace("{id}", "0123456789abcdef0123456789abcdef")
            .replace("{name}", "square");
        let r = srv.client.get(srv.url(&concrete)).send().await.unwrap();
        if r.status() == 404 {
            let v: Value = r.json().await.unwrap();
            assert!(
                !v["detail"].as_str().unwrap().starts_with("no route"),
                "{path} is not routed"
            );
        }
    }
    srv.stop().await;

    // With keys: `/v1` asks for one (401), admin operations may answer 403, and the
    // open operational endpoints ask for nothing.
    let keys = "[auth]\nkeys = [{ name = \"app\", key = \"client-key-0123456789\", role = \"client\" }]";
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(keys)).await;
    let (_, doc) = srv.get_json("/openapi.json").await;
    assert!(doc["components"]["securitySchemes"]["api_key"].is_object());
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            let admin = op["tags"].as_array().unwrap().iter().any(|t| t == "admin");
            if path.starts_with("/v1/") {
                assert_eq!(
                    op["security"],
                    serde_json::json!([{ "api_key": [] }]),
                    "{method} {path}"
                );
                assert!(op["responses"].get("401").is_some(), "{method} {path}");
                assert_eq!(op["responses"].get("403").is_some(), admin, "{method} {path}");
            } else {
                assert!(op.get("security").is_none(), "{method} {path}");
            }
        }
    }
    srv.stop().await;
}

/// `/readyz` says not ready when the photo store or the database cannot be written,
/// though the database still answers `SELECT 1` (before, it stayed ready).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn readyz_checks_that_storage_and_database_take_writes() {
    use sqlx::Connection;
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let (s, v) = srv.get_json("/readyz").await;
    assert_eq!(
        (s, &v["storage"], &v["database"]),
        (200, &Value::Bool(true), &Value::Bool(true)),
        "{v}"
    );

    // The photo store unwritable: its folder replaced by a file.
    let photos = srv.shared.data_dir.join("photos");
    let aside = srv.shared.data_dir.join("photos.aside");
    std::fs::rename(&photos, &aside).unwrap();
    std::fs::write(&photos, b"not a folder").unwrap();
    let (s, v) = srv.get_json("/readyz").await;
    assert_eq!(
        (s, &v["storage"], &v["ready"]),
        (503, &Value::Bool(false), &Value::Bool(false)),
        "{v}"
    );
    std::fs::remove_file(&photos).unwrap();
    std::fs::rename(&aside, &photos).unwrap();
    assert_eq!(srv.get_json("/readyz").await.0, 200);

    // The database refuses writes (an injected failure) but still answers reads.
    let db = srv.shared.data_dir.join("gail.sqlite");
    let mut c = sqlx::SqliteConnection::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    for sql in [
        "CREATE TRIGGER ro_insert BEFORE INSERT ON write_probe BEGIN SELECT RAISE(ABORT, 'read-only (injected)'); END",
        "CREATE TRIGGER ro_update BEFORE UPDATE ON write_probe BEGIN SELECT RAISE(ABORT, 'read-only (injected)'); END",
    ] {
        sqlx::query(sql).execute(&mut c).await.unwrap();
    }
    let (s, v) = srv.get_json("/readyz").await;
    assert_eq!((s, &v["database"]), (503, &Value::Bool(false)), "{v}");
    srv.stop().await;
}

/// With a multipart body the job's fields may be given in the query too (as schemathesis
/// found, the document allows both at once); a field given in both must agree. A list
/// filter on a client_ref longer than any can be is refused, as documented.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn multipart_fields_may_come_from_the_query_and_must_agree() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let form = |fields: &[(&str, &str)]| {
        let mut f = reqwest::multipart::Form::new().part(
            "image",
            reqwest::multipart::Part::bytes(jpeg(3))
                .file_name("photo.jpg")
                .mime_str("image/jpeg")
                .unwrap(),
        );
        for (k, v) in fields {
            f = f.text(k.to_string(), v.to_string());
        }
        f
    };
    let r = srv
        .client
        .post(srv.url("/v1/localizations?location=rejecting&client_ref=from-query"))
        .multipart(form(&[("client_ref", "from-query")]))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202, "{:?}", r.text().await);
    let v: Value = r.json().await.unwrap();
    assert_eq!(
        (v["requested_location"].as_str(), v["client_ref"].as_str()),
        (Some("rejecting"), Some("from-query")),
        "{v}"
    );
    let r = srv
        .client
        .post(srv.url("/v1/localizations?client_ref=one"))
        .multipart(form(&[("client_ref", "another")]))
        .send()
        .await
        .unwrap();
    let v = assert_problem(r, 422, "conflicting-fields").await;
    assert!(v["detail"].as_str().unwrap().contains("client_ref"), "{v}");
    let long = "x".repeat(201);
    let r = srv
        .client
        .get(srv.url(&format!("/v1/localizations?client_ref={long}")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 400, "invalid-parameter").await;
    srv.stop().await;
}
