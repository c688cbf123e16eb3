//! The HTTP service (`gail serve`): a thin shell around a [`Localizer`].
//!
//! - [`config`]: layered settings; [`startup`]: binding, start, graceful stop;
//!   [`http`]: the listener (header read timeout, connection cap);
//! - [`routes`]: the `/v1` API, health, metrics, OpenAPI; [`problem`]: RFC 9457 errors;
//! - [`exposition`]: the metrics' catalog (HELP texts) and the process metrics;
//! - [`jobs`]: worker pool and queue housekeeping; [`db`]: SQLite / PostgreSQL job store;
//! - [`promotion`]: self-training, by an admin or automatically (`jobs.auto_promote`);
//! - [`cluster`]: nodes on one database: the catalog of locations, what each node holds,
//!   location files and photos as blobs in PostgreSQL;
//! - [`photo`]: upload checks and the content-addressed photo store;
//! - [`conditional`]: ETags and 304 for what the web page downloads;
//! - [`auth`]: API keys and roles; [`webhook`]: signed callbacks; [`telemetry`]: logs.
//!
//! The pipeline is behind the [`Localizer`] trait ([`localizer`]): `gail serve` runs
//! [`pipeline_localizer::PipelineLocalizer`]; the tests run stand-ins behind the same trait.

pub mod api;
pub mod assets;
pub mod auth;
pub mod clock;
pub mod cluster;
pub mod conditional;
pub mod config;
pub mod db;
pub mod error;
pub mod exposition;
pub mod http;
pub mod jobs;
pub mod localizer;
pub mod node;
pub mod photo;
pub mod pipeline_localizer;
pub mod problem;
pub mod promotion;
pub mod result_schema;
pub mod routes;
pub mod startup;
pub mod state;
pub mod telemetry;
pub mod webhook;

pub use error::ServiceError;
pub use localizer::{LocalizeError, LocalizeRequest, Localizer, LocationInfo};
pub use startup::Application;
