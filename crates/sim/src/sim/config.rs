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
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub heading_deg: f64,
}

/// One robot of a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDef {
    pub spec: RobotSpec,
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
    pub world: WorldSpec,
    pub robots: Vec<RobotDef>,
    #[serde(default)]
    pub errors: ErrorModel,
    #[serde(default)]
    pub radio: RadioConfig,
    #[serde(default)]
    pub waypoints: WaypointConfig,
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
    #[error("world.{0}")]
    World(WorldError),
    #[error("robots[{robot}].spec: {error}")]
    Spec { robot: usize, error: SpecError },
    #[error("{field}.{error}")]
    Errors {
        field: String,
        error: ErrorModelError,
    },
    #[error(transparent)]
    Radio(#[from] RadioError),
    #[error("{field} is {value}: {why}")]
    Invalid {
        field: String,
        value: String,
        why: String,
    },
    #[error("robots[{a}] and robots[{b}] overlap at their start poses")]
    RobotsOverlap { a: usize, b: usize },
    #[error("robots[{robot}].start: the robot at ({x}, {y}) with radius {radius} overlaps a wall or obstacle")]
    RobotInObstacle {
        robot: usize,
        x: f64,
        y: f64,
        radius: f64,
    },
    #[error("the mission has no robots")]
    NoRobots,
    #[error("{given} commands for {robots} robots: give exactly one per robot (Idle for none)")]
    CommandCount { given: usize, robots: usize },
    #[error("robot {robot} is still carrying out a command: wait for it to complete")]
    Busy { robot: u32 },
    #[error(transparent)]
    Grid(#[from] GridError),
}

impl From<WorldError> for SimError {
    fn from(e: WorldError) -> Self {
        SimError::World(e)
    }
}
