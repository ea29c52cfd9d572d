//! The simulation: the world, the robots' true state, their seeded noise, waypoints and radio, and
//! the commands that change them, on one clock ([`crate::clock`]).
//!
//! Truth is kept here in f64. Every command takes time: a move lasts its length over the robot's
//! speed, a rotation its angle over the turn rate, a scan, a waypoint query, a deployment or a
//! reconfiguration the robot's time for it ([`CommandTimes`]). A robot is given a command with
//! [`Sim::begin`]; [`Sim::advance`] moves the clock on to the next instant at which some command
//! completes, and [`Sim::take_completed`] hands back what each robot perceived. Robots act at the
//! same time: while one scans, another drives.
//!
//! Moves are kinematic: the robot's disc slides along its heading at constant speed, shortened by
//! the traction-loss model, and stops at the first contact. A move that nothing else can reach
//! during its time (no other robot can get within touching distance of its swept path at its
//! speed, and the world has no moving obstacles) is resolved at its start by one shape cast.
//! Any other move advances in fixed sub-steps ([`SimConfig::substep`]): at each sub-step boundary
//! the moving obstacles take their pose at that instant and then every sub-stepped robot, in id
//! order, casts its disc to where it should be by then. So robots meet where and when they would,
//! a teammate blocks a move mid-way, and moving obstacles move in the same time.
//!
//! Sensor commands read the world at the instant they are given and report when they complete.
//! Every robot × component draws from its own [`StreamRng`], so the numbers a robot sees never
//! depend on other robots or on the order robots are served at one instant; what robots do at the
//! same instant is applied in robot id order. So the result is the same bit for bit on every run.

use mdl_core::bounds::{Bound, MAX_ANGLE_DEG, MAX_SECONDS, MIN_COMMAND_SECONDS};
use mdl_core::{ConfigId, GridError, GridSpec, RobotSpec, SpecError, TruthGrid, WaypointAnswer};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::clock::{duration_micros, seconds};
use crate::errors::{moved_distance, ErrorModel, ErrorModelError};
use crate::io::{Command, Message, Reading, Refusal, RobotId, RobotIo};
use crate::physics::{Hits, Physics};
use crate::radio::{
    Delivery, Destination, Radio, RadioConfig, RadioCounters, RadioError, RadioEvent,
};
use crate::rng::{Stream, StreamRng};
use crate::world::{WorldError, WorldSpec};
use mdl_core::math;

/// Rays per sonar cone: the reading is the nearest of them (the cone's first echo).
const SONAR_RAYS: usize = 5;
/// A moving disc stops this far short of what it would touch, so the next move can start.
const SKIN: f64 = 1e-6;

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
    fn fields(&self) -> [(&'static str, f64); 7] {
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

/// The capability to read ground truth. Only [`Sim::new`] makes one, and it is handed to whoever
/// creates the simulation (the mission runner), never to robot programs.
#[derive(Debug)]
pub struct TruthAccess(());

/// A robot's true pose: for the runner and the metrics only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruePose {
    pub x: f64,
    pub y: f64,
    /// Radians, not wrapped: the sum of every true rotation since the start.
    pub heading: f64,
    pub config: ConfigId,
    pub alive: bool,
}

/// A waypoint's true state: for the runner and the metrics only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaypointState {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    /// The position it believes and announces, once it has ranged a locked waypoint.
    pub locked: Option<[f64; 2]>,
    /// Who dropped it; `None` for the origin and surveyed waypoints.
    pub deployed_by: Option<RobotId>,
}

/// Per-robot noise streams, one per component.
struct Streams {
    movement: StreamRng,
    rotation: StreamRng,
    sonar: StreamRng,
    laser: StreamRng,
    waypoint: StreamRng,
}

struct RobotState {
    x: f64,
    y: f64,
    heading: f64,
    config: ConfigId,
    alive: bool,
    waypoints_left: u32,
    errors: ErrorModel,
    streams: Streams,
}

