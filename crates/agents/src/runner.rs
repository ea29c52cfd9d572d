//! The mission runner: builds the world and the agents from a scenario, steps every robot's program
//! once per tick in robot order, and collects what came of it.
//!
//! The runner is the only code that holds the simulation's [`TruthAccess`]: it uses ground truth to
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
use mdl_sim::io::{Command, Message, Reading, RobotIo};
use mdl_sim::radio::Destination;
use mdl_sim::radio::{RadioCounters, RadioEvent};
use mdl_sim::{RobotId, Sim, TruePose, TruthAccess};

use crate::agent::{AgentCounters, MappingAgent, Pose};
use crate::programs::{Program, ProgramStatus};
use crate::scenario::{Completion, Fault, Scenario, ScenarioError};
use crate::shell::RobotShell;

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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultReport {
    pub kind: FaultKind,
    pub robot: u32,
    /// The tick the runner applied it, before any robot acted in that tick.
    pub tick: u64,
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
    /// The tick the robot was killed, if it was: it did nothing from then on, and its maps and log
    /// are what it had then.
    #[serde(default)]
    pub died_at: Option<u64>,
    /// The tick the robot was declared defective, if it was (its data is left out of every global
    /// map from each robot's next fusion on, its own included).
    #[serde(default)]
    pub excluded_at: Option<u64>,
    /// The true and believed pose over the mission: a sample at tick 0 and at every tick either
    /// changed (for the viewer, the recordings and path plots).
    pub path: Vec<PathSample>,
}

/// Where a robot really was and where it believed it was, from `tick` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathSample {
    pub tick: u64,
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
    /// The mission clock when the mission ended: the time limit, or the tick in which it
    /// completed, reached its coverage cut-off or lost its last robot. The closing exchange round
    /// (every live robot's final map to every other) takes no time and is not counted.
    pub ticks: u64,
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

/// A robot's I/O handle that notes the robot's true location after every command it carries out,
/// so the log can be scored against the true path. Programs only see its [`RobotShell`] side.
struct TracedIo<'a> {
    io: RobotIo<'a>,
    truth: &'a TruthAccess,
    /// Entry `k`: where the robot truly was after its `k`th command (entry 0: its start).
    path: &'a mut Vec<[f64; 2]>,
}

impl RobotShell for TracedIo<'_> {
    fn clock(&self) -> u64 {
        self.io.clock()
    }
    fn execute(&mut self, command: &Command) -> Reading {
        let reading = self.io.execute(command);
        let p = self.io.true_pose(self.truth);
        self.path.push([p.x, p.y]);
        reading
    }
    fn send(&mut self, to: Destination, payload: Vec<u8>) {
        self.io.send(to, payload)
    }
    fn receive(&mut self) -> Vec<Message> {
        self.io.receive()
    }
}

