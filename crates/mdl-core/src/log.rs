//! The statement log: the append-only Map Description List of one robot, its registry points and the
//! block pointer of §4.9 / Table 6.
//!
//! Recorded poses are never edited. A fix (a waypoint answer, or the return-to-start reasoning of
//! §4.9) states where the robot really was at one statement; the error Δ between that and the
//! *currently corrected* pose there is spread over the block since the previous fix by a TDT, which
//! sets each statement's pose CorFac. The block pointer then moves to the fix: the next block starts
//! from the fix's correction (its `carry`), which statements after the fix inherit until the next fix
//! writes their own CorFac. Because the fixes themselves are kept, corrections can be cleared and
//! rebuilt with another engine, and the result is the same as if that engine had been used all along.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::math::{self, angle_diff};
use crate::pose_fit::{self, PoseEngine};
use crate::statement::{Location, Mds, PoseCorrection, Time};
use crate::tdt::{check_fractions, Tdt, TdtError};

/// Why a statement could not be appended, or a fix applied or reapplied.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LogError {
    /// A statement's time is earlier than the previous statement's.
    #[error("statement {index}: time {got} is earlier than the previous statement's time {last}; times must be non-decreasing")]
    TimeWentBack {
        /// Index the statement would have had.
        index: usize,
        /// The previous statement's time, seconds.
        last: f64,
        /// The refused time, seconds.
        got: f64,
    },
    /// A statement's time is below 0.
    #[error("statement {index}: time {got} is before the clock's start; times are seconds >= 0")]
    NegativeTime {
        /// Index the statement would have had.
        index: usize,
        /// The refused time, seconds.
        got: f64,
    },
    /// A statement holds a NaN or an infinity.
    #[error("statement {index}: `{field}` is not a finite number")]
    NonFinite {
        /// Index the statement would have had.
        index: usize,
        /// The first non-finite field, as `position.location.x` or `corfac.pose`.
        field: &'static str,
    },
    /// A fix names a statement before the block pointer or past the end of the log.
    #[error(
        "fix at statement {at} is outside the current block (statements {block_start}..{len})"
    )]
    FixOutsideBlock {
        /// The statement the fix named.
        at: usize,
        /// The block pointer: the first statement a fix may name.
        block_start: usize,
        /// Statements in the log; a fix must name one below this.
        len: usize,
    },
    /// The fix statement has no recorded location, so there is no error Δ to measure.
    #[error("fix at statement {at}: the statement has no recorded location to correct")]
    FixWithoutLocation {
        /// The statement the fix named.
        at: usize,
    },
    /// The fixed pose holds a NaN or an infinity.
    #[error("fix at statement {at}: fixed pose `{field}` is not a finite number")]
    FixNonFinite {
        /// The statement the fix named.
        at: usize,
        /// The bad field of the [`FixedPose`]: `x`, `y` or `rotation`.
        field: &'static str,
    },
    /// The TDT engine refused the block or broke its contract ([`check_fractions`]).
    ///
    /// The engine's error is part of the message, so it is not also the source (an error chain
    /// would print it twice).
    #[error("TDT `{engine}` failed: {error}")]
    Tdt {
        /// The engine's [`Tdt::name`].
        engine: &'static str,
        /// What the engine or the contract check reported.
        error: TdtError,
    },
}

/// Where a fix says the robot really was.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixedPose {
    /// True x, world units.
    pub x: f64,
    /// True y, world units.
    pub y: f64,
    /// The true heading, when the fix can tell it; only then is heading corrected.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<f64>,
}

/// A registry point: the observation, kept so corrections can be rebuilt with any engine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegistryPoint {
    /// Index of the statement at which the fix was taken.
    pub at: usize,
    /// Where the fix says the robot was at that statement.
    pub fixed: FixedPose,
}

/// What applying one fix did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AppliedFix {
    /// The registry point the fix was applied from.
    pub point: RegistryPoint,
    /// The error detected at the fix, relative to the correction already in force there.
    pub delta: PoseCorrection,
    /// The correction of the fix statement afterwards: the next block's carry.
    pub total: PoseCorrection,
    /// First statement of the corrected block.
    pub block_start: usize,
}

