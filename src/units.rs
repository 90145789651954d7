//! Units, the lowest layer with [`crate::ids`] ([`crate::model`] re-exports them). Time is integer seconds and distance integer metres inside the core; floats appear only at I/O,
//! in LP adapters and in metrics. A float read from a file is rounded once, to the nearest integer
//! (halves away from zero), by [`round_to_i64`].

/// Seconds since the start of the scenario day (or a duration in seconds).
pub type Seconds = i64;
/// Metres.
pub type Metres = i64;

/// Largest absolute time accepted in an input file: about 31,700 years. Far below `i64::MAX`, so sums of
/// thousands of times and travel times can never overflow.
pub const MAX_ABS_TIME: Seconds = 1_000_000_000_000;

/// Rounds a finite float to the nearest integer, halves away from zero. `None` for NaN, infinities and
/// values outside `±MAX_ABS_TIME`.
pub fn round_to_i64(x: f64) -> Option<i64> {
    if !x.is_finite() || x.abs() > MAX_ABS_TIME as f64 {
        return None;
    }
    Some(x.round() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_rule() {
        assert_eq!(round_to_i64(19.5), Some(20));
        assert_eq!(round_to_i64(-19.5), Some(-20));
        assert_eq!(round_to_i64(19.49), Some(19));
        assert_eq!(round_to_i64(f64::NAN), None);
        assert_eq!(round_to_i64(f64::INFINITY), None);
        assert_eq!(round_to_i64(1e13), None);
    }
}
