//! Scenarios: everything a mission needs, as one TOML file or built in code. The format is
//! documented key by key in `docs/scenarios.md`; unknown keys are errors, with the nearest valid key
//! suggested.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use mdl_core::bounds::{Bound, MAX_SENSORS, MIN_COMMAND_SECONDS};
use mdl_core::pose_fit::OdometryModel;
use mdl_core::tdt::{Tdt, TdtError, TdtKind};
use mdl_core::{GridSpec, RobotSpec};
use mdl_sim::noise::ErrorModel;
use mdl_sim::radio::RadioConfig;
use mdl_sim::world::{PaperShape, WorldSpec};
use mdl_sim::{CommandTimes, RobotDef, SimConfig, StartPose, WaypointConfig};

use crate::limits::{Limits, MAX_TIME_LIMIT};
use crate::programs::spacefill::SpaceFillParams;
use crate::programs::{ProgramName, ProgramSpec};

mod paper;

/// Why a scenario was refused, or a mission on it did not run to its end.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// The text is not TOML or does not fit the scenario format: the parser's message with its
    /// line, and the nearest valid key when a key is unknown.
    #[error("{0}")]
    Parse(String),
    /// A value is outside what its key accepts.
    #[error("{field} is {value}: {why}")]
    Invalid {
        /// The key at fault, as a path (`program.trace.step`, `faults[0].robot`); for a mission
        /// result being re-corrected, the part of it at fault (`truth.spec`).
        field: String,
        /// The value it holds, as text.
        value: String,
        /// What the key accepts, or what is wrong with the value.
        why: String,
    },
    /// The simulator refused the scenario (its world, robots, error models, radio or waypoints)
    /// or a request of the runner's.
    #[error(transparent)]
    Sim(#[from] mdl_sim::SimError),
    /// The scenario is larger than a limit ([`crate::limits`]).
    #[error("{what} is {size}, more than the limit of {limit}; {raise}")]
    TooLarge {
        /// What is too large (`the scenario text`, the mission's estimated memory, …).
        what: String,
        /// Its size, with its unit (`17000000 bytes`).
        size: String,
        /// The limit it exceeds, with its unit.
        limit: String,
        /// How to raise the limit.
        raise: String,
    },
    /// A scenario file could not be read.
    #[error("cannot read scenario file {path}: {why}")]
    Read {
        /// The path as given.
        path: String,
        /// The operating system's error message.
        why: String,
    },
    /// [`Scenario::load`] found neither a preset nor a file of that name.
    #[error("`{name}` is neither a preset ({presets}) nor a scenario file{hint}")]
    NotFound {
        /// The name or path as given.
        name: String,
        /// Every preset's name, comma-separated.
        presets: String,
        /// "; did you mean `…`?" naming the nearest preset, when one is close; else empty.
        hint: String,
    },
    /// [`crate::runner::run_until`] was told to stop before the mission ended.
    #[error("the mission was stopped at {at} s of simulated time, before its end")]
    Stopped {
        /// The mission clock when it stopped, seconds (0 for a sweep job that never started).
        at: f64,
    },
}

/// A ring robot described by its few numbers (the dissertation's robot by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Body {
    /// Radius of the disc, world units.
    pub radius: f64,
    /// Sonar transducers, equally spaced on the rim, the first pointing ahead (0 to
    /// [`MAX_SENSORS`]).
    pub sonars: usize,
    /// Full opening angle of each sonar cone, degrees, in (0, 180).
    pub beam_width_deg: f64,
    /// Longest sonar range, world units; the ring robot's front laser reaches twice as far.
    pub max_range: f64,
    /// A traction sensor with this relative error, in `[0, 1]` ([`mdl_core::TractionMount`]);
    /// none when not given (the dissertation's robot).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traction_noise: Option<f64>,
}

impl Default for Body {
    fn default() -> Self {
        Body {
            radius: 5.0,
            sonars: 8,
            beam_width_deg: 30.0,
            max_range: 30.0,
            traction_noise: None,
        }
    }
}