/// One robot's Map Description List.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MdlLog {
    statements: Vec<Mds>,
    registry: Vec<RegistryPoint>,
    /// One entry per registry point whose correction is currently applied (all of them, unless
    /// corrections were cleared).
    applied: Vec<AppliedFix>,
    block_start: usize,
}

/// The correction of a statement recorded at `here` after a fix at `fix` whose correction is
/// `total` and before the next fix: the fix's rigid motion, so a heading correction turns the path
/// since the fix about the fix's pose. Without a heading correction it is `total` itself.
fn carried(total: PoseCorrection, fix: Option<Location>, here: Option<Location>) -> PoseCorrection {
    match (fix, here) {
        (Some(f), Some(h)) if total.dtheta != 0.0 => {
            let (s, c) = math::sin_cos(total.dtheta);
            let (vx, vy) = (h.x - f.x, h.y - f.y);
            PoseCorrection {
                dx: total.dx + (c * vx - s * vy - vx),
                dy: total.dy + (s * vx + c * vy - vy),
                dtheta: total.dtheta,
            }
        }
        _ => total,
    }
}

impl MdlLog {
    /// An empty log, block pointer at 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds a log from statements, checking each as [`MdlLog::append`] does.
    pub fn from_statements(statements: impl IntoIterator<Item = Mds>) -> Result<Self, LogError> {
        let mut log = MdlLog::new();
        for s in statements {
            log.append(s)?;
        }
        Ok(log)
    }

    /// Appends a statement and returns its index. Rejects a time earlier than the last statement's
    /// and any non-finite number.
    pub fn append(&mut self, mds: Mds) -> Result<usize, LogError> {
        let index = self.statements.len();
        if !mds.time.0.is_finite() {
            return Err(LogError::NonFinite {
                index,
                field: "time",
            });
        }
        if mds.time.0 < 0.0 {
            return Err(LogError::NegativeTime {
                index,
                got: mds.time.0,
            });
        }
        if let Some(last) = self.statements.last() {
            if mds.time < last.time {
                return Err(LogError::TimeWentBack {
                    index,
                    last: last.time.0,
                    got: mds.time.0,
                });
            }
        }
        if let Some(field) = mds.position.first_non_finite().or_else(|| {
            mds.action_reaction
                .as_ref()
                .and_then(|ar| ar.first_non_finite())
        }) {
            return Err(LogError::NonFinite { index, field });
        }
        if mds.corfac.time.is_some_and(|t| !t.is_finite()) {
            return Err(LogError::NonFinite {
                index,
                field: "corfac.time",
            });
        }
        if let Some(p) = &mds.corfac.pose {
            if !(p.dx.is_finite() && p.dy.is_finite() && p.dtheta.is_finite()) {
                return Err(LogError::NonFinite {
                    index,
                    field: "corfac.pose",
                });
            }
        }
        self.statements.push(mds);
        Ok(index)
    }

    /// Number of statements.
    pub fn len(&self) -> usize {
        self.statements.len()
    }
    /// Whether the log holds no statement.
    pub fn is_empty(&self) -> bool {
        self.statements.is_empty()
    }
    /// Every statement, in the order appended (time order).
    pub fn statements(&self) -> &[Mds] {
        &self.statements
    }
    /// Statement `index`; `None` past the end.
    pub fn get(&self, index: usize) -> Option<&Mds> {
        self.statements.get(index)
    }
    /// Time of the last statement; `None` when the log is empty.
    pub fn last_time(&self) -> Option<Time> {
        self.statements.last().map(|m| m.time)
    }
    /// The block pointer: first statement of the block the next fix will correct.
    pub fn block_start(&self) -> usize {
        self.block_start
    }
    /// Every fix applied, in order; kept when corrections are cleared.
    pub fn registry_points(&self) -> &[RegistryPoint] {
        &self.registry
    }
    /// What each fix currently applied did, in order; empty after
    /// [`MdlLog::clear_corrections`].
    pub fn applied_fixes(&self) -> &[AppliedFix] {
        &self.applied
    }

    /// The correction in force after the last applied fix; statements after it inherit it.
    pub fn carry(&self) -> PoseCorrection {
        self.applied
            .last()
            .map_or(PoseCorrection::ZERO, |f| f.total)
    }