/// Runs a scenario to its end.
pub fn run(scenario: &Scenario) -> Result<MissionResult, ScenarioError> {
    scenario.validate()?;
    let tdt = scenario.tdt_kind()?;
    let grid = scenario.grid()?;
    let (mut sim, truth_access) = Sim::new(scenario.sim_config())?;
    let mut agents: Vec<MappingAgent> = scenario
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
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
            .expect("robot specs are validated with the scenario")
        })
        .collect();
    let mut programs: Vec<Box<dyn Program>> = (0..agents.len())
        .map(|i| scenario.program.build(scenario.seed, i as u32))
        .collect();
    let mut finished = vec![false; agents.len()];
    let mut paths: Vec<Vec<PathSample>> = vec![Vec::new(); agents.len()];
    let mut after_commands: Vec<Vec<[f64; 2]>> = (0..agents.len())
        .map(|i| {
            let p = sim.true_pose(RobotId(i as u32), &truth_access);
            vec![[p.x, p.y]]
        })
        .collect();
    let mut dead = vec![false; agents.len()];
    let mut died_at: Vec<Option<u64>> = vec![None; agents.len()];
    let mut excluded_at: Vec<Option<u64>> = vec![None; agents.len()];
    let mut faults: Vec<FaultReport> = Vec::new();
    // The faults by tick (the scenario's order within a tick), so a tick looks only at its own.
    let mut schedule: Vec<(u64, &Fault)> = scenario
        .faults
        .iter()
        .map(|f| match *f {
            Fault::Kill { at, .. } | Fault::Exclude { at, .. } => (at, f),
        })
        .collect();
    schedule.sort_by_key(|&(at, _)| at);
    let mut next_fault = 0;
    let period = scenario.team.exchange_period;
    // The coverage cut-off scores against the world as it starts (moving obstacles aside).
    let static_truth = sim
        .truth_grid(grid, &truth_access)
        .map_err(ScenarioError::Sim)?;
    let end = loop {
        let tick = sim.tick();
        while let Some(&(at, fault)) = schedule.get(next_fault) {
            if at > tick {
                break;
            }
            next_fault += 1;
            let robot = fault.robot();
            let r = robot as usize;
            match *fault {
                Fault::Kill { .. } if !dead[r] => {
                    sim.kill(RobotId(robot), &truth_access);
                    dead[r] = true;
                    died_at[r] = Some(tick);
                    faults.push(FaultReport {
                        kind: FaultKind::Killed,
                        robot,
                        tick,
                    });
                }
                Fault::Exclude { .. } => {
                    agents.iter_mut().for_each(|a| a.exclude(robot));
                    if excluded_at[r].is_none() {
                        excluded_at[r] = Some(tick);
                        faults.push(FaultReport {
                            kind: FaultKind::Excluded,
                            robot,
                            tick,
                        });
                    }
                }
                Fault::Kill { .. } => {}
            }
        }
        if dead.iter().all(|&d| d) {
            break EndReason::AllRobotsDead;
        }
        if tick >= scenario.time_limit {
            break EndReason::TimeLimit;
        }
        let exchange = period > 0 && tick % period == 0;
        for i in 0..agents.len() {
            if dead[i] {
                continue;
            }
            if finished[i] {
                // A finished robot keeps its radio on and keeps the newest map of each robot (what
                // the closing round fuses), so nothing piles up in its inbox however long the
                // others go on; it no longer fuses or sends.
                if exchange {
                    agents[i].listen(&mut sim.io(RobotId(i as u32)));
                }
                continue;
            }
            let mut io = TracedIo {
                io: sim.io(RobotId(i as u32)),
                truth: &truth_access,
                path: &mut after_commands[i],
            };
            if programs[i].step(&mut agents[i], &mut io) == ProgramStatus::Done {
                finished[i] = true;
            }
            if exchange {
                // Table 6, lines 51–52: read what arrived, fuse, broadcast.
                agents[i].listen(&mut io);
                agents[i].fuse();
                agents[i].share(&mut io);
            }
        }
        for (i, path) in paths.iter_mut().enumerate() {
            let sample = PathSample {
                tick,
                true_pose: sim.true_pose(RobotId(i as u32), &truth_access),
                believed: agents[i].pose(),
            };
            let changed = path.last().is_none_or(|last| {
                last.true_pose != sample.true_pose || last.believed != sample.believed
            });
            if changed {
                path.push(sample);
            }
        }
        if (0..agents.len()).all(|i| dead[i] || finished[i]) {
            break EndReason::Completed;
        }
        if let Completion::Coverage { free_known } = scenario.completion {
            let reached = (0..agents.len())
                .filter(|&i| !dead[i])
                .any(|i| free_known_fraction(agents[i].global_map(), &static_truth) >= free_known);
            if reached {
                break EndReason::CoverageReached;
            }
        }
        sim.advance();
    };
    let ticks = sim.tick();
    if period > 0 {
        // A closing round so every live robot's global map holds every live robot's final map.
        // No program acts any more, so instead of waiting out the latency (a tick of simulation per
        // tick of latency) every robot hears at once all that is still queued for it: the same
        // messages in the same order, with the loss and corruption decided when they were sent.
        for (i, a) in agents.iter_mut().enumerate() {
            if !dead[i] {
                a.share(&mut sim.io(RobotId(i as u32)));
            }
        }
        for (i, a) in agents.iter_mut().enumerate() {
            if !dead[i] {
                a.hear(sim.io(RobotId(i as u32)).receive_pending(&truth_access));
                a.fuse();
            }
        }
    }
    let truth = sim
        .truth_grid(grid, &truth_access)
        .map_err(ScenarioError::Sim)?;
    let robots = agents
        .into_iter()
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
        ticks,
        seed: scenario.seed,
        tdt: scenario.tdt.clone(),
        truth,
        robots,
        radio: sim.radio_counters(),
        radio_events: sim.radio_events(&truth_access).to_vec(),
        faults,
    })
}
