//! The dissertation's error model (§3.1.2, §5.1.2, §5.2.1, Eq. 37–41).
//!
//! This module owns the *numbers*: given a robot's random stream, how large is this sonar reading's
//! error, this rotation's error, this move's traction loss. It does not know about the world: the
//! world decides which stream each draw comes from (one [`StreamRng`] per robot × component, see
//! [`crate::rng`]), what the terrain's traction factor is under the robot, and applies the result
//! to the true motion or reading. The agent is never told; its encoder reports what was commanded.
//!
//! Every error is `Magnitude · RANDOM(δ)` with `RANDOM` in `[0, 1]` drawn from a base distribution
//! ([`BaseDistribution`]; the paper's is a gaussian of mean 0.5 and sd 0.2 kept in `[0, 1]`):
//!
//! * sonar (Eq. 39): `P·g − P/2`, in `[−P/2, P/2]`, with `P` the position error range;
//! * laser: half the sonar error, in `[−P/4, P/4]`;
//! * rotation (Eq. 40): `R·g − R/2`, in `[−R/2, R/2]`, with `R` the rotation error range (degrees in
//!   the configuration, radians returned);
//! * movement (Eq. 41): `−(P + M·d)·err`, always ≤ 0: it shortens the move (§5.1.2: traction loss
//!   and wheel slip only, no skid past the stop point).
//!
//! **Draw-count invariant.** Every method draws the same number of base samples whatever the
//! magnitudes are — even when a range is zero and the sample is multiplied away. Changing one
//! magnitude in a scenario therefore never shifts the position of any later draw in the stream, and
//! switching an error off changes only that error. (Rejection sampling makes the count of raw
//! `u64`s per base sample depend on the values drawn, but never on the magnitudes.)
//!
//! **Exact zeros.** With every range zero every error is exactly `+0.0` and a move loses exactly
//! nothing, so dead reckoning equals ground truth bit for bit. The formulas are written so this
//! holds: `0·g` with `g ≥ 0` is `+0.0`, and `+0.0 − +0.0` is `+0.0` (never `−0.0`, never NaN, as all
//! samples are finite).

use mdl_core::bounds::Bound;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rng::StreamRng;
use mdl_core::math;

/// The distribution `RANDOM(δ)` every error is scaled from. Every variant yields values in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BaseDistribution {
    /// Uniform on `[0, 1)`.
    Uniform,
    /// A gaussian kept in `[0, 1]` by rejection: a draw outside is discarded and redrawn, so the
    /// result is the normal distribution conditioned on `[0, 1]` (nothing piles up at the ends).
    /// The paper's is mean 0.5, sd 0.2 (§5.2.1).
    Gaussian {
        /// Mean of the gaussian before it is kept in `[0, 1]`, strictly between 0 and 1; 0.5 by
        /// default.
        #[serde(default = "default_mean")]
        mean: f64,
        /// Standard deviation of the gaussian before it is kept in `[0, 1]`, in (0, 1]; 0.2 by
        /// default.
        #[serde(default = "default_sd")]
        sd: f64,
    },
    /// An exponential of the given rate conditioned on `[0, 1]`.
    Exponential {
        /// The rate λ of the exponential before it is conditioned, finite and > 0: the larger, the
        /// more the samples crowd towards 0.
        rate: f64,
    },
}

fn default_mean() -> f64 {
    0.5
}

fn default_sd() -> f64 {
    0.2
}

impl Default for BaseDistribution {
    fn default() -> Self {
        BaseDistribution::Gaussian {
            mean: default_mean(),
            sd: default_sd(),
        }
    }
}

/// Largest accepted gaussian sd. Rejection keeps at least a third of the draws for any mean in
/// (0, 1) and sd ≤ 1 (worst case: mean → 0, sd = 1, acceptance Φ(1) − Φ(0) ≈ 0.34); a much larger sd
/// would make rejection loop for ages, and the kept distribution would be indistinguishable from
/// the uniform anyway (at sd = 1 the density varies by under 12 % across [0, 1]).
const MAX_SD: f64 = 1.0;

