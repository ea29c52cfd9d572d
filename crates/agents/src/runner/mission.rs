//! The event loop of one mission ([`Mission`]): what happens at each instant, in its fixed order
//! (faults, then program resumptions in robot id order, then the exchange), and the closing
//! exchange round once it has ended.

use std::future::Future;
use std::pin::Pin;
use std::task::Poll;

use mdl_core::metrics::paper_coverage;
use mdl_core::{GlobalMap, GridSpec, TruthGrid};
use mdl_sim::clock::{duration_micros, micros};
use mdl_sim::{RobotId, Sim, TruthAccess};
use serde::{Deserialize, Serialize};

use super::result::{free_known_fraction, EndReason, FaultKind, FaultReport, PathSample};
use crate::decoded::DecodedMaps;
use crate::robot::Robot;
use crate::scenario::{Completion, Fault, Scenario, ScenarioError};
use crate::shell::poll_once;

/// A robot's program driven to its end, as the future the event loop polls.
pub(super) type Task<'a> = Pin<Box<dyn Future<Output = ()> + 'a>>;

/// A pause hook stopped the mission.
pub(super) struct Stopped;

pub(super) fn id(i: usize) -> RobotId {
    RobotId(i as u32)
}

/// The map exchange's period in clock ticks; `None` when the team does not exchange maps.
pub(super) fn exchange_period(scenario: &Scenario) -> Option<u64> {
    (scenario.team.exchange_period > 0.0).then(|| duration_micros(scenario.team.exchange_period))
}

/// What the runner notes of one robot as the mission goes.
pub(super) struct RobotRecord {
    pub(super) finished: bool,
    pub(super) dead: bool,
    pub(super) died_at: Option<f64>,
    pub(super) excluded_at: Option<f64>,
    pub(super) path: Vec<PathSample>,
    /// Where the robot truly was at the start and after each of its commands (completed or cut
    /// off): the agent's pose epochs index it to pair each statement with its true location.
    pub(super) after_commands: Vec<[f64; 2]>,
}

/// A mission under way: the world, every robot's program as a task, and what the runner notes.
/// Its methods are the event loop's steps, in the order they happen at one instant.
pub(super) struct Mission<'a> {
    scenario: &'a Scenario,
    sim: Sim,
    truth_access: &'a TruthAccess,
    robots: &'a [Robot],
    /// Each robot's program, until it finishes or the robot dies.
    tasks: Vec<Option<Task<'a>>>,
    records: Vec<RobotRecord>,
    faults: Vec<FaultReport>,
    /// The faults by instant (the scenario's order within one), so the clock stops at each.
    schedule: Vec<(u64, &'a Fault)>,
    next_fault: usize,
    limit: u64,
    period: Option<u64>,
    next_exchange: u64,
    /// The cut-offs score against the world as it starts (moving obstacles aside).
    static_truth: TruthGrid,
    /// The coverage statistic (Eq. 36) of a map that knows nothing, against `static_truth`.
    empty_map_coverage: f64,
    /// Who resumes at the current instant: every program starts at 0.
    resume: Vec<usize>,
    /// Whose programs hold at the current instant, waiting for the pause hook.
    held: Vec<usize>,
    /// Map broadcasts decoded once for all their recipients.
    decoded: DecodedMaps,
}

/// Where a robot is when the pause hook runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotStatus {
    /// Its program holds at this instant: the hook decides what it does next.
    Held,
    /// A command is under way.
    Busy,
    /// Its program has finished.
    Finished,
    /// It died.
    Dead,
}

/// The mission as a pause hook sees it: the instant, every robot (agent and port, never ground
/// truth) and where each one is. A hook runs at every instant at which some program holds
/// ([`Robot::hold`]), after the programs whose commands completed then have been resumed and
/// before the exchange.
pub struct Pause<'p> {
    /// The mission clock, seconds.
    pub time: f64,
    /// Every robot of the mission, by index.
    pub robots: &'p [Robot],
    /// By robot index.
    pub status: &'p [RobotStatus],
}

/// A pause hook: true to go on, false to stop the mission there (as `stop` would).
pub type PauseHook<'h> = dyn FnMut(&Pause<'_>) -> bool + 'h;

