//! What came of a mission ([`MissionResult`]): how it ended, the faults that took effect, and
//! each robot's maps, log, path and scores against ground truth; re-correcting a result's logs
//! with another TDT, and the coverage fraction the cut-off uses.

use serde::{Deserialize, Serialize};

use mdl_core::log::MdlLog;
use mdl_core::metrics::{coverage_gain_abs, position_error, MapMetrics, TruthDistances};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use mdl_core::{GlobalMap, LocalMap, PoseCorrection, RobotSpec, TruthGrid};
use mdl_sim::radio::{RadioCounters, RadioEvent};
use mdl_sim::{TruePose, WaypointState};

use crate::agent::{AgentCounters, Pose};
use crate::scenario::{Scenario, ScenarioError};

/// What ended a mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every live robot's program finished.
    Completed,
    /// The time limit was reached first.
    TimeLimit,
    /// Every robot died.
    AllRobotsDead,
    /// A global map reached the dissertation's coverage cut-off ([`Completion::Coverage`]).
    ///
    /// [`Completion::Coverage`]: crate::scenario::Completion::Coverage
    CoverageReached,
    /// A global map reached this project's known-free cut-off ([`Completion::FreeKnown`]).
    ///
    /// [`Completion::FreeKnown`]: crate::scenario::Completion::FreeKnown
    FreeKnownReached,
}

impl EndReason {
    /// The name everything writes (`completed`, `time_limit`, `all_robots_dead`,
    /// `coverage_reached`, `free_known_reached`): the serde name, in JSON, CSV, Python and the
    /// CLI's text alike.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Completed => "completed",
            EndReason::TimeLimit => "time_limit",
            EndReason::AllRobotsDead => "all_robots_dead",
            EndReason::CoverageReached => "coverage_reached",
            EndReason::FreeKnownReached => "free_known_reached",
        }
    }
}

impl std::fmt::Display for EndReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a fault did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The robot died ([`Fault::Kill`](crate::scenario::Fault::Kill)).
    Killed,
    /// The robot was declared defective
    /// ([`Fault::Exclude`](crate::scenario::Fault::Exclude)): every robot drops its data from its
    /// global map at its next fusion.
    Excluded,
}

/// A scheduled fault that took effect, and when. A fault scheduled after the mission ended, a
/// kill of a robot already dead and a repeated exclusion change nothing and are not reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    /// What the fault did.
    pub kind: FaultKind,
    /// The robot it struck, by index.
    pub robot: u32,
    /// When the runner applied it, seconds: the first instant the runner stopped at on or after
    /// the fault's `at` (it stops at every fault's), before anything else happened then.
    pub time: f64,
}

/// One robot's share of a mission result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotResult {
    /// The robot's body and sensors.
    pub spec: RobotSpec,
    /// This robot's fused global map at the end.
    pub global: GlobalMap,
    /// The global map with the most known cells this robot fused over the mission (§5.3.2's
    /// "last, best" map).
    pub last_best: GlobalMap,
    /// `global` scored against ground truth.
    pub metrics_global: MapMetrics,
    /// The local map painted from the log as recorded (pure dead reckoning).
    pub raw: LocalMap,
    /// The local map painted from the log with every correction applied.
    pub corrected: LocalMap,
    /// The robot's MDL log, with the correction factors of its fixes.
    pub log: MdlLog,
    /// Where the robot truly was at each statement of `log` (ground truth, for scoring).
    pub true_locations: Vec<[f64; 2]>,
    /// `raw` scored against ground truth.
    pub metrics_raw: MapMetrics,
    /// `corrected` scored against ground truth.
    pub metrics_corrected: MapMetrics,
    /// Mean distance from each statement's recorded location to its true one, world units
    /// ([`position_error`]); `None` for an empty log.
    pub position_error_raw: Option<f64>,
    /// The same with every correction applied: what the TDT achieved.
    pub position_error_corrected: Option<f64>,
    /// What the robot's agent did over the mission.
    pub counters: AgentCounters,
    /// Where the robot really ended (ground truth, for reports).
    pub true_pose: TruePose,
    /// Where it believed it ended, corrected.
    pub believed_pose: Pose,
    /// Whether its program ran to its end
    /// ([`ProgramStatus::Done`](crate::programs::ProgramStatus::Done)) before the mission ended.
    pub finished: bool,
    /// When the robot was killed, seconds, if it was: it stopped where it was and did nothing from
    /// then on, and its maps and log are what it had then.
    #[serde(default)]
    pub died_at: Option<f64>,
    /// When the robot was declared defective, seconds, if it was (its data is left out of every
    /// global map from each robot's next fusion on, its own included).
    #[serde(default)]
    pub excluded_at: Option<f64>,
    /// The true and believed pose over the mission: a sample at the start and whenever a command
    /// of the robot completed and either had changed (for the viewer, the recordings and path
    /// plots). Between two samples a robot drove straight or turned in place.
    pub path: Vec<PathSample>,
}

