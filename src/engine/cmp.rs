//! NaN-refusing float tests.
//!
//! A check written `!(x > 0.0)` is deliberate: it refuses NaN together with
//! the values that are not above zero, where `x <= 0.0` would let NaN
//! through. Clippy (`neg_cmp_op_on_partial_ord`) finds that form hard to read,
//! rightly: these two functions name it, so that `if not_above(scale, 0.0)
//! { refuse }` says what it refuses. Each is exactly the negated comparison
//! (no reordering, the same result for every input).

/// `!(a > b)`: `a` is at most `b`, or either is NaN. `not_above(x, 0.0)` is
/// true unless `x` is a positive number; `not_above(b, a)` is `!(a < b)`.
#[inline]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the one place: this is what the function names
pub fn not_above(a: f64, b: f64) -> bool {
    !(a > b)
}

/// `!(a <= b)`: `a` exceeds `b`, or either is NaN. `not_at_most(err, max)` is
/// true unless `err` is a number within `max`; `not_at_most(b, a)` is
/// `!(a >= b)`.
#[inline]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the one place: this is what the function names
pub fn not_at_most(a: f64, b: f64) -> bool {
    !(a <= b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_refused_either_side() {
        assert!(not_above(0.0, 0.0) && not_above(-1.0, 0.0) && !not_above(1.0, 0.0));
        assert!(not_above(f64::NAN, 0.0) && not_above(1.0, f64::NAN));
        assert!(!not_at_most(0.0, 0.0) && !not_at_most(-1.0, 0.0) && not_at_most(1.0, 0.0));
        assert!(not_at_most(f64::NAN, 0.0) && not_at_most(1.0, f64::NAN));
    }
}
