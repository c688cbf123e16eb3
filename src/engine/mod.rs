//! The engine: the GAIL pipeline as pure computation.
//!
//! Invariant: nothing in `engine` touches files, sockets, clocks, the
//! environment, an async runtime, HTTP or SQL. Deadlines and random number
//! generators are passed in; every stage takes an explicit options struct.

pub mod calibrate;
pub mod cmp;
pub mod deadline;
pub mod estimators;
pub mod features;
pub mod geometry;
pub mod mesh;
pub mod optim;
pub mod options;
pub mod pipeline;
pub mod ransac;
pub mod render;
pub mod result;
pub mod retrieval;
pub mod sfm;
pub mod solvers;
pub mod support;
pub mod synth;
pub mod validate;
pub mod variant;