impl<'a> Mission<'a> {
    /// Set-up: the fault schedule, the clock's stops and every robot's first path sample.
    pub(super) fn start(
        scenario: &'a Scenario,
        grid: GridSpec,
        sim: Sim,
        truth_access: &'a TruthAccess,
        robots: &'a [Robot],
        tasks: Vec<Option<Task<'a>>>,
    ) -> Result<Self, ScenarioError> {
        let n = robots.len();
        let records = (0..n)
            .map(|i| {
                let p = sim.true_pose(id(i), truth_access);
                RobotRecord {
                    finished: false,
                    dead: false,
                    died_at: None,
                    excluded_at: None,
                    path: Vec::new(),
                    after_commands: vec![[p.x, p.y]],
                }
            })
            .collect();
        let mut schedule: Vec<(u64, &Fault)> = scenario
            .faults
            .iter()
            .map(|f| match *f {
                Fault::Kill { at, .. } | Fault::Exclude { at, .. } => (micros(at), f),
            })
            .collect();
        schedule.sort_by_key(|&(at, _)| at);
        let period = exchange_period(scenario);
        let static_truth = sim
            .truth_grid(grid, truth_access)
            .map_err(ScenarioError::Sim)?;
        let empty = GlobalMap::new(grid).map_err(|e| ScenarioError::Invalid {
            field: "world".into(),
            value: format!("{grid:?}"),
            why: e.to_string(),
        })?;
        let empty_map_coverage =
            paper_coverage(empty.view(), &static_truth).expect("the map is on the truth's grid");
        let mut mission = Mission {
            scenario,
            sim,
            truth_access,
            robots,
            tasks,
            records,
            faults: Vec::new(),
            schedule,
            next_fault: 0,
            limit: micros(scenario.time_limit),
            period,
            next_exchange: period.unwrap_or(u64::MAX),
            static_truth,
            empty_map_coverage,
            resume: (0..n).collect(),
            held: Vec::new(),
            decoded: DecodedMaps::new(),
        };
        for i in 0..n {
            mission.sample(i);
        }
        Ok(mission)
    }

    /// The event loop: at each instant the faults due, then the programs whose commands
    /// completed, then the exchange when it is due; then the clock runs on to the next instant at
    /// which something happens.
    /// Runs the mission to its end, or until `stop` says so (asked once per instant the clock
    /// stops at) or the pause hook does: `None` then.
    pub(super) fn run_to_end(
        &mut self,
        stop: &dyn Fn() -> bool,
        progress: Option<&dyn Fn(f64)>,
        pause: &mut PauseHook<'_>,
    ) -> Option<EndReason> {
        loop {
            if stop() {
                return None;
            }
            if let Some(progress) = progress {
                progress(self.sim.time());
            }
            match self.step(pause) {
                Ok(Some(end)) => return Some(end),
                Ok(None) => {}
                Err(Stopped) => return None,
            }
        }
    }

    /// What happens at one instant, then the clock's move to the next; the end, if it came.
    fn step(&mut self, pause: &mut PauseHook<'_>) -> Result<Option<EndReason>, Stopped> {
        Ok({
            let now = self.sim.now();
            let time = self.sim.time();
            self.apply_faults(now, time);
            if self.records.iter().all(|r| r.dead) {
                return Ok(Some(EndReason::AllRobotsDead));
            }
            self.resume_programs(time);
            self.pause_while_held(time, pause)?;
            if now >= self.next_exchange {
                self.exchange(now);
                if let Some(end) = self.cut_off_reached() {
                    return Ok(Some(end));
                }
            }
            if self.records.iter().all(|r| r.dead || r.finished) {
                return Ok(Some(EndReason::Completed));
            }
            if now >= self.limit {
                return Ok(Some(EndReason::TimeLimit));
            }
            let fault_at = self
                .schedule
                .get(self.next_fault)
                .map_or(u64::MAX, |&(at, _)| at);
            self.sim
                .advance(self.limit.min(self.next_exchange).min(fault_at));
            None
        })
    }

