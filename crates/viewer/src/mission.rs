//! What the viewer shows, whatever it came from: a mission run in the app or a recording. A
//! [`Mission`] holds each robot's statement log with its registry points (so it can be repainted
//! at any time and re-corrected with any TDT), its paths, and the ground truth (the truth grid and,
//! when known, where each robot truly was at each statement).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use mdl_agents::{MissionHooks, MissionResult, PathSample, Pose, Scenario, ScenarioError};
use mdl_core::log::MdlLog;
use mdl_core::paint::Painter;
use mdl_core::pose_fit::OdometryModel;
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, GlobalMap, GridSpec, RobotSpec, TruthGrid};
use mdl_sim::clock::seconds;
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::world::TerrainPatch;
use serde::{Deserialize, Serialize};

/// One robot as the viewer sees it.
#[derive(Debug, Clone)]
pub struct RobotTrack {
    /// The robot's spec from the scenario: its configurations and sensor mounts.
    pub spec: RobotSpec,
    /// The painter built from `spec`, which paints the robot's statements into its maps.
    pub painter: Painter,
    /// The whole log with the corrections of the mission's TDT and every registry point.
    pub log: MdlLog,
    /// True and believed pose over the mission, by time (seconds): at the start and wherever either
    /// changed.
    pub path: Vec<PathSample>,
    /// The robot's own fused global map at the end of the mission.
    pub global_at_end: Option<GlobalMap>,
    /// Where the robot truly was at each statement of `log` (ground truth, one per statement), for
    /// the statements' position error; `None` from a recording that does not carry it.
    pub true_locations: Option<Vec<[f64; 2]>>,
}

impl RobotTrack {
    /// Number of statements with time ≤ `time` (seconds).
    pub fn statements_until(&self, time: f64) -> usize {
        self.log.statements().partition_point(|m| m.time.0 <= time)
    }

    /// Number of path samples with time ≤ `time` (seconds).
    pub fn samples_until(&self, time: f64) -> usize {
        self.path.partition_point(|p| p.time <= time)
    }

    /// The path sample in force at `time`, seconds (the last one at or before it).
    pub fn pose_at(&self, time: f64) -> Option<&PathSample> {
        let k = self.samples_until(time);
        k.checked_sub(1).and_then(|k| self.path.get(k))
    }
}

/// A mission ready to be viewed.
#[derive(Debug, Clone)]
pub struct Mission {
    /// Where it came from, for the title bar (a preset name, a file name).
    pub source: String,
    /// The scenario the mission ran (for a recording, the one it carries).
    pub scenario: Scenario,
    /// The scenario's map grid: the truth and every map shown are on it.
    pub grid: GridSpec,
    /// The ground truth on `grid`: the environment panel and what coverage is scored against.
    pub truth: TruthGrid,
    /// The TDT the mission ran with.
    pub tdt: TdtKind,
    /// What each robot knows of its errors ([`Scenario::odometry_model`]): the `heading` and
    /// `smoothing` engines re-correct its log with it, as the mission and the CLI do.
    pub odometry: Vec<OdometryModel>,
    /// Every robot, in the order of its index.
    pub robots: Vec<RobotTrack>,
    /// How long the mission ran, seconds of mission clock: the scrubber runs from 0 to this.
    pub duration: f64,
    /// Every radio event, for who had heard from whom by a given time.
    pub radio_events: Vec<RadioEvent>,
    /// For a recording cut short, what of it was read (every complete chunk); `None` for a whole
    /// recording and a mission run here.
    pub truncated: Option<crate::recording::Truncated>,
}

impl Mission {
    /// Runs `scenario` to its end in this process.
    pub fn run(source: &str, scenario: Scenario) -> Result<Mission, String> {
        Mission::run_controlled(source, scenario, &Arc::new(RunControl::default()))
    }

