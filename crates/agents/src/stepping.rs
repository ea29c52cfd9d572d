//! A mission stepped from outside, one slice of simulated time at a time ([`Stepper`]): the
//! engine under the Python module's PettingZoo environment.
//!
//! Some robots are *driven*: an [`External`] program whose commands come from [`Stepper::step`];
//! the others run the scenario's program. The mission runs on a thread of its own (its robots
//! never leave it) and pauses at slice boundaries — multiples of `slice` seconds on the mission
//! clock. At a pause every driven robot is *held* (ready for a command) or *busy* (a command
//! under way). A step hands each held robot one action; one whose command ends before the next
//! boundary waits there (a wait the log does not record), so robots act in lock-step slices
//! while the world, the other robots and the exchange go on in continuous time. An action for a
//! busy robot is ignored. A pause comes at the first boundary at which some driven robot is
//! held: when every driven robot is busy across a boundary (a long move), the clock runs on to
//! the next; and a command that ends less than the shortest wait (1 ms) before a boundary pauses
//! that robot up to 1 ms after it.
//!
//! Nothing here reads ground truth: observations are the robots' agents and perceived values.
//! The thread is deterministic like any mission, so a scenario, seed and sequence of actions give
//! the same observations and result on every run.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use mdl_sim::clock::{duration_micros, micros, seconds};

use crate::agent::Pose;
use crate::notes::Note;
use crate::programs::external::{Action, Controller, External, Outcome};
use crate::programs::Program;
use crate::robot::Robot;
use crate::runner::{run_with, MissionHooks, MissionResult, Pause, RobotStatus};
use crate::scenario::{Scenario, ScenarioError};

/// The longest slice a stepper takes, seconds (a day of mission time).
pub const MAX_SLICE: f64 = 86_400.0;

/// What a stepper drives and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepperConfig {
    /// The driven robots' indices, each once, in the order observations and actions use.
    pub driven: Vec<u32>,
    /// The slice of mission time between pauses, seconds: (0, [`MAX_SLICE`]], and at least the
    /// clock's microsecond.
    pub slice: f64,
    /// Whether observations carry copies of the maps.
    pub maps: bool,
}

/// One driven robot as a pause finds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// The robot's index in the scenario.
    pub robot: u32,
    /// Whether it is held (ready for an action), busy, finished or dead.
    pub status: RobotStatus,
    /// The mission clock, seconds, at the pause.
    pub time: f64,
    /// The pose the robot navigates by (dead reckoning corrected by its fixes).
    pub pose: Pose,
    /// What its last completed command perceived.
    pub last: Outcome,
    /// The most sonar mounts any of its configurations has: the longest `ranges` can be.
    pub sonar_mounts: u32,
    /// Known free cells of its corrected local map.
    pub known_free_local: u64,
    /// Known free cells of its global map.
    pub known_free_global: u64,
    /// Statements in its log so far.
    pub statements: u64,
    /// Fixes applied to its log so far.
    pub fixes: u64,
    /// Maps it has received from teammates and used so far (the team's exchange, at the
    /// scenario's period).
    pub maps_received: u64,
    /// Maps it has broadcast so far, by the same exchange.
    pub maps_sent: u64,
    /// The notes from teammates heard since the robot was last observed ([`crate::notes`]).
    pub messages: Vec<Note>,
    /// With [`StepperConfig::maps`]: the corrected local map's and the global map's b1 and b2
    /// bands, row-major as the grid stores them.
    pub maps: Option<ObservedMaps>,
}

/// Copies of a robot's maps at a pause.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObservedMaps {
    /// The corrected local map's b1 band: 0 free … 255 occupied, one byte a cell.
    pub local_occupancy: Vec<u8>,
    /// The corrected local map's b2 band: 1 known, 0 unknown.
    pub local_known: Vec<u8>,
    /// The global map's b1 band: the fused occupancy, 0 free … 255 occupied.
    pub global_occupancy: Vec<u8>,
    /// The global map's b2 band: 1 where some contributing robot knew the cell, else 0.
    pub global_known: Vec<u8>,
}

/// What a step (or the start) came to.
#[derive(Debug)]
pub enum Stepped {
    /// The mission paused: the driven robots, in [`StepperConfig::driven`]'s order.
    Paused(Vec<Observation>),
    /// The mission ended (or failed); nothing more can be stepped.
    Ended(Box<Result<MissionResult, ScenarioError>>),
}

/// The driven robots' shared state between the pause hook and their controllers (both live on
/// the mission's thread).
struct Slots {
    /// The next boundary, µs: the first multiple of the slice after the last pause.
    boundary: u64,
    /// The action each driven robot takes next, set at a pause, taken once.
    action: Vec<Option<Action>>,
    /// What each driven robot's last command perceived.
    last: Vec<Outcome>,
    /// The boundary a robot waits for, once it has been told to wait.
    waiting_for: Vec<Option<u64>>,
}

