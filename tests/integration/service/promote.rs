//! Promotion (the paper's self-training) through the real pipeline: a query of
//! a generated site is localized by `POST /v1/localizations`, promoted by an
//! admin, and from then on is a support photo of its location, in memory and
//! on disk; the refusals (client key, unknown job, rejected job, twice the
//! same job or photo) are problem documents.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use gail::engine::deadline::{Deadline, NoDeadline, NoStopwatch};
use gail::engine::pipeline::{Env, PipelineOptions, Scope, localize};
use gail::engine::synth::{SynthOptions, generate};
use gail::io::image::{PhotoOptions, decode_photo};
use gail::io::location::{Location, read_location_file};
use gail::io::support_cache::{IndexOptions, load_or_build_support};
use gail::service::localizer::{LocalizeRequest, Localizer};
use gail::service::pipeline_localizer::PipelineLocalizer;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use super::support::{Backend, Opts, TestServer, assert_problem};

const CLIENT: &str = "client-key-0123456789abcdef";
const ADMIN: &str = "admin-key-0123456789abcdef";

/// The default generated site (`gail synth --seed 5`: 24 support photos,
/// 640×480, 150k triangles): smaller sites register too few photos.
fn plaza(root: &Path) -> PathBuf {
    let site = generate(&SynthOptions::default(), &mut ChaCha8Rng::seed_from_u64(5));
    gail::io::synth::write_synthetic_location(&site, "plaza", &root.join("plaza"), false).unwrap()
}