    /// While programs hold at this instant: the pause hook, then every held program resumed
    /// in robot id order (it may give a command, finish, or hold again for another round).
    fn pause_while_held(&mut self, time: f64, pause: &mut PauseHook<'_>) -> Result<(), Stopped> {
        while !self.held.is_empty() {
            let status: Vec<RobotStatus> = (0..self.robots.len())
                .map(|i| {
                    let r = &self.records[i];
                    if r.dead {
                        RobotStatus::Dead
                    } else if r.finished {
                        RobotStatus::Finished
                    } else if self.robots[i].shell().is_held() {
                        RobotStatus::Held
                    } else {
                        RobotStatus::Busy
                    }
                })
                .collect();
            let go_on = pause(&Pause {
                time,
                robots: self.robots,
                status: &status,
            });
            if !go_on {
                return Err(Stopped);
            }
            let mut held = std::mem::take(&mut self.held);
            for &i in &held {
                self.robots[i].shell().release();
            }
            for i in held.drain(..) {
                self.resume_program(i);
            }
            if self.held.is_empty() {
                self.held = held;
            }
        }
        Ok(())
    }

    /// Notes robot `i`'s true and believed pose, when either changed since its last sample.
    fn sample(&mut self, i: usize) {
        let s = PathSample {
            time: self.sim.time(),
            true_pose: self.sim.true_pose(id(i), self.truth_access),
            believed: self.robots[i].pose(),
        };
        let path = &mut self.records[i].path;
        if path
            .last()
            .is_none_or(|last| last.true_pose != s.true_pose || last.believed != s.believed)
        {
            path.push(s);
        }
    }

    /// Every fault due by `now`, in the schedule's order.
    fn apply_faults(&mut self, now: u64, time: f64) {
        while let Some(&(at, fault)) = self.schedule.get(self.next_fault) {
            if at > now {
                break;
            }
            self.next_fault += 1;
            self.apply_fault(fault, time);
        }
    }

    fn apply_fault(&mut self, fault: &Fault, time: f64) {
        let robot = fault.robot();
        let r = robot as usize;
        match *fault {
            Fault::Kill { .. } if !self.records[r].dead => {
                if self.sim.is_busy(id(r)) {
                    // The command under way is cut off where the robot is.
                    let p = self.sim.true_pose(id(r), self.truth_access);
                    self.records[r].after_commands.push([p.x, p.y]);
                }
                self.sim.kill(id(r), self.truth_access);
                self.tasks[r] = None;
                self.records[r].dead = true;
                self.records[r].died_at = Some(time);
                self.faults.push(FaultReport {
                    kind: FaultKind::Killed,
                    robot,
                    time,
                });
                self.sample(r);
            }
            Fault::Exclude { .. } => {
                self.robots
                    .iter()
                    .for_each(|a| a.agent_mut().exclude(robot));
                if self.records[r].excluded_at.is_none() {
                    self.records[r].excluded_at = Some(time);
                    self.faults.push(FaultReport {
                        kind: FaultKind::Excluded,
                        robot,
                        time,
                    });
                }
            }
            Fault::Kill { .. } => {}
        }
    }

    /// Hands each completed command's reading to its robot, then resumes in robot id order every
    /// program whose command completed (at the start, every program).
    fn resume_programs(&mut self, time: f64) {
        for (robot, reading) in self.sim.take_completed() {
            let i = robot.0 as usize;
            let p = self.sim.true_pose(robot, self.truth_access);
            self.records[i].after_commands.push([p.x, p.y]);
            self.robots[i].shell().complete(time, reading);
            self.resume.push(i);
        }
        let mut resume = std::mem::take(&mut self.resume);
        resume.sort_unstable();
        for i in resume.drain(..) {
            self.resume_program(i);
        }
        self.resume = resume;
    }

    /// Runs robot `i`'s program up to its next command and begins that command; a program that
    /// gives none is finished.
    fn resume_program(&mut self, i: usize) {
        if self.records[i].dead || self.records[i].finished {
            return;
        }
        let Some(task) = self.tasks[i].as_mut() else {
            return;
        };
        let command = match poll_once(task.as_mut()) {
            Poll::Ready(()) => None,
            Poll::Pending if self.robots[i].shell().is_held() => {
                self.held.push(i);
                self.sample(i);
                return;
            }
            // A program suspends only on its commands and its holds; one that gave neither is
            // over.
            Poll::Pending => self.robots[i].shell().take_command(),
        };
        match command {
            Some(c) => self
                .sim
                .begin(id(i), &c)
                .expect("a robot is idle when its program resumes"),
            None => {
                self.records[i].finished = true;
                self.tasks[i] = None;
            }
        }
        self.sample(i);
    }

