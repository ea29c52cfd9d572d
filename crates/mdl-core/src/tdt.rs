//! Time Dependent Transforms (§4.7): how much of a detected position error Δ each statement of a
//! block receives.
//!
//! A block runs from the previous registry point (or the start of the log, assumed accurate) to the
//! statement at which the new fix was taken. Every engine returns one fraction per statement of the
//! block: 0 at the block start, 1 at the fix, non-decreasing in between. The log turns fractions into
//! pose corrections (`carry + f·Δ`); engines never see or touch corrections, so swapping an engine and
//! re-correcting is exact and reproducible.
//!
//! Where an engine's key never advances inside a block (no move, zero distance, one position), the
//! robot never left the block start, so every statement after it is where the fix was taken and gets
//! the full Δ.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::math;
use crate::pose_fit::{OdometryModel, PoseEngine};
use crate::statement::{LabelId, Location, Mds};

/// Why an engine could not produce, or produced bad, fractions.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TdtError {
    /// A weight, a parameter or a statement's weight is not finite and ≥ 0 (a log curve's
    /// sharpness must also be > 0).
    #[error("TDT weight `{field}` is {value}: weights must be finite and >= 0")]
    BadWeight {
        /// What was weighed: a parameter (`default`, `weights[label 2]`, `sharpness`) or a
        /// statement (`statement at time 12.5`, `register humidity at time 12.5`).
        field: String,
        /// The refused value.
        value: f64,
    },
    /// A user curve is invalid, or fractions break the engine contract ([`check_fractions`]);
    /// the text says how.
    #[error("TDT curve is invalid: {0}")]
    BadCurve(String),
    /// [`TdtKind::from_name`] does not know the name given.
    #[error(
        "unknown TDT `{0}`; valid names are: linear, linear-positions, stepped, scaled-stepped, log, traction, heading, smoothing"
    )]
    UnknownName(String),
}

/// One correction engine. `fractions` must leave `out` with one value per statement of `block`,
/// `out[0] = 0` (when the block has more than one statement), the last value 1, non-decreasing and
/// within [0, 1]. [`check_fractions`] verifies that contract.
pub trait Tdt {
    /// A stable name for reports.
    fn name(&self) -> &'static str;
    /// Fills `out` (cleared first) with the fraction of Δ for each statement of `block`.
    fn fractions(&self, block: &[Mds], out: &mut Vec<f64>) -> Result<(), TdtError>;
    /// `Some` for an engine that fits corrected poses itself ([`crate::pose_fit`]) instead of
    /// spreading Δ by fractions; the log then asks it for poses and never for fractions.
    fn pose_engine(&self) -> Option<PoseEngine<'_>> {
        None
    }
}

/// Verifies the engine contract; the log calls this so a user-written engine cannot corrupt a log.
pub fn check_fractions(block_len: usize, f: &[f64]) -> Result<(), TdtError> {
    let bad = |why: String| Err(TdtError::BadCurve(why));
    if f.len() != block_len {
        return bad(format!(
            "{} fractions for a block of {block_len} statements",
            f.len()
        ));
    }
    if let Some((i, v)) = f
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return bad(format!("fraction {v} at statement {i} is outside [0, 1]"));
    }
    if let Some(i) = (1..f.len()).find(|&i| f[i] < f[i - 1]) {
        return bad(format!("fractions decrease at statement {i}"));
    }
    if block_len > 1 && f[0] != 0.0 {
        return bad(format!("first fraction is {}, not 0", f[0]));
    }
    if block_len > 0 && f[block_len - 1] != 1.0 {
        return bad(format!("last fraction is {}, not 1", f[block_len - 1]));
    }
    Ok(())
}

/// What the linear ramp counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RampUnit {
    /// One step per statement (Fig. 21).
    #[default]
    Statements,
    /// One step per change of recorded location: statements taken at one place share a correction
    /// (Table 8, Eq. 33).
    Positions,
}