/// One robot of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEntry {
    /// The ring robot's few numbers; unused when `spec` is given.
    #[serde(default)]
    pub body: Body,
    /// A full robot spec (several configurations, lasers, …); replaces `body` when given.
    #[serde(default)]
    pub spec: Option<RobotSpec>,
    /// Where the robot is at the mission's start; its agent takes this pose as exact (§4.9).
    pub start: StartPose,
    /// World units per second.
    #[serde(default = "one")]
    pub speed: f64,
    /// Degrees per second.
    #[serde(default = "ninety")]
    pub turn_rate_deg: f64,
    /// Seconds each other command takes.
    #[serde(default)]
    pub times: CommandTimes,
    /// Waypoints the robot carries to deploy (only space-fill deploys them).
    #[serde(default)]
    pub waypoints: u32,
    /// This robot's own error model, replacing the mission's `errors` as a whole; `None` uses
    /// the mission's.
    #[serde(default)]
    pub errors: Option<ErrorModel>,
}

fn one() -> f64 {
    1.0
}
fn ninety() -> f64 {
    90.0
}

impl RobotEntry {
    /// The dissertation's robot (the default body, 1 unit/s, 90°/s, the default command times, no
    /// waypoints, the mission's error model) starting at (`x`, `y`), world units, facing
    /// `heading_deg` degrees counter-clockwise from +x.
    pub fn paper(x: f64, y: f64, heading_deg: f64) -> Self {
        RobotEntry {
            body: Body::default(),
            spec: None,
            start: StartPose { x, y, heading_deg },
            speed: 1.0,
            turn_rate_deg: 90.0,
            times: CommandTimes::default(),
            waypoints: 0,
            errors: None,
        }
    }

    /// The robot's full spec: `spec` when given, else a one-configuration ring robot built from
    /// `body` (with a traction sensor when `body.traction_noise` is set).
    pub fn robot_spec(&self) -> RobotSpec {
        self.spec.clone().unwrap_or_else(|| {
            let mut spec = RobotSpec::ring_robot(
                self.body.radius,
                self.body.sonars,
                self.body.beam_width_deg.to_radians(),
                self.body.max_range,
            );
            spec.configs[0].traction = self
                .body
                .traction_noise
                .map(|noise| mdl_core::TractionMount { noise });
            spec
        })
    }
}

/// The local maps' grid: it covers the world at `cells_per_unit` cells per world unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapConfig {
    /// Cells per world unit along each axis, finite and > 0; a cell's side is its inverse.
    pub cells_per_unit: f64,
}

impl Default for MapConfig {
    fn default() -> Self {
        MapConfig {
            cells_per_unit: 1.0,
        }
    }
}

/// When the mission ends, besides its time limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum Completion {
    /// When every live robot's program says it is done (for space-fill: no reachable unknown
    /// region left, or its attempt bound reached — a test that needs no ground truth).
    #[default]
    Program,
    /// The dissertation's cut-off (§5.3.2, §6.2: "the map was considered complete once the
    /// coverage statistic reached a predetermined cut-off level"), which needs ground truth: once
    /// no live robot is deploying waypoints any more (the dissertation deploys first and maps
    /// afterwards), when some live robot's global map has a coverage statistic Cov (Eq. 36) of at
    /// most `fraction` of an empty map's. An empty map's Cov counts every free cell; `fraction`
    /// is the share of that disagreement the map may keep, its errors and its unknown free cells
    /// alike.
    Coverage {
        /// The share of an empty map's Cov the global map may keep, in (0, 1].
        fraction: f64,
    },
    /// This project's cut-off (before 2026-12-20 the presets' default): when some live robot's
    /// global map knows at least `free_known` of the truly free cells, deploying or not.
    FreeKnown {
        /// The share of the truly free cells the global map must know, in (0, 1].
        free_known: f64,
    },
}

/// Things that go wrong on purpose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// Robot `robot` dies `at` seconds into the mission.
    Kill {
        /// The robot's index.
        robot: u32,
        /// When, seconds of mission time, in [0, 10⁶].
        at: f64,
    },
    /// Robot `robot` is declared defective `at` seconds into the mission: every robot drops its
    /// data from the global map at the next fusion.
    Exclude {
        /// The robot's index.
        robot: u32,
        /// When, seconds of mission time, in [0, 10⁶].
        at: f64,
    },
}