    /// Runs `scenario` in this process, reporting the mission clock to `control` as it goes and
    /// stopping, with an error saying so, soon after [`RunControl::cancel`] (at the next instant
    /// the mission clock stops at). A mission not cancelled is [`Mission::run`]'s, bit for bit.
    pub fn run_controlled(
        source: &str,
        scenario: Scenario,
        control: &Arc<RunControl>,
    ) -> Result<Mission, String> {
        control.started(scenario.time_limit);
        let stop = || control.is_cancelled();
        let progress = |clock: f64| control.reached(clock);
        let hooks = MissionHooks {
            stop: &stop,
            progress: Some(&progress),
            ..MissionHooks::default()
        };
        let result = match mdl_agents::run_with(&scenario, hooks) {
            Ok(result) => result,
            Err(ScenarioError::Stopped { at }) => {
                return Err(format!("{source}: cancelled at {at:.3} s of mission clock"))
            }
            Err(e) => return Err(e.to_string()),
        };
        Mission::from_result(source, scenario, result)
    }

    /// Wraps a finished run.
    pub fn from_result(
        source: &str,
        scenario: Scenario,
        result: MissionResult,
    ) -> Result<Mission, String> {
        Mission::from_parts(source, scenario, RunParts::from(result))
    }

    /// Wraps what the viewer takes of a finished run ([`RunParts`]): the same mission as
    /// [`Mission::from_result`] of the result they were taken from.
    pub fn from_parts(source: &str, scenario: Scenario, run: RunParts) -> Result<Mission, String> {
        let tdt = scenario.tdt_kind().map_err(|e| e.to_string())?;
        let grid = scenario.grid().map_err(|e| e.to_string())?;
        // The viewer looks every cell of the mission's grid up in the truth and in each robot's
        // global map, so a result (which can come from anywhere a result deserialises from) must
        // hold them on that grid.
        let on_grid = |what: &str, spec: &GridSpec, bands: &[usize]| {
            spec.ensure_same(&grid)
                .map_err(|e| format!("{source}: {what} is not on the scenario's grid: {e}"))?;
            match bands.iter().find(|&&len| len != grid.cells()) {
                Some(len) => Err(format!(
                    "{source}: {what} has {len} cells, the scenario's grid {}",
                    grid.cells()
                )),
                None => Ok(()),
            }
        };
        on_grid("the truth", &run.truth.spec, &[run.truth.occupied.len()])?;
        for (i, r) in run.robots.iter().enumerate() {
            let g = &r.global;
            on_grid(
                &format!("robot {i}'s global map"),
                &g.spec,
                &[g.occupancy.len(), g.known.len()],
            )?;
        }
        let robots = run
            .robots
            .into_iter()
            .map(|r| {
                Ok(RobotTrack {
                    painter: Painter::new(&r.spec).map_err(|e| e.to_string())?,
                    spec: r.spec,
                    log: r.log,
                    path: r.path,
                    global_at_end: Some(r.global),
                    true_locations: Some(r.true_locations),
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let odometry = scenario.odometry_models();
        Ok(Mission {
            source: source.to_string(),
            scenario,
            grid,
            truth: run.truth,
            tdt,
            odometry,
            robots,
            duration: run.duration,
            radio_events: run.radio_events,
            truncated: None,
        })
    }

    /// The engine `name` (one of [`TdtKind::NAMES`]) as robot `robot` runs it, with its own
    /// odometry model ([`Scenario::engine_for`]); `None` for an unknown name.
    pub fn engine(&self, name: &str, robot: usize) -> Option<TdtKind> {
        let kind = TdtKind::from_name(name).ok()?;
        Some(match self.odometry.get(robot) {
            Some(m) => kind.with_odometry(*m),
            None => kind,
        })
    }

    /// The scenario world's terrain patches, drawn over the environment.
    pub fn terrain(&self) -> &[TerrainPatch] {
        &self.scenario.world.terrain
    }

    /// Waypoints known to the mission: those placed by the scenario and the locked positions every
    /// waypoint answer up to `time` (seconds) reported, once each.
    pub fn waypoints_until(&self, time: f64) -> Vec<(u32, f64, f64)> {
        let mut out: Vec<(u32, f64, f64)> = Vec::new();
        for r in &self.robots {
            for m in r.log.statements().iter().take_while(|m| m.time.0 <= time) {
                if let Some(ActionReaction::WaypointFix { answer: Some(a) }) = &m.action_reaction {
                    if !out.iter().any(|w| w.0 == a.waypoint) {
                        out.push((a.waypoint, a.locked_x, a.locked_y));
                    }
                }
            }
        }
        out.sort_by_key(|w| w.0);
        out
    }

    /// Whether robot `receiver` had been handed at least one undamaged map message from `sender`
    /// by `time`, seconds (a robot always knows its own map).
    pub fn heard_from(&self, receiver: u32, sender: u32, time: f64) -> bool {
        receiver == sender
            || self.radio_events.iter().any(|e| {
                seconds(e.at_us) <= time
                    && e.from == sender
                    && matches!(e.kind, RadioEventKind::Delivered { to, corrupted: false } if to == receiver)
            })
    }

    /// The believed pose of robot `i` at `time`, seconds.
    pub fn believed_at(&self, i: usize, time: f64) -> Option<Pose> {
        self.robots.get(i)?.pose_at(time).map(|p| p.believed)
    }
}

/// What the viewer takes of a finished run ([`MissionResult`]): everything a [`Mission`] is built
/// from, and no more (not the robots' final local maps, which the viewer repaints from the logs).
/// The browser's mission worker sends these to the page.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunParts {
    /// [`MissionResult::duration`].
    pub duration: f64,
    /// [`MissionResult::truth`].
    pub truth: TruthGrid,
    /// [`MissionResult::radio_events`].
    pub radio_events: Vec<RadioEvent>,
    /// Of each robot's result, by index.
    pub robots: Vec<RunRobot>,
}

/// What the viewer takes of one robot's result ([`mdl_agents::RobotResult`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRobot {
    /// Its spec.
    pub spec: RobotSpec,
    /// Its whole log, corrected with the mission's TDT.
    pub log: MdlLog,
    /// Its true and believed path.
    pub path: Vec<PathSample>,
    /// Its own fused global map at the end.
    pub global: GlobalMap,
    /// Where it truly was at each statement.
    pub true_locations: Vec<[f64; 2]>,
}

impl From<MissionResult> for RunParts {
    fn from(result: MissionResult) -> RunParts {
        RunParts {
            duration: result.duration,
            truth: result.truth,
            radio_events: result.radio_events,
            robots: result
                .robots
                .into_iter()
                .map(|r| RunRobot {
                    spec: r.spec,
                    log: r.log,
                    path: r.path,
                    global: r.global,
                    true_locations: r.true_locations,
                })
                .collect(),
        }
    }
}

/// How far a mission running on another thread has got, and the request to stop it: shared by
/// the viewer's UI thread and the thread running [`Mission::run_controlled`].
#[derive(Debug, Default)]
pub struct RunControl {
    /// The latest mission clock the run reported ([`MissionHooks::progress`]), seconds, as `f64`
    /// bits.
    clock_bits: AtomicU64,
    /// The scenario's time limit, seconds, as `f64` bits; 0 until the run starts.
    limit_bits: AtomicU64,
    cancelled: AtomicBool,
}

impl RunControl {
    /// The mission clock the run has reached, seconds (0 before it starts).
    pub fn clock(&self) -> f64 {
        f64::from_bits(self.clock_bits.load(Ordering::Relaxed))
    }

    /// The time limit of the scenario being run, seconds: where the clock would stop if no robot
    /// finished first. `None` until the run has started.
    pub fn time_limit(&self) -> Option<f64> {
        let limit = f64::from_bits(self.limit_bits.load(Ordering::Relaxed));
        (limit > 0.0).then_some(limit)
    }

    /// Asks the run to stop; it does at the next instant the mission clock stops at.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether [`RunControl::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Records that a run of a scenario with time limit `limit` (seconds) has started.
    pub(crate) fn started(&self, limit: f64) {
        self.limit_bits.store(limit.to_bits(), Ordering::Relaxed);
    }

    /// Records that the run has reached `clock`, seconds of mission clock.
    pub(crate) fn reached(&self, clock: f64) {
        // The clock never runs back, so the largest is the latest; `fetch_max` on the bits
        // orders non-negative floats rightly.
        if clock.is_finite() && clock >= 0.0 {
            self.clock_bits
                .fetch_max(clock.to_bits(), Ordering::Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error of `r` (a mission would print whole maps on failure).
    fn refused(r: Result<Mission, String>) -> String {
        match r {
            Ok(m) => panic!("{} was accepted", m.source),
            Err(e) => e,
        }
    }

    #[test]
    fn a_result_whose_maps_are_not_on_the_scenario_grid_is_refused() {
        // A result can be deserialised from anything; the viewer indexes the scenario's grid into
        // its truth and global maps.
        let scenario = mdl_agents::preset("exp1-potato").unwrap().unwrap();
        let result = mdl_agents::run(&scenario).unwrap();
        Mission::from_result("ok", scenario.clone(), result.clone()).unwrap();
        let mut smaller = result.clone();
        smaller.robots[0].global =
            GlobalMap::new(GridSpec::new(10, 10, 1.0, 0.0, 0.0).unwrap()).unwrap();
        let err = refused(Mission::from_result("smaller", scenario.clone(), smaller));
        assert!(
            err.contains("robot 0's global map is not on the scenario's grid"),
            "{err}"
        );
        let mut short = result.clone();
        short.robots[0].global.known.pop();
        let err = refused(Mission::from_result("short", scenario.clone(), short));
        assert!(err.contains("robot 0's global map has"), "{err}");
        let mut truth = result;
        truth.truth.occupied.truncate(3);
        let err = refused(Mission::from_result("truth", scenario, truth));
        assert!(err.contains("the truth has 3 cells"), "{err}");
    }

    #[test]
    fn a_run_reporting_its_clock_is_the_plain_run_bit_for_bit() {
        let scenario = mdl_agents::preset("exp1-potato").unwrap().unwrap();
        let plain = mdl_agents::run(&scenario).unwrap();
        let control = Arc::new(RunControl::default());
        let reported = Mission::run_controlled("reported", scenario.clone(), &control).unwrap();
        assert_eq!(reported.duration, plain.duration);
        assert_eq!(reported.robots.len(), plain.robots.len());
        for (i, (a, b)) in reported.robots.iter().zip(&plain.robots).enumerate() {
            assert!(a.log == b.log, "robot {i}'s log differs");
            assert!(a.path == b.path, "robot {i}'s path differs");
            assert_eq!(a.true_locations.as_deref(), Some(&b.true_locations[..]));
        }
        // The clock was reported, up to the mission's end and no further.
        assert!(control.clock() > 0.0, "no clock reported");
        assert!(control.clock() <= plain.duration, "{}", control.clock());
        assert_eq!(control.time_limit(), Some(scenario.time_limit));
        assert!(!control.is_cancelled());
    }

    /// A long mission: the stress scenario (8 robots on a 1000 × 1000 grid) with its robots
    /// wandering, which never ends a program, so it runs to its 20,000 s time limit.
    fn long_scenario() -> Scenario {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/stress-8robots-1000.toml"
        );
        let mut scenario = Scenario::load(path).unwrap();
        scenario.program.name = mdl_agents::programs::ProgramName::Wander;
        scenario
    }

    #[test]
    fn a_cancelled_run_stops_within_two_seconds_with_an_error_saying_so() {
        use std::time::{Duration, Instant};
        let control = Arc::new(RunControl::default());
        let (tx, rx) = std::sync::mpsc::channel();
        let worker = Arc::clone(&control);
        std::thread::spawn(move || {
            let _ = tx.send(Mission::run_controlled("long", long_scenario(), &worker));
        });
        // Let it get going: the clock moves.
        let started = Instant::now();
        while control.clock() < 1.0 {
            assert!(
                started.elapsed() < Duration::from_secs(120),
                "the mission clock did not move in 2 minutes"
            );
            if let Ok(r) = rx.try_recv() {
                panic!(
                    "the long mission ended before it was cancelled: {:?}",
                    r.err()
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let before = control.clock();
        std::thread::sleep(Duration::from_millis(300));
        assert!(
            control.clock() > before,
            "the clock stood still at {before} s"
        );
        let cancelled = Instant::now();
        control.cancel();
        let result = rx
            .recv_timeout(Duration::from_secs(2))
            .expect("the run did not stop within 2 s of being cancelled");
        let waited = cancelled.elapsed();
        let err = refused(result);
        assert!(err.starts_with("long: cancelled at "), "{err}");
        eprintln!(
            "stopped {waited:?} after the cancel, at {} s",
            control.clock()
        );
    }
}