struct SliceController {
    /// The robot's position in [`StepperConfig::driven`].
    k: usize,
    slice_us: u64,
    slots: Rc<RefCell<Slots>>,
}

impl Controller for SliceController {
    fn decide(&mut self, robot: &Robot, last: &Outcome) -> Action {
        let mut slots = self.slots.borrow_mut();
        let k = self.k;
        if slots.waiting_for[k].is_none() {
            // The waits to a boundary are the stepper's own: what the robot last perceived is
            // what the command before them did.
            slots.last[k] = last.clone();
        }
        let now = micros(robot.clock());
        let on_grid = now.is_multiple_of(self.slice_us);
        let waited = slots.waiting_for[k].is_some_and(|b| now >= b);
        if waited || (now >= slots.boundary && on_grid) {
            slots.waiting_for[k] = None;
            return Action::Hold;
        }
        let target = if now >= slots.boundary {
            // No pause since this robot's command began: the next boundary is its own.
            (now / self.slice_us + 1) * self.slice_us
        } else {
            match slots.action[k].take() {
                Some(action) => return action,
                None => slots.boundary,
            }
        };
        slots.waiting_for[k] = Some(target);
        Action::Wait {
            seconds: seconds(target - now),
        }
    }
}

enum Order {
    Step(Vec<Option<Action>>),
    Stop,
}

/// A mission under way on its own thread, stepped slice by slice.
pub struct Stepper {
    orders: Sender<Order>,
    reports: Receiver<Stepped>,
    thread: Option<JoinHandle<()>>,
    driven: usize,
    ended: bool,
    interrupted: Arc<AtomicBool>,
}

impl Stepper {
    /// Starts `scenario` and runs it to its first pause (at 0 s, every driven robot held).
    /// Errors name the field: a bad scenario, a driven robot the scenario does not have or named
    /// twice, a slice out of range.
    pub fn start(
        scenario: Scenario,
        config: StepperConfig,
    ) -> Result<(Self, Stepped), ScenarioError> {
        scenario.validate()?;
        let n = scenario.robots.len();
        if let Some(&r) = config.driven.iter().find(|&&r| r as usize >= n) {
            return Err(ScenarioError::Invalid {
                field: "driven".into(),
                value: r.to_string(),
                why: format!("the scenario has robots 0 to {}", n.saturating_sub(1)),
            });
        }
        let mut seen = vec![false; n];
        for &r in &config.driven {
            if std::mem::replace(&mut seen[r as usize], true) {
                return Err(ScenarioError::Invalid {
                    field: "driven".into(),
                    value: r.to_string(),
                    why: "each robot is driven once".into(),
                });
            }
        }
        if !(config.slice >= 1e-6 && config.slice <= MAX_SLICE) {
            return Err(ScenarioError::Invalid {
                field: "slice".into(),
                value: mdl_core::bounds::show(config.slice),
                why: format!("a slice lies in [0.000001, {MAX_SLICE}] seconds"),
            });
        }
        let (orders, take_orders) = channel();
        let (send_report, reports) = channel();
        let driven = config.driven.len();
        let interrupted = Arc::new(AtomicBool::new(false));
        let stop = Arc::clone(&interrupted);
        let thread = std::thread::Builder::new()
            .name("mdlsim-stepper".into())
            .spawn(move || mission_thread(scenario, config, take_orders, send_report, stop))
            .map_err(|e| ScenarioError::Invalid {
                field: "stepper".into(),
                value: "a thread".into(),
                why: e.to_string(),
            })?;
        let mut stepper = Stepper {
            orders,
            reports,
            thread: Some(thread),
            driven,
            ended: false,
            interrupted,
        };
        let first = stepper.next_report();
        Ok((stepper, first))
    }

    /// Hands each held driven robot its action (in [`StepperConfig::driven`]'s order; `None`:
    /// wait for the next boundary) and runs to the next pause or the end. After the end, the
    /// end is all there is: `Ended` with [`ScenarioError::Stopped`].
    pub fn step(&mut self, actions: Vec<Option<Action>>) -> Result<Stepped, ScenarioError> {
        self.send(actions)?;
        Ok(self.next_report())
    }

    /// [`Stepper::step`] in two halves, for a front end that must stay responsive while the
    /// mission runs: this one hands over the actions ...
    pub fn send(&mut self, actions: Vec<Option<Action>>) -> Result<(), ScenarioError> {
        if actions.len() != self.driven {
            return Err(ScenarioError::Invalid {
                field: "actions".into(),
                value: actions.len().to_string(),
                why: format!(
                    "one action (or none) for each of the {} driven robots",
                    self.driven
                ),
            });
        }
        if !self.ended && self.orders.send(Order::Step(actions)).is_err() {
            self.ended = true;
        }
        Ok(())
    }