/// A move under way.
#[derive(Debug, Clone)]
struct Motion {
    commanded: f64,
    /// How far the body goes if nothing stops it (the traction loss shortens it), ≥ 0.
    target: f64,
    from: (f64, f64),
    /// Unit direction of travel (backwards for a negative move).
    dir: (f64, f64),
    radius: f64,
    start: u64,
    /// When the wheels have turned the commanded distance.
    end: u64,
    /// How far the body has gone.
    moved: f64,
    /// For a move resolved at its start, how far it goes and whether it bumps there; `None` for a
    /// sub-stepped one.
    resolved: Option<(f64, bool)>,
    bumped: bool,
}

impl Motion {
    /// How far the body should be along by `t` if nothing stops it.
    fn planned(&self, t: u64) -> f64 {
        if t >= self.end {
            return self.target;
        }
        // f < 1 here, so this never passes the target.
        let f = (t - self.start) as f64 / (self.end - self.start) as f64;
        self.target * f
    }

    fn reading(&self) -> Reading {
        // The wheels turn the commanded distance unless the body is stopped; then they stop in
        // proportion to how far the body got.
        let reported = if self.bumped && self.target > 0.0 {
            self.commanded * (self.moved / self.target)
        } else {
            self.commanded
        };
        Reading::Moved {
            commanded: self.commanded,
            reported,
            bumped: self.bumped,
        }
    }
}

/// What a robot is doing, and when it will be done.
#[derive(Debug, Clone)]
struct Activity {
    until: u64,
    work: Work,
}

#[derive(Debug, Clone)]
enum Work {
    /// The reading is known; a rotation's true turn is applied when it completes.
    Timed {
        reading: Reading,
        turn: f64,
    },
    Move(Motion),
}

pub struct Sim {
    config: SimConfig,
    physics: Physics,
    robots: Vec<RobotState>,
    /// What each robot is doing; `None` when it waits for a command.
    activities: Vec<Option<Activity>>,
    /// Each robot's largest radius over its configurations (how close it can ever come).
    reach_radius: Vec<f64>,
    waypoints: Vec<WaypointState>,
    waypoint_streams: Vec<StreamRng>,
    unlocked_waypoints: usize,
    radio: Radio,
    /// The mission clock, microseconds.
    now: u64,
    substep: u64,
}

/// Errors unless `v` lies in `bound` ([`mdl_core::bounds`]), naming `field`.
fn check(field: String, v: f64, bound: Bound) -> Result<(), SimError> {
    bound.check(v).map_err(|why| SimError::Invalid {
        field,
        value: mdl_core::bounds::show(v),
        why,
    })
}

/// The bounding wall as boxes: the wall band inside the bounds plus a margin outside, so a robot
/// can never leave the world even with no wall band.
fn wall_boxes(w: f64, h: f64, t: f64) -> [[f64; 4]; 4] {
    let m = 1.0;
    [
        [-m, -m, w + m, t],
        [-m, h - t, w + m, h + m],
        [-m, -m, t, h + m],
        [w - t, -m, w + m, h + m],
    ]
}

/// Distance from `p` to the segment from `a` along `dir` (a unit vector) for `len`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), dir: (f64, f64), len: f64) -> f64 {
    let (px, py) = (p.0 - a.0, p.1 - a.1);
    let along = (px * dir.0 + py * dir.1).clamp(0.0, len);
    math::hypot(px - along * dir.0, py - along * dir.1)
}

