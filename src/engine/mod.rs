//! The engine: the GAIL pipeline as pure computation.
//!
//! Invariant: nothing in `engine` touches files, sockets, clocks, the
//! environment, an async runtime, HTTP or SQL. Deadlines and random number
//! generators are passed in; every stage takes an explicit options struct.

pub mod deadline;
pub mod geometry;
pub mod mesh;
pub mod ransac;
pub mod retrieval;
pub mod validate;