    /// The map exchange, every live robot in id order.
    fn exchange(&mut self, now: u64) {
        self.next_exchange = self
            .next_exchange
            .saturating_add(self.period.unwrap_or(u64::MAX));
        for (i, robot) in self.robots.iter().enumerate() {
            let record = &self.records[i];
            if record.dead {
                continue;
            }
            let mut agent = robot.agent_mut();
            // A finished robot keeps its radio on and keeps the newest map of each robot (what the
            // closing round fuses), so nothing piles up in its inbox however long the others go
            // on; it no longer fuses or sends maps. Table 6, lines 51–52: read what arrived, fuse,
            // broadcast.
            agent.hear_decoding(self.sim.io(id(i)).receive(), &mut self.decoded);
            let outgoing = if record.finished {
                // What its program said before it finished still goes out.
                agent.queued_notes()
            } else {
                agent.fuse_decoded(&self.decoded);
                if self.sim.io(id(i)).transmitting() {
                    // Its last broadcast is still going out (a map that takes longer to send than
                    // the exchange period at the radio's bandwidth). A new one would queue behind
                    // it, stale before it left, and the queue would grow with the mission: it
                    // broadcasts at the first exchange its transmitter is free.
                    Vec::new()
                } else {
                    agent.share(now)
                }
            };
            for (to, bytes) in outgoing {
                self.sim.io(id(i)).send(to, bytes);
            }
        }
    }

    /// Whether a live robot's global map has reached the scenario's cut-off, and which.
    fn cut_off_reached(&self) -> Option<EndReason> {
        let live = || {
            self.records
                .iter()
                .zip(self.robots)
                .filter(|(record, _)| !record.dead)
                .map(|(_, robot)| robot)
        };
        match self.scenario.completion {
            Completion::Program => None,
            Completion::FreeKnown { free_known } => live()
                .any(|robot| {
                    free_known_fraction(robot.agent().global_map(), &self.static_truth)
                        >= free_known
                })
                .then_some(EndReason::FreeKnownReached),
            Completion::Coverage { fraction } => {
                // Deployment first: the cut-off waits until no live robot is placing waypoints.
                if live().any(Robot::deploying) {
                    return None;
                }
                let tolerance = fraction * self.empty_map_coverage;
                live()
                    .any(|robot| {
                        paper_coverage(robot.agent().global_map().view(), &self.static_truth)
                            .is_ok_and(|cov| cov <= tolerance)
                    })
                    .then_some(EndReason::CoverageReached)
            }
        }
    }

    /// Ends the event loop: a command still under way is cut off where its robot is, and the
    /// programs' tasks are dropped (they borrow the robots). Returns the world and the notes.
    pub(super) fn stop(self) -> (Sim, Vec<RobotRecord>, Vec<FaultReport>) {
        let mut this = self;
        // The path's last sample is where each robot was when the mission ended, also when that
        // was in the middle of a command.
        for i in 0..this.robots.len() {
            this.sample(i);
        }
        let Mission {
            sim,
            truth_access,
            tasks,
            mut records,
            faults,
            ..
        } = this;
        for (i, record) in records.iter_mut().enumerate() {
            if sim.is_busy(id(i)) {
                // A command still under way when the mission ended is cut off where the robot is.
                let p = sim.true_pose(id(i), truth_access);
                record.after_commands.push([p.x, p.y]);
            }
        }

        drop(tasks);
        (sim, records, faults)
    }
}

/// A closing round so every live robot's global map holds every live robot's final map. No
/// program acts any more, so instead of waiting out the latency every robot hears at once all
/// that is still queued for it: the same messages in the same order, with the loss and
/// corruption decided when they were sent.
pub(super) fn closing_round(
    sim: &mut Sim,
    truth_access: &TruthAccess,
    robots: &[Robot],
    records: &[RobotRecord],
) {
    let now = sim.now();
    let mut decoded = DecodedMaps::new();
    for (i, (r, record)) in robots.iter().zip(records).enumerate() {
        if !record.dead {
            for (to, bytes) in r.agent_mut().share(now) {
                sim.io(id(i)).send(to, bytes);
            }
        }
    }
    for (i, (r, record)) in robots.iter().zip(records).enumerate() {
        if !record.dead {
            let mut agent = r.agent_mut();
            agent.hear_decoding(sim.io(id(i)).receive_pending(truth_access), &mut decoded);
            agent.fuse_decoded(&decoded);
        }
    }
}
