//! JSON documents of the HTTP API (besides the localization result itself,
//! `engine::result`, and problems, `problem.rs`).

use serde::{Deserialize, Serialize};

use crate::engine::result::LocalizationResult;

use super::clock::rfc3339;
use super::db::{JobRecord, JobState};
use super::localizer::LocationInfo;

/// A localization job.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct JobDoc {
    pub id: String,
    pub state: JobState,
    /// While running: the stage in progress; when rejected: the stage that rejected it.
    pub stage: Option<String>,
    /// The location the photo was localized on once the result names one
    /// (`result.location`), the location asked for until then (null: none
    /// asked for and no result yet).
    pub location: Option<String>,
    /// The location asked for at submission (null: every loaded location
    /// was searched).
    #[serde(default)]
    pub requested_location: Option<String>,
    pub focal_px: Option<f64>,
    /// The position hint given at submission (null: none; the photo's EXIF
    /// GPS, when it has one, then serves as the hint).
    #[serde(default)]
    pub hint: Option<HintDoc>,
    pub client_ref: Option<String>,
    pub callback_url: Option<String>,
    pub media_type: String,
    pub width: u32,
    pub height: u32,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// How many times a worker started the job (more than one after a crash).
    pub attempts: u32,
    /// The localization result (README.md, "The result JSON") once `state` is `done`.
    #[schema(value_type = Option<super::result_schema::LocalizationResult>)]
    pub result: Option<LocalizationResult>,
    /// Why the job failed (`state` = `failed`).
    pub error: Option<String>,
    pub webhook: Option<WebhookDoc>,
    /// Whether the photo joined its location's support set: promoted by an admin
    /// (`POST …/promote`) or, under `jobs.auto_promote`, by the worker once the result
    /// was stored (so a job may turn promoted shortly after it is done).
    pub promoted: bool,
    pub links: JobLinks,
}

/// A submission's position hint: WGS 84 degrees and a radius in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct HintDoc {
    pub latitude: f64,
    pub longitude: f64,
    pub radius_m: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WebhookDoc {
    /// pending | delivered | failed
    pub state: String,
    pub attempts: u32,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct JobLinks {
    #[serde(rename = "self")]
    pub self_: String,
    /// Present when the job was accepted.
    pub overlay: Option<String>,
}

impl JobDoc {
    pub fn from_record(j: &JobRecord) -> Self {
        let result: Option<LocalizationResult> =
            j.result.as_deref().and_then(|s| serde_json::from_str(s).ok());
        let accepted = result.as_ref().is_some_and(|r| r.is_accepted());
        let self_ = format!("/v1/localizations/{}", j.id);
        JobDoc {
            id: j.id.clone(),
            state: j.state,
            stage: j.stage.clone(),
            location: result
                .as_ref()
                .and_then(|r| r.location.clone())
                .or_else(|| j.location.clone()),
            requested_location: j.location.clone(),
            focal_px: j.focal_px,
            hint: j.hint.map(|h| HintDoc {
                latitude: h.latitude_deg,
                longitude: h.longitude_deg,
                radius_m: h.radius_m,
            }),
            client_ref: j.client_ref.clone(),
            callback_url: j.callback_url.clone(),
            media_type: j.media_type.clone(),
            width: j.width as u32,
            height: j.height as u32,
            created_at: rfc3339(j.created_at),
            started_at: j.started_at.map(rfc3339),
            finished_at: j.finished_at.map(rfc3339),
            attempts: j.attempts as u32,
            result,
            error: j.error.clone(),
            webhook: j.webhook_state.as_ref().map(|s| WebhookDoc {
                state: s.clone(),
                attempts: j.webhook_attempts as u32,
            }),
            promoted: j.promoted_at.is_some(),
            links: JobLinks {
                overlay: accepted.then(|| format!("{self_}/overlay.png")),
                self_,
            },
        }
    }
}

/// A page of jobs, newest first.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct JobPage {
    pub items: Vec<JobDoc>,
    /// Pass as `cursor` to get the next page; null on the last page.
    pub next_cursor: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct LocationList {
    pub items: Vec<ClusterLocation>,
}

/// A location of the cluster: as this node has it (`ready`: loaded here), or as the
/// node holding it (or the catalog) describes it, with the nodes that hold it.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ClusterLocation {
    #[serde(flatten)]
    pub info: LocationInfo,
    /// The catalog's version: the SHA-256 of the location's manifest (its files and their
    /// hashes). Null for a location in no catalog (only its node has it).
    pub version: Option<String>,
    /// The live nodes holding it loaded, and which version each holds.
    pub nodes: Vec<LocationHolder>,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct LocationHolder {
    /// The node's id (unique per process start).
    pub node: String,
    /// Where it is reached (`cluster.advertise`, else its listening address).
    pub addr: String,
    /// The version it holds (null: a location in no catalog).
    pub version: Option<String>,
    /// Whether it is the node answering.
    pub this_node: bool,
}

/// Register a location stored on the server, under the configured locations root.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RegisterLocation {
    /// Folder relative to the locations root (`locations.root`); cannot leave it.
    /// Each part a plain name (the schema is stricter than the check: no part begins with
    /// a dot).
    #[schema(min_length = 1, pattern = "^[^/.][^/]*(/[^/.][^/]*)*$")]
    pub path: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Health {
    pub status: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Readiness {
    pub ready: bool,
    /// The database answers and takes writes.
    pub database: bool,
    /// The photo store (under the data directory) takes writes.
    pub storage: bool,
    pub locations: usize,
    /// Whether this server can localize (false for a server built without a pipeline,
    /// which serves locations only).
    pub pipeline: bool,
    /// Whether the locations there were at start (configured folders, the catalog) have
    /// been loaded (or failed to).
    pub loaded: bool,
    /// Locations being loaded in the background now (names, or folders).
    pub loading: Vec<String>,
    /// Locations that failed to load, and why.
    pub failed: std::collections::BTreeMap<String, String>,
}
