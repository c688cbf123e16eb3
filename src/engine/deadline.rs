//! Time limits without clocks.
//!
//! The engine never reads a clock; a stage that must stop in time is handed a
//! [`Deadline`], which the caller (the io layer, the service) backs with a real
//! clock and tests back with a counter.

use std::sync::atomic::{AtomicU64, Ordering};

/// Something a long computation polls to learn it must stop.
pub trait Deadline: Sync {
    /// Whether the computation must stop now (cheap: polled in loops).
    fn expired(&self) -> bool;
}

/// Never expires.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoDeadline;

impl Deadline for NoDeadline {
    fn expired(&self) -> bool {
        false
    }
}

/// Expires after it has been polled `polls` times: deterministic, for tests.
#[derive(Debug)]
pub struct PollBudget {
    left: AtomicU64,
}

impl PollBudget {
    /// A deadline that answers "not expired" `polls` times, then "expired".
    pub fn new(polls: u64) -> Self {
        Self {
            left: AtomicU64::new(polls),
        }
    }
}

impl Deadline for PollBudget {
    fn expired(&self) -> bool {
        self.left
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1))
            .is_err()
    }
}

impl<F: Fn() -> bool + Sync> Deadline for F {
    fn expired(&self) -> bool {
        self()
    }
}

/// Elapsed time, for the timings a result reports. The engine never reads a
/// clock: the shells pass one in (tests pass a fake).
pub trait Stopwatch: Sync {
    /// Milliseconds since an arbitrary fixed origin, non-decreasing.
    fn elapsed_ms(&self) -> f64;
}

/// A stopwatch that never moves: every timing reads 0.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoStopwatch;

impl Stopwatch for NoStopwatch {
    fn elapsed_ms(&self) -> f64 {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poll_budget_counts_down() {
        let d = PollBudget::new(2);
        assert!(!d.expired());
        assert!(!d.expired());
        assert!(d.expired());
        assert!(d.expired());
        assert!(!NoDeadline.expired());
    }
}