/// How a weighted engine weighs the statements of a block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "by", rename_all = "snake_case")]
pub enum Weighting {
    /// Each move weighs its distance times the weight of the terrain label its brush carries
    /// (`default` for unlabelled or unlisted labels): more slippery ground takes more of the blame.
    TerrainLabel {
        /// Weight of each terrain label, finite and ≥ 0.
        weights: Vec<(LabelId, f64)>,
        /// Weight of a move with no label or a label not in `weights`, finite and ≥ 0.
        default: f64,
    },
    /// Each move weighs its distance times the value of a recorded environment register.
    Register {
        /// The register's [`EnvRegister::name`](crate::statement::EnvRegister::name).
        name: String,
        /// The value used where a move did not record the register, finite and ≥ 0.
        default: f64,
    },
    /// A nonlinear ramp over statements, `ln(1 + k·t) / ln(1 + k)` (the logarithmic TDT of Fig. 21).
    LogCurve {
        /// `k`, finite and > 0: the larger, the faster the fraction rises near the block start.
        sharpness: f64,
    },
    /// A user curve over the statement ramp: piecewise-linear through `points` (t, f), which must run
    /// from (0, 0) to (1, 1) with both coordinates non-decreasing.
    Curve {
        /// The curve's corners (t, f), at least two.
        points: Vec<(f64, f64)>,
    },
}

/// The engines shipped with the library, selectable by name in scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "engine", rename_all = "snake_case")]
pub enum TdtKind {
    /// The linear ramp (Fig. 21): the fraction grows from 0 at the block start to 1 at the fix in
    /// equal steps, one per `unit`.
    Linear {
        /// What each step of the ramp counts.
        #[serde(default)]
        unit: RampUnit,
    },
    /// Staircase keyed to moves (Eq. 27–28, Fig. 22).
    Stepped,
    /// Staircase keyed to cumulative distance moved (Eq. 29, Fig. 23).
    ScaledStepped,
    /// Fractions from a [`Weighting`] of the block's statements.
    Weighted(Weighting),
    /// The heading-aware engine ([`crate::pose_fit`]): a heading error ramped over the block's
    /// rotations rotates every later move, and the location error left is spread by distance.
    Heading(OdometryModel),
    /// The smoothing engine ([`crate::pose_fit`]): every pose of the log fitted in least squares to
    /// the odometry and every waypoint answer received, re-solved at each fix.
    Smoothing(OdometryModel),
}

impl TdtKind {
    /// The linear ramp over statements, `linear` by name.
    pub const LINEAR: TdtKind = TdtKind::Linear {
        unit: RampUnit::Statements,
    };

    /// The short names accepted by [`TdtKind::from_name`].
    pub const NAMES: [&'static str; 8] = [
        "linear",
        "linear-positions",
        "stepped",
        "scaled-stepped",
        "log",
        "traction",
        "heading",
        "smoothing",
    ];

    /// The environment register a traction sensor records on each move (its reading, the
    /// ground's traction factor), which the `traction` engine weighs moves by.
    pub const TRACTION_REGISTER: &'static str = "traction";

    /// The `traction` engine: each move weighs its distance times the traction factor its robot
    /// sensed (1, plain ground, where it sensed none), so a move on slippery ground takes more of
    /// the blame (§4.7's terrain-aware weighting, with what the robot can know).
    pub fn traction() -> TdtKind {
        TdtKind::Weighted(Weighting::Register {
            name: Self::TRACTION_REGISTER.to_string(),
            default: 1.0,
        })
    }

    /// Looks up an engine by the short names used on the command line and in Python.
    pub fn from_name(name: &str) -> Result<TdtKind, TdtError> {
        Ok(match name {
            "linear" => TdtKind::LINEAR,
            "linear-positions" => TdtKind::Linear {
                unit: RampUnit::Positions,
            },
            "stepped" => TdtKind::Stepped,
            "scaled-stepped" => TdtKind::ScaledStepped,
            "log" => TdtKind::Weighted(Weighting::LogCurve { sharpness: 9.0 }),
            "traction" => TdtKind::traction(),
            "heading" => TdtKind::Heading(OdometryModel::default()),
            "smoothing" => TdtKind::Smoothing(OdometryModel::default()),
            other => return Err(TdtError::UnknownName(other.to_string())),
        })
    }

    /// The engine with `model` as what the robot knows of its odometry, for the engines that use
    /// one (`heading`, `smoothing`); any other engine is returned as it is.
    pub fn with_odometry(self, model: OdometryModel) -> TdtKind {
        match self {
            TdtKind::Heading(_) => TdtKind::Heading(model),
            TdtKind::Smoothing(_) => TdtKind::Smoothing(model),
            other => other,
        }
    }