async fn submit(srv: &TestServer, photo: &[u8]) -> String {
    let r = srv
        .client
        .post(srv.url("/v1/localizations?location=plaza"))
        .bearer_auth(CLIENT)
        .header("content-type", "image/png")
        .body(photo.to_vec())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// The real pipeline takes seconds a photo (more on a busy machine).
async fn wait_done(srv: &TestServer, id: &str) -> Value {
    let deadline = Instant::now() + Duration::from_secs(600);
    loop {
        let r = srv
            .client
            .get(srv.url(&format!("/v1/localizations/{id}")))
            .bearer_auth(CLIENT)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
        let v: Value = r.json().await.unwrap();
        if matches!(v["state"].as_str(), Some("done" | "failed" | "cancelled")) {
            assert_eq!(v["state"], "done", "{v}");
            return v;
        }
        assert!(Instant::now() < deadline, "job {id} did not finish: {v}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn promote(srv: &TestServer, key: &str, id: &str) -> reqwest::Response {
    srv.client
        .post(srv.url(&format!("/v1/localizations/{id}/promote")))
        .bearer_auth(key)
        .send()
        .await
        .unwrap()
}

const HELD: &str = "held-localization";

/// A deadline that never expires but holds the polls of the thread named
/// [`HELD`] until released (not those of the rayon pool, which the promotion
/// needs too).
#[derive(Default)]
struct Gate {
    state: Mutex<(bool, bool)>, // (polled, released)
    changed: Condvar,
}

impl Gate {
    fn wait_until_polled(&self) {
        let mut s = self.state.lock().unwrap();
        while !s.0 {
            s = self.changed.wait(s).unwrap();
        }
    }

    fn release(&self) {
        self.state.lock().unwrap().1 = true;
        self.changed.notify_all();
    }

    fn released(&self) -> bool {
        self.state.lock().unwrap().1
    }
}

impl Deadline for Gate {
    fn expired(&self) -> bool {
        if std::thread::current().name() != Some(HELD) {
            return false;
        }
        let mut s = self.state.lock().unwrap();
        s.0 = true;
        self.changed.notify_all();
        while !s.1 {
            s = self.changed.wait(s).unwrap();
        }
        false
    }
}

async fn photos_of_plaza(srv: &TestServer) -> u64 {
    let r = srv
        .client
        .get(srv.url("/v1/locations/plaza"))
        .bearer_auth(CLIENT)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    r.json::<Value>().await.unwrap()["photos"].as_u64().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_accepted_photo_is_promoted_into_the_support_set() {
    let root = tempfile::tempdir().unwrap();
    let dir = plaza(root.path());
    let location = Location::open(&dir).unwrap();
    let support_before = location.meta.photos.len();
    let queries = location.queries().unwrap();
    let negatives = location.negatives().unwrap();
    drop(location);
    let config = format!(
        "[locations]\npaths = [{:?}]\n[jobs]\nworkers = 1\ntimeout_seconds = 600\n\
         [auth]\nkeys = [{{ name = \"app\", key = \"{CLIENT}\", role = \"client\" }}, \
         {{ name = \"ops\", key = \"{ADMIN}\", role = \"admin\" }}]",
        dir.to_string_lossy()
    );
    let localizer = Arc::new(PipelineLocalizer::new(PipelineOptions::default()).unwrap());
    let srv =
        TestServer::start_with_localizer(Opts::new(Backend::Sqlite).toml(&config), localizer.clone()).await;
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64);

    // The first query the pipeline accepts (the default site accepts them all).
    let mut accepted = None;
    for file in queries.iter().map(|q| &q.path) {
        let photo = std::fs::read(file).unwrap();
        let id = submit(&srv, &photo).await;
        let v = wait_done(&srv, &id).await;
        if v["result"]["status"] == "accepted" {
            accepted = Some((id, photo, v));
            break;
        }
    }
    let (id, photo, job) = accepted.expect("no query of the generated site was accepted");

    // Refusals first: a client key, an unknown job.
    let r = promote(&srv, CLIENT, &id).await;
    assert_problem(r, 403, "forbidden").await;
    let r = promote(&srv, ADMIN, &"0".repeat(32)).await;
    assert_problem(r, 404, "not-found").await;
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64);

    // A localization running meanwhile (held at its first deadline poll,
    // inside the pipeline) neither delays the promotion nor sees it: it ends
    // on the sites it began with.
    let gate = Arc::new(Gate::default());
    let running = {
        let (localizer, gate, photo) = (Arc::clone(&localizer), Arc::clone(&gate), photo.clone());
        std::thread::Builder::new()
            .name(HELD.into())
            .spawn(move || {
                let request = LocalizeRequest {
                    job_id: "held".into(),
                    location: Some("plaza".into()),
                    focal_px: None,
                    hint: None,
                    media_type: "image/png".into(),
                    width: 0,
                    height: 0,
                };
                localizer.localize(&photo, &request, &|_| {}, &*gate)
            })
            .unwrap()
    };
    gate.wait_until_polled();

    // Promoted: one more support photo, in memory and in location.json.
    let r = tokio::time::timeout(Duration::from_secs(120), promote(&srv, ADMIN, &id))
        .await
        .expect("the promotion waited for a running localization");
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    assert!(!gate.released(), "the localization was still running");
    gate.release();
    let held = running.join().unwrap().expect("the held localization");
    assert_eq!(held.status, gail::engine::result::Status::Accepted, "{held:?}");
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["items"][0]["name"], "plaza");
    assert_eq!(v["items"][0]["photos"], support_before as u64 + 1);
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64 + 1);
    let meta = read_location_file(&dir).unwrap();
    assert_eq!(meta.photos.len(), support_before + 1);
    let entry = meta.photos.last().unwrap();
    assert!(entry.image.starts_with("images/validated/"), "{}", entry.image);
    assert_eq!(
        std::fs::read(dir.join(&entry.image)).unwrap(),
        photo,
        "the upload, as it was"
    );
    let camera = &job["result"]["camera"];
    let stored = gail::engine::geometry::Camera::from(&entry.camera);
    assert_eq!(stored.intrinsics.width as u64, camera["width"].as_u64().unwrap());
    assert!((stored.intrinsics.fx - camera["focal_px"].as_f64().unwrap()).abs() < 1e-9);
    let position = stored.position();
    for i in 0..3 {
        let found = camera["position"][i].as_f64().unwrap();
        assert!((position[i] - found).abs() < 1e-6, "{position} vs {camera}");
    }
    let j: Value = srv
        .client
        .get(srv.url(&format!("/v1/localizations/{id}")))
        .bearer_auth(CLIENT)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(j["promoted"], true, "{j}");

    // Twice the same job; then the same photo again, from another job.
    let r = promote(&srv, ADMIN, &id).await;
    assert_problem(r, 409, "already-promoted").await;
    let again = submit(&srv, &photo).await;
    let v = wait_done(&srv, &again).await;
    if v["result"]["status"] == "accepted" {
        let r = promote(&srv, ADMIN, &again).await;
        let p = assert_problem(r, 409, "already-promoted").await;
        assert!(p["detail"].as_str().unwrap().contains("support set"), "{p}");
    } else {
        eprintln!("the same photo was rejected by another job: its second promotion is not tried");
    }
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64 + 1);

    // A rejected photo (of another site) cannot be promoted.
    assert!(!negatives.is_empty(), "the default site has negatives");
    if let Some(negative) = negatives.first() {
        let rejected = submit(&srv, &std::fs::read(negative).unwrap()).await;
        let v = wait_done(&srv, &rejected).await;
        assert_eq!(v["result"]["status"], "rejected", "{v}");
        let r = promote(&srv, ADMIN, &rejected).await;
        assert_problem(r, 409, "not-accepted").await;
    }
    srv.stop().await;

    // On disk the caches are fresh (read, not rebuilt) and hold the photo, and
    // a photo like it retrieves the promoted one.
    let location = Location::open(&dir).unwrap();
    let caster = gail::engine::mesh::RayCaster::new(&location.mesh, &Default::default());
    let (set, index, report) = load_or_build_support(
        &dir,
        &location,
        &caster,
        &IndexOptions::default(),
        false,
        &|_, _, _| {},
    )
    .unwrap();
    assert!(report.loaded, "{report:?}");
    assert_eq!(set.photos.len(), support_before + 1);
    assert_eq!(index.num_photos(), support_before + 1);
    assert_eq!(set.photos.last().unwrap().name, entry.image);
    drop((set, index, caster, location));
    let sites =
        gail::io::sites::open_sites(std::slice::from_ref(&dir), &Default::default(), &|_, _| {}).unwrap();
    let similar = brighter(&photo);
    let decoded = decode_photo(&similar, &PhotoOptions::default()).unwrap();
    let query = decoded.as_query(None, None);
    let env = Env {
        deadline: &NoDeadline,
        stopwatch: &NoStopwatch,
        progress: &|_| {},
    };
    let scope = Scope {
        site: Some(0),
        exclude: Vec::new(),
    };
    let l = localize(&query, &sites, &scope, &PipelineOptions::default(), 7, &env).unwrap();
    let promoted = sites.sites[0].support.find(&entry.image).unwrap();
    assert!(
        l.trace.selected.iter().any(|(r, _)| r.photo == promoted),
        "the promoted photo was not retrieved: {:?}",
        l.trace.selected
    );
}

