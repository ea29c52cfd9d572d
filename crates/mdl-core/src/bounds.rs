//! The ranges every number of a scenario is held to, in one place.
//!
//! "Finite and > 0" is not enough: a step of 1e308 world units times a robot radius overflows to
//! infinity, and a reach of 1e300 world units sizes a loop that never ends. Every length, angle
//! and factor a scenario can set is therefore bounded here, so that every quantity derived from
//! them (a product of a few of them, a square, a count of cells along a length) stays finite and
//! every loop they size stays bounded. The bounds are far beyond any mission this simulator is
//! for (the dissertation's world is 100 × 100 units), so they refuse only nonsense.
//!
//! Each crate checks its own keys with these bounds and reports the error in its own type, naming
//! the key; `docs/scenarios.md` lists them.

use crate::math;
use std::fmt;

/// The longest length, and the largest coordinate magnitude, anywhere in a scenario: 10⁶ world
/// units. Squares of lengths (1e12) and products with the largest factor (1e9) stay far from
/// overflow, and an f64 still resolves 10⁻¹⁰ units at this magnitude.
pub const MAX_LENGTH: f64 = 1e6;

/// The largest angle magnitude in degrees (rotations as written, headings): 10⁶°.
pub const MAX_ANGLE_DEG: f64 = 1e6;

/// The largest dimensionless factor (traction, movement error per unit, step in radii): 10³.
pub const MAX_FACTOR: f64 = 1e3;

/// The largest time in seconds a moving obstacle's path point may name: 10¹².
pub const MAX_PATH_TIME: f64 = 1e12;

/// The longest span of simulated time anywhere in a scenario (a time limit, a latency, a fault's
/// instant): 10⁶ s, about 11.6 days. Microseconds of it fit a `u64` a million times over.
pub const MAX_SECONDS: f64 = 1e6;

/// The shortest time a command may be set to take: 1 ms. Every command takes at least this long
/// (a program cannot issue commands faster than 1000 a second), so a mission's history grows with
/// its simulated time, never without bound within it.
pub const MIN_COMMAND_SECONDS: f64 = 1e-3;

/// Sensors of one kind (sonars, lasers) on one configuration: at most 1024. Every scan reads
/// each sensor, and the sonar statement stores one range per sonar.
pub const MAX_SENSORS: usize = 1024;

/// Configurations of one robot: at most 64.
pub const MAX_CONFIGS: usize = 64;

/// A closed or half-open interval a number must lie in (finite, always).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The lower end.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// The upper end, always allowed.
    pub max: f64,
}

impl Bound {
    /// A length that must be positive: (0, [`MAX_LENGTH`]].
    pub const LENGTH: Bound = Bound::above(0.0, MAX_LENGTH);
    /// A length that may be 0: [0, [`MAX_LENGTH`]].
    pub const LENGTH_OR_ZERO: Bound = Bound::from(0.0, MAX_LENGTH);
    /// A coordinate or signed offset: [−[`MAX_LENGTH`], [`MAX_LENGTH`]].
    pub const COORDINATE: Bound = Bound::from(-MAX_LENGTH, MAX_LENGTH);
    /// An angle in degrees: [−[`MAX_ANGLE_DEG`], [`MAX_ANGLE_DEG`]].
    pub const ANGLE_DEG: Bound = Bound::from(-MAX_ANGLE_DEG, MAX_ANGLE_DEG);
    /// An angle in radians, the same range as [`Bound::ANGLE_DEG`].
    pub const ANGLE_RAD: Bound = Bound::from(
        -MAX_ANGLE_DEG * std::f64::consts::PI / 180.0,
        MAX_ANGLE_DEG * std::f64::consts::PI / 180.0,
    );
    /// A factor that must be positive: (0, [`MAX_FACTOR`]].
    pub const FACTOR: Bound = Bound::above(0.0, MAX_FACTOR);
    /// A factor that may be 0: [0, [`MAX_FACTOR`]].
    pub const FACTOR_OR_ZERO: Bound = Bound::from(0.0, MAX_FACTOR);

