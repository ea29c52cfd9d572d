//! The mission clock's units. Scenarios and results speak seconds; inside the simulation every
//! instant is a whole number of microseconds since the mission started (`u64`), so events are
//! ordered exactly — two events at the same instant compare equal on every platform — and a
//! duration added to an instant never rounds differently depending on how far the mission has run.
//!
//! Conversions happen at the edges: a key in seconds becomes microseconds when the simulation is
//! built ([`micros`], to the nearest microsecond), and an instant becomes seconds when it is
//! reported ([`seconds`]). Both are single IEEE operations, correctly rounded everywhere.

/// Microseconds in a second.
pub const MICROS_PER_SECOND: u64 = 1_000_000;

/// An instant or span of microseconds, in seconds.
pub fn seconds(us: u64) -> f64 {
    us as f64 / MICROS_PER_SECOND as f64
}

/// `s` seconds as whole microseconds, to the nearest one. `s` is a validated time (finite, at
/// least 0, at most [`mdl_core::bounds::MAX_SECONDS`] or a duration computed from validated keys);
/// anything else saturates rather than wrapping.
pub fn micros(s: f64) -> u64 {
    (s * MICROS_PER_SECOND as f64).round() as u64
}

/// A command's duration of `s` seconds as microseconds: at least one, so every command moves the
/// clock on and two commands of one robot never share an instant.
pub fn duration_micros(s: f64) -> u64 {
    micros(s).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_and_micros_round_trip_on_the_microsecond_grid() {
        for us in [0, 1, 999_999, 1_000_000, 123_456_789, 1_000_000_000_000] {
            assert_eq!(micros(seconds(us)), us);
        }
        assert_eq!(micros(0.1), 100_000);
        assert_eq!(micros(0.3), 300_000);
        assert_eq!(micros(1.0 / 3.0), 333_333);
        assert_eq!(duration_micros(0.0), 1);
        assert_eq!(duration_micros(1e-9), 1);
        assert_eq!(micros(f64::NAN), 0);
        assert_eq!(micros(1e300), u64::MAX);
    }
}
