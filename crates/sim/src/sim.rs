//! The simulation: the world, the robots' true state, their seeded noise, waypoints and radio, and
//! the commands that change them.
//!
//! Truth is kept here in f64 and moved kinematically: a move is a shape cast of the robot's disc
//! (it stops at walls, obstacles and other robots), shortened by the traction-loss model; a rotation
//! adds its error; sensors cast rays from their mounts and add theirs. Every robot × component draws
//! from its own [`StreamRng`], so the numbers a robot sees never depend on other robots, on the order
//! robots are served within a tick, or on how many worker threads read the sensors.
//!
//! A tick ([`Sim::step`]) serves one command per robot in two phases: first every sensor command,
//! read-only and spread over worker threads; then every command that changes the world, one robot at
//! a time in id order. So all robots sense the same world, and the result is the same for any thread
//! count.

use mdl_core::bounds::Bound;
use mdl_core::{ConfigId, GridError, GridSpec, RobotSpec, SpecError, TruthGrid, WaypointAnswer};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::errors::{moved_distance, ErrorModel, ErrorModelError};
use crate::io::{Command, Message, Reading, Refusal, RobotId, RobotIo};
use crate::physics::{Hits, Physics};
use crate::radio::{
    Delivery, Destination, Radio, RadioConfig, RadioCounters, RadioError, RadioEvent,
};
use crate::rng::{Stream, StreamRng};
use crate::world::{WorldError, WorldSpec};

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
    /// World units per tick; a runner uses it to give moves their duration.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Waypoints the robot carries for deployment.
    #[serde(default)]
    pub waypoints: u32,
    /// This robot's own error model; the mission's when absent.
    #[serde(default)]
    pub errors: Option<ErrorModel>,
}

fn default_speed() -> f64 {
    1.0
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
}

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