    /// An instant or a span of simulated time that may be 0, seconds: [0, [`MAX_SECONDS`]].
    pub const SECONDS_OR_ZERO: Bound = Bound::from(0.0, MAX_SECONDS);
    /// How long one command takes, seconds: [[`MIN_COMMAND_SECONDS`], [`MAX_SECONDS`]].
    pub const COMMAND_SECONDS: Bound = Bound::from(MIN_COMMAND_SECONDS, MAX_SECONDS);

    /// [min, max].
    pub const fn from(min: f64, max: f64) -> Bound {
        Bound {
            min,
            min_inclusive: true,
            max,
        }
    }

    /// (min, max].
    pub const fn above(min: f64, max: f64) -> Bound {
        Bound {
            min,
            min_inclusive: false,
            max,
        }
    }

    /// Whether `v` lies in the bound; NaN and infinities never do.
    pub fn contains(&self, v: f64) -> bool {
        let low = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        // NaN fails both comparisons, and ±inf fails one: "finite" needs no separate test.
        low && v <= self.max
    }

    /// `Ok` when `v` lies in the bound; otherwise why not, as "must be a finite number in (0, 1e6]".
    pub fn check(&self, v: f64) -> Result<(), String> {
        if self.contains(v) {
            Ok(())
        } else {
            Err(format!("must be a finite number in {self}"))
        }
    }
}

/// A number as an error message shows it: the shortest text that reads back as the same value,
/// in exponent form when large or small (`1e308`, not 309 digits), without a trailing `.0`.
pub fn show(v: f64) -> String {
    let s = format!("{v:?}");
    match s.strip_suffix(".0") {
        Some(whole) => whole.to_string(),
        None => s,
    }
}

/// A bound for error messages: `(0, 1e6]`, `[-1e6, 1e6]`, `[0, 360]`.
impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_inclusive { '[' } else { '(' };
        write!(f, "{open}{}, {}]", end(self.min), end(self.max))
    }
}

/// A bound's end as people write it: `1e6` rather than `1000000`, `0.5` as it is.
fn end(v: f64) -> String {
    if v != 0.0 && v.abs() >= 1e4 && math::log10(v.abs()).fract() == 0.0 {
        format!(
            "{}1e{}",
            if v < 0.0 { "-" } else { "" },
            math::log10(v.abs()) as i32
        )
    } else {
        show(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_refuse_non_finite_values_and_their_ends_as_stated() {
        for b in [Bound::LENGTH, Bound::LENGTH_OR_ZERO, Bound::COORDINATE] {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1e308] {
                assert!(!b.contains(v), "{b} accepted {v}");
            }
        }
        assert!(!Bound::LENGTH.contains(0.0));
        assert!(Bound::LENGTH_OR_ZERO.contains(0.0));
        assert!(Bound::LENGTH.contains(MAX_LENGTH));
        assert!(!Bound::LENGTH.contains(MAX_LENGTH * (1.0 + f64::EPSILON)));
        assert!(Bound::COORDINATE.contains(-MAX_LENGTH));
    }

    #[test]
    fn values_read_as_written() {
        assert_eq!(show(1e308), "1e308");
        assert_eq!(show(5.0), "5");
        assert_eq!(show(-0.25), "-0.25");
        assert_eq!(show(f64::NAN), "NaN");
        assert_eq!(show(f64::INFINITY), "inf");
    }

    #[test]
    fn messages_show_the_interval() {
        assert_eq!(
            Bound::LENGTH.check(-1.0).unwrap_err(),
            "must be a finite number in (0, 1e6]"
        );
        assert_eq!(Bound::COORDINATE.to_string(), "[-1e6, 1e6]");
        assert_eq!(Bound::from(0.0, 360.0).to_string(), "[0, 360]");
        assert_eq!(Bound::FACTOR_OR_ZERO.to_string(), "[0, 1000]");
    }
}