/// The photo a little brighter, as another PNG: similar, not the same bytes.
fn brighter(png: &[u8]) -> Vec<u8> {
    let mut img = image::load_from_memory(png).unwrap().to_rgb8();
    for p in img.pixels_mut() {
        for c in &mut p.0 {
            *c = c.saturating_add(12);
        }
    }
    let mut out = Vec::new();
    image::DynamicImage::ImageRgb8(img)
        .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

/// `jobs.auto_promote` through the real pipeline, with the default thresholds: the
/// worker promotes an accepted query of the generated site itself; the job says so,
/// and the location has one more support photo, in memory and in location.json.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_accepted_photo_is_promoted_automatically() {
    let root = tempfile::tempdir().unwrap();
    let dir = plaza(root.path());
    let location = Location::open(&dir).unwrap();
    let support_before = location.meta.photos.len();
    let queries = location.queries().unwrap();
    drop(location);
    let config = format!(
        "[locations]\npaths = [{:?}]\n[jobs]\nworkers = 1\ntimeout_seconds = 600\nauto_promote = true\n\
         [auth]\nkeys = [{{ name = \"app\", key = \"{CLIENT}\", role = \"client\" }}]",
        dir.to_string_lossy()
    );
    let localizer = Arc::new(PipelineLocalizer::new(PipelineOptions::default()).unwrap());
    let srv = TestServer::start_with_localizer(Opts::new(Backend::Sqlite).toml(&config), localizer).await;
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64);

    let photo = std::fs::read(&queries[0].path).unwrap();
    let id = submit(&srv, &photo).await;
    let v = wait_done(&srv, &id).await;
    assert_eq!(v["result"]["status"], "accepted", "{v}");
    let result: gail::engine::result::LocalizationResult =
        serde_json::from_value(v["result"].clone()).unwrap();
    let settings = gail::service::config::Settings::from_toml("").unwrap();
    gail::service::promotion::auto_promote_verdict(&settings.jobs, &result)
        .expect("a query of the generated site passes the default thresholds");
    eprintln!("quality of the promoted query: {}", v["result"]["quality"]);

    let deadline = Instant::now() + Duration::from_secs(300);
    let job = loop {
        let j: Value = srv
            .client
            .get(srv.url(&format!("/v1/localizations/{id}")))
            .bearer_auth(CLIENT)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if j["promoted"] == true {
            break j;
        }
        assert!(Instant::now() < deadline, "not promoted: {j}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(job["result"], v["result"], "the job keeps its result");
    assert_eq!(photos_of_plaza(&srv).await, support_before as u64 + 1);
    let meta = read_location_file(&dir).unwrap();
    assert_eq!(meta.photos.len(), support_before + 1);
    let entry = meta.photos.last().unwrap();
    assert!(entry.image.starts_with("images/validated/"), "{}", entry.image);
    assert_eq!(std::fs::read(dir.join(&entry.image)).unwrap(), photo);
    srv.stop().await;
}
