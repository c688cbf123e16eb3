//! Minimal and linear solvers (pure functions on geometry).
//!
//! Relative pose and structure: `five_point`, `eight_point`, `essential`,
//! `triangulation`, `similarity`.

pub mod eight_point;
pub mod essential;
pub mod five_point;
mod poly;
pub mod similarity;
#[cfg(test)]
pub(crate) mod test_support;
pub mod triangulation;