impl BaseDistribution {
    /// A sample in `[0, 1]`.
    pub fn sample(&self, rng: &mut StreamRng) -> f64 {
        match *self {
            BaseDistribution::Uniform => rng.next_f64(),
            BaseDistribution::Gaussian { mean, sd } => loop {
                let g = rng.gaussian(mean, sd);
                if (0.0..=1.0).contains(&g) {
                    break g;
                }
            },
            BaseDistribution::Exponential { rate } => loop {
                // Inverse CDF of the exponential *conditioned on [0, 1]*, so a draw is almost always
                // accepted at once whatever the rate (plain rejection of an untruncated draw would
                // keep only 1 − e^{−rate} of them: 1 % at rate 0.01). With c = 1 − e^{−rate},
                // x = −ln(1 − U·c)/rate; `expm1`/`ln_1p` keep it accurate for tiny rates. The loop
                // only guards against rounding carrying x a hair above 1.
                let c = -math::exp_m1(-rate);
                let x = -math::ln_1p(-rng.next_f64() * c) / rate;
                if (0.0..=1.0).contains(&x) {
                    break x;
                }
            },
        }
    }

    /// The base distribution made one-sided with its mode at 0 — `err` of Eq. 41 — in `[0, 1]`.
    ///
    /// * Gaussian: folded over on its mean (§5.1.2, Fig. 29) and scaled so the far end of `[0, 1]`
    ///   maps to 1: `|g − mean| / max(mean, 1 − mean)`. For the paper's mean 0.5 this is
    ///   `2·|g − 0.5|`, a half-normal of σ = 2·sd truncated to `[0, 1]`.
    /// * Uniform: folded the same way about 0.5, which is again uniform on `[0, 1]`.
    /// * Exponential: already one-sided with its mode at 0 (the paper remarks the folded gaussian is
    ///   "very similar to an exponential distribution"), so the sample is used as it is.
    ///
    /// The ratio never exceeds 1: rounding is monotone, so `|g − mean|` rounds to at most the
    /// rounded `max(mean, 1 − mean)`.
    pub fn folded(&self, rng: &mut StreamRng) -> f64 {
        let x = self.sample(rng);
        match *self {
            BaseDistribution::Uniform => 2.0 * (x - 0.5).abs(),
            BaseDistribution::Gaussian { mean, .. } => (x - mean).abs() / mean.max(1.0 - mean),
            BaseDistribution::Exponential { .. } => x,
        }
    }

    fn validate(&self) -> Result<(), ErrorModelError> {
        match *self {
            BaseDistribution::Uniform => Ok(()),
            BaseDistribution::Gaussian { mean, sd } => {
                if !(mean.is_finite() && mean > 0.0 && mean < 1.0) {
                    return Err(invalid(
                        "base.mean",
                        mean,
                        "must be strictly between 0 and 1",
                    ));
                }
                if !(sd.is_finite() && sd > 0.0 && sd <= MAX_SD) {
                    return Err(invalid(
                        "base.sd",
                        sd,
                        "must be > 0 and <= 1 (a wider gaussian kept in [0, 1] is all but \
                         uniform: use kind = \"uniform\")",
                    ));
                }
                Ok(())
            }
            BaseDistribution::Exponential { rate } => {
                if !(rate.is_finite() && rate > 0.0) {
                    return Err(invalid("base.rate", rate, "must be finite and > 0"));
                }
                Ok(())
            }
        }
    }
}

/// The error ranges of one robot (§5.2.1: "position error", "rotation error", "movement error").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ErrorModel {
    /// `P`: the full width of the sonar error range, world units; also the fixed part of every
    /// move's traction loss (Eq. 41).
    pub position_error: f64,
    /// `R`: the full width of the rotation error range, degrees.
    pub rotation_error_deg: f64,
    /// `M`: the traction loss per unit of distance moved, a fraction (0.2 = up to 20 %).
    pub movement_error: f64,
    /// `P` of Eq. 41 alone, world units, when a move's fixed loss should differ from the sonar's
    /// error range: `None` (the dissertation's model) uses `position_error` for both. Setting it
    /// to 0 makes a move's loss proportional to its distance, the error model scaled-stepped
    /// assumes (an experiment of `scenarios/grids/`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub move_fixed_error: Option<f64>,
    /// The distribution every error is scaled from.
    pub base: BaseDistribution,
}

impl Default for ErrorModel {
    /// No error at all, with the paper's gaussian base.
    fn default() -> Self {
        Self::none()
    }
}

/// A field of an [`ErrorModel`] that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ErrorModelError {
    /// A field's value is outside what it accepts.
    #[error("{field} is {}: {why}", mdl_core::bounds::show(*value))]
    Invalid {
        /// The field's name within the error model, e.g. `movement_error` or `base.sd`.
        field: &'static str,
        /// The value it was given.
        value: f64,
        /// What the field accepts.
        why: String,
    },
}

fn invalid(field: &'static str, value: f64, why: &str) -> ErrorModelError {
    ErrorModelError::Invalid {
        field,
        value,
        why: why.to_string(),
    }
}

