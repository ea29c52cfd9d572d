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

mod mission;
mod result;

pub use result::{
    free_known_fraction, EndReason, FaultKind, FaultReport, MissionResult, PathSample, RobotResult,
    TRUE_POSES,
};

use mdl_core::metrics::{position_error, MapMetrics, TruthDistances};
use mdl_core::paint::PaintMode;
use mdl_core::tdt::Tdt as _;
use mdl_core::{GridSpec, LocalMap};
use mdl_sim::{Sim, TruePose};

use crate::agent::{MappingAgent, Pose};
use crate::programs::{Program, ProgramStatus};
use crate::robot::Robot;
use crate::scenario::{Scenario, ScenarioError};
use mission::{closing_round, exchange_period, id, Mission, RobotRecord, Task};
pub use mission::{Pause, PauseHook, RobotStatus};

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

/// Runs a scenario to its end.
pub fn run(scenario: &Scenario) -> Result<MissionResult, ScenarioError> {
    run_until(scenario, &|| false)
}

/// Runs a scenario to its end unless `stop` returns true first, which it is asked once per
/// instant the mission clock stops at (a front end's Ctrl-C: it reads a flag another thread
/// sets); then [`ScenarioError::Stopped`]. Whether and when `stop` says so is the only thing that
/// can differ from [`run`]: a mission that is not stopped is [`run`]'s, bit for bit.
pub fn run_until(
    scenario: &Scenario,
    stop: &dyn Fn() -> bool,
) -> Result<MissionResult, ScenarioError> {
    run_with(
        scenario,
        MissionHooks {
            stop,
            ..MissionHooks::default()
        },
    )
}

/// What a front end brings to a mission besides its scenario: programs of its own for some
/// robots (a Python callable, a stepping environment's agents), a pause hook, and a stop flag.
pub struct MissionHooks<'h> {
    /// A program in place of the scenario's, by robot index (`None`, or past the end: the
    /// scenario's own). Such a program is a mapping agent's like any other: each command is a
    /// statement, and it sees its robot, never ground truth.
    pub programs: Vec<Option<Box<dyn Program>>>,
    /// Runs at every instant at which a program holds ([`Pause`]); without one, holds are
    /// released at once.
    pub pause: Option<Box<PauseHook<'h>>>,
    /// As [`run_until`]'s.
    pub stop: &'h dyn Fn() -> bool,
    /// Told the mission clock, seconds, at every instant the mission stops at, before anything
    /// happens there: how far a long mission has got (a front end's progress bar). It cannot
    /// change the mission.
    pub progress: Option<&'h dyn Fn(f64)>,
}

impl Default for MissionHooks<'_> {
    fn default() -> Self {
        MissionHooks {
            programs: Vec::new(),
            pause: None,
            stop: &|| false,
            progress: None,
        }
    }
}

