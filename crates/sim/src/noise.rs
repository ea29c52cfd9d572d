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
mod tests;
