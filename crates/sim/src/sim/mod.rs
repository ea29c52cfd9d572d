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

// The state is defined here, so that the children that change it (`commands`, `motion`) see its
// private fields; nothing here calls into them. `config` is the plain data the state is built from.
mod commands;
mod config;
mod motion;

pub use config::{
    CommandTimes, RobotDef, SimConfig, SimError, StartPose, WaypointConfig, MAX_SUBSTEP,
};

use mdl_core::bounds::{Bound, MAX_ANGLE_DEG, MAX_SECONDS, MIN_COMMAND_SECONDS};
use mdl_core::math;
use mdl_core::{ConfigId, GridSpec, TruthGrid, WaypointAnswer};
use serde::{Deserialize, Serialize};

use crate::clock::{duration_micros, seconds};
use crate::io::{Command, Message, Reading, RobotId, RobotIo};
use crate::noise::ErrorModel;
use crate::physics::{Hits, Physics};
use crate::radio::{Delivery, Destination, Radio, RadioCounters, RadioEvent};
use crate::rng::{Stream, StreamRng};
use crate::world::Occupancy;

/// A moving disc stops this far short of what it would touch, so the next move can start.
const SKIN: f64 = 1e-6;

/// The capability to read ground truth. Only [`Sim::new`] makes one, and it is handed to whoever
/// creates the simulation (the mission runner), never to robot programs.
#[derive(Debug)]
pub struct TruthAccess(());

/// A robot's true pose: for the runner and the metrics only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruePose {
    /// x of the body's centre, world units.
    pub x: f64,
    /// y of the body's centre, world units.
    pub y: f64,
    /// Radians, not wrapped: the sum of every true rotation since the start.
    pub heading: f64,
    /// The configuration the robot is in.
    pub config: ConfigId,
    /// False once the robot has been killed ([`Sim::kill`]).
    pub alive: bool,
}

/// A waypoint's true state: for the runner and the metrics only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaypointState {
    /// The waypoint's id: its index in [`Sim::waypoints`], the origin (if any) first, then the
    /// surveyed waypoints, then those dropped, in the order they were dropped.
    pub id: u32,
    /// x of where it really stands, world units.
    pub x: f64,
    /// y of where it really stands, world units.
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
    traction: StreamRng,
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
    /// What the robot's traction sensor read at the start, if it has one.
    sensed_traction: Option<f64>,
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

/// One mission's simulation: the world, every robot's true state and pending command, the
/// waypoints, the radio and the clock. Built by [`Sim::new`]; robot programs drive it through
/// [`Sim::io`].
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

/// The origin and every placed waypoint: each coordinate within its bound, in free space inside
/// the world (`occupancy` is the world at time 0).
fn check_waypoints(config: &SimConfig, occupancy: &Occupancy) -> Result<(), SimError> {
    let (w, h) = (config.world.width, config.world.height);
    let wp = &config.waypoints;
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
    Ok(())
}

/// Robot `i`'s definition: its spec, start, rates, command times and own errors.
fn check_robot(i: usize, r: &RobotDef) -> Result<(), SimError> {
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
    Ok(())
}

/// Robot `i` at its start: its own error model (or the scenario's) and its random streams.
fn initial_state(i: usize, r: &RobotDef, config: &SimConfig) -> RobotState {
    let seed = config.seed;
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
            traction: StreamRng::new(seed, id, Stream::Traction),
        },
    }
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
        check_waypoints(&config, &occupancy)?;
        for (i, r) in config.robots.iter().enumerate() {
            check_robot(i, r)?;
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
        let robots = config
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| initial_state(i, r, &config))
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

    /// The configuration the simulation was built from.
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

    /// How many robots the mission has, dead ones included.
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

    /// What the radio has done so far, summed over the mission.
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

    /// Whether `robot`'s transmitter is still sending what it was given before now.
    pub(crate) fn transmitting(&self, robot: RobotId) -> bool {
        self.radio.transmitting_until(robot.0) > self.now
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