/// Runs a scenario with a front end's [`MissionHooks`]. With the defaults it is [`run`], bit for
/// bit; a program given for a robot the scenario does not have is an error naming `programs`.
pub fn run_with(
    scenario: &Scenario,
    hooks: MissionHooks<'_>,
) -> Result<MissionResult, ScenarioError> {
    scenario.validate()?;
    let grid = scenario.grid()?;
    let MissionHooks {
        programs: mut own,
        pause,
        stop,
        progress,
    } = hooks;
    if let Some(extra) = own
        .iter()
        .enumerate()
        .skip(scenario.robots.len())
        .find(|(_, p)| p.is_some())
    {
        return Err(ScenarioError::Invalid {
            field: "programs".into(),
            value: format!("a program for robot {}", extra.0),
            why: format!(
                "the scenario has robots 0 to {}",
                scenario.robots.len().saturating_sub(1)
            ),
        });
    }
    let (sim, truth_access) = Sim::new(scenario.sim_config())?;
    let robots = build_robots(scenario, grid)?;
    // Past the robots there are only `None`s (checked above).
    own.resize_with(robots.len(), || None);
    let mut programs: Vec<Box<dyn Program>> = own
        .into_iter()
        .enumerate()
        .map(|(i, p)| p.unwrap_or_else(|| scenario.program.build(scenario.seed, i as u32)))
        .collect();
    let tasks = programs
        .iter_mut()
        .zip(&robots)
        .map(|(p, r)| Some(Box::pin(drive(p.as_mut(), r)) as Task<'_>))
        .collect();
    let mut mission = Mission::start(scenario, grid, sim, &truth_access, &robots, tasks)?;
    let mut release_at_once = |_: &Pause<'_>| true;
    let end = match pause {
        Some(mut hook) => mission.run_to_end(stop, progress, hook.as_mut()),
        None => mission.run_to_end(stop, progress, &mut release_at_once),
    };
    let (mut sim, records, faults) = mission.stop();
    // Stopping moves no clock: this is the instant the mission ended at.
    let duration = sim.time();
    let Some(end) = end else {
        return Err(ScenarioError::Stopped { at: duration });
    };
    drop(programs);
    if exchange_period(scenario).is_some() {
        closing_round(&mut sim, &truth_access, &robots, &records);
    }
    let truth = sim
        .truth_grid(grid, &truth_access)
        .map_err(ScenarioError::Sim)?;
    // One distance transform of the truth scores every robot's three maps.
    let distances = TruthDistances::new(&truth);
    let robots = robots
        .into_iter()
        .map(Robot::into_agent)
        .zip(records)
        .enumerate()
        .map(|(i, (agent, record))| {
            let true_pose = sim.true_pose(id(i), &truth_access);
            robot_result(agent, record, true_pose, &distances)
        })
        .collect();
    drop(distances); // its borrow of the truth ends before the truth moves into the result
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
        waypoints: sim.waypoints(&truth_access).to_vec(),
    })
}

/// Every robot of the scenario, with its mapping agent at its start pose.
fn build_robots(scenario: &Scenario, grid: GridSpec) -> Result<Vec<Robot>, ScenarioError> {
    let tdt = scenario.tdt_kind()?;
    // Only the engines that fit poses need each robot's odometry model.
    let models = tdt.pose_engine().map(|_| scenario.odometry_models());
    scenario
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let tdt = match &models {
                Some(models) => tdt.clone().with_odometry(models[i]),
                None => tdt.clone(),
            };
            Ok(Robot::new(
                MappingAgent::new(
                    i as u32,
                    r.robot_spec(),
                    Pose {
                        x: r.start.x,
                        y: r.start.y,
                        heading: r.start.heading_deg.to_radians(),
                    },
                    grid,
                    tdt,
                )
                .expect("robot specs are validated with the scenario")
                .carrying(r.waypoints),
            ))
        })
        .collect()
}

/// One robot's result: its maps and log scored against the world's `truth` at the end, each
/// statement paired with where the robot truly was then.
fn robot_result(
    a: MappingAgent,
    record: RobotRecord,
    true_pose: TruePose,
    distances: &TruthDistances<'_>,
) -> RobotResult {
    let RobotRecord {
        finished,
        died_at,
        excluded_at,
        path,
        after_commands,
        ..
    } = record;
    let score = |m: &LocalMap| MapMetrics::compute_with(m.view(), distances).expect("same grid");
    // Every command goes through the agent, which counts it, and through the traced handle;
    // if not, statements would be paired with the wrong true poses.
    assert_eq!(after_commands.len() as u64, a.counters().commands + 1);
    let true_locations: Vec<[f64; 2]> = a
        .pose_epochs()
        .iter()
        .map(|&k| after_commands[k as usize])
        .collect();
    let error = |mode| {
        position_error(a.log(), &true_locations, mode).expect("one true location per statement")
    };
    RobotResult {
        position_error_raw: error(PaintMode::Raw),
        position_error_corrected: error(PaintMode::Corrected),
        global: a.global_map().clone(),
        last_best: a.last_best_map().clone(),
        metrics_global: MapMetrics::compute_with(a.global_map().view(), distances)
            .expect("same grid"),
        metrics_raw: score(a.raw_map()),
        metrics_corrected: score(a.corrected_map()),
        counters: a.counters(),
        true_pose,
        believed_pose: a.pose(),
        finished,
        died_at,
        excluded_at,
        spec: a.spec().clone(),
        raw: a.raw_map().clone(),
        corrected: a.corrected_map().clone(),
        log: a.log().clone(),
        true_locations,
        path,
    }
}
