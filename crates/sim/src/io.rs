//! The boundary between the world and robot programs — the dissertation's "algorithm shell"
//! (§5.1.2): commands a robot can give and the *perceived* readings it gets back.
//!
//! Nothing in this module carries ground truth. A [`Reading`] holds what the robot's own sensors and
//! encoders report (noisy ranges, the distance the encoders counted, a waypoint's answer); a
//! [`Message`] is what the radio delivered, possibly corrupted, without a flag saying so. The true
//! pose of a robot is reachable only through [`Sim::true_pose`](crate::Sim::true_pose), which needs a
//! [`TruthAccess`] that only the creator of the simulation holds — so a program
//! handed a [`RobotIo`] cannot see where it really is. [`RobotIo::true_pose`] needs the same
//! capability: it is for the runner, which wraps the handle to note the true path as it goes.

use mdl_core::{ConfigId, WaypointAnswer};
use serde::{Deserialize, Serialize};

use crate::radio::{Destination, Payload};
use crate::sim::{Sim, TruePose, TruthAccess};

/// A robot's index in its simulation: the one robot identity of the crates.
pub use mdl_core::robot_id::RobotId;

/// One thing a robot can be told to do; each takes time ([`Sim::command_duration`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "command", rename_all = "snake_case")]
pub enum Command {
    /// Wait (the robot's `times.idle`).
    Idle,
    /// Wait `seconds` (at least 1 ms, at most 10⁶ s; anything else, NaN included, waits the
    /// nearer of the two).
    Wait {
        /// How long to wait, seconds.
        seconds: f64,
    },
    /// Drive straight ahead (negative: back up), world units.
    Move {
        /// How far to drive, world units; negative backs up.
        distance: f64,
    },
    /// Turn in place, radians, counter-clockwise positive.
    Rotate {
        /// How far to turn, radians, counter-clockwise positive.
        angle: f64,
    },
    /// Fire the whole sonar ring of the current configuration.
    Sonar,
    /// Fire one laser of the current configuration.
    Laser {
        /// Index of the laser in the current configuration's list of lasers.
        mount: u8,
    },
    /// Read the contact sensor.
    Contact,
    /// Ask for the nearest locked waypoint in range and line of sight.
    QueryWaypoint,
    /// Drop a waypoint here.
    DeployWaypoint,
    /// Change configuration (P_C): radius and sensor mounts change with it.
    SetConfig {
        /// The configuration to change to, an index into the robot spec's configurations.
        config: ConfigId,
    },
}

/// Why a command was not carried out.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// The robot is dead.
    Dead,
    /// The current configuration has no such sensor (a laser mount, a contact sensor).
    NoSuchSensor,
    /// The robot carries no more waypoints.
    NoWaypointsLeft,
    /// The spec has no such configuration.
    NoSuchConfig,
    /// The new configuration's body would overlap something.
    NoRoomToReconfigure,
}

/// What a robot perceives after a command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reading", rename_all = "snake_case")]
pub enum Reading {
    /// An [`Command::Idle`] or a [`Command::Wait`] is over.
    Idle,
    /// `reported` is what the encoders counted; `bumped` is the contact sensor firing because the
    /// body ran into something before the move was complete.
    Moved {
        /// The distance commanded, world units (negative: backwards).
        commanded: f64,
        /// The distance the encoders counted, world units: the commanded distance, or after a bump
        /// the part of it the wheels had turned when the body stopped (in proportion to how far
        /// the body got). Traction loss is never counted.
        reported: f64,
        /// Whether the body ran into something and stopped short.
        bumped: bool,
        /// The ground's traction factor where the move started, as the robot's traction sensor
        /// read it; `None` without one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        traction: Option<f64>,
    },
    /// A rotation is over.
    Rotated {
        /// The angle commanded, radians, counter-clockwise positive.
        commanded: f64,
        /// The angle the encoders counted, radians: the commanded one, as the rotation error is
        /// not counted.
        reported: f64,
    },
    /// One range per sonar mount; `None` is no echo within the maximum range.
    Sonar {
        /// Noisy ranges in world units, in the order of the configuration's sonar mounts.
        ranges: Vec<Option<f64>>,
    },
    /// One laser reading.
    Laser {
        /// The laser mount that was fired (as commanded).
        mount: u8,
        /// Noisy range in world units; `None` is no hit within the laser's maximum range.
        range: Option<f64>,
    },
    /// The contact sensor's answer.
    Contact {
        /// Whether the body, moved straight ahead by the sensor's depth, would touch something.
        hit: bool,
    },
    /// A waypoint query's answer.
    Waypoint {
        /// The nearest locked waypoint in range and line of sight; `None` when there is none.
        answer: Option<WaypointAnswer>,
    },
    /// The id of the waypoint dropped.
    Deployed {
        /// The new waypoint's id, as later waypoint answers name it.
        waypoint: u32,
    },
    /// The configuration changed.
    Configured {
        /// The configuration now in force.
        config: ConfigId,
    },
    /// The command was not carried out; it still took its time.
    Refused {
        /// Why not.
        why: Refusal,
    },
}

/// A radio message as the receiver sees it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Message {
    /// The sender's robot id.
    pub from: u32,
    /// When it was sent, seconds on the mission clock.
    pub sent_at: f64,
    /// The bytes, shared with every other robot that got the same intact broadcast.
    pub payload: Payload,
}

/// One robot's handle on the world: commands in, perceived readings out, the radio and the clock.
/// It borrows the simulation for as long as it is used, and offers nothing else.
pub struct RobotIo<'a> {
    pub(crate) sim: &'a mut Sim,
    pub(crate) robot: RobotId,
}

impl RobotIo<'_> {
    /// The robot this handle drives.
    pub fn id(&self) -> RobotId {
        self.robot
    }

    /// The mission clock, seconds.
    pub fn clock(&self) -> f64 {
        self.sim.time()
    }

    /// Starts a command now ([`Sim::begin`]); what the robot perceives comes back from
    /// [`Sim::take_completed`] when it completes.
    pub fn begin(&mut self, command: &Command) -> Result<(), crate::SimError> {
        self.sim.begin(self.robot, command)
    }

    /// Sends `payload` to `to` over the radio now; whether and when each copy arrives is up to
    /// the radio ([`crate::radio`]). A dead robot sends nothing.
    pub fn send(&mut self, to: Destination, payload: Vec<u8>) {
        self.sim.send(self.robot, to, payload);
    }

    /// Whether this robot's transmitter is still sending what it was given earlier (airtime at
    /// the radio's bandwidth): what a robot knows of its own radio.
    pub fn transmitting(&self) -> bool {
        self.sim.transmitting(self.robot)
    }

    /// Messages delivered by now, oldest first.
    pub fn receive(&mut self) -> Vec<Message> {
        self.sim.receive(self.robot)
    }

    /// Every message queued for this robot, due or not, oldest first, as heard now: the mission
    /// runner's closing exchange, once no program acts any more, so the clock need not wait out
    /// the latency. It needs the truth capability because no robot may hear a message early.
    pub fn receive_pending(&mut self, _: &TruthAccess) -> Vec<Message> {
        self.sim.receive_pending(self.robot)
    }

    /// This robot's true pose, for the holder of the simulation's truth capability.
    pub fn true_pose(&self, truth: &TruthAccess) -> TruePose {
        self.sim.true_pose(self.robot, truth)
    }
}