    /// The correction a statement recorded at `here` after the last applied fix would get: the
    /// carry, turned about the fix's pose when it corrects heading. What the robot's current
    /// pose is corrected by.
    pub fn carry_at(&self, here: Location) -> PoseCorrection {
        self.applied.last().map_or(PoseCorrection::ZERO, |fix| {
            carried(
                fix.total,
                self.statements[fix.point.at].position.location,
                Some(here),
            )
        })
    }

    /// The pose correction painting applies to statement `index`: its own CorFac, else the carry of
    /// the last applied fix before it, else none.
    pub fn effective_pose_correction(&self, index: usize) -> PoseCorrection {
        if let Some(p) = self.statements.get(index).and_then(|m| m.corfac.pose) {
            return p;
        }
        let k = self.applied.partition_point(|f| f.point.at < index);
        k.checked_sub(1).map_or(PoseCorrection::ZERO, |k| {
            let fix = &self.applied[k];
            carried(
                fix.total,
                self.statements[fix.point.at].position.location,
                self.statements.get(index).and_then(|m| m.position.location),
            )
        })
    }

    /// Statements `range` paired with the pose correction painting applies to each, in order,
    /// without allocating.
    pub fn corrected(
        &self,
        range: std::ops::Range<usize>,
    ) -> impl Iterator<Item = (&Mds, PoseCorrection)> + '_ {
        let start = range.start.min(self.statements.len());
        let end = range.end.min(self.statements.len()).max(start);
        let mut next_fix = self.applied.partition_point(|f| f.point.at < start);
        let fix_of = |k: usize| {
            let f = &self.applied[k];
            (f.total, self.statements[f.point.at].position.location)
        };
        let mut carry = next_fix
            .checked_sub(1)
            .map_or((PoseCorrection::ZERO, None), fix_of);
        self.statements[start..end]
            .iter()
            .enumerate()
            .map(move |(k, m)| {
                let i = start + k;
                let c = m
                    .corfac
                    .pose
                    .unwrap_or_else(|| carried(carry.0, carry.1, m.position.location));
                while next_fix < self.applied.len() && self.applied[next_fix].point.at <= i {
                    carry = fix_of(next_fix);
                    next_fix += 1;
                }
                (m, c)
            })
    }

    /// Applies a fix taken at statement `at` (which must lie in the current block) with `engine`:
    /// writes the pose CorFac of every statement from the block pointer to `at`, records the
    /// registry point and moves the block pointer to `at`.
    pub fn apply_fix(
        &mut self,
        at: usize,
        fixed: FixedPose,
        engine: &dyn Tdt,
    ) -> Result<AppliedFix, LogError> {
        let len = self.statements.len();
        if at < self.block_start || at >= len {
            return Err(LogError::FixOutsideBlock {
                at,
                block_start: self.block_start,
                len,
            });
        }
        for (field, v) in [("x", fixed.x), ("y", fixed.y)] {
            if !v.is_finite() {
                return Err(LogError::FixNonFinite { at, field });
            }
        }
        if fixed.rotation.is_some_and(|r| !r.is_finite()) {
            return Err(LogError::FixNonFinite {
                at,
                field: "rotation",
            });
        }
        let point = RegistryPoint { at, fixed };
        let applied = self.correct_block(point, engine)?;
        self.registry.push(point);
        Ok(applied)
    }

    fn correct_block(
        &mut self,
        point: RegistryPoint,
        engine: &dyn Tdt,
    ) -> Result<AppliedFix, LogError> {
        let at = point.at;
        let start = self.block_start;
        let m = &self.statements[at];
        let loc = m
            .position
            .location
            .ok_or(LogError::FixWithoutLocation { at })?;
        let carry = self.carry();
        if let Some(pose_engine) = engine.pose_engine() {
            return self.fit_poses(point, pose_engine, engine.name(), carry);
        }
        let dtheta = match (point.fixed.rotation, m.position.rotation) {
            (Some(t), Some(r)) => angle_diff(t, r + carry.dtheta),
            _ => 0.0,
        };
        let delta = PoseCorrection {
            dx: point.fixed.x - (loc.x + carry.dx),
            dy: point.fixed.y - (loc.y + carry.dy),
            dtheta,
        };
        let total = PoseCorrection {
            dx: point.fixed.x - loc.x,
            dy: point.fixed.y - loc.y,
            dtheta: carry.dtheta + dtheta,
        };
        let block = &self.statements[start..=at];
        let mut fractions = Vec::with_capacity(block.len());
        let tdt_err = |error| LogError::Tdt {
            engine: engine.name(),
            error,
        };
        engine.fractions(block, &mut fractions).map_err(tdt_err)?;
        check_fractions(block.len(), &fractions).map_err(tdt_err)?;
        for (m, &f) in self.statements[start..=at].iter_mut().zip(&fractions) {
            // Exact end points: the block start keeps the carry, the fix lands exactly on the fix.
            m.corfac.pose = Some(if f == 0.0 {
                carry
            } else if f == 1.0 {
                total
            } else {
                carry.lerp(total, f)
            });
        }
        Ok(self.record_applied(AppliedFix {
            point,
            delta,
            total,
            block_start: start,
        }))
    }

    /// Keeps what a fix did and moves the block pointer to its statement.
    fn record_applied(&mut self, applied: AppliedFix) -> AppliedFix {
        self.applied.push(applied);
        self.block_start = applied.point.at;
        applied
    }

    /// [`MdlLog::correct_block`] for an engine that fits poses ([`crate::pose_fit`]).
    fn fit_poses(
        &mut self,
        point: RegistryPoint,
        pose_engine: PoseEngine<'_>,
        name: &'static str,
        carry: PoseCorrection,
    ) -> Result<AppliedFix, LogError> {
        let at = point.at;
        let tdt_err = |error| LogError::Tdt {
            engine: name,
            error,
        };
        let (first, corrections) = match pose_engine {
            PoseEngine::Heading(model) => {
                let start = self.block_start;
                let block = &self.statements[start..=at];
                let c =
                    pose_fit::heading_block(model, block, carry, point.fixed).map_err(tdt_err)?;
                (start, c)
            }
            PoseEngine::Smoothing(model) => {
                let current: Vec<PoseCorrection> =
                    self.corrected(0..at + 1).map(|(_, c)| c).collect();
                // The fixes applied so far and this one: when `reapply` replays the registry,
                // the later points are not known yet, as they were not when first applied.
                let mut registry =
                    self.registry[..self.applied.len().min(self.registry.len())].to_vec();
                registry.push(point);
                let c = pose_fit::smooth(model, &self.statements[..=at], &registry, &current)
                    .map_err(tdt_err)?;
                (0, c)
            }
        };
        if corrections
            .iter()
            .any(|c| !(c.dx.is_finite() && c.dy.is_finite() && c.dtheta.is_finite()))
        {
            return Err(tdt_err(TdtError::BadCurve(format!(
                "`{name}` produced a non-finite corfac.pose"
            ))));
        }
        for (m, c) in self.statements[first..=at].iter_mut().zip(&corrections) {
            m.corfac.pose = Some(*c);
        }
        let total = corrections.last().copied().unwrap_or(carry);
        let delta = PoseCorrection {
            dx: total.dx - carry.dx,
            dy: total.dy - carry.dy,
            dtheta: total.dtheta - carry.dtheta,
        };
        Ok(self.record_applied(AppliedFix {
            point,
            delta,
            total,
            block_start: first,
        }))
    }

    /// Removes every correction factor (all four elements) from every statement. Registry points
    /// are kept, so [`MdlLog::reapply`] can rebuild the pose corrections.
    pub fn clear_corrections(&mut self) {
        for m in &mut self.statements {
            m.corfac = Default::default();
        }
        self.applied.clear();
    }

    /// Rebuilds every pose correction from the recorded registry points with `engine`. Other
    /// correction elements are left as they are.
    pub fn reapply(&mut self, engine: &dyn Tdt) -> Result<(), LogError> {
        for m in &mut self.statements {
            m.corfac.pose = None;
        }
        self.applied.clear();
        self.block_start = 0;
        let points = self.registry.clone();
        for p in points {
            self.correct_block(p, engine)?;
        }
        Ok(())
    }
}
