//! GAIL: geometry-aware automatic image localization.
//!
//! Layers (each uses only those below it): [`engine`] computes, [`io`] reads
//! and writes, [`cli`] and [`service`] are thin shells. See
//! `ARCHITECTURE.md`.

pub mod cli;
pub mod engine;
pub mod io;
pub mod service;