    /// Checks the engine's parameters, naming the first bad one.
    pub fn validate(&self) -> Result<(), TdtError> {
        let check = |field: String, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(TdtError::BadWeight { field, value })
            }
        };
        match self {
            TdtKind::Weighted(Weighting::TerrainLabel { weights, default }) => {
                check("default".into(), *default)?;
                for (label, w) in weights {
                    check(format!("weights[label {}]", label.0), *w)?;
                }
                Ok(())
            }
            TdtKind::Weighted(Weighting::Register { default, .. }) => {
                check("default".into(), *default)
            }
            TdtKind::Weighted(Weighting::LogCurve { sharpness }) => {
                if sharpness.is_finite() && *sharpness > 0.0 {
                    Ok(())
                } else {
                    Err(TdtError::BadWeight {
                        field: "sharpness".into(),
                        value: *sharpness,
                    })
                }
            }
            TdtKind::Weighted(Weighting::Curve { points }) => validate_curve(points),
            TdtKind::Heading(m) | TdtKind::Smoothing(m) => m.validate(),
            _ => Ok(()),
        }
    }
}

fn validate_curve(points: &[(f64, f64)]) -> Result<(), TdtError> {
    let bad = |s: String| Err(TdtError::BadCurve(s));
    if points.len() < 2 {
        return bad(format!("needs at least 2 points, has {}", points.len()));
    }
    if points[0] != (0.0, 0.0) || points[points.len() - 1] != (1.0, 1.0) {
        return bad("must start at (0, 0) and end at (1, 1)".into());
    }
    for w in points.windows(2) {
        let ((t0, f0), (t1, f1)) = (w[0], w[1]);
        if !(t0.is_finite() && t1.is_finite() && f0.is_finite() && f1.is_finite()) {
            return bad("points must be finite".into());
        }
        if t1 < t0 || f1 < f0 {
            return bad(format!(
                "({t0}, {f0}) -> ({t1}, {f1}) is not non-decreasing"
            ));
        }
    }
    Ok(())
}

/// Fractions proportional to the running sum of per-statement weights over the statements *before*
/// each one. The fix statement's own weight never counts: its position was recorded before its
/// reaction happened.
fn cumulative(block: &[Mds], out: &mut Vec<f64>, weights: &[f64]) -> Result<(), TdtError> {
    out.clear();
    let n = block.len();
    if n == 0 {
        return Ok(());
    }
    let mut total = 0.0;
    for (m, &v) in block.iter().zip(weights) {
        if !(v.is_finite() && v >= 0.0) {
            return Err(TdtError::BadWeight {
                field: format!("statement at time {}", m.time.0),
                value: v,
            });
        }
        total += v;
    }
    if total <= 0.0 {
        out.push(if n == 1 { 1.0 } else { 0.0 });
        out.extend(std::iter::repeat_n(1.0, n - 1));
        return Ok(());
    }
    let mut acc = 0.0;
    for &v in &weights[..n - 1] {
        out.push((acc / total).min(1.0));
        acc += v;
    }
    out.push(1.0);
    Ok(())
}

/// Per-statement weights `w(m)` for every statement but the last.
fn weights_of(
    block: &[Mds],
    w: impl FnMut(&Mds) -> Result<f64, TdtError>,
) -> Result<Vec<f64>, TdtError> {
    block[..block.len().saturating_sub(1)]
        .iter()
        .map(w)
        .collect()
}

/// The statement ramp `t_i = i / (n − 1)` mapped through `curve`.
fn ramp(n: usize, out: &mut Vec<f64>, curve: impl Fn(f64) -> f64) {
    out.clear();
    match n {
        0 => {}
        1 => out.push(1.0),
        _ => {
            let last = (n - 1) as f64;
            out.extend((0..n - 1).map(|i| curve(i as f64 / last).clamp(0.0, 1.0)));
            out.push(1.0);
        }
    }
}

fn same_place(a: Option<Location>, b: Option<Location>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => a.x == b.x && a.y == b.y && a.z == b.z,
        // A statement without a location cannot have moved the robot.
        _ => true,
    }
}