impl ErrorModel {
    /// No error: every draw is multiplied by zero (but still drawn, see the module docs).
    pub fn none() -> Self {
        Self {
            position_error: 0.0,
            rotation_error_deg: 0.0,
            movement_error: 0.0,
            move_fixed_error: None,
            base: BaseDistribution::default(),
        }
    }

    /// The paper's parameter sets: position and rotation ranges both `pos_rot` (its "Pos/Rot = 2/2"
    /// or 0/0), movement error `movement`, gaussian base of mean 0.5 and sd 0.2.
    pub fn paper(pos_rot: f64, movement: f64) -> Self {
        Self {
            position_error: pos_rot,
            rotation_error_deg: pos_rot,
            movement_error: movement,
            move_fixed_error: None,
            base: BaseDistribution::default(),
        }
    }

    /// Checks every field; the error names the field and its value. The ranges
    /// ([`mdl_core::bounds`]) keep every error, and every move shortened by one, finite: `P` a
    /// length, `R` at most a full turn (a wider range only wraps round), `M` a factor.
    pub fn validate(&self) -> Result<(), ErrorModelError> {
        for (field, value, bound) in [
            ("position_error", self.position_error, Bound::LENGTH_OR_ZERO),
            (
                "rotation_error_deg",
                self.rotation_error_deg,
                Bound::from(0.0, 360.0),
            ),
            ("movement_error", self.movement_error, Bound::FACTOR_OR_ZERO),
            (
                "move_fixed_error",
                self.move_fixed_error.unwrap_or(0.0),
                Bound::LENGTH_OR_ZERO,
            ),
        ] {
            bound
                .check(value)
                .map_err(|why| ErrorModelError::Invalid { field, value, why })?;
        }
        self.base.validate()
    }

    /// One sample of the base distribution, in `[0, 1]`.
    pub fn base_sample(&self, rng: &mut StreamRng) -> f64 {
        self.base.sample(rng)
    }

    /// Eq. 39: the error added to a sonar range, `P·g − P/2`, in `[−P/2, P/2]`, world units.
    pub fn sonar_error(&self, rng: &mut StreamRng) -> f64 {
        let g = self.base_sample(rng);
        let p = self.position_error;
        // Written as in Eq. 39, not as P·(g − 1/2): with P = 0 and g < 1/2 the latter is −0.0.
        p * g - p / 2.0
    }

    /// The error added to a laser range: half the sonar error (§5.2.1), in `[−P/4, P/4]`.
    pub fn laser_error(&self, rng: &mut StreamRng) -> f64 {
        self.sonar_error(rng) / 2.0
    }

    /// Eq. 40: the error added to a rotation, `R·g − R/2` with `R` in degrees, returned in radians,
    /// in `[−R/2, R/2]`.
    pub fn rotation_error(&self, rng: &mut StreamRng) -> f64 {
        let g = self.base_sample(rng);
        let r = self.rotation_error_deg;
        (r * g - r / 2.0).to_radians()
    }

    /// `err` of Eq. 41: the base distribution folded to `[0, 1]` with its mode at 0
    /// (see [`BaseDistribution::folded`]).
    ///
    /// Why `[0, 1]` and not `[0, 1/2]`: §5.2.1 describes `err` as the gaussian on `[0, 1]` "folded in
    /// half and translated", with "0 probability at 0.5", which read literally is `|g − 0.5|` on
    /// `[0, 1/2]`. But Eq. 37's worked example fixes the scale: with the movement part at 20 % of a
    /// 10-unit move, the loss "could be anything in the range" from 0 to 2 — the full `0.2·d`. So the
    /// folded value is rescaled to `[0, 1]`: for the paper's base, `err = 2·|g − 0.5|`, a half-normal
    /// of σ = 0.4 truncated to `[0, 1]`, its density greatest at 0.
    pub fn folded(&self, rng: &mut StreamRng) -> f64 {
        self.base.folded(rng)
    }

    /// The magnitude of Eq. 41's overall movement error for a move of length `distance` over ground
    /// of traction factor `traction` (1 = normal ground, 2 = twice the slip): `(P + M·|d|·t)·err`,
    /// always ≥ 0. The move really covers `|d|` minus this; see [`moved_distance`].
    ///
    /// Only the distance-proportional part is scaled by the terrain: `P` is the fixed per-move loss
    /// (start-up slip) of §5.1.2, which the paper does not tie to the ground. The `P` part applies
    /// to every move, so a zero-length move returns `P·err`; it loses nothing in the end because
    /// [`moved_distance`] cannot go below zero. The formula value is returned unmodified so the
    /// draw and the magnitude are the same whatever the distance.
    ///
    /// `distance` and `traction` come from the simulator (traction from a validated terrain patch),
    /// not from the user, and must be finite with `traction ≥ 0`.
    pub fn movement_loss(&self, rng: &mut StreamRng, distance: f64, traction: f64) -> f64 {
        debug_assert!(distance.is_finite() && traction.is_finite() && traction >= 0.0);
        let err = self.folded(rng);
        let fixed = self.move_fixed_error.unwrap_or(self.position_error);
        (fixed + self.movement_error * distance.abs() * traction) * err
    }
}