impl Fault {
    /// The robot the fault strikes, by index.
    pub fn robot(&self) -> u32 {
        match *self {
            Fault::Kill { robot, .. } | Fault::Exclude { robot, .. } => robot,
        }
    }
}

/// Map exchange between robots (§3.2.4, §4.8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeamConfig {
    /// Every this many seconds each robot reads its messages, fuses its global map and
    /// broadcasts its local map; 0 turns the exchange off.
    pub exchange_period: f64,
}

/// The default exchange period, seconds: about two of the dissertation robot's moves.
pub const DEFAULT_EXCHANGE_PERIOD: f64 = 10.0;

impl Default for TeamConfig {
    fn default() -> Self {
        TeamConfig {
            exchange_period: DEFAULT_EXCHANGE_PERIOD,
        }
    }
}

/// A mission's whole description: the world, the robots and the program they run, the error
/// model, the radio, the waypoints, the map grid, when the mission ends, planned faults, the map
/// exchange and the size limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A label for reports; not used otherwise.
    #[serde(default)]
    pub name: String,
    /// The mission seed: every robot's every component (movement, rotation, sonar, laser,
    /// waypoint ranging, radio, program) draws from its own stream derived from it, so the same
    /// scenario and seed give the same mission bit for bit.
    #[serde(default, with = "crate::overrides::seed_toml")]
    pub seed: u64,
    /// Seconds of simulated time after which the mission stops whatever else happens.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
    /// Seconds between the physics sub-steps of moves that may meet something moving
    /// ([`mdl_sim::SimConfig::substep`]).
    #[serde(default = "default_substep")]
    pub substep: f64,
    /// Name of the TDT engine: linear, linear-positions, stepped, scaled-stepped, log, traction,
    /// heading, smoothing.
    #[serde(default = "default_tdt")]
    pub tdt: String,
    /// The world: its bounds, wall, obstacles, terrain and moving obstacles.
    pub world: WorldSpec,
    /// The robots, at least one; robot `i` is the `i`-th entry.
    pub robots: Vec<RobotEntry>,
    /// The program every robot runs, with its parameters.
    pub program: ProgramSpec,
    /// The error model of every robot without one of its own (§5.2.1); no error by default.
    #[serde(default)]
    pub errors: ErrorModel,
    /// The radio the robots exchange maps and tunnels over.
    #[serde(default)]
    pub radio: RadioConfig,
    /// The waypoints' range and ranging error, the origin and any surveyed ones; none by
    /// default.
    #[serde(default)]
    pub waypoints: WaypointConfig,
    /// The local maps' resolution (the grid covers the world).
    #[serde(default)]
    pub map: MapConfig,
    /// When the mission ends, besides its time limit.
    #[serde(default)]
    pub completion: Completion,
    /// Faults scheduled on purpose, in any order; none by default.
    #[serde(default)]
    pub faults: Vec<Fault>,
    /// The map exchange between the robots.
    #[serde(default)]
    pub team: TeamConfig,
    /// How big the scenario may be ([`crate::limits`]).
    #[serde(default, skip_serializing_if = "Limits::is_default")]
    pub limits: Limits,
}

fn default_time_limit() -> f64 {
    20_000.0
}
fn default_substep() -> f64 {
    0.1
}
fn default_tdt() -> String {
    "linear".into()
}

/// The candidate closest to `bad` by edit distance, if it is close enough to be a likely typo. On a
/// tie a candidate that `bad` is missing letters of wins (`sped` → `speed`, not `spec`).
pub(crate) fn nearest<'a>(
    bad: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let not_a_shortening = |c: &str| {
        let mut rest = c.chars();
        !bad.chars().all(|b| rest.any(|x| x == b))
    };
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(bad, c), not_a_shortening(c), c))
        .min()
        .filter(|(d, _, _)| *d <= bad.len().max(2) / 2 + 1)
        .map(|(_, _, c)| c)
}

/// Every field of every obstacle shape: the keys serde lists for a flattened obstacle table.
const SHAPE_FIELDS: [&str; 7] = ["width", "height", "points", "rx", "ry", "radius", "dent"];

