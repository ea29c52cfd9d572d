//! How big a scenario may be: limits checked before anything is allocated in proportion to the
//! scenario, so a hostile or mistaken file gets an error naming the limit instead of exhausting
//! the machine.
//!
//! Two kinds:
//!
//! * **The text**: a scenario's TOML is at most [`scenario_bytes_limit`] bytes (16 MiB, or the
//!   environment variable `MDLSIM_MAX_SCENARIO_MIB`), checked before parsing, so parsing itself
//!   allocates a bounded amount.
//! * **The mission** (the scenario's `[limits]` table, so a big scenario says it is big): the
//!   number of obstacles, of outline points, of robots and of waypoints, and an estimate of the
//!   memory the mission's maps and history need. Each has a default that fits an ordinary machine
//!   and can be raised in the file or with `--set limits.<key>=…`.
//!
//! Value ranges of single numbers (lengths, angles, factors) live in `mdl_core::bounds`.

use serde::{Deserialize, Serialize};

use crate::scenario::{Scenario, ScenarioError};
use mdl_sim::world::Shape;

/// The default largest scenario text: 16 MiB (a 10⁵-point polygon takes about 3 MiB).
pub const DEFAULT_SCENARIO_BYTES: usize = 16 << 20;

/// The environment variable that raises (or lowers) the scenario text limit, in MiB.
pub const SCENARIO_BYTES_VAR: &str = "MDLSIM_MAX_SCENARIO_MIB";

/// The longest mission: 10⁶ simulated seconds ([`mdl_core::bounds::MAX_SECONDS`]).
pub const MAX_TIME_LIMIT: f64 = mdl_core::bounds::MAX_SECONDS;

/// Bytes of history a robot adds per simulated second, as an estimate: with the default command
/// times the built-in programs give about one command a second (a 4-unit move takes 4 s, a sonar
/// ring 0.5 s), and each makes a statement (a sonar statement with its ranges is about 200 bytes),
/// a true location, a pose epoch and a path sample. A program that gives shorter commands adds
/// more; the hard floor is one command per millisecond.
const HISTORY_BYTES_PER_ROBOT_SECOND: u128 = 512;

/// Bytes of one radio event in the mission's event log (`mdl_sim::radio::RadioEvent`).
const RADIO_EVENT_BYTES: u128 = std::mem::size_of::<mdl_sim::radio::RadioEvent>() as u128;

/// The largest scenario text accepted: [`DEFAULT_SCENARIO_BYTES`], unless
/// `MDLSIM_MAX_SCENARIO_MIB` holds a whole number of MiB. (An unreadable value is ignored: it can
/// only have been meant to raise the limit, and the error for a too-large file names the
/// variable.)
pub fn scenario_bytes_limit() -> usize {
    std::env::var(SCENARIO_BYTES_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .map_or(DEFAULT_SCENARIO_BYTES, |mib| mib.saturating_mul(1 << 20))
}

/// Errors unless a scenario text of `bytes` bytes is within [`scenario_bytes_limit`].
pub fn check_scenario_bytes(bytes: u64) -> Result<(), ScenarioError> {
    let limit = scenario_bytes_limit();
    if bytes > limit as u64 {
        return Err(ScenarioError::TooLarge {
            what: "the scenario text".into(),
            size: format!("{bytes} bytes"),
            limit: format!("{limit} bytes"),
            raise: format!("set the environment variable {SCENARIO_BYTES_VAR} to a size in MiB"),
        });
    }
    Ok(())
}

/// A scenario's `[limits]` table.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Obstacles, static and moving together.
    pub obstacles: u64,
    /// Outline points of every obstacle together (a rectangle counts 4, an ellipse or a potato
    /// 64, a moving obstacle its outline once per point of its path).
    pub outline_points: u64,
    /// Robots.
    pub robots: u64,
    /// Waypoints: the origin, the surveyed ones and every carried one.
    pub waypoints: u64,
    /// The mission's estimated memory ([`MemoryEstimate`]), MiB.
    pub memory_mib: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            obstacles: 10_000,
            outline_points: 1_000_000,
            robots: 1_000,
            waypoints: 1_000,
            memory_mib: 4096,
        }
    }
}

impl Limits {
    /// Whether every limit is its default: a scenario written as TOML then leaves `[limits]` out.
    pub fn is_default(&self) -> bool {
        *self == Limits::default()
    }
}

/// What a mission's memory is estimated from: the maps every robot keeps, the maps in flight, and
/// the history every robot accumulates up to the time limit. It is an estimate of the largest
/// parts, not a bound on every allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// Each robot's own maps: raw and corrected local maps (3 bytes a cell each) and its global
    /// and last-best maps (2 bytes a cell each).
    pub own_maps: u128,
    /// With the map exchange on, the received local maps (3 bytes a cell each): a sender's newest
    /// few ([`crate::decoded::KEPT_PER_SENDER`]) when the radio reaches everyone intact (they are
    /// shared), else each robot's own copy of every other's newest; and every robot's map messages on the air: one per exchange within the
    /// radio's latency.
    pub received_maps: u128,
    /// Statements, true path and path samples up to the time limit, and the radio's event log
    /// (with the exchange on, a broadcast and a delivery per pair of robots per exchange).
    pub history: u128,
    /// Truth grids and planning buffers.
    pub scratch: u128,
}