pub struct Sim {
    config: SimConfig,
    physics: Physics,
    robots: Vec<RobotState>,
    waypoints: Vec<WaypointState>,
    waypoint_streams: Vec<StreamRng>,
    radio: Radio,
    tick: u64,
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
                if (da.0 - db.0).hypot(da.1 - db.1) < da.2 + db.2 {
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
        let mut sim = Sim {
            physics,
            robots,
            waypoints: Vec::new(),
            waypoint_streams: Vec::new(),
            radio,
            tick: 0,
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

    pub fn tick(&self) -> u64 {
        self.tick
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

    /// The world rasterised at the current tick (runner and metrics only).
    pub fn truth_grid(&self, spec: GridSpec, _: &TruthAccess) -> Result<TruthGrid, SimError> {
        Ok(self.config.world.truth(spec, self.tick as f64)?)
    }

    pub fn radio_counters(&self) -> RadioCounters {
        self.radio.counters()
    }

    /// Every radio event so far. Ground truth (which copies were corrupted), hence the capability.
    pub fn radio_events(&self, _: &TruthAccess) -> &[RadioEvent] {
        self.radio.events()
    }

    /// Kills a robot: it stops answering commands and leaves the scene.
    /// What was queued for it is dropped, counted lost: it will never listen again.
    pub fn kill(&mut self, robot: RobotId, _: &TruthAccess) {
        let i = robot.0 as usize;
        self.robots[i].alive = false;
        self.physics.disable_robot(i);
        self.radio.drop_queue(self.tick, robot.0);
    }

    /// The number of ticks `command` keeps `robot` busy: moves take their length over the robot's
    /// speed (at least one tick), everything else one tick.
    pub fn command_duration(&self, robot: RobotId, command: &Command) -> u64 {
        match command {
            Command::Move { distance } => {
                let speed = self.config.robots[robot.0 as usize].speed;
                ((distance.abs() / speed).ceil() as u64).max(1)
            }
            _ => 1,
        }
    }

    /// Moves the clock one tick on: moving obstacles follow their paths and unlocked waypoints try
    /// to range a locked one.
    pub fn advance(&mut self) {
        self.tick += 1;
        let t = self.tick as f64;
        for (i, m) in self.config.world.moving.iter().enumerate() {
            let (x, y, rot) = m.pose_at(t);
            self.physics.set_moving_pose(i, x, y, rot);
        }
        self.lock_waypoints();
    }

    /// Serves one command per robot (`commands[i]` for robot i) in one tick, reading sensors on up
    /// to `threads` worker threads. Does not advance the clock.
    pub fn step(&mut self, commands: &[Command], threads: usize) -> Result<Vec<Reading>, SimError> {
        let mut readings = Vec::new();
        self.step_into(commands, threads, &mut readings)?;
        Ok(readings)
    }

    /// [`Sim::step`] into a reused buffer: once `readings` has held a tick's readings, later ticks
    /// allocate nothing in the simulator (sonar range lists are refilled in place).
    pub fn step_into(
        &mut self,
        commands: &[Command],
        threads: usize,
        readings: &mut Vec<Reading>,
    ) -> Result<(), SimError> {
        if commands.len() != self.robots.len() {
            return Err(SimError::CommandCount {
                given: commands.len(),
                robots: self.robots.len(),
            });
        }
        readings.resize(commands.len(), Reading::Idle);
        // Phase 1: sensors, read-only on the world, each robot with its own streams.
        let threads = threads.clamp(1, self.robots.len());
        let chunk = self.robots.len().div_ceil(threads);
        let physics = &self.physics;
        let specs = &self.config.robots;
        std::thread::scope(|scope| {
            let mut base = 0;
            for ((robots, cmds), out) in self
                .robots
                .chunks_mut(chunk)
                .zip(commands.chunks(chunk))
                .zip(readings.chunks_mut(chunk))
            {
                let first = base;
                base += robots.len();
                let work = move || {
                    for (k, ((r, c), o)) in robots.iter_mut().zip(cmds).zip(out).enumerate() {
                        sense(physics, &specs[first + k].spec, first + k, r, c, o);
                    }
                };
                if threads == 1 {
                    work();
                } else {
                    scope.spawn(work);
                }
            }
        });
        // Phase 2: everything that changes the world, in robot order.
        for (i, c) in commands.iter().enumerate() {
            if !is_sensor(c) {
                readings[i] = self.act(i, c);
            }
        }
        Ok(())
    }

    /// Carries out one command for one robot now (the [`RobotIo`] path).
    pub(crate) fn execute_one(&mut self, robot: RobotId, command: &Command) -> Reading {
        let i = robot.0 as usize;
        if is_sensor(command) {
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
            reading
        } else {
            self.act(i, command)
        }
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
        self.radio.send(self.tick, robot.0, to, payload, &positions);
    }

    pub(crate) fn receive(&mut self, robot: RobotId) -> Vec<Message> {
        if !self.robots[robot.0 as usize].alive {
            return Vec::new();
        }
        Self::messages(self.radio.receive(self.tick, robot.0))
    }

    /// [`Radio::receive_pending`] for a live robot.
    pub(crate) fn receive_pending(&mut self, robot: RobotId) -> Vec<Message> {
        if !self.robots[robot.0 as usize].alive {
            return Vec::new();
        }
        Self::messages(self.radio.receive_pending(self.tick, robot.0))
    }

    fn messages(deliveries: Vec<Delivery>) -> Vec<Message> {
        deliveries
            .into_iter()
            .map(|d| Message {
                from: d.from,
                sent_at: d.sent_at,
                payload: d.payload,
            })
            .collect()
    }

    fn act(&mut self, i: usize, command: &Command) -> Reading {
        if !self.robots[i].alive {
            return Reading::Refused { why: Refusal::Dead };
        }
        match *command {
            Command::Idle => Reading::Idle,
            Command::Move { distance } => self.do_move(i, distance),
            Command::Rotate { angle } => {
                let r = &mut self.robots[i];
                let err = r.errors.rotation_error(&mut r.streams.rotation);
                r.heading += angle + err;
                Reading::Rotated {
                    commanded: angle,
                    reported: angle,
                }
            }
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
            // Sensor commands are served in phase 1.
            Command::Sonar | Command::Laser { .. } | Command::Contact => Reading::Idle,
        }
    }

    fn do_move(&mut self, i: usize, distance: f64) -> Reading {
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
        let (sin, cos) = r.heading.sin_cos();
        let dir = (sign * cos, sign * sin);
        let free = if target > 0.0 {
            self.physics
                .cast_disc(i, (r.x, r.y), radius, dir, target, SKIN)
        } else {
            None
        };
        let (moved, bumped) = match free {
            Some(t) => (t.clamp(0.0, target), true),
            None => (target, false),
        };
        r.x += moved * dir.0;
        r.y += moved * dir.1;
        // The wheels turn the commanded distance unless the body is stopped; then they stop in
        // proportion to how far the body got.
        let reported = if bumped && target > 0.0 {
            distance * (moved / target)
        } else {
            distance
        };
        let (x, y) = (r.x, r.y);
        self.physics.set_robot_position(i, x, y);
        Reading::Moved {
            commanded: distance,
            reported,
            bumped,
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
                    .map(|(o, l)| ((o.x - x).hypot(o.y - y), o, l))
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
            .map(|(w, l)| ((w.x - x).hypot(w.y - y), w, l))
            .filter(|(d, w, _)| *d <= range && self.physics.line_of_sight((x, y), (w.x, w.y)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)))
            .map(|(d, w, l)| (d, w.id, l, (w.y - y).atan2(w.x - x)));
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
    let (sin, cos) = r.heading.sin_cos();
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
                        let (s, c) = a.sin_cos();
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
            let (s, c) = axis.sin_cos();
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
