//! What a mission is built from (the robots, their speeds and command times, waypoints, the
//! sub-step) and why it can be refused. Plain serde data that names no simulator state, so it
//! stands below the simulator that checks and runs it.

use mdl_core::{GridError, RobotSpec, SpecError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::noise::{ErrorModel, ErrorModelError};
use crate::radio::{RadioConfig, RadioError};
use crate::world::{WorldError, WorldSpec};

/// Where a robot starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// x of the body's centre, world units.
    pub x: f64,
    /// y of the body's centre, world units.
    pub y: f64,
    /// Heading, degrees counter-clockwise from the +x axis; 0 by default.
    #[serde(default)]
    pub heading_deg: f64,
}

/// One robot of a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDef {
    /// The body and sensors of each configuration; the robot starts in configuration 0.
    pub spec: RobotSpec,
    /// Where the robot is at the mission's start.
    pub start: StartPose,
    /// How fast the robot drives, world units per second.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// How fast it turns in place, degrees per second.
    #[serde(default = "default_turn_rate_deg")]
    pub turn_rate_deg: f64,
    /// How long its other commands take.
    #[serde(default)]
    pub times: CommandTimes,
    /// Waypoints the robot carries for deployment.
    #[serde(default)]
    pub waypoints: u32,
    /// This robot's own error model; the mission's when absent.
    #[serde(default)]
    pub errors: Option<ErrorModel>,
}

impl RobotDef {
    /// A robot with the default speed, turn rate and command times, no waypoints, and the
    /// mission's error model.
    pub fn new(spec: RobotSpec, start: StartPose) -> Self {
        RobotDef {
            spec,
            start,
            speed: default_speed(),
            turn_rate_deg: default_turn_rate_deg(),
            times: CommandTimes::default(),
            waypoints: 0,
            errors: None,
        }
    }
}

fn default_speed() -> f64 {
    1.0
}
fn default_turn_rate_deg() -> f64 {
    90.0
}

/// Seconds each command other than a move or a rotation takes, each in [0.001, 10⁶]. The defaults
/// make the dissertation's robot plausible: a ring of sonars fired one after another, a laser
/// range finder, a bumper read, a beacon's radio reply, a beacon set down, a body reshaped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandTimes {
    /// Firing the whole sonar ring (`Command::Sonar`).
    pub sonar: f64,
    /// One laser reading.
    pub laser: f64,
    /// Reading the contact sensor.
    pub contact: f64,
    /// Asking for a waypoint until its answer (or silence) comes back.
    pub query: f64,
    /// Dropping a waypoint.
    pub deploy: f64,
    /// Changing configuration.
    pub reconfigure: f64,
    /// `Command::Idle`: waiting.
    pub idle: f64,
}

impl Default for CommandTimes {
    fn default() -> Self {
        CommandTimes {
            sonar: 0.5,
            laser: 0.05,
            contact: 0.01,
            query: 0.2,
            deploy: 2.0,
            reconfigure: 1.0,
            idle: 0.1,
        }
    }
}

impl CommandTimes {
    pub(super) fn fields(&self) -> [(&'static str, f64); 7] {
        [
            ("sonar", self.sonar),
            ("laser", self.laser),
            ("contact", self.contact),
            ("query", self.query),
            ("deploy", self.deploy),
            ("reconfigure", self.reconfigure),
            ("idle", self.idle),
        ]
    }
}

/// Waypoint behaviour (§3.2.1, §5.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointConfig {
    /// How far a waypoint answers robots and ranges other waypoints, world units.
    #[serde(default = "default_waypoint_range")]
    pub range: f64,
    /// Full width of the uniform ranging error (per coordinate when locking, on range when
    /// answering), world units.
    #[serde(default = "default_ranging_error")]
    pub ranging_error: f64,
    /// The primary waypoint, locked exactly where it stands: the origin of the coordinate system.
    #[serde(default)]
    pub origin: Option<[f64; 2]>,
    /// Waypoints surveyed before the mission: locked exactly where they stand, like the origin
    /// (experiment one's second registry point).
    #[serde(default)]
    pub placed: Vec<[f64; 2]>,
}

fn default_waypoint_range() -> f64 {
    30.0
}
fn default_ranging_error() -> f64 {
    0.1
}

impl Default for WaypointConfig {
    fn default() -> Self {
        WaypointConfig {
            range: default_waypoint_range(),
            ranging_error: default_ranging_error(),
            origin: None,
            placed: Vec::new(),
        }
    }
}