impl ErrorModel {
    /// What a robot that knows its error model (and the waypoints' ranging error) knows of its
    /// odometry: the spreads the `heading` and `smoothing` engines weigh evidence by
    /// ([`mdl_core::pose_fit`]).
    ///
    /// The base distribution's spread and the folded `err`'s mean and spread are estimated from
    /// 65,536 draws of a fixed stream (mission seed 0, robot 0): exact enough for weights, and the
    /// same on every platform and in every mission.
    pub fn odometry_model(&self, ranging_error: f64) -> mdl_core::pose_fit::OdometryModel {
        const DRAWS: usize = 1 << 16;
        let mut rng = StreamRng::new(0, 0, crate::rng::Stream::Program);
        let moments = |xs: &mut dyn FnMut() -> f64| {
            let (mut sum, mut sq) = (0.0, 0.0);
            for _ in 0..DRAWS {
                let x = xs();
                sum += x;
                sq += x * x;
            }
            let mean = sum / DRAWS as f64;
            (mean, (sq / DRAWS as f64 - mean * mean).max(0.0).sqrt())
        };
        let (_, base_sd) = moments(&mut || self.base.sample(&mut rng));
        let (loss_mean, loss_sd) = moments(&mut || self.base.folded(&mut rng));
        // A uniform error of full width e has sd e/√12.
        let uniform_sd = ranging_error / 12.0_f64.sqrt();
        mdl_core::pose_fit::OdometryModel {
            rotation_sd: (self.rotation_error_deg * base_sd).to_radians(),
            move_loss_fixed: self.move_fixed_error.unwrap_or(self.position_error),
            move_loss_per_distance: self.movement_error,
            loss_mean,
            loss_sd,
            range_sd: uniform_sd,
            // Bearings are measured exactly; a small floor keeps the weights finite.
            bearing_sd: 0.002,
            lock_sd: uniform_sd,
            fix_sd: mdl_core::pose_fit::OdometryModel::default().fix_sd,
        }
    }
}

