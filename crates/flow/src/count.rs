//! Checked conversion of a computed float to a count (cells, samples, periods): a
//! plain `as usize` turns NaN into 0 and saturates infinity, and a count near
//! `usize::MAX` then wraps to 0 in the next addition, so a bad input ended as an index
//! out of bounds far from its cause. Here it is an error naming what was counted.

use crate::FlowError;

/// `x.ceil()` as a count of `what`, required to be at most `max`.
///
/// # Errors
/// [`FlowError::BadCount`] when `x` is NaN, negative or its ceiling exceeds `max`.
pub fn ceil_count(x: f64, what: &'static str, max: usize) -> Result<usize, FlowError> {
    let c = x.ceil();
    // `max as f64` may round up for huge `max`; the integer check below is exact
    if c >= 0.0 && c <= max as f64 && (c as usize) <= max {
        Ok(c as usize)
    } else {
        Err(FlowError::BadCount {
            what,
            value: x,
            max,
        })
    }
}

/// `x.ceil()` as a count of `what`, capped at `max` (a prediction that may exceed the
/// allowed count, which the caller then tries at `max`).
///
/// # Errors
/// [`FlowError::BadCount`] when `x` is NaN or negative.
pub fn ceil_count_capped(x: f64, what: &'static str, max: usize) -> Result<usize, FlowError> {
    if x > max as f64 {
        return Ok(max);
    }
    ceil_count(x, what, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_their_errors() {
        assert_eq!(ceil_count(2.1, "cells", 10).unwrap(), 3);
        assert_eq!(ceil_count(-0.0, "cells", 10).unwrap(), 0);
        assert_eq!(ceil_count(10.0, "cells", 10).unwrap(), 10);
        for bad in [10.5, f64::NAN, f64::INFINITY, -1.0, 1e300] {
            let e = ceil_count(bad, "cells per period", 10).unwrap_err();
            assert!(
                matches!(
                    e,
                    FlowError::BadCount {
                        what: "cells per period",
                        max: 10,
                        ..
                    }
                ),
                "{bad}: {e}"
            );
            assert!(e.to_string().contains("cells per period"), "{e}");
        }
        assert_eq!(ceil_count_capped(1e300, "cells", 64).unwrap(), 64);
        assert_eq!(ceil_count_capped(f64::INFINITY, "cells", 64).unwrap(), 64);
        assert!(ceil_count_capped(f64::NAN, "cells", 64).is_err());
        assert!(ceil_count(1e19, "x", usize::MAX).is_ok());
    }
}