/// Everything the world needs to start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// The world the robots move in.
    pub world: WorldSpec,
    /// The robots, at least one; `robots[i]` is robot `i`.
    pub robots: Vec<RobotDef>,
    /// The error model of every robot that has none of its own; no error by default.
    #[serde(default)]
    pub errors: ErrorModel,
    /// The robots' radio; a perfect one by default.
    #[serde(default)]
    pub radio: RadioConfig,
    /// Waypoint range, ranging error and the waypoints locked before the mission.
    #[serde(default)]
    pub waypoints: WaypointConfig,
    /// The mission seed every random stream is derived from ([`crate::rng`]); 0 by default.
    #[serde(default)]
    pub seed: u64,
    /// Seconds between the sub-steps of moves that may meet something that moves (see the module
    /// docs), in [0.001, 10]: the finer, the closer two robots' meeting point to where continuous
    /// motion would put it, and the more shape casts a move costs.
    #[serde(default = "default_substep")]
    pub substep: f64,
}

fn default_substep() -> f64 {
    0.1
}

impl SimConfig {
    /// `robots` in `world` with no errors, a perfect default radio, default waypoints, seed 0 and
    /// the default sub-step.
    pub fn new(world: WorldSpec, robots: Vec<RobotDef>) -> Self {
        SimConfig {
            world,
            robots,
            errors: ErrorModel::default(),
            radio: RadioConfig::default(),
            waypoints: WaypointConfig::default(),
            seed: 0,
            substep: default_substep(),
        }
    }
}

/// The longest sub-step, seconds.
pub const MAX_SUBSTEP: f64 = 10.0;

/// Why a simulation cannot be built or stepped. Each message is complete on its own: a variant
/// that wraps another error prints it inside its own text (naming where it happened) and so does
/// not also report it as its `source`, or an error chain would print it twice.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The world description is invalid.
    #[error("world.{0}")]
    World(WorldError),
    /// A robot's spec is invalid.
    #[error("robots[{robot}].spec: {error}")]
    Spec {
        /// The robot's index in [`SimConfig::robots`].
        robot: usize,
        /// What is wrong with its spec.
        error: SpecError,
    },
    /// An error model is invalid: the mission's or a robot's own.
    #[error("{field}.{error}")]
    Errors {
        /// Where the error model sits: `errors` or `robots[i].errors`.
        field: String,
        /// What is wrong with it.
        error: ErrorModelError,
    },
    /// The radio configuration is invalid.
    #[error(transparent)]
    Radio(#[from] RadioError),
    /// Some other field is out of its bounds, or a waypoint is not in free space.
    #[error("{field} is {value}: {why}")]
    Invalid {
        /// Path of the field in the configuration, e.g. `robots[0].speed`.
        field: String,
        /// The value it was given, as printed in the message.
        value: String,
        /// What the field accepts.
        why: String,
    },
    /// Two robots' bodies (in configuration 0) overlap where they start.
    #[error("robots[{a}] and robots[{b}] overlap at their start poses")]
    RobotsOverlap {
        /// The lower of the two robots' indices.
        a: usize,
        /// The higher of the two robots' indices.
        b: usize,
    },
    /// A robot's body (in configuration 0) overlaps a wall or obstacle where it starts, or starts
    /// inside one.
    #[error("robots[{robot}].start: the robot at ({x}, {y}) with radius {radius} overlaps a wall or obstacle")]
    RobotInObstacle {
        /// The robot's index in [`SimConfig::robots`].
        robot: usize,
        /// x of its start, world units.
        x: f64,
        /// y of its start, world units.
        y: f64,
        /// Its body radius in configuration 0, world units.
        radius: f64,
    },
    /// [`SimConfig::robots`] is empty.
    #[error("the mission has no robots")]
    NoRobots,
    /// [`Sim::run_together`](crate::Sim::run_together) was not given one command per robot.
    #[error("{given} commands for {robots} robots: give exactly one per robot (Idle for none)")]
    CommandCount {
        /// How many commands were given.
        given: usize,
        /// How many robots the simulation has.
        robots: usize,
    },
    /// A robot was given a command while it was still carrying out another.
    #[error("robot {robot} is still carrying out a command: wait for it to complete")]
    Busy {
        /// The busy robot's id.
        robot: u32,
    },
    /// The grid asked of [`Sim::truth_grid`](crate::Sim::truth_grid) cannot be rasterised.
    #[error(transparent)]
    Grid(#[from] GridError),
}

impl From<WorldError> for SimError {
    fn from(e: WorldError) -> Self {
        SimError::World(e)
    }
}
