//! Programs decided outside this crate: a [`Controller`] chooses each next command of a robot from
//! what its last one perceived — a Python callable, or the agent of a stepping environment. The
//! robot is a mapping agent like the others: every command becomes a statement through
//! [`Robot`], a fix corrects its log, and the runner exchanges its maps; the controller sees the
//! robot (its agent and perceived values), never ground truth.

use serde::{Deserialize, Serialize};

use mdl_core::WaypointAnswer;

use super::{Program, ProgramStatus, StepFuture};
use crate::robot::Robot;

/// A command as a controller gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "command", rename_all = "snake_case")]
pub enum Action {
    /// Wait the robot's idle time.
    Idle,
    /// Wait `seconds`.
    Wait {
        /// How long to wait, seconds (clamped by the simulator to [1 ms, 10⁶ s]).
        seconds: f64,
    },
    /// Drive `distance` ahead (negative: back up), world units.
    Move {
        /// How far to drive, world units; negative backs up.
        distance: f64,
    },
    /// Turn in place by `angle` radians, counter-clockwise positive.
    Rotate {
        /// How far to turn, radians, counter-clockwise positive.
        angle: f64,
    },
    /// Fire the sonar ring.
    Sonar,
    /// Read the contact sensor.
    Contact,
    /// Ask for the nearest locked waypoint in range and line of sight.
    Query,
    /// Ask, and take an answer as a fix: the log is corrected by the scenario's TDT.
    Fix,
    /// Drop a waypoint here.
    Deploy,
    /// Queue a note to the team, to go out with the next map broadcast ([`crate::notes`]); it
    /// takes the robot's idle time.
    Send {
        /// What it says: UTF-8, at most [`crate::notes::MAX_NOTE_BYTES`] bytes.
        text: String,
    },
    /// Hold at this instant until the mission's pause hook has run, then decide again
    /// ([`Robot::hold`]). Only a stepping front end, which has a pause hook, needs it.
    Hold,
    /// End the program: the robot stays where it is, its radio on.
    Finish,
}

/// What a robot's last command perceived, as its controller sees it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// No command yet.
    #[default]
    Start,
    /// An idle time or a wait passed.
    Waited,
    /// What the encoders counted, and whether the body bumped into something on the way.
    Moved {
        /// The distance the encoders counted, world units (negative backing up; 0 when the
        /// move was refused).
        reported: f64,
        /// Whether the body ran into something and stopped short.
        bumped: bool,
    },
    /// The angle the robot reports having turned.
    Rotated {
        /// The angle the encoders counted, radians, counter-clockwise positive (0 when the
        /// rotation was refused).
        reported: f64,
    },
    /// One range per sonar mount; `None` is no echo.
    Sonar {
        /// Noisy ranges, world units, in the order of the configuration's sonar mounts (empty
        /// when the scan was refused).
        ranges: Vec<Option<f64>>,
    },
    /// The contact sensor's answer.
    Contact {
        /// Whether the body, moved straight ahead by the sensor's depth, would touch something
        /// (false when the reading was refused).
        hit: bool,
    },
    /// The waypoint's answer, if one answered, and whether it was taken as a fix.
    Waypoint {
        /// The nearest locked waypoint in range and line of sight; `None` when none answered.
        answer: Option<WaypointAnswer>,
        /// Whether the answer corrected the log: only for [`Action::Fix`], and only when the fix
        /// was applied.
        fixed: bool,
    },
    /// A note was queued (false: it was too long and nothing was sent).
    Sent {
        /// Whether the note was queued.
        queued: bool,
    },
    /// The id of the waypoint dropped; `None` when the robot carries none.
    Deployed {
        /// The new waypoint's id, as later waypoint answers name it; `None` when none was dropped.
        waypoint: Option<u32>,
    },
}

/// Chooses a robot's commands.
pub trait Controller {
    /// The next command for `robot`, whose last command came to `last`.
    fn decide(&mut self, robot: &Robot, last: &Outcome) -> Action;
}

/// A program whose every command a [`Controller`] decides.
pub struct External<C> {
    controller: C,
    last: Outcome,
}

impl<C: Controller> External<C> {
    /// A program driven by `controller`, which first sees [`Outcome::Start`].
    pub fn new(controller: C) -> Self {
        External {
            controller,
            last: Outcome::Start,
        }
    }
}

impl<C: Controller> Program for External<C> {
    fn name(&self) -> &'static str {
        "external"
    }

    fn step<'a>(&'a mut self, robot: &'a Robot) -> StepFuture<'a> {
        Box::pin(self.iterate(robot))
    }
}

impl<C: Controller> External<C> {
    /// One command (after any number of holds), or the end.
    async fn iterate(&mut self, robot: &Robot) -> ProgramStatus {
        let action = loop {
            match self.controller.decide(robot, &self.last) {
                // A hold perceives nothing: the controller decides again from the same outcome.
                Action::Hold => robot.hold().await,
                action => break action,
            }
        };
        self.last = match action {
            Action::Finish => return ProgramStatus::Done,
            Action::Hold => unreachable!("holds are resolved above"),
            Action::Idle => {
                robot.idle().await;
                Outcome::Waited
            }
            Action::Wait { seconds } => {
                robot.wait(seconds).await;
                Outcome::Waited
            }
            Action::Move { distance } => {
                let (reported, bumped) = robot.move_by(distance).await;
                Outcome::Moved { reported, bumped }
            }
            Action::Rotate { angle } => Outcome::Rotated {
                reported: robot.rotate_by(angle).await,
            },
            Action::Sonar => Outcome::Sonar {
                ranges: robot.sonar().await,
            },
            Action::Contact => Outcome::Contact {
                hit: robot.contact().await,
            },
            Action::Query => Outcome::Waypoint {
                answer: robot.query_waypoint().await.map(|(_, a)| a),
                fixed: false,
            },
            Action::Fix => match robot.query_waypoint().await {
                Some((at, answer)) => {
                    let mut agent = robot.agent_mut();
                    let pose = agent.position_from(&answer);
                    Outcome::Waypoint {
                        answer: Some(answer),
                        fixed: agent.apply_fix(at, pose).is_ok(),
                    }
                }
                None => Outcome::Waypoint {
                    answer: None,
                    fixed: false,
                },
            },
            Action::Deploy => Outcome::Deployed {
                waypoint: robot.deploy_waypoint().await,
            },
            Action::Send { text } => {
                let queued = robot.agent_mut().post_note(&text);
                robot.idle().await;
                Outcome::Sent { queued }
            }
        };
        ProgramStatus::Running
    }
}
