//! The mission runner: builds the world and the agents from a scenario, drives every robot's
//! program on the mission clock, and collects what came of it.
//!
//! Programs are `async` state machines ([`crate::shell`]). The runner gives each robot's command to
//! the simulation, lets the clock run to the next instant at which something happens (a command
//! completes, a fault is due, the map exchange is due, the time limit), and resumes the programs
//! whose commands completed. What happens at one instant happens in a fixed order: first the
//! faults due then (in the scenario's order), then every robot whose command completed resumes its
//! program, in robot id order, and last, when the exchange is due, every robot in id order reads
//! its messages, fuses and broadcasts. Faults come first so that a robot killed or excluded at an
//! instant is so for everything else at that instant.
//!
//! The runner is the only code that holds the simulation's [`TruthAccess`](mdl_sim::TruthAccess): it uses ground truth to
//! kill robots on schedule, to note each robot's true path as it goes and to score the maps and
//! logs afterwards, and hands programs nothing but their agent and their robot's I/O handle.
//! Everything is single-threaded and seeded, so a scenario and seed give bit-identical results on
//! any machine and in any sweep, whatever its thread count.

use serde::{Deserialize, Serialize};

use mdl_core::log::MdlLog;
use mdl_core::metrics::{coverage_gain_abs, position_error, MapMetrics};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use mdl_core::{GlobalMap, LocalMap, RobotSpec, TruthGrid};
use std::future::Future;
use std::pin::Pin;
use std::task::Poll;

use mdl_sim::clock::{duration_micros, micros};
use mdl_sim::radio::{RadioCounters, RadioEvent};
use mdl_sim::{RobotId, Sim, TruePose};

use crate::agent::{AgentCounters, MappingAgent, Pose};
use crate::programs::{Program, ProgramStatus};
use crate::robot::Robot;
use crate::scenario::{Completion, Fault, Scenario, ScenarioError};
use crate::shell::poll_once;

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
    /// A global map reached the scenario's coverage cut-off.
    CoverageReached,
}

/// What a fault did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The robot died ([`Fault::Kill`]).
    Killed,
    /// The robot was declared defective ([`Fault::Exclude`]): every robot drops its data from its
    /// global map at its next fusion.
    Excluded,
}

/// A scheduled fault that took effect, and when. A fault scheduled after the mission ended, a
/// kill of a robot already dead and a repeated exclusion change nothing and are not reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    pub kind: FaultKind,
    pub robot: u32,
    /// When the runner applied it, seconds: the first instant the runner stopped at on or after
    /// the fault's `at` (it stops at every fault's), before anything else happened then.
    pub time: f64,
}

/// One robot's share of a mission result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotResult {
    pub spec: RobotSpec,
    /// This robot's fused global map and its last, best one.
    pub global: GlobalMap,
    pub last_best: GlobalMap,
    pub metrics_global: MapMetrics,
    pub raw: LocalMap,
    pub corrected: LocalMap,
    pub log: MdlLog,
    /// Where the robot truly was at each statement of `log` (ground truth, for scoring).
    pub true_locations: Vec<[f64; 2]>,
    pub metrics_raw: MapMetrics,
    pub metrics_corrected: MapMetrics,
    /// Mean distance from each statement's recorded location to its true one, world units
    /// ([`position_error`]); `None` for an empty log.
    pub position_error_raw: Option<f64>,
    /// The same with every correction applied: what the TDT achieved.
    pub position_error_corrected: Option<f64>,
    pub counters: AgentCounters,
    /// Where the robot really ended (ground truth, for reports).
    pub true_pose: TruePose,
    /// Where it believed it ended, corrected.
    pub believed_pose: Pose,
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
    pub time: f64,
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

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionResult {
    pub end: EndReason,
    /// The mission's simulated duration, seconds: the clock when the mission ended (the time
    /// limit, or the instant it completed, reached its coverage cut-off or lost its last robot).
    /// The closing exchange round (every live robot's final map to every other) takes no time.
    pub duration: f64,
    pub seed: u64,
    pub tdt: String,
    pub truth: TruthGrid,
    pub robots: Vec<RobotResult>,
    pub radio: RadioCounters,
    /// Every radio event of the mission, in order (the counters' itemised record).
    pub radio_events: Vec<RadioEvent>,
    /// Every fault that took effect, in the order it did.
    #[serde(default)]
    pub faults: Vec<FaultReport>,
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
        let invalid = |field: String, value: String, why: String| ScenarioError::Invalid {
            field,
            value,
            why,
        };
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
            let mut corrected = LocalMap::new(grid)
                .map_err(|e| invalid("truth.spec".into(), format!("{grid:?}"), e.to_string()))?;
            corrected.label_table = r.corrected.label_table.clone();
            painter.paint_log(&log, PaintMode::Corrected, &mut corrected);
            let metrics = MapMetrics::compute(corrected.view(), &self.truth)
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
        self.tdt = tdt.name().to_string();
        Ok(())
    }
}