/// Weight 1 on statement i when the robot is somewhere else at the next located statement, so all
/// statements recorded at one place share a fraction.
fn position_changes(block: &[Mds]) -> Vec<f64> {
    let mut here = block.first().and_then(|m| m.position.location);
    let mut w = Vec::with_capacity(block.len());
    for next in block.iter().skip(1).map(|m| m.position.location) {
        w.push(if same_place(here, next) { 0.0 } else { 1.0 });
        if next.is_some() {
            here = next;
        }
    }
    w
}

impl Tdt for TdtKind {
    fn name(&self) -> &'static str {
        match self {
            TdtKind::Linear {
                unit: RampUnit::Statements,
            } => "linear",
            TdtKind::Linear {
                unit: RampUnit::Positions,
            } => "linear-positions",
            TdtKind::Stepped => "stepped",
            TdtKind::ScaledStepped => "scaled-stepped",
            TdtKind::Weighted(Weighting::LogCurve { .. }) => "log",
            TdtKind::Weighted(Weighting::Register { name, default })
                if name == TdtKind::TRACTION_REGISTER && *default == 1.0 =>
            {
                "traction"
            }
            TdtKind::Weighted(_) => "weighted",
            TdtKind::Heading(_) => "heading",
            TdtKind::Smoothing(_) => "smoothing",
        }
    }

    fn pose_engine(&self) -> Option<PoseEngine<'_>> {
        match self {
            TdtKind::Heading(m) => Some(PoseEngine::Heading(m)),
            TdtKind::Smoothing(m) => Some(PoseEngine::Smoothing(m)),
            _ => None,
        }
    }

    fn fractions(&self, block: &[Mds], out: &mut Vec<f64>) -> Result<(), TdtError> {
        self.validate()?;
        let weights = match self {
            TdtKind::Linear {
                unit: RampUnit::Statements,
            } => {
                ramp(block.len(), out, |t| t);
                return Ok(());
            }
            TdtKind::Weighted(Weighting::LogCurve { sharpness }) => {
                let k = *sharpness;
                let norm = math::ln(1.0 + k);
                ramp(block.len(), out, |t| math::ln(1.0 + k * t) / norm);
                return Ok(());
            }
            TdtKind::Weighted(Weighting::Curve { points }) => {
                ramp(block.len(), out, |t| piecewise(points, t));
                return Ok(());
            }
            TdtKind::Linear {
                unit: RampUnit::Positions,
            } => position_changes(block),
            TdtKind::Heading(_) | TdtKind::Smoothing(_) => {
                return Err(TdtError::BadCurve(format!(
                    "`{}` fits poses, not fractions of one error",
                    self.name()
                )))
            }
            TdtKind::Stepped => weights_of(block, |m| Ok(if m.is_move() { 1.0 } else { 0.0 }))?,
            TdtKind::ScaledStepped => weights_of(block, |m| Ok(m.moved_distance().unwrap_or(0.0)))?,
            TdtKind::Weighted(Weighting::TerrainLabel { weights, default }) => {
                weights_of(block, |m| {
                    let k = m
                        .brush
                        .label
                        .and_then(|l| weights.iter().find(|(wl, _)| *wl == l))
                        .map_or(*default, |(_, w)| *w);
                    Ok(m.moved_distance().unwrap_or(0.0) * k)
                })?
            }
            TdtKind::Weighted(Weighting::Register { name, default }) => weights_of(block, |m| {
                let k = m.brush.register(name).unwrap_or(*default);
                if !(k.is_finite() && k >= 0.0) {
                    return Err(TdtError::BadWeight {
                        field: format!("register {name} at time {}", m.time.0),
                        value: k,
                    });
                }
                Ok(m.moved_distance().unwrap_or(0.0) * k)
            })?,
        };
        cumulative(block, out, &weights)
    }
}

fn piecewise(points: &[(f64, f64)], t: f64) -> f64 {
    for w in points.windows(2) {
        let ((t0, f0), (t1, f1)) = (w[0], w[1]);
        if t <= t1 {
            return if t1 > t0 {
                f0 + (f1 - f0) * (t - t0) / (t1 - t0)
            } else {
                f1
            };
        }
    }
    1.0
}