/// Where a robot really was and where it believed it was, at `time` seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathSample {
    /// The mission clock, seconds.
    pub time: f64,
    /// Where the robot really was (ground truth).
    pub true_pose: TruePose,
    /// The agent's pose belief, corrected by every fix so far.
    pub believed: Pose,
}

impl RobotResult {
    /// Cov(raw) − Cov(corrected): positive when correction improved the map (Eq. 36).
    pub fn coverage_gain(&self) -> f64 {
        coverage_gain_abs(
            self.metrics_raw.paper_coverage,
            self.metrics_corrected.paper_coverage,
        )
    }
}

/// Everything a mission came to: how and when it ended, the ground truth the maps are scored
/// against, each robot's result, and the radio's record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionResult {
    /// What ended the mission.
    pub end: EndReason,
    /// The mission's simulated duration, seconds: the clock when the mission ended (the time
    /// limit, or the instant it completed, reached its coverage cut-off or lost its last robot).
    /// The closing exchange round (every live robot's final map to every other) takes no time.
    pub duration: f64,
    /// The scenario's seed.
    pub seed: u64,
    /// Name of the TDT the logs are corrected with: the scenario's `tdt`, or the engine of the
    /// last [`MissionResult::recorrect`].
    pub tdt: String,
    /// The world rasterised on the map grid at the mission's end: the ground truth every map is
    /// scored against.
    pub truth: TruthGrid,
    /// Every robot's result, by robot index.
    pub robots: Vec<RobotResult>,
    /// How many messages the radio carried, lost and damaged over the mission.
    pub radio: RadioCounters,
    /// Every radio event of the mission, in order (the counters' itemised record).
    pub radio_events: Vec<RadioEvent>,
    /// Every fault that took effect, in the order it did.
    #[serde(default)]
    pub faults: Vec<FaultReport>,
    /// Every waypoint at the mission's end (ground truth: where each really stands, and the
    /// position it locked, if it did), by id: the origin and surveyed ones first, then those
    /// dropped, in the order they were.
    #[serde(default)]
    pub waypoints: Vec<WaypointState>,
}

impl MissionResult {
    /// The statements' position error ([`position_error`]), raw or as corrected now, mean over the
    /// robots that recorded any; `None` when none did.
    pub fn mean_position_error(&self, mode: PaintMode) -> Option<f64> {
        let errors: Vec<f64> = self
            .robots
            .iter()
            .filter_map(|r| match mode {
                PaintMode::Raw => r.position_error_raw,
                PaintMode::Corrected => r.position_error_corrected,
            })
            .collect();
        (!errors.is_empty()).then(|| errors.iter().sum::<f64>() / errors.len() as f64)
    }

    /// Re-corrects every robot's log with another TDT (the same raw record), repaints and rescores
    /// the corrected maps. The raw maps do not change.
    ///
    /// A result can be deserialised from anything its types allow, so every part this reads is
    /// checked first and a part that does not fit is an error naming it; on an error the result is
    /// left as it was.
    pub fn recorrect(&mut self, tdt: &TdtKind) -> Result<(), ScenarioError> {
        let engines = vec![tdt.clone(); self.robots.len()];
        self.recorrect_each(&engines)
    }