impl MemoryEstimate {
    /// The estimate for `scenario` on a map grid of `cells` cells, in bytes, from its robots, its
    /// time limit, its exchange period and its radio's latency.
    pub fn of(scenario: &Scenario, cells: u64) -> MemoryEstimate {
        let robots = scenario.robots.len() as u128;
        let cells = u128::from(cells);
        let exchange = scenario.team.exchange_period > 0.0;
        MemoryEstimate {
            own_maps: robots * cells * 10,
            received_maps: if exchange {
                // A message is shared by its recipients, but each sender has one on the air for
                // every exchange within the latency.
                let period = scenario.team.exchange_period;
                let latency = scenario.radio.latency.min(scenario.time_limit);
                let on_air = robots * ((latency / period) as u128 + 1) * cells * 3;
                // A broadcast's map is decoded once and kept by reference by all who hear it
                // (`crate::decoded`, which keeps a sender's newest few). On a radio that reaches
                // everyone intact, every robot holds one of those. Loss, damage or a range limit
                // can leave each robot with a version of its own.
                let radio = &scenario.radio;
                let kept = if radio.loss == 0.0 && radio.corruption == 0.0 && radio.range.is_none()
                {
                    robots * crate::decoded::KEPT_PER_SENDER as u128
                } else {
                    robots * robots.saturating_sub(1)
                };
                kept * cells * 3 + on_air
            } else {
                0
            },
            history: robots * (scenario.time_limit.ceil() as u128) * HISTORY_BYTES_PER_ROBOT_SECOND
                + if exchange {
                    let exchanges =
                        (scenario.time_limit / scenario.team.exchange_period) as u128 + 1;
                    exchanges * robots * robots * RADIO_EVENT_BYTES
                } else {
                    0
                },
            scratch: cells * 4,
        }
    }

    /// The whole estimate, bytes: what [`Limits::memory_mib`] is checked against.
    pub fn total(&self) -> u128 {
        self.own_maps + self.received_maps + self.history + self.scratch
    }
}

/// "12.3 GiB", "512.0 MiB".
fn show_bytes(b: u128) -> String {
    let mib = b as f64 / f64::from(1 << 20);
    if mib >= 1024.0 {
        format!("{:.1} GiB", mib / 1024.0)
    } else {
        format!("{mib:.1} MiB")
    }
}

/// Points of a shape's outline as the world builds it.
fn outline_points(shape: &Shape) -> u64 {
    match shape {
        Shape::Polygon { points } => points.len() as u64,
        Shape::Triangle { .. } => 3,
        Shape::Rectangle { .. } => 4,
        Shape::Ellipse { .. } | Shape::Potato { .. } => mdl_sim::world::CURVE_VERTICES as u64,
    }
}

impl Scenario {
    /// Checks the scenario's sizes against its `[limits]`, before anything is built from it.
    /// `cells` is the number of cells of the map grid.
    pub fn check_limits(&self, cells: u64) -> Result<(), ScenarioError> {
        let l = &self.limits;
        let exceeds = |what: &str, size: u64, limit: u64, key: &str| {
            (size > limit).then(|| ScenarioError::TooLarge {
                what: what.into(),
                size: size.to_string(),
                limit: format!("limits.{key} = {limit}"),
                raise: format!("raise limits.{key} in the scenario or with --set limits.{key}=…"),
            })
        };
        let world = &self.world;
        let obstacles = (world.obstacles.len() + world.moving.len()) as u64;
        // A moving obstacle's outline is checked and placed at every point of its path.
        let points: u64 = world
            .obstacles
            .iter()
            .map(|o| outline_points(&o.shape))
            .chain(
                world
                    .moving
                    .iter()
                    .map(|m| outline_points(&m.shape).saturating_mul(m.path.len() as u64)),
            )
            .fold(0, u64::saturating_add);
        let waypoints = u64::from(self.waypoints.origin.is_some())
            + self.waypoints.placed.len() as u64
            + self
                .robots
                .iter()
                .map(|r| u64::from(r.waypoints))
                .fold(0, u64::saturating_add);
        if let Some(e) = [
            exceeds("obstacles", obstacles, l.obstacles, "obstacles"),
            exceeds(
                "outline points (a moving obstacle's once per path point)",
                points,
                l.outline_points,
                "outline_points",
            ),
            exceeds("robots", self.robots.len() as u64, l.robots, "robots"),
            exceeds("waypoints", waypoints, l.waypoints, "waypoints"),
        ]
        .into_iter()
        .flatten()
        .next()
        {
            return Err(e);
        }
        let estimate = MemoryEstimate::of(self, cells);
        let limit = u128::from(l.memory_mib) << 20;
        if estimate.total() > limit {
            return Err(ScenarioError::TooLarge {
                what: format!(
                    "the mission's estimated memory ({} robots × {cells} cells: own maps {}, \
                     received maps {}, history to the time limit {})",
                    self.robots.len(),
                    show_bytes(estimate.own_maps),
                    show_bytes(estimate.received_maps),
                    show_bytes(estimate.history),
                ),
                size: show_bytes(estimate.total()),
                limit: format!("limits.memory_mib = {}", l.memory_mib),
                raise: "raise limits.memory_mib if the machine has the memory (or use fewer \
                        robots, a coarser map.cells_per_unit, a shorter time_limit)"
                    .into(),
            });
        }
        Ok(())
    }
}
