//! Integration tests of the HTTP service (issue 8): a real server on a free
//! loopback port, a fresh data directory and SQLite database per test, and the
//! same cases against PostgreSQL when GAIL_TEST_POSTGRES_URL is set.

pub mod support;

mod api;
mod auth;
mod auto_promote;
mod bad_input;
mod cluster;
mod crash;
mod faults;
mod hardening;
mod jobs;
mod promote;
mod queue;
mod upload;
mod web;
mod webhook;