impl Sim {
    /// Validates the configuration and builds the world. Returns the simulation and the one
    /// capability to read its ground truth.
    pub fn new(config: SimConfig) -> Result<(Sim, TruthAccess), SimError> {
        config.world.validate()?;
        if config.robots.is_empty() {
            return Err(SimError::NoRobots);
        }
        config.errors.validate().map_err(|error| SimError::Errors {
            field: "errors".into(),
            error,
        })?;
        let radio = Radio::new(config.radio.clone(), config.seed)?;
        check(
            "substep".into(),
            config.substep,
            Bound::from(MIN_COMMAND_SECONDS, MAX_SUBSTEP),
        )?;
        let wp = &config.waypoints;
        check("waypoints.range".into(), wp.range, Bound::LENGTH)?;
        check(
            "waypoints.ranging_error".into(),
            wp.ranging_error,
            Bound::LENGTH_OR_ZERO,
        )?;
        let (w, h) = (config.world.width, config.world.height);
        // Prepared once: every start and waypoint is tested against it.
        let occupancy = config.world.occupancy_at(0.0);
        let inside = |p: [f64; 2]| p[0] > 0.0 && p[0] < w && p[1] > 0.0 && p[1] < h;
        for (name, p) in config
            .waypoints
            .origin
            .iter()
            .map(|p| ("waypoints.origin".to_string(), *p))
            .chain(
                wp.placed
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (format!("waypoints.placed[{i}]"), *p)),
            )
        {
            check(format!("{name}[0]"), p[0], Bound::COORDINATE)?;
            check(format!("{name}[1]"), p[1], Bound::COORDINATE)?;
            if !inside(p) || occupancy.is_occupied(p[0], p[1]) {
                return Err(SimError::Invalid {
                    field: name,
                    value: format!("({}, {})", p[0], p[1]),
                    why: "must lie in free space inside the world".into(),
                });
            }
        }
        for (i, r) in config.robots.iter().enumerate() {
            r.spec
                .validate()
                .map_err(|error| SimError::Spec { robot: i, error })?;
            check(format!("robots[{i}].start.x"), r.start.x, Bound::COORDINATE)?;
            check(format!("robots[{i}].start.y"), r.start.y, Bound::COORDINATE)?;
            check(
                format!("robots[{i}].start.heading_deg"),
                r.start.heading_deg,
                Bound::ANGLE_DEG,
            )?;
            check(format!("robots[{i}].speed"), r.speed, Bound::LENGTH)?;
            check(
                format!("robots[{i}].turn_rate_deg"),
                r.turn_rate_deg,
                Bound::above(0.0, MAX_ANGLE_DEG),
            )?;
            for (name, v) in r.times.fields() {
                check(
                    format!("robots[{i}].times.{name}"),
                    v,
                    Bound::COMMAND_SECONDS,
                )?;
            }
            if let Some(e) = &r.errors {
                e.validate().map_err(|error| SimError::Errors {
                    field: format!("robots[{i}].errors"),
                    error,
                })?;
            }
        }
        let discs: Vec<(f64, f64, f64)> = config
            .robots
            .iter()
            .map(|r| (r.start.x, r.start.y, r.spec.configs[0].radius))
            .collect();
        for (a, da) in discs.iter().enumerate() {
            for (b, db) in discs.iter().enumerate().skip(a + 1) {
                if math::hypot(da.0 - db.0, da.1 - db.1) < da.2 + db.2 {
                    return Err(SimError::RobotsOverlap { a, b });
                }
            }
        }
        let moving: Vec<(Vec<[f64; 2]>, [f64; 3])> = config
            .world
            .moving
            .iter()
            .map(|m| {
                let (x, y, rot) = m.pose_at(0.0);
                (m.shape.local_outline(), [x, y, rot])
            })
            .collect();
        let physics = Physics::new(
            &wall_boxes(w, h, config.world.wall_thickness),
            &config.world.static_outlines(),
            &moving,
            &discs,
        );
        for (i, &(x, y, radius)) in discs.iter().enumerate() {
            // A disc wholly inside a (hollow) obstacle outline touches no edge: test its centre too.
            if physics.disc_touches(x, y, radius, Hits::Scenery, Some(i))
                || occupancy.is_occupied(x, y)
            {
                return Err(SimError::RobotInObstacle {
                    robot: i,
                    x,
                    y,
                    radius,
                });
            }
        }
        let seed = config.seed;
        let robots = config
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let id = i as u32;
                RobotState {
                    x: r.start.x,
                    y: r.start.y,
                    heading: r.start.heading_deg.to_radians(),
                    config: ConfigId(0),
                    alive: true,
                    waypoints_left: r.waypoints,
                    errors: r.errors.clone().unwrap_or_else(|| config.errors.clone()),
                    streams: Streams {
                        movement: StreamRng::new(seed, id, Stream::Move),
                        rotation: StreamRng::new(seed, id, Stream::Rotate),
                        sonar: StreamRng::new(seed, id, Stream::Sonar),
                        laser: StreamRng::new(seed, id, Stream::Laser),
                        waypoint: StreamRng::new(seed, id, Stream::Waypoint),
                    },
                }
            })
            .collect();
        let reach_radius = config
            .robots
            .iter()
            .map(|r| r.spec.configs.iter().map(|c| c.radius).fold(0.0, f64::max))
            .collect();
        let mut sim = Sim {
            physics,
            activities: vec![None; config.robots.len()],
            reach_radius,
            robots,
            waypoints: Vec::new(),
            waypoint_streams: Vec::new(),
            unlocked_waypoints: 0,
            radio,
            now: 0,
            substep: duration_micros(config.substep),
            config,
        };
        if let Some(o) = sim.config.waypoints.origin {
            sim.add_waypoint(o, Some(o), None);
        }
        for p in sim.config.waypoints.placed.clone() {
            sim.add_waypoint(p, Some(p), None);
        }
        sim.lock_waypoints();
        Ok((sim, TruthAccess(())))
    }

    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The mission clock, microseconds since the start.
    pub fn now(&self) -> u64 {
        self.now
    }

    /// The mission clock, seconds since the start.
    pub fn time(&self) -> f64 {
        seconds(self.now)
    }

    pub fn robot_count(&self) -> usize {
        self.robots.len()
    }

    /// The handle a robot program drives the robot with.
    pub fn io(&mut self, robot: RobotId) -> RobotIo<'_> {
        RobotIo { sim: self, robot }
    }

    /// A robot's true pose (runner and metrics only).
    pub fn true_pose(&self, robot: RobotId, _: &TruthAccess) -> TruePose {
        let r = &self.robots[robot.0 as usize];
        TruePose {
            x: r.x,
            y: r.y,
            heading: r.heading,
            config: r.config,
            alive: r.alive,
        }
    }

    /// Every waypoint's true state (runner and metrics only).
    pub fn waypoints(&self, _: &TruthAccess) -> &[WaypointState] {
        &self.waypoints
    }

    /// The world rasterised now (runner and metrics only).
    pub fn truth_grid(&self, spec: GridSpec, _: &TruthAccess) -> Result<TruthGrid, SimError> {
        Ok(self.config.world.truth(spec, self.time())?)
    }

    pub fn radio_counters(&self) -> RadioCounters {
        self.radio.counters()
    }

    /// Every radio event so far. Ground truth (which copies were corrupted), hence the capability.
    pub fn radio_events(&self, _: &TruthAccess) -> &[RadioEvent] {
        self.radio.events()
    }

    /// Kills a robot: it stops where it is, drops what it was doing, and leaves the scene.
    /// What was queued for it is dropped, counted lost: it will never listen again.
    pub fn kill(&mut self, robot: RobotId, _: &TruthAccess) {
        let i = robot.0 as usize;
        self.robots[i].alive = false;
        self.activities[i] = None;
        self.physics.disable_robot(i);
        self.radio.drop_queue(self.now, robot.0);
    }

    /// Whether `robot` is carrying out a command.
    pub fn is_busy(&self, robot: RobotId) -> bool {
        self.activities[robot.0 as usize].is_some()
    }

    /// When `robot`'s command will complete if nothing interrupts it, microseconds.
    pub fn busy_until(&self, robot: RobotId) -> Option<u64> {
        self.activities[robot.0 as usize].as_ref().map(|a| a.until)
    }

    /// How long `command` keeps `robot` busy if nothing interrupts it, microseconds: a move its
    /// length over the speed, a rotation its angle over the turn rate, anything else the robot's
    /// time for it; at least [`MIN_COMMAND_SECONDS`].
    pub fn command_duration(&self, robot: RobotId, command: &Command) -> u64 {
        let def = &self.config.robots[robot.0 as usize];
        let t = &def.times;
        let secs = match *command {
            Command::Move { distance } => distance.abs() / def.speed,
            Command::Rotate { angle } => angle.abs().to_degrees() / def.turn_rate_deg,
            Command::Sonar => t.sonar,
            Command::Laser { .. } => t.laser,
            Command::Contact => t.contact,
            Command::QueryWaypoint => t.query,
            Command::DeployWaypoint => t.deploy,
            Command::SetConfig { .. } => t.reconfigure,
            Command::Idle => t.idle,
            Command::Wait { seconds } => seconds.min(MAX_SECONDS),
        };
        // `max` turns NaN into the minimum.
        duration_micros(secs.max(MIN_COMMAND_SECONDS))
    }

    /// Gives `robot` a command, starting now. A sensor reads the world at once and reports when
    /// the command completes; a move starts driving. Refused while the robot is busy.
    pub fn begin(&mut self, robot: RobotId, command: &Command) -> Result<(), SimError> {
        let i = robot.0 as usize;
        if self.activities[i].is_some() {
            return Err(SimError::Busy { robot: robot.0 });
        }
        let until = self
            .now
            .saturating_add(self.command_duration(robot, command));
        let timed = |reading: Reading| Work::Timed { reading, turn: 0.0 };
        let work = if !self.robots[i].alive {
            timed(Reading::Refused { why: Refusal::Dead })
        } else if is_sensor(command) {
            let spec = &self.config.robots[i].spec;
            let mut reading = Reading::Idle;
            sense(
                &self.physics,
                spec,
                i,
                &mut self.robots[i],
                command,
                &mut reading,
            );
            timed(reading)
        } else {
            match *command {
                Command::Move { distance } => Work::Move(self.start_move(i, distance, until)),
                Command::Rotate { angle } => {
                    let r = &mut self.robots[i];
                    let err = r.errors.rotation_error(&mut r.streams.rotation);
                    Work::Timed {
                        reading: Reading::Rotated {
                            commanded: angle,
                            reported: angle,
                        },
                        turn: angle + err,
                    }
                }
                _ => timed(self.act(i, command)),
            }
        };
        let until = match &work {
            Work::Move(m) => match m.resolved {
                // A bump ends the move when the body stops.
                Some((stop, true)) if m.target > 0.0 => {
                    let f = stop / m.target;
                    let t = (f * (m.end - m.start) as f64).ceil() as u64;
                    m.start + t.clamp(1, m.end - m.start)
                }
                _ => m.end,
            },
            Work::Timed { .. } => until,
        };
        self.activities[i] = Some(Activity { until, work });
        Ok(())
    }

    fn start_move(&mut self, i: usize, distance: f64, end: u64) -> Motion {
        let traction = {
            let r = &self.robots[i];
            self.config.world.traction_at(r.x, r.y)
        };
        let radius = self.radius(i);
        let r = &mut self.robots[i];
        let loss = r
            .errors
            .movement_loss(&mut r.streams.movement, distance.abs(), traction);
        let target = moved_distance(distance, loss).abs();
        let sign = if distance < 0.0 { -1.0 } else { 1.0 };
        let (sin, cos) = math::sin_cos(r.heading);
        let dir = (sign * cos, sign * sin);
        let from = (r.x, r.y);
        let mut motion = Motion {
            commanded: distance,
            target,
            from,
            dir,
            radius,
            start: self.now,
            end,
            moved: 0.0,
            resolved: None,
            bumped: false,
        };
        if self.alone_on(i, &motion) {
            let hit = if target > 0.0 {
                self.physics.cast_disc(i, from, radius, dir, target, SKIN)
            } else {
                None
            };
            motion.resolved = Some(match hit {
                Some(t) => (t.clamp(0.0, target), true),
                None => (target, false),
            });
        }
        motion
    }

    /// Whether nothing that moves can touch the disc anywhere along `m`'s path before it ends:
    /// no moving obstacles, and every other live robot farther from the path than the two radii
    /// (its largest) plus the distance it could drive at its speed in the time.
    fn alone_on(&self, i: usize, m: &Motion) -> bool {
        if !self.config.world.moving.is_empty() {
            return false;
        }
        let secs = seconds(m.end - m.start);
        self.robots.iter().enumerate().all(|(j, r)| {
            if j == i || !r.alive {
                return true;
            }
            let reach =
                m.radius + self.reach_radius[j] + self.config.robots[j].speed * secs + 4.0 * SKIN;
            distance_to_segment((r.x, r.y), m.from, m.dir, m.target) > reach
        })
    }

    /// Moves the clock on to the first instant at which some robot's command completes, or to
    /// `limit` if that comes first (never back: a `limit` before now changes nothing). Moves in
    /// progress advance on the way; returns the new time, microseconds.
    pub fn advance(&mut self, limit: u64) -> u64 {
        while self.now < limit {
            let mut next = limit;
            let mut stepped = false;
            for a in self.activities.iter().flatten() {
                next = next.min(a.until);
                stepped |= matches!(&a.work, Work::Move(m) if m.resolved.is_none());
            }
            if stepped {
                next = next.min((self.now / self.substep + 1).saturating_mul(self.substep));
            }
            self.set_time(next);
            if self.activities.iter().flatten().any(|a| a.until <= next) {
                break;
            }
        }
        self.now
    }

    /// Sets the clock to `t` and everything that moves to where it is then: the moving obstacles,
    /// every resolved move, then every sub-stepped move in robot order.
    fn set_time(&mut self, t: u64) {
        self.now = t;
        let secs = seconds(t);
        for (k, m) in self.config.world.moving.iter().enumerate() {
            let (x, y, rot) = m.pose_at(secs);
            self.physics.set_moving_pose(k, x, y, rot);
        }
        for pass in [true, false] {
            for i in 0..self.robots.len() {
                let Some(Activity {
                    until,
                    work: Work::Move(m),
                }) = &mut self.activities[i]
                else {
                    continue;
                };
                if m.resolved.is_some() != pass {
                    continue;
                }
                let r = &mut self.robots[i];
                match m.resolved {
                    Some((stop, bumps)) => {
                        m.moved = m.planned(t).min(stop);
                        if t >= *until {
                            m.moved = stop;
                            m.bumped = bumps;
                        }
                    }
                    None => {
                        let want = m.planned(t) - m.moved;
                        if want <= 0.0 {
                            continue;
                        }
                        match self
                            .physics
                            .cast_disc(i, (r.x, r.y), m.radius, m.dir, want, SKIN)
                        {
                            Some(hit) => {
                                m.moved += hit.clamp(0.0, want);
                                m.bumped = true;
                                *until = t;
                            }
                            None => m.moved += want,
                        }
                    }
                }
                r.x = m.from.0 + m.moved * m.dir.0;
                r.y = m.from.1 + m.moved * m.dir.1;
                self.physics.set_robot_position(i, r.x, r.y);
            }
        }
        if self.unlocked_waypoints > 0 {
            self.lock_waypoints();
        }
    }

    /// The robots whose commands have completed by now, in id order, with what each perceived;
    /// each is then free for its next command.
    pub fn take_completed(&mut self) -> Vec<(RobotId, Reading)> {
        let mut done = Vec::new();
        for i in 0..self.robots.len() {
            if self.activities[i]
                .as_ref()
                .is_none_or(|a| a.until > self.now)
            {
                continue;
            }
            let a = self.activities[i].take().expect("checked above");
            let reading = match a.work {
                Work::Timed { reading, turn } => {
                    self.robots[i].heading += turn;
                    reading
                }
                Work::Move(m) => m.reading(),
            };
            done.push((RobotId(i as u32), reading));
        }
        done
    }

    /// Gives every robot one command at once (`commands[i]` for robot i; `Idle` for none) and runs
    /// the clock until every one has completed. Returns the readings in robot order. For tests and
    /// benchmarks that drive robots in lock-step.
    pub fn run_together(&mut self, commands: &[Command]) -> Result<Vec<Reading>, SimError> {
        if commands.len() != self.robots.len() {
            return Err(SimError::CommandCount {
                given: commands.len(),
                robots: self.robots.len(),
            });
        }
        for (i, c) in commands.iter().enumerate() {
            self.begin(RobotId(i as u32), c)?;
        }
        let mut readings = vec![Reading::Idle; commands.len()];
        while self.activities.iter().any(Option::is_some) {
            self.advance(u64::MAX);
            for (robot, reading) in self.take_completed() {
                readings[robot.0 as usize] = reading;
            }
        }
        Ok(readings)
    }

    pub(crate) fn send(&mut self, robot: RobotId, to: Destination, payload: Vec<u8>) {
        if !self.robots[robot.0 as usize].alive {
            return;
        }
        let positions: Vec<(u32, f64, f64)> = self
            .robots
            .iter()
            .enumerate()
            .filter(|(_, r)| r.alive)
            .map(|(i, r)| (i as u32, r.x, r.y))
            .collect();
        self.radio.send(self.now, robot.0, to, payload, &positions);
    }

    pub(crate) fn receive(&mut self, robot: RobotId) -> Vec<Message> {
        if !self.robots[robot.0 as usize].alive {
            return Vec::new();
        }
        Self::messages(self.radio.receive(self.now, robot.0))
    }

    /// [`Radio::receive_pending`] for a live robot.
    pub(crate) fn receive_pending(&mut self, robot: RobotId) -> Vec<Message> {
        if !self.robots[robot.0 as usize].alive {
            return Vec::new();
        }
        Self::messages(self.radio.receive_pending(self.now, robot.0))
    }

    fn messages(deliveries: Vec<Delivery>) -> Vec<Message> {
        deliveries
            .into_iter()
            .map(|d| Message {
                from: d.from,
                sent_at: seconds(d.sent_at_us),
                payload: d.payload,
            })
            .collect()
    }

    /// The commands that change the world at once (not moves, rotations or sensors).
    fn act(&mut self, i: usize, command: &Command) -> Reading {
        match *command {
            Command::QueryWaypoint => Reading::Waypoint {
                answer: self.query_waypoint(i),
            },
            Command::DeployWaypoint => {
                let r = &mut self.robots[i];
                if r.waypoints_left == 0 {
                    return Reading::Refused {
                        why: Refusal::NoWaypointsLeft,
                    };
                }
                r.waypoints_left -= 1;
                let at = [r.x, r.y];
                let id = self.add_waypoint(at, None, Some(RobotId(i as u32)));
                self.lock_waypoints();
                Reading::Deployed { waypoint: id }
            }
            Command::SetConfig { config } => {
                let Some(c) = self.config.robots[i].spec.config(Some(config)) else {
                    return Reading::Refused {
                        why: Refusal::NoSuchConfig,
                    };
                };
                let radius = c.radius;
                let r = &self.robots[i];
                if self
                    .physics
                    .disc_touches(r.x, r.y, radius, Hits::Everything, Some(i))
                {
                    return Reading::Refused {
                        why: Refusal::NoRoomToReconfigure,
                    };
                }
                self.physics.set_robot_radius(i, radius);
                self.robots[i].config = config;
                Reading::Configured { config }
            }
            // Moves, rotations and sensors are served by `begin`.
            _ => Reading::Idle,
        }
    }

    fn radius(&self, i: usize) -> f64 {
        let r = &self.robots[i];
        self.config.robots[i]
            .spec
            .config(Some(r.config))
            .map_or(0.0, |c| c.radius)
    }

    fn add_waypoint(
        &mut self,
        at: [f64; 2],
        locked: Option<[f64; 2]>,
        deployed_by: Option<RobotId>,
    ) -> u32 {
        let id = self.waypoints.len() as u32;
        self.unlocked_waypoints += usize::from(locked.is_none());
        self.waypoints.push(WaypointState {
            id,
            x: at[0],
            y: at[1],
            locked,
            deployed_by,
        });
        self.waypoint_streams.push(StreamRng::for_entity(
            self.config.seed,
            Stream::Waypoint,
            id,
        ));
        id
    }

    /// Every unlocked waypoint ranges the nearest locked one in range and line of sight, until no
    /// more can lock.
    fn lock_waypoints(&mut self) {
        let range = self.config.waypoints.range;
        let e = self.config.waypoints.ranging_error;
        loop {
            let mut progress = false;
            for k in 0..self.waypoints.len() {
                if self.waypoints[k].locked.is_some() {
                    continue;
                }
                let (x, y) = (self.waypoints[k].x, self.waypoints[k].y);
                let best = self
                    .waypoints
                    .iter()
                    .filter_map(|o| o.locked.map(|l| (o, l)))
                    .map(|(o, l)| (math::hypot(o.x - x, o.y - y), o, l))
                    .filter(|(d, o, _)| {
                        *d <= range && self.physics.line_of_sight((x, y), (o.x, o.y))
                    })
                    .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
                if let Some((_, o, l)) = best {
                    let (dx, dy) = (x - o.x, y - o.y);
                    let rng = &mut self.waypoint_streams[k];
                    let ex = e * (rng.next_f64() - 0.5);
                    let ey = e * (rng.next_f64() - 0.5);
                    self.waypoints[k].locked = Some([l[0] + dx + ex, l[1] + dy + ey]);
                    self.unlocked_waypoints -= 1;
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
    }

    fn query_waypoint(&mut self, i: usize) -> Option<WaypointAnswer> {
        let range = self.config.waypoints.range;
        let e = self.config.waypoints.ranging_error;
        let r = &self.robots[i];
        let (x, y, heading) = (r.x, r.y, r.heading);
        let best = self
            .waypoints
            .iter()
            .filter_map(|w| w.locked.map(|l| (w, l)))
            .map(|(w, l)| (math::hypot(w.x - x, w.y - y), w, l))
            .filter(|(d, w, _)| *d <= range && self.physics.line_of_sight((x, y), (w.x, w.y)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)))
            .map(|(d, w, l)| (d, w.id, l, math::atan2(w.y - y, w.x - x)));
        // One draw per query, answered or not, so the stream does not depend on what was in view.
        let noise = e * (self.robots[i].streams.waypoint.next_f64() - 0.5);
        best.map(|(d, id, l, angle)| WaypointAnswer {
            waypoint: id,
            locked_x: l[0],
            locked_y: l[1],
            range: (d + noise).max(0.0),
            bearing: angle - heading,
        })
    }
}

fn is_sensor(c: &Command) -> bool {
    matches!(c, Command::Sonar | Command::Laser { .. } | Command::Contact)
}

/// Reads a sensor for robot `i` into `out`; leaves `out` alone for commands that are not sensor
/// reads. A sonar reading reuses the range list `out` already holds.
fn sense(
    physics: &Physics,
    spec: &RobotSpec,
    i: usize,
    r: &mut RobotState,
    command: &Command,
    out: &mut Reading,
) {
    if !is_sensor(command) {
        return;
    }
    if !r.alive {
        *out = Reading::Refused { why: Refusal::Dead };
        return;
    }
    let Some(cfg) = spec.config(Some(r.config)) else {
        *out = Reading::Refused {
            why: Refusal::NoSuchConfig,
        };
        return;
    };
    let (sin, cos) = math::sin_cos(r.heading);
    let mount_pose = |ox: f64, oy: f64, heading: f64| {
        let p = (r.x + ox * cos - oy * sin, r.y + ox * sin + oy * cos);
        (p, r.heading + heading)
    };
    *out = match *command {
        Command::Sonar => {
            let mut ranges = match std::mem::replace(out, Reading::Idle) {
                Reading::Sonar { mut ranges } => {
                    ranges.clear();
                    ranges
                }
                _ => Vec::with_capacity(cfg.sonars.len()),
            };
            for m in &cfg.sonars {
                let (p, axis) = mount_pose(m.offset_x, m.offset_y, m.heading);
                let half = m.beam_width / 2.0;
                let nearest = (0..SONAR_RAYS)
                    .filter_map(|k| {
                        let a = axis - half + m.beam_width * k as f64 / (SONAR_RAYS - 1) as f64;
                        let (s, c) = math::sin_cos(a);
                        physics.cast_ray(p, (c, s), m.max_range, Hits::Everything, Some(i))
                    })
                    .min_by(f64::total_cmp);
                // One draw per mount whether or not it echoes: the stream stays aligned.
                let err = r.errors.sonar_error(&mut r.streams.sonar);
                ranges.push(
                    nearest
                        .map(|d| (d + err).max(0.0))
                        .filter(|&d| d <= m.max_range),
                );
            }
            Reading::Sonar { ranges }
        }
        Command::Laser { mount } => {
            let Some(m) = cfg.lasers.get(mount as usize) else {
                *out = Reading::Refused {
                    why: Refusal::NoSuchSensor,
                };
                return;
            };
            let (p, axis) = mount_pose(m.offset_x, m.offset_y, m.heading);
            let (s, c) = math::sin_cos(axis);
            let hit = physics.cast_ray(p, (c, s), m.max_range, Hits::Everything, Some(i));
            let err = r.errors.laser_error(&mut r.streams.laser);
            Reading::Laser {
                mount,
                range: hit
                    .map(|d| (d + err).max(0.0))
                    .filter(|&d| d <= m.max_range),
            }
        }
        Command::Contact => {
            let Some(k) = cfg.contact else {
                *out = Reading::Refused {
                    why: Refusal::NoSuchSensor,
                };
                return;
            };
            let hit = physics
                .cast_disc(i, (r.x, r.y), cfg.radius, (cos, sin), k.depth, SKIN)
                .is_some();
            Reading::Contact { hit }
        }
        _ => return,
    };
}
