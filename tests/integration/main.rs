//! The integration tests: one binary (faster to link than one per file),
//! one module per area.

mod calibrate;
mod data;
mod features;
mod front_door;
mod fuzz_corpus;
mod import;
mod intake;
mod pipeline;
mod service;
mod synth;
mod tidy;
