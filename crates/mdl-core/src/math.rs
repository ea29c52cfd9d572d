//! Platform-independent maths. Every transcendental function on the simulation, painting and
//! correction path goes through here, on [`libm`] (a pure-Rust port of musl's), so a mission gives
//! the same bits on every platform and in the browser's wasm32. The `f64` methods of the same
//! names call the platform's own library (glibc, macOS, the JavaScript engine's), whose results may
//! differ in the last bit: one ulp can move a cell index, a branch or a rejection draw, and the
//! mission diverges from there. `clippy.toml` bans those methods everywhere in the workspace.
//!
//! Square roots, `floor`, `ceil`, `round`, `abs`, `rem_euclid`, `mul_add` and the unit conversions
//! (`to_radians`, `to_degrees`) are exact IEEE 754 operations on every platform and stay methods.

/// Sine of `x` radians.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine of `x` radians.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Tangent of `x` radians.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// The angle of the point `(x, y)`, radians in `[-π, π]` (note the order: `atan2(y, x)`).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// Arc tangent, radians.
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// Arc sine, radians.
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// Arc cosine, radians.
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// `√(x² + y²)` without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// `eˣ`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `eˣ − 1`, accurate near 0.
#[inline]
pub fn exp_m1(x: f64) -> f64 {
    libm::expm1(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `ln(1 + x)`, accurate near 0.
#[inline]
pub fn ln_1p(x: f64) -> f64 {
    libm::log1p(x)
}

/// Base-10 logarithm.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// Base-2 logarithm.
#[inline]
pub fn log2(x: f64) -> f64 {
    libm::log2(x)
}

/// `xʸ`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// Cube root.
#[inline]
pub fn cbrt(x: f64) -> f64 {
    libm::cbrt(x)
}

/// Smallest signed difference `a − b` of two angles, radians, in (−π, π] (exact arithmetic, no
/// platform maths).
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let d = (a - b).rem_euclid(tau);
    if d > std::f64::consts::PI {
        d - tau
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values every correct libm gives to the last bit (exactly representable results, or results
    /// whose correctly rounded value is known), so a broken binding fails here and not as a
    /// diverging mission.
    #[test]
    fn exact_cases() {
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(atan2(0.0, 1.0), 0.0);
        assert_eq!(atan2(1.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan2(0.0, -1.0), std::f64::consts::PI);
        assert_eq!(hypot(3.0, 4.0), 5.0);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp_m1(0.0), 0.0);
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(std::f64::consts::E), 1.0);
        assert_eq!(ln_1p(0.0), 0.0);
        assert_eq!(log10(1000.0), 3.0);
        assert_eq!(log2(1024.0), 10.0);
        assert_eq!(powf(2.0, 10.0), 1024.0);
        assert_eq!(cbrt(27.0), 3.0);
        assert_eq!(atan(1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(asin(1.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(acos(1.0), 0.0);
        assert_eq!(tan(0.0), 0.0);
    }

    /// `sin_cos` agrees with `sin` and `cos`, and a few results lie within one ulp of the exact value.
    #[test]
    fn near_reference_values() {
        let (s, c) = sin_cos(1.0);
        assert_eq!(s, sin(1.0));
        assert_eq!(c, cos(1.0));
        // Each within one ulp of the mathematically exact value (from a 50-digit reference).
        let close = |got: f64, want: f64| (got - want).abs() <= want.abs() * f64::EPSILON;
        assert!(close(sin(1.0), 0.841_470_984_807_896_5));
        assert!(close(cos(1.0), 0.540_302_305_868_139_8));
        assert!(close(exp(1.0), std::f64::consts::E));
        assert!(close(ln(10.0), std::f64::consts::LN_10));
        assert!(close(atan2(1.0, 2.0), 0.463_647_609_000_806_1));
    }
}