/// Fraction of the truly free cells a map knows (for the coverage cut-off).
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

/// Drives a program: one iteration after another until it is done. An iteration that gave no
/// command is followed by the robot's idle wait, so a program always moves the clock on.
async fn drive(program: &mut dyn Program, robot: &Robot) {
    loop {
        let before = robot.shell().issued();
        if program.step(robot).await == ProgramStatus::Done {
            return;
        }
        if robot.shell().issued() == before {
            robot.idle().await;
        }
    }
}

type Task<'a> = Pin<Box<dyn Future<Output = ()> + 'a>>;

/// Runs a scenario to its end.
pub fn run(scenario: &Scenario) -> Result<MissionResult, ScenarioError> {
    scenario.validate()?;
    let tdt = scenario.tdt_kind()?;
    let grid = scenario.grid()?;
    let (mut sim, truth_access) = Sim::new(scenario.sim_config())?;
    let robots: Vec<Robot> = scenario
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Robot::new(
                MappingAgent::new(
                    i as u32,
                    r.robot_spec(),
                    Pose {
                        x: r.start.x,
                        y: r.start.y,
                        heading: r.start.heading_deg.to_radians(),
                    },
                    grid,
                    tdt.clone(),
                )
                .expect("robot specs are validated with the scenario"),
            )
        })
        .collect();
    let n = robots.len();
    let id = |i: usize| RobotId(i as u32);
    let mut programs: Vec<Box<dyn Program>> = (0..n)
        .map(|i| scenario.program.build(scenario.seed, i as u32))
        .collect();
    let mut tasks: Vec<Option<Task<'_>>> = programs
        .iter_mut()
        .zip(&robots)
        .map(|(p, r)| Some(Box::pin(drive(p.as_mut(), r)) as Task<'_>))
        .collect();
    let mut finished = vec![false; n];
    let mut paths: Vec<Vec<PathSample>> = vec![Vec::new(); n];
    let mut after_commands: Vec<Vec<[f64; 2]>> = (0..n)
        .map(|i| {
            let p = sim.true_pose(id(i), &truth_access);
            vec![[p.x, p.y]]
        })
        .collect();
    let mut dead = vec![false; n];
    let mut died_at: Vec<Option<f64>> = vec![None; n];
    let mut excluded_at: Vec<Option<f64>> = vec![None; n];
    let mut faults: Vec<FaultReport> = Vec::new();
    // The faults by instant (the scenario's order within one), so the clock stops at each.
    let mut schedule: Vec<(u64, &Fault)> = scenario
        .faults
        .iter()
        .map(|f| match *f {
            Fault::Kill { at, .. } | Fault::Exclude { at, .. } => (micros(at), f),
        })
        .collect();
    schedule.sort_by_key(|&(at, _)| at);
    let mut next_fault = 0;
    let limit = micros(scenario.time_limit);
    let period = (scenario.team.exchange_period > 0.0)
        .then(|| duration_micros(scenario.team.exchange_period));
    let mut next_exchange = period.unwrap_or(u64::MAX);
    // The coverage cut-off scores against the world as it starts (moving obstacles aside).
    let static_truth = sim
        .truth_grid(grid, &truth_access)
        .map_err(ScenarioError::Sim)?;
    // Who resumes at the current instant: every program starts at 0.
    let mut resume: Vec<usize> = (0..n).collect();
    let sample = |paths: &mut Vec<Vec<PathSample>>, sim: &Sim, robots: &[Robot], i: usize| {
        let s = PathSample {
            time: sim.time(),
            true_pose: sim.true_pose(id(i), &truth_access),
            believed: robots[i].pose(),
        };
        let path = &mut paths[i];
        if path
            .last()
            .is_none_or(|last| last.true_pose != s.true_pose || last.believed != s.believed)
        {
            path.push(s);
        }
    };
    for i in 0..n {
        sample(&mut paths, &sim, &robots, i);
    }
    let end = loop {
        let now = sim.now();
        let time = sim.time();
        while let Some(&(at, fault)) = schedule.get(next_fault) {
            if at > now {
                break;
            }
            next_fault += 1;
            let robot = fault.robot();
            let r = robot as usize;
            match *fault {
                Fault::Kill { .. } if !dead[r] => {
                    if sim.is_busy(id(r)) {
                        // The command under way is cut off where the robot is.
                        let p = sim.true_pose(id(r), &truth_access);
                        after_commands[r].push([p.x, p.y]);
                    }
                    sim.kill(id(r), &truth_access);
                    tasks[r] = None;
                    dead[r] = true;
                    died_at[r] = Some(time);
                    faults.push(FaultReport {
                        kind: FaultKind::Killed,
                        robot,
                        time,
                    });
                    sample(&mut paths, &sim, &robots, r);
                }
                Fault::Exclude { .. } => {
                    robots.iter().for_each(|a| a.agent_mut().exclude(robot));
                    if excluded_at[r].is_none() {
                        excluded_at[r] = Some(time);
                        faults.push(FaultReport {
                            kind: FaultKind::Excluded,
                            robot,
                            time,
                        });
                    }
                }
                Fault::Kill { .. } => {}
            }
        }
        if dead.iter().all(|&d| d) {
            break EndReason::AllRobotsDead;
        }
        for (robot, reading) in sim.take_completed() {
            let i = robot.0 as usize;
            let p = sim.true_pose(robot, &truth_access);
            after_commands[i].push([p.x, p.y]);
            robots[i].shell().complete(time, reading);
            resume.push(i);
        }
        resume.sort_unstable();
        for i in resume.drain(..) {
            if dead[i] || finished[i] {
                continue;
            }
            let Some(task) = tasks[i].as_mut() else {
                continue;
            };
            let command = match poll_once(task.as_mut()) {
                Poll::Ready(()) => None,
                // A program suspends only on its commands; one that gave none is over.
                Poll::Pending => robots[i].shell().take_command(),
            };
            match command {
                Some(c) => sim
                    .begin(id(i), &c)
                    .expect("a robot is idle when its program resumes"),
                None => {
                    finished[i] = true;
                    tasks[i] = None;
                }
            }
            sample(&mut paths, &sim, &robots, i);
        }
        if now >= next_exchange {
            next_exchange = next_exchange.saturating_add(period.unwrap_or(u64::MAX));
            for (i, robot) in robots.iter().enumerate() {
                if dead[i] {
                    continue;
                }
                let mut agent = robot.agent_mut();
                // A finished robot keeps its radio on and keeps the newest map of each robot
                // (what the closing round fuses), so nothing piles up in its inbox however long
                // the others go on; it no longer fuses or sends. Table 6, lines 51–52: read what
                // arrived, fuse, broadcast.
                agent.hear(sim.io(id(i)).receive());
                if !finished[i] {
                    agent.fuse();
                    for (to, bytes) in agent.share(now) {
                        sim.io(id(i)).send(to, bytes);
                    }
                }
            }
            if let Completion::Coverage { free_known } = scenario.completion {
                let reached = (0..n).filter(|&i| !dead[i]).any(|i| {
                    free_known_fraction(robots[i].agent().global_map(), &static_truth) >= free_known
                });
                if reached {
                    break EndReason::CoverageReached;
                }
            }
        }
        if (0..n).all(|i| dead[i] || finished[i]) {
            break EndReason::Completed;
        }
        if now >= limit {
            break EndReason::TimeLimit;
        }
        let fault_at = schedule.get(next_fault).map_or(u64::MAX, |&(at, _)| at);
        sim.advance(limit.min(next_exchange).min(fault_at));
    };
    let duration = sim.time();
    for (i, after) in after_commands.iter_mut().enumerate() {
        if sim.is_busy(id(i)) {
            // A command still under way when the mission ended is cut off where the robot is.
            let p = sim.true_pose(id(i), &truth_access);
            after.push([p.x, p.y]);
        }
    }
    drop(tasks);
    drop(programs);
    if period.is_some() {
        // A closing round so every live robot's global map holds every live robot's final map.
        // No program acts any more, so instead of waiting out the latency every robot hears at
        // once all that is still queued for it: the same messages in the same order, with the
        // loss and corruption decided when they were sent.
        let now = sim.now();
        for (i, r) in robots.iter().enumerate() {
            if !dead[i] {
                for (to, bytes) in r.agent_mut().share(now) {
                    sim.io(id(i)).send(to, bytes);
                }
            }
        }
        for (i, r) in robots.iter().enumerate() {
            if !dead[i] {
                let mut agent = r.agent_mut();
                agent.hear(sim.io(id(i)).receive_pending(&truth_access));
                agent.fuse();
            }
        }
    }
    let truth = sim
        .truth_grid(grid, &truth_access)
        .map_err(ScenarioError::Sim)?;
    let robots = robots
        .into_iter()
        .map(Robot::into_agent)
        .zip(paths)
        .zip(after_commands)
        .enumerate()
        .map(|(i, ((a, path), after_commands))| {
            let score = |m: &LocalMap| MapMetrics::compute(m.view(), &truth).expect("same grid");
            // Every command goes through the agent, which counts it, and through the traced handle;
            // if not, statements would be paired with the wrong true poses.
            assert_eq!(after_commands.len() as u64, a.counters().commands + 1);
            let true_locations: Vec<[f64; 2]> = a
                .pose_epochs()
                .iter()
                .map(|&k| after_commands[k as usize])
                .collect();
            let error = |mode| {
                position_error(a.log(), &true_locations, mode)
                    .expect("one true location per statement")
            };
            RobotResult {
                position_error_raw: error(PaintMode::Raw),
                position_error_corrected: error(PaintMode::Corrected),
                global: a.global_map().clone(),
                last_best: a.last_best_map().clone(),
                metrics_global: MapMetrics::compute(a.global_map().view(), &truth)
                    .expect("same grid"),
                metrics_raw: score(a.raw_map()),
                metrics_corrected: score(a.corrected_map()),
                counters: a.counters(),
                true_pose: sim.true_pose(RobotId(i as u32), &truth_access),
                believed_pose: a.pose(),
                finished: finished[i],
                died_at: died_at[i],
                excluded_at: excluded_at[i],
                spec: a.spec().clone(),
                raw: a.raw_map().clone(),
                corrected: a.corrected_map().clone(),
                log: a.log().clone(),
                true_locations,
                path,
            }
        })
        .collect();
    Ok(MissionResult {
        end,
        duration,
        seed: scenario.seed,
        tdt: scenario.tdt.clone(),
        truth,
        robots,
        radio: sim.radio_counters(),
        radio_events: sim.radio_events(&truth_access).to_vec(),
        faults,
    })
}