    /// ... and this one waits up to `timeout` for the pause or the end it leads to (`None`: not
    /// yet; ask again).
    pub fn report_within(&mut self, timeout: Duration) -> Option<Stepped> {
        if self.ended {
            return Some(self.ended_already());
        }
        match self.reports.recv_timeout(timeout) {
            Ok(report) => Some(self.note(report)),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => Some(self.ended_already()),
        }
    }

    /// Stops the mission at the next instant its clock stops at: the report then is `Ended`
    /// with [`ScenarioError::Stopped`] (a front end's Ctrl-C).
    pub fn interrupt(&self) {
        self.interrupted.store(true, Ordering::Relaxed);
    }

    fn next_report(&mut self) -> Stepped {
        if self.ended {
            return self.ended_already();
        }
        match self.reports.recv() {
            Ok(report) => self.note(report),
            Err(_) => self.ended_already(),
        }
    }

    fn note(&mut self, report: Stepped) -> Stepped {
        if matches!(report, Stepped::Ended(_)) {
            self.ended = true;
        }
        report
    }

    fn ended_already(&mut self) -> Stepped {
        self.ended = true;
        Stepped::Ended(Box::new(Err(ScenarioError::Stopped { at: f64::NAN })))
    }
}

impl Drop for Stepper {
    /// Stops the mission where it is and waits for its thread.
    fn drop(&mut self) {
        self.interrupt();
        let _ = self.orders.send(Order::Stop);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn mission_thread(
    scenario: Scenario,
    config: StepperConfig,
    orders: Receiver<Order>,
    reports: Sender<Stepped>,
    interrupted: Arc<AtomicBool>,
) {
    let slice_us = duration_micros(config.slice).max(1);
    let driven = config.driven.clone();
    let slots = Rc::new(RefCell::new(Slots {
        boundary: 0,
        action: vec![None; driven.len()],
        last: vec![Outcome::Start; driven.len()],
        waiting_for: vec![None; driven.len()],
    }));
    let mut programs: Vec<Option<Box<dyn Program>>> = vec![];
    programs.resize_with(scenario.robots.len(), || None);
    for (k, &r) in driven.iter().enumerate() {
        programs[r as usize] = Some(Box::new(External::new(SliceController {
            k,
            slice_us,
            slots: Rc::clone(&slots),
        })));
    }
    let pause_slots = Rc::clone(&slots);
    let pause_reports = reports.clone();
    let hook = move |pause: &Pause<'_>| {
        let observations = observe(pause, &driven, &pause_slots.borrow(), config.maps);
        if pause_reports.send(Stepped::Paused(observations)).is_err() {
            return false;
        }
        match orders.recv() {
            Ok(Order::Step(actions)) => {
                let mut slots = pause_slots.borrow_mut();
                let now = micros(pause.time);
                slots.boundary = (now / slice_us + 1) * slice_us;
                for (k, action) in actions.into_iter().enumerate() {
                    let held = pause.status[driven[k] as usize] == RobotStatus::Held;
                    // A hold is the stepper's own; an action cannot ask for one.
                    slots.action[k] = action.filter(|a| held && *a != Action::Hold);
                }
                true
            }
            Ok(Order::Stop) | Err(_) => false,
        }
    };
    let result = run_with(
        &scenario,
        MissionHooks {
            programs,
            pause: Some(Box::new(hook)),
            stop: &|| interrupted.load(Ordering::Relaxed),
            progress: None,
        },
    );
    let _ = reports.send(Stepped::Ended(Box::new(result)));
}

fn observe(pause: &Pause<'_>, driven: &[u32], slots: &Slots, maps: bool) -> Vec<Observation> {
    driven
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            let i = r as usize;
            observation(
                &pause.robots[i],
                pause.status[i],
                pause.time,
                &slots.last[k],
                maps,
            )
        })
        .collect()
}

/// What a controller may know of `robot` at `time`: its agent's pose, maps and counts, and the
/// outcome of its last command (nothing of ground truth).
pub fn observation(
    robot: &Robot,
    status: RobotStatus,
    time: f64,
    last: &Outcome,
    maps: bool,
) -> Observation {
    let messages = robot.agent_mut().take_notes();
    let agent = robot.agent();
    Observation {
        robot: agent.id(),
        status,
        time,
        pose: agent.pose(),
        last: last.clone(),
        sonar_mounts: agent
            .spec()
            .configs
            .iter()
            .map(|c| c.sonars.len() as u32)
            .max()
            .unwrap_or(0),
        known_free_local: agent.corrected_map().view().known_free_cells() as u64,
        known_free_global: agent.global_map().view().known_free_cells() as u64,
        statements: agent.log().len() as u64,
        fixes: agent.counters().fixes,
        maps_received: agent.counters().maps_received,
        maps_sent: agent.counters().maps_sent,
        messages,
        maps: maps.then(|| ObservedMaps {
            local_occupancy: agent.corrected_map().occupancy().to_vec(),
            local_known: agent.corrected_map().known().to_vec(),
            global_occupancy: agent.global_map().occupancy.clone(),
            global_known: agent.global_map().known.clone(),
        }),
    }
}