/// Keys that counted ticks before the mission clock counted seconds, and the key to use now.
const RENAMED_TIME_KEYS: [(&str, &str); 1] = [("latency_ticks", "latency (seconds)")];

/// Appends "did you mean …" to serde's "unknown field/variant `x`, expected one of `a`, `b`".
fn suggest(message: &str) -> String {
    let ticked = |s: &str| -> Vec<String> {
        s.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    // The last "unknown": toml quotes the offending source line before serde's message.
    let Some(pos) = message.rfind("unknown ") else {
        return message.to_string();
    };
    let rest = &message[pos..];
    let (Some(bad), Some(exp)) = (ticked(rest).into_iter().next(), rest.find("expected")) else {
        return message.to_string();
    };
    let mut candidates = ticked(&rest[exp..]);
    // An obstacle's shape is flattened into it, so for a key the shape does not know serde lists
    // only the shape's fields; add the obstacle's own keys (the quoted line tells which table).
    if !candidates.is_empty()
        && candidates
            .iter()
            .all(|c| SHAPE_FIELDS.contains(&c.as_str()))
    {
        let own: &[&str] = if message.contains("moving") {
            &["shape", "path", "looped"]
        } else if message.contains("obstacles") {
            &["shape", "x", "y", "rotation_deg"]
        } else {
            &["shape", "x", "y", "rotation_deg", "path", "looped"]
        };
        candidates.extend(own.iter().map(|c| c.to_string()));
    }
    // Keys of the tick clock, renamed when time became seconds.
    if let Some(now) = RENAMED_TIME_KEYS
        .iter()
        .find(|(old, _)| *old == bad)
        .map(|(_, now)| now)
    {
        return format!(
            "{} — times are in seconds now: use `{now}`",
            message.trim_end()
        );
    }
    match nearest(&bad, candidates.iter().map(String::as_str)) {
        Some(b) => format!("{} — did you mean `{b}`?", message.trim_end()),
        None => message.to_string(),
    }
}

impl Scenario {
    /// Parses and validates a scenario file's text, which must be within
    /// [`crate::limits::scenario_bytes_limit`].
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        crate::limits::check_scenario_bytes(text.len() as u64)?;
        let s: Scenario = toml::from_str(text)
            .map_err(|e| ScenarioError::Parse(suggest(&e.to_string()).trim_end().to_string()))?;
        s.validate()?;
        Ok(s)
    }

    /// Reads, parses and validates a scenario file. Its size is checked before it is read
    /// ([`crate::limits::scenario_bytes_limit`]); read errors and the size name the path.
    pub fn from_file(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let read = |e: std::io::Error| ScenarioError::Read {
            path: path.display().to_string(),
            why: e.to_string(),
        };
        let size = std::fs::metadata(path).map_err(read)?.len();
        crate::limits::check_scenario_bytes(size).map_err(|e| match e {
            ScenarioError::TooLarge {
                size, limit, raise, ..
            } => ScenarioError::TooLarge {
                what: format!("the scenario file {}", path.display()),
                size,
                limit,
                raise,
            },
            other => other,
        })?;
        let text = std::fs::read_to_string(path).map_err(read)?;
        Scenario::from_toml_str(&text)
    }

    /// The scenario as TOML, which [`Scenario::from_toml_str`] reads back; a seed above
    /// `i64::MAX` is written as a string (TOML integers are `i64`).
    pub fn to_toml_string(&self) -> String {
        // Every part of a scenario is a table, an array, a string, a number or a boolean, which
        // toml writes whatever its value, so this does not fail; should a new part ever be one it
        // cannot write, the text says so and reading it back is refused, rather than a panic.
        toml::to_string(self)
            .unwrap_or_else(|e| format!("# this scenario cannot be written as TOML: {e}\n"))
    }

    /// The TDT engine `tdt` names; an unknown name is refused with the valid names and the
    /// nearest one. The engines that fit poses carry the default odometry model here; a robot
    /// runs the one [`Scenario::engine_for`] gives.
    pub fn tdt_kind(&self) -> Result<TdtKind, ScenarioError> {
        self.engine_named("tdt", &self.tdt)
    }

    /// The TDT engine `name` as robot `robot` runs it: `heading` and `smoothing` weigh evidence
    /// by what the robot knows of its errors, its own error model (else the mission's) and the
    /// waypoints' ranging error; the other engines are the same for every robot. Every front end
    /// that re-corrects a robot's log (CLI, Python, viewer) asks here.
    pub fn engine_for(&self, name: &str, robot: usize) -> Result<TdtKind, ScenarioError> {
        let kind = self.engine_named("tdt", name)?;
        if kind.pose_engine().is_none() {
            return Ok(kind);
        }
        Ok(kind.with_odometry(self.odometry_model(robot)))
    }

    /// What robot `robot` knows of its errors, which `heading` and `smoothing` weigh evidence by:
    /// its own error model (else the mission's) and the waypoints' ranging error. A robot the
    /// scenario does not have gets the mission's.
    pub fn odometry_model(&self, robot: usize) -> OdometryModel {
        let errors = self
            .robots
            .get(robot)
            .and_then(|r| r.errors.as_ref())
            .unwrap_or(&self.errors);
        errors.odometry_model(self.waypoints.ranging_error)
    }

    /// The engine `name` as each robot runs it ([`Scenario::engine_for`] for every robot).
    /// `models` keeps the robots' odometry models once an engine that fits poses has needed
    /// them, so that the engines of one mission estimate them once.
    pub fn engines(
        &self,
        name: &str,
        models: &mut Option<Vec<OdometryModel>>,
    ) -> Result<Vec<TdtKind>, ScenarioError> {
        let kind = self.engine_named("tdt", name)?;
        if kind.pose_engine().is_none() {
            return Ok(vec![kind; self.robots.len()]);
        }
        let models = models.get_or_insert_with(|| self.odometry_models());
        Ok(models
            .iter()
            .map(|m| kind.clone().with_odometry(*m))
            .collect())
    }

    /// [`Scenario::odometry_model`] of every robot, the mission's error model estimated once for
    /// all the robots without one of their own (an estimate takes some milliseconds).
    pub fn odometry_models(&self) -> Vec<OdometryModel> {
        let mut shared = None;
        (0..self.robots.len())
            .map(|i| match self.robots[i].errors {
                Some(_) => self.odometry_model(i),
                None => *shared.get_or_insert_with(|| {
                    self.errors.odometry_model(self.waypoints.ranging_error)
                }),
            })
            .collect()
    }

    fn engine_named(&self, field: &str, name: &str) -> Result<TdtKind, ScenarioError> {
        TdtKind::from_name(name).map_err(|_: TdtError| ScenarioError::Invalid {
            field: field.into(),
            value: format!("`{name}`"),
            why: format!(
                "not a TDT; valid names are {}{}",
                TdtKind::NAMES.join(", "),
                nearest(name, TdtKind::NAMES)
                    .map_or(String::new(), |n| format!(" — did you mean `{n}`?"))
            ),
        })
    }

    /// The local maps' grid.
    pub fn grid(&self) -> Result<GridSpec, ScenarioError> {
        let c = self.map.cells_per_unit;
        if !(c.is_finite() && c > 0.0) {
            return Err(ScenarioError::Invalid {
                field: "map.cells_per_unit".into(),
                value: c.to_string(),
                why: "must be a finite number > 0".into(),
            });
        }
        let cells = |side: f64| (side * c).ceil().min(u32::MAX as f64) as u32;
        GridSpec::new(
            cells(self.world.width),
            cells(self.world.height),
            1.0 / c,
            0.0,
            0.0,
        )
        .map_err(|e| ScenarioError::Invalid {
            field: "map.cells_per_unit".into(),
            value: c.to_string(),
            why: e.to_string(),
        })
    }

    /// The simulator's part of the scenario.
    pub fn sim_config(&self) -> SimConfig {
        SimConfig {
            world: self.world.clone(),
            robots: self
                .robots
                .iter()
                .map(|r| RobotDef {
                    spec: r.robot_spec(),
                    start: r.start,
                    speed: r.speed,
                    turn_rate_deg: r.turn_rate_deg,
                    times: r.times,
                    waypoints: r.waypoints,
                    errors: r.errors.clone(),
                })
                .collect(),
            errors: self.errors.clone(),
            radio: self.radio.clone(),
            waypoints: self.waypoints.clone(),
            seed: self.seed,
            substep: self.substep,
        }
    }

    /// Checks everything a mission would trip over, naming the key.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.tdt_kind()?;
        // The world first: the grid is sized from it, and a bad width should be blamed, not the
        // empty grid it makes.
        self.world
            .validate()
            .map_err(|e| ScenarioError::Sim(mdl_sim::SimError::World(e)))?;
        let grid = self.grid()?;
        let seconds = |field: String, v: f64, bound: Bound| {
            bound.check(v).map_err(|why| ScenarioError::Invalid {
                field,
                value: mdl_core::bounds::show(v),
                why: format!("{why} (seconds)"),
            })
        };
        seconds(
            "time_limit".into(),
            self.time_limit,
            Bound::above(0.0, MAX_TIME_LIMIT),
        )?;
        seconds(
            "team.exchange_period".into(),
            self.team.exchange_period,
            Bound::SECONDS_OR_ZERO,
        )?;
        if self.team.exchange_period > 0.0 && self.team.exchange_period < MIN_COMMAND_SECONDS {
            return Err(ScenarioError::Invalid {
                field: "team.exchange_period".into(),
                value: mdl_core::bounds::show(self.team.exchange_period),
                why: format!("must be 0 (no exchange) or at least {MIN_COMMAND_SECONDS} seconds"),
            });
        }
        for (i, f) in self.faults.iter().enumerate() {
            let (Fault::Kill { at, .. } | Fault::Exclude { at, .. }) = *f;
            seconds(format!("faults[{i}].at"), at, Bound::SECONDS_OR_ZERO)?;
        }
        // Before anything is built in proportion to the scenario's size.
        self.check_limits(grid.cells() as u64)?;
        let fraction = match self.completion {
            Completion::Program => None,
            Completion::Coverage { fraction } => Some(("completion.fraction", fraction)),
            Completion::FreeKnown { free_known } => Some(("completion.free_known", free_known)),
        };
        if let Some((field, v)) = fraction {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(ScenarioError::Invalid {
                    field: field.into(),
                    value: v.to_string(),
                    why: "must be a fraction in (0, 1]".into(),
                });
            }
        }
        for (i, f) in self.faults.iter().enumerate() {
            let robot = &f.robot();
            if *robot as usize >= self.robots.len() {
                return Err(ScenarioError::Invalid {
                    field: format!("faults[{i}].robot"),
                    value: robot.to_string(),
                    why: format!(
                        "the scenario has {} robot(s), numbered from 0",
                        self.robots.len()
                    ),
                });
            }
        }
        for (i, r) in self.robots.iter().enumerate() {
            let b = &r.body;
            // Before the ring robot is built from it: the spec holds one mount per sonar.
            if b.sonars > MAX_SENSORS {
                return Err(ScenarioError::Invalid {
                    field: format!("robots[{i}].body.sonars"),
                    value: b.sonars.to_string(),
                    why: format!("must be from 0 to {MAX_SENSORS}"),
                });
            }
            let invalid = |name: &str, v: f64, why: String| ScenarioError::Invalid {
                field: format!("robots[{i}].body.{name}"),
                value: mdl_core::bounds::show(v),
                why,
            };
            for (name, v) in [("radius", b.radius), ("max_range", b.max_range)] {
                Bound::LENGTH
                    .check(v)
                    .map_err(|why| invalid(name, v, why))?;
            }
            if !(b.beam_width_deg > 0.0 && b.beam_width_deg < 180.0) {
                return Err(invalid(
                    "beam_width_deg",
                    b.beam_width_deg,
                    "must be a finite number in (0, 180)".into(),
                ));
            }
            if let Some(noise) = b.traction_noise {
                Bound::from(0.0, 1.0)
                    .check(noise)
                    .map_err(|why| invalid("traction_noise", noise, why))?;
            }
        }
        self.program.validate()?;
        // The simulator checks the world, robots, errors, radio and waypoints.
        mdl_sim::Sim::new(self.sim_config())?;
        Ok(())
    }
}