    /// [`MissionResult::recorrect`] with the engine `name` as each robot of `scenario` (the one
    /// this result came from) runs it ([`Scenario::engine_for`]): the engines that fit poses
    /// weigh each robot's evidence by its own error model.
    pub fn recorrect_as(&mut self, scenario: &Scenario, name: &str) -> Result<(), ScenarioError> {
        self.recorrect_each(&scenario.engines(name, &mut None)?)
    }

    /// Re-corrects robot `i` with `engines[i]`, one engine per robot (from
    /// [`Scenario::engines`]); a robot past the end of `engines` is an error naming `tdt`.
    pub fn recorrect_each(&mut self, engines: &[TdtKind]) -> Result<(), ScenarioError> {
        let Some(tdt) = engines.first() else {
            return Ok(());
        };
        if engines.len() < self.robots.len() {
            return Err(invalid(
                "tdt".into(),
                tdt.name().to_string(),
                format!("{} engines for {} robots", engines.len(), self.robots.len()),
            ));
        }
        let name = tdt.name();
        self.repaint_with(name, |i, r| {
            let tdt = &engines[i];
            // The log is rebuilt through its checked API (what `MdlLog::reapply` does, statement
            // by statement), so statements and registry points that never went through it are
            // refused instead of indexing past the log.
            let log_error = |e: mdl_core::log::LogError| match e {
                mdl_core::log::LogError::Tdt { .. } => {
                    invalid("tdt".into(), tdt.name().to_string(), e.to_string())
                }
                e => invalid(format!("robots[{i}].log"), "the log".into(), e.to_string()),
            };
            let mut log = MdlLog::new();
            let mut points = r.log.registry_points().iter().peekable();
            for (k, m) in r.log.statements().iter().enumerate() {
                let mut m = m.clone();
                m.corfac.pose = None;
                log.append(m).map_err(log_error)?;
                while let Some(p) = points.next_if(|p| p.at == k) {
                    log.apply_fix(p.at, p.fixed, tdt).map_err(log_error)?;
                }
            }
            if let Some(p) = points.next() {
                return Err(invalid(
                    format!("robots[{i}].log"),
                    format!("a registry point at statement {}", p.at),
                    format!(
                        "registry points must be in statement order and within the log's {} \
                         statements",
                        r.log.len()
                    ),
                ));
            }
            Ok(log)
        })
    }

    /// The reference no engine can beat, for scoring only: every statement of every robot's log
    /// corrected to where the robot truly was (its true location, and its true heading from the
    /// path), repainted and rescored as [`MissionResult::recorrect`] does; `tdt` becomes
    /// [`TRUE_POSES`]. The corrected logs keep no registry point.
    pub fn correct_to_truth(&mut self) -> Result<(), ScenarioError> {
        self.repaint_with(TRUE_POSES, |i, r| {
            if r.true_locations.len() != r.log.len() {
                return Err(invalid(
                    format!("robots[{i}].true_locations"),
                    format!("{} entries", r.true_locations.len()),
                    format!("the log has {} statements", r.log.len()),
                ));
            }
            let statements = r
                .log
                .statements()
                .iter()
                .zip(&r.true_locations)
                .map(|(m, t)| {
                    let mut m = m.clone();
                    // The true pose when the statement was taken: the last path sample before it.
                    let k = r.path.partition_point(|p| p.time <= m.time.0);
                    let heading = k.checked_sub(1).map(|k| r.path[k].true_pose.heading);
                    m.corfac = Default::default();
                    if let (Some(l), Some(rot), Some(h)) =
                        (m.position.location, m.position.rotation, heading)
                    {
                        m.corfac.pose = Some(PoseCorrection {
                            dx: t[0] - l.x,
                            dy: t[1] - l.y,
                            dtheta: mdl_core::math::angle_diff(h, rot),
                        });
                    }
                    m
                });
            MdlLog::from_statements(statements)
                .map_err(|e| invalid(format!("robots[{i}].log"), "the log".into(), e.to_string()))
        })
    }