/// The distance a move really covers: the requested distance shortened by `loss` (from
/// [`ErrorModel::movement_loss`]), in the requested direction, never past zero.
///
/// The floor at zero is physics, not input clamping: traction loss means the wheels turn without
/// the robot advancing as far as they turned; a slipping wheel cannot carry the robot backwards, so
/// once the loss reaches the requested length the robot simply stays where it is (the paper likewise
/// excludes any motion other than falling short). A reverse move (negative `requested`) falls short
/// in the same way, toward zero. With `loss = +0.0` the result is `requested` exactly.
pub fn moved_distance(requested: f64, loss: f64) -> f64 {
    debug_assert!(loss >= 0.0);
    let covered = (requested.abs() - loss).max(0.0);
    if requested < 0.0 {
        -covered
    } else {
        covered
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    const N: usize = 100_000;

    fn rng(stream: Stream) -> StreamRng {
        StreamRng::new(2001, 0, stream)
    }

    /// Trapezoid rule with `steps` intervals.
    fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, steps: usize) -> f64 {
        let h = (b - a) / steps as f64;
        let inner: f64 = (1..steps).map(|i| f(a + i as f64 * h)).sum();
        h * (0.5 * (f(a) + f(b)) + inner)
    }

    /// Abramowitz & Stegun 7.1.26, |error| ≤ 1.5e-7 for x ≥ 0.
    fn erf(x: f64) -> f64 {
        let t = 1.0 / (1.0 + 0.327_591_1 * x);
        let poly = t
            * (0.254_829_592
                + t * (-0.284_496_736
                    + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
        1.0 - poly * math::exp(-x * x)
    }

    /// The unnormalised density of `err` for the paper's base: the half-normal of σ = 0.4 on [0, 1].
    fn half_normal(x: f64) -> f64 {
        const SIGMA: f64 = 0.4;
        math::exp(-x * x / (2.0 * SIGMA * SIGMA))
    }

    /// The mean of `err` for the paper's base, by numerical integration of the density (independent
    /// of both the sampler and the closed form).
    fn folded_mean_numeric() -> f64 {
        let z = integrate(half_normal, 0.0, 1.0, 100_000);
        integrate(|x| x * half_normal(x), 0.0, 1.0, 100_000) / z
    }

    fn mean_sd(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    #[test]
    fn analytic_folded_mean_agrees_with_closed_form() {
        // Truncated half-normal: mean = σ·√(2/π)·(1 − e^{−1/(2σ²)}) / erf(1/(σ√2)).
        let sigma: f64 = 0.4;
        let closed = sigma
            * (2.0 / std::f64::consts::PI).sqrt()
            * (1.0 - math::exp(-1.0 / (2.0 * sigma * sigma)))
            / erf(1.0 / (sigma * std::f64::consts::SQRT_2));
        let numeric = folded_mean_numeric();
        assert!((closed - numeric).abs() < 1e-6, "{closed} vs {numeric}");
        assert!((numeric - 0.308_97).abs() < 1e-4, "{numeric}");
    }

    #[test]
    fn folded_paper_base_support_and_mean() {
        let model = ErrorModel::paper(2.0, 0.2);
        let mut r = rng(Stream::Move);
        let xs: Vec<f64> = (0..N).map(|_| model.folded(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
        let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let max = xs.iter().copied().fold(0.0, f64::max);
        assert!(min < 1e-3, "min {min}");
        assert!(max > 0.9, "max {max}");
        let (mean, _) = mean_sd(&xs);
        let analytic = folded_mean_numeric();
        // Standard error ≈ 0.24/√N ≈ 0.0008.
        assert!((mean - analytic).abs() < 0.005, "mean {mean} vs {analytic}");
    }

    #[test]
    fn folded_paper_base_histogram_matches_half_normal() {
        let model = ErrorModel::paper(2.0, 0.2);
        let mut r = rng(Stream::Move);
        let mut counts = [0usize; 10];
        for _ in 0..N {
            let x = model.folded(&mut r);
            counts[((x * 10.0) as usize).min(9)] += 1;
        }
        let z = integrate(half_normal, 0.0, 1.0, 100_000);
        let observed: Vec<f64> = counts.iter().map(|&c| c as f64 / N as f64).collect();
        for (i, &obs) in observed.iter().enumerate() {
            let lo = i as f64 / 10.0;
            let expected = integrate(half_normal, lo, lo + 0.1, 10_000) / z;
            // Binomial standard error is at most √(0.25/N) ≈ 0.0016 (≈ 0.0012 for the largest bin).
            assert!(
                (obs - expected).abs() < 0.006,
                "bin {i}: observed {obs}, expected {expected}"
            );
        }
        // Fig. 29's shape: the density falls from its maximum at 0.
        for w in observed.windows(2) {
            assert!(w[0] > w[1], "histogram not decreasing: {observed:?}");
        }
    }

    #[test]
    fn gaussian_base_matches_truncated_moments() {
        let model = ErrorModel::paper(2.0, 0.2);
        let mut r = rng(Stream::Sonar);
        let xs: Vec<f64> = (0..N).map(|_| model.base_sample(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
        let density = |x: f64| math::exp(-(x - 0.5) * (x - 0.5) / (2.0 * 0.04));
        let z = integrate(density, 0.0, 1.0, 100_000);
        let mean_a = integrate(|x| x * density(x), 0.0, 1.0, 100_000) / z;
        let var_a = integrate(|x| (x - mean_a).powi(2) * density(x), 0.0, 1.0, 100_000) / z;
        let sd_a = var_a.sqrt();
        // Truncation at ±2.5 sd trims the sd a little: σ·√(1 − 2·2.5·φ(2.5)/(2Φ(2.5) − 1)) ≈ 0.1909.
        assert!((mean_a - 0.5).abs() < 1e-9);
        assert!((sd_a - 0.190_92).abs() < 1e-4, "analytic sd {sd_a}");
        let (mean, sd) = mean_sd(&xs);
        // Standard errors: mean ≈ 0.0006, sd ≈ 0.0004.
        assert!((mean - mean_a).abs() < 0.003, "mean {mean}");
        assert!((sd - sd_a).abs() < 0.003, "sd {sd} vs {sd_a}");
        assert!(sd < 0.2);
    }

    #[test]
    fn uniform_and_exponential_bases() {
        let uniform = BaseDistribution::Uniform;
        let mut r = rng(Stream::Program);
        let xs: Vec<f64> = (0..N).map(|_| uniform.sample(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        assert!((mean_sd(&xs).0 - 0.5).abs() < 0.005);
        let xs: Vec<f64> = (0..N).map(|_| uniform.folded(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
        assert!((mean_sd(&xs).0 - 0.5).abs() < 0.005);

        // Exponential of rate λ conditioned on [0, 1]: mean = 1/λ − e^{−λ}/(1 − e^{−λ}).
        for rate in [3.0_f64, 1e-9, 50.0] {
            let exp = BaseDistribution::Exponential { rate };
            let analytic = if rate < 1e-6 {
                0.5 // the limit λ → 0 is the uniform
            } else {
                1.0 / rate - math::exp(-rate) / (1.0 - math::exp(-rate))
            };
            let xs: Vec<f64> = (0..N).map(|_| exp.sample(&mut r)).collect();
            assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)));
            let mean = mean_sd(&xs).0;
            assert!(
                (mean - analytic).abs() < 0.005,
                "rate {rate}: {mean} vs {analytic}"
            );
        }
        assert!(
            (1.0 / 3.0 - math::exp(-3.0f64) / (1.0 - math::exp(-3.0f64)) - 0.280_94).abs() < 1e-5
        );

        // The exponential is used unfolded.
        let exp = BaseDistribution::Exponential { rate: 3.0 };
        let (mut a, mut b) = (rng(Stream::Move), rng(Stream::Move));
        for _ in 0..100 {
            assert_eq!(exp.folded(&mut a), exp.sample(&mut b));
        }
    }

    #[test]
    fn sonar_error_is_eq39_symmetric_in_half_range() {
        let model = ErrorModel::paper(2.0, 0.0);
        let (mut a, mut b) = (rng(Stream::Sonar), rng(Stream::Sonar));
        let xs: Vec<f64> = (0..N).map(|_| model.sonar_error(&mut a)).collect();
        for &x in &xs {
            let g = model.base_sample(&mut b);
            assert_eq!(x, 2.0 * g - 1.0);
            assert!((-1.0..=1.0).contains(&x));
        }
        let (mean, _) = mean_sd(&xs);
        assert!(mean.abs() < 0.005, "mean {mean}");
        let neg = xs.iter().filter(|&&x| x < 0.0).count() as f64 / N as f64;
        assert!((neg - 0.5).abs() < 0.01, "fraction negative {neg}");
        assert!(xs.iter().any(|&x| x < -0.8) && xs.iter().any(|&x| x > 0.8));
    }

    #[test]
    fn laser_error_is_half_the_sonar_error() {
        let model = ErrorModel::paper(2.0, 0.0);
        let (mut a, mut b) = (rng(Stream::Laser), rng(Stream::Laser));
        for _ in 0..10_000 {
            let laser = model.laser_error(&mut a);
            assert_eq!(laser, model.sonar_error(&mut b) / 2.0);
            assert!((-0.5..=0.5).contains(&laser));
        }
    }

    #[test]
    fn rotation_error_is_eq40_in_radians() {
        let model = ErrorModel::paper(2.0, 0.0);
        let (mut a, mut b) = (rng(Stream::Rotate), rng(Stream::Rotate));
        let half_range = 1.0_f64.to_radians();
        let mut extreme = 0.0_f64;
        for _ in 0..10_000 {
            let e = model.rotation_error(&mut a);
            let g = model.base_sample(&mut b);
            assert_eq!(e, (2.0 * g - 1.0).to_radians());
            assert!(e.abs() <= half_range);
            extreme = extreme.max(e.abs());
        }
        // Radians, not degrees: the largest is about 1° = 0.01745 rad.
        assert!(extreme > 0.8 * half_range && extreme < 0.02, "{extreme}");
    }

    #[test]
    fn a_move_fixed_error_replaces_p_in_the_move_loss_only() {
        let paper = ErrorModel::paper(2.0, 0.2);
        let proportional = ErrorModel {
            move_fixed_error: Some(0.0),
            ..paper.clone()
        };
        let (mut a, mut b, mut c) = (rng(Stream::Move), rng(Stream::Move), rng(Stream::Move));
        let fixed_only = ErrorModel {
            movement_error: 0.0,
            ..paper.clone()
        };
        for i in 0..1000 {
            let d = (i % 13) as f64;
            let with_p = paper.movement_loss(&mut a, d, 1.0);
            let without = proportional.movement_loss(&mut b, d, 1.0);
            let p_part = fixed_only.movement_loss(&mut c, d, 1.0);
            // The same draw each time: with P gone only the distance part is left, in
            // proportion to the distance (nothing at all for a zero-length move).
            assert!(
                (with_p - (without + p_part)).abs() < 1e-12,
                "{with_p} {without} {p_part}"
            );
            if d == 0.0 {
                assert_eq!(without, 0.0);
            }
        }
        // The sonar keeps its P.
        let (mut s1, mut s2) = (rng(Stream::Sonar), rng(Stream::Sonar));
        assert_eq!(
            paper.sonar_error(&mut s1),
            proportional.sonar_error(&mut s2)
        );
        // Validated like P, and left out of a written scenario when not set.
        let bad = ErrorModel {
            move_fixed_error: Some(-1.0),
            ..paper.clone()
        };
        assert!(
            message(&bad).starts_with("move_fixed_error is -1"),
            "{}",
            message(&bad)
        );
        assert!(!toml::to_string(&paper).unwrap().contains("move_fixed"));
    }

    #[test]
    fn movement_loss_bounds_terrain_and_mean() {
        let model = ErrorModel::paper(2.0, 0.2);
        let mut r = rng(Stream::Move);
        for i in 0..10_000 {
            let d = (i % 37) as f64;
            let t = [0.0, 0.5, 1.0, 2.0][i % 4];
            let loss = model.movement_loss(&mut r, d, t);
            assert!(
                loss >= 0.0 && loss <= 2.0 + 0.2 * d * t,
                "loss {loss} d {d} t {t}"
            );
            let moved = moved_distance(d, loss);
            assert!(moved >= 0.0 && moved <= d);
        }

        // Movement part only (P = 0): traction 2 doubles every loss, hence the mean, exactly.
        let slip = ErrorModel::paper(0.0, 0.2);
        let (mut a, mut b) = (rng(Stream::Move), rng(Stream::Move));
        let mut sums = (0.0, 0.0);
        for _ in 0..N {
            let one = slip.movement_loss(&mut a, 10.0, 1.0);
            let two = slip.movement_loss(&mut b, 10.0, 2.0);
            assert_eq!(two, 2.0 * one);
            sums.0 += one;
            sums.1 += two;
        }
        // Mean loss on normal ground: M·d·E[err] = 0.2·10·0.30897 ≈ 0.6179 (Eq. 37's example: the
        // loss ranges over [0, 2]).
        let expected = 0.2 * 10.0 * folded_mean_numeric();
        let (m1, m2) = (sums.0 / N as f64, sums.1 / N as f64);
        assert!((m1 - expected).abs() < 0.01, "{m1} vs {expected}");
        assert!(
            (m2 - 2.0 * expected).abs() < 0.02,
            "{m2} vs {}",
            2.0 * expected
        );
    }

    #[test]
    fn moved_distance_never_passes_zero() {
        assert_eq!(moved_distance(10.0, 2.0), 8.0);
        assert_eq!(moved_distance(1.0, 3.0), 0.0);
        assert_eq!(moved_distance(-10.0, 2.0), -8.0);
        assert_eq!(moved_distance(-1.0, 3.0), 0.0);
        assert_eq!(moved_distance(0.0, 0.7), 0.0);
        assert_eq!(moved_distance(0.1 + 0.2, 0.0), 0.1 + 0.2);
    }

    #[test]
    fn odometry_model_of_the_full_set_matches_the_closed_form() {
        let m = ErrorModel::paper(2.0, 0.25).odometry_model(0.1);
        let d = mdl_core::pose_fit::OdometryModel::default();
        // The defaults are the closed forms (a half-normal of σ = 0.4 and a gaussian of sd 0.2,
        // both truncated to [0, 1]); 65,536 draws come within 1 %.
        assert!(
            (m.loss_mean - d.loss_mean).abs() < 0.01 * d.loss_mean,
            "{m:?}"
        );
        assert!((m.loss_sd - d.loss_sd).abs() < 0.01 * d.loss_sd, "{m:?}");
        assert!(
            (m.rotation_sd - d.rotation_sd).abs() < 0.01 * d.rotation_sd,
            "{m:?}"
        );
        assert_eq!((m.move_loss_fixed, m.move_loss_per_distance), (2.0, 0.25));
        assert_eq!(m.range_sd, d.range_sd);
        let none = ErrorModel::none().odometry_model(0.1);
        assert_eq!((none.rotation_sd, none.move_loss_fixed), (0.0, 0.0));
    }

    #[test]
    fn zero_model_gives_exact_zeros() {
        let model = ErrorModel::none();
        let mut r = rng(Stream::Move);
        for i in 0..10_000 {
            let d = i as f64 * 0.37 - 100.0;
            assert_eq!(model.sonar_error(&mut r).to_bits(), 0);
            assert_eq!(model.laser_error(&mut r).to_bits(), 0);
            assert_eq!(model.rotation_error(&mut r).to_bits(), 0);
            let loss = model.movement_loss(&mut r, d, 2.0);
            assert_eq!(loss.to_bits(), 0);
            assert_eq!(moved_distance(d, loss).to_bits(), d.to_bits());
        }
    }

    #[test]
    fn draw_count_does_not_depend_on_magnitudes() {
        let models = [
            ErrorModel::none(),
            ErrorModel::paper(2.0, 0.2),
            ErrorModel::paper(0.0, 0.2),
        ];
        let mut ends = Vec::new();
        for model in &models {
            let mut r = rng(Stream::Program);
            for _ in 0..1000 {
                model.sonar_error(&mut r);
                model.laser_error(&mut r);
                model.rotation_error(&mut r);
                model.movement_loss(&mut r, 5.0, 1.0);
            }
            ends.push(r.next_u64());
        }
        assert!(ends.windows(2).all(|w| w[0] == w[1]), "{ends:?}");
    }

    fn message(model: &ErrorModel) -> String {
        model.validate().unwrap_err().to_string()
    }

    #[test]
    fn validation_names_field_and_value() {
        assert!(ErrorModel::none().validate().is_ok());
        assert!(ErrorModel::paper(2.0, 0.2).validate().is_ok());

        let mut m = ErrorModel::paper(2.0, 0.2);
        m.movement_error = -0.1;
        assert_eq!(
            message(&m),
            "movement_error is -0.1: must be a finite number in [0, 1000]"
        );
        let mut m = ErrorModel::none();
        m.position_error = f64::NAN;
        assert!(message(&m).starts_with("position_error is NaN"));
        let mut m = ErrorModel::none();
        m.rotation_error_deg = f64::INFINITY;
        assert!(message(&m).starts_with("rotation_error_deg is inf"));

        for (base, prefix) in [
            (
                BaseDistribution::Gaussian { mean: 0.5, sd: 0.0 },
                "base.sd is 0",
            ),
            (
                BaseDistribution::Gaussian { mean: 0.5, sd: 3.0 },
                "base.sd is 3",
            ),
            (
                BaseDistribution::Gaussian { mean: 1.0, sd: 0.2 },
                "base.mean is 1",
            ),
            (
                BaseDistribution::Gaussian { mean: 0.0, sd: 0.2 },
                "base.mean is 0",
            ),
            (
                BaseDistribution::Exponential { rate: 0.0 },
                "base.rate is 0",
            ),
            (
                BaseDistribution::Exponential { rate: -2.0 },
                "base.rate is -2",
            ),
        ] {
            let m = ErrorModel {
                base,
                ..ErrorModel::none()
            };
            let msg = message(&m);
            assert!(msg.starts_with(prefix), "{msg}");
        }
    }

    #[test]
    fn serde_defaults_and_unknown_fields() {
        let m: ErrorModel = toml::from_str("").unwrap();
        assert_eq!(m, ErrorModel::none());
        let m: ErrorModel = toml::from_str(
            "position_error = 2.0\nrotation_error_deg = 2.0\nmovement_error = 0.2\n",
        )
        .unwrap();
        assert_eq!(m, ErrorModel::paper(2.0, 0.2));
        let m: ErrorModel = toml::from_str("[base]\nkind = \"gaussian\"\n").unwrap();
        assert_eq!(m.base, BaseDistribution::default());
        let m: ErrorModel = toml::from_str("[base]\nkind = \"exponential\"\nrate = 3.0\n").unwrap();
        assert_eq!(m.base, BaseDistribution::Exponential { rate: 3.0 });
        let m: ErrorModel = toml::from_str("base = { kind = \"uniform\" }\n").unwrap();
        assert_eq!(m.base, BaseDistribution::Uniform);

        let e = toml::from_str::<ErrorModel>("movement_eror = 0.2\n").unwrap_err();
        assert!(e.to_string().contains("movement_eror"), "{e}");
        let e =
            toml::from_str::<ErrorModel>("[base]\nkind = \"gaussian\"\nsigma = 0.2\n").unwrap_err();
        assert!(e.to_string().contains("sigma"), "{e}");
        let e = toml::from_str::<ErrorModel>("[base]\nkind = \"cauchy\"\n").unwrap_err();
        assert!(e.to_string().contains("cauchy"), "{e}");

        let round: ErrorModel =
            toml::from_str(&toml::to_string(&ErrorModel::paper(2.0, 0.2)).unwrap()).unwrap();
        assert_eq!(round, ErrorModel::paper(2.0, 0.2));
    }
}