    /// Replaces every robot's log by `build`'s, repaints the corrected maps and rescores them;
    /// on an error the result is left as it was.
    fn repaint_with(
        &mut self,
        name: &str,
        build: impl Fn(usize, &RobotResult) -> Result<MdlLog, ScenarioError>,
    ) -> Result<(), ScenarioError> {
        let grid = self.truth.spec;
        grid.validate()
            .map_err(|e| invalid("truth.spec".into(), format!("{grid:?}"), e.to_string()))?;
        // Before any map is allocated on the truth's grid, so the allocation is one the truth's
        // own data justifies.
        if self.truth.occupied.len() != grid.cells() {
            return Err(invalid(
                "truth.occupied".into(),
                format!("{} cells", self.truth.occupied.len()),
                format!("the truth grid {grid:?} has {} cells", grid.cells()),
            ));
        }
        let mut fresh = Vec::with_capacity(self.robots.len());
        let distances = TruthDistances::new(&self.truth);
        for (i, r) in self.robots.iter().enumerate() {
            let painter = Painter::new(&r.spec).map_err(|e| {
                invalid(
                    format!("robots[{i}].spec"),
                    "the robot spec".into(),
                    e.to_string(),
                )
            })?;
            if r.corrected.spec() != &grid {
                return Err(invalid(
                    format!("robots[{i}].corrected.spec"),
                    format!("{:?}", r.corrected.spec()),
                    format!("not the truth's grid {grid:?}"),
                ));
            }
            let log = build(i, r)?;
            let mut corrected = LocalMap::new(grid)
                .map_err(|e| invalid("truth.spec".into(), format!("{grid:?}"), e.to_string()))?;
            corrected.label_table = r.corrected.label_table.clone();
            painter.paint_log(&log, PaintMode::Corrected, &mut corrected);
            let metrics = MapMetrics::compute_with(corrected.view(), &distances)
                .map_err(|e| invalid("truth".into(), format!("{grid:?}"), e.to_string()))?;
            let position_error = position_error(&log, &r.true_locations, PaintMode::Corrected)
                .map_err(|e| {
                    invalid(
                        format!("robots[{i}].true_locations"),
                        format!("{} entries", r.true_locations.len()),
                        e.to_string(),
                    )
                })?;
            fresh.push((log, corrected, metrics, position_error));
        }
        for (r, (log, corrected, metrics, position_error)) in self.robots.iter_mut().zip(fresh) {
            r.log = log;
            r.corrected = corrected;
            r.metrics_corrected = metrics;
            r.position_error_corrected = position_error;
        }
        self.tdt = name.to_string();
        Ok(())
    }
}

/// The `tdt` of a result corrected to the true poses ([`MissionResult::correct_to_truth`]): a
/// reference for the engines, not an engine.
pub const TRUE_POSES: &str = "true-poses";

fn invalid(field: String, value: String, why: String) -> ScenarioError {
    ScenarioError::Invalid { field, value, why }
}

/// Fraction of the truly free cells a map knows (for the known-free cut-off).
pub fn free_known_fraction(map: &GlobalMap, truth: &TruthGrid) -> f64 {
    let (free, known) = truth
        .occupied
        .iter()
        .zip(&map.known)
        .filter(|(t, _)| **t == 0)
        .fold((0usize, 0usize), |(f, k), (_, &kn)| {
            (f + 1, k + kn as usize)
        });
    if free == 0 {
        1.0
    } else {
        known as f64 / free as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_end_reason_is_named_as_serde_writes_it() {
        for end in [
            EndReason::Completed,
            EndReason::TimeLimit,
            EndReason::AllRobotsDead,
            EndReason::CoverageReached,
            EndReason::FreeKnownReached,
        ] {
            let json = serde_json::to_string(&end).unwrap();
            assert_eq!(json, format!("\"{}\"", end.name()));
            assert_eq!(end.to_string(), end.name());
        }
    }
}
