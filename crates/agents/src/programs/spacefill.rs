//! Multi-agent space-fill (Table 6, §5.2.2) with the modified Singh–Fujimura collision handling of
//! §3.3.1.
//!
//! The program runs in three phases, one iteration per [`Program::step`]:
//!
//! 1. **Deployment** (§5.2.2): the robot fans out along its start heading (returning to it whenever
//!    the sonars show the way open), turning away from what its front sonars show within a
//!    clearance, and after every move asks for a waypoint. When a locked one answers from at least
//!    [`SpaceFillParams::deploy_spacing`] away it drops a waypoint there (the simulator locks it by
//!    ranging the one that answered, which is in range and in line of sight by construction). When
//!    no waypoint answers any more it backs up to where one did and drops one there if that is at
//!    least half the spacing from it: "just before visibility to an existing waypoint is lost".
//!    Deployment ends when the robot carries no more waypoints (it learns that from a refused
//!    drop) or after [`SpaceFillParams::deploy_moves`] iterations.
//! 2. **Space-fill** (Table 6): registry point, sonar, move 4 radii (stopping short of an echo
//!    ahead); a short move (a bump, or the front sonar showing something nearer than the move)
//!    starts a boustrophedon turn: rotate −90° + 180°·toggle, move 3 radii (a shift of less than a
//!    tenth of a radius "got nowhere" and counts as stuck), rotate the same way again and flip the
//!    toggle. Stuck more than [`SpaceFillParams::stuck_limit`] times in a row is a dead end:
//!    * **FindRegion** picks the frontier cell of the global map (an unknown cell entered from a
//!      known-free one) nearest by path length: a Dijkstra search ([`pathfinding`]) over the
//!      8-connected known-free cells that lie at least a robot radius from every known occupied
//!      cell and from the map's edge (the world's bounds). Unknown cells are goals only, never a
//!      way through. Two readings keep the search from trusting the sonar brush too far: a thin
//!      occupied line with known free space on both sides is read as echo smear, not an obstacle
//!      ([`SpaceFillParams::smear_reach`]), and within two radii of the start any known cell may be
//!      crossed at a cost, so a robot against something (or believing it is) can leave.
//!    * **MoveTo** shortcuts the cell path into straight segments (line of sight over passable
//!      cells, at most [`SpaceFillParams::segment_max`] long) and drives one per iteration:
//!      registry point, sonar, rotate towards the segment's end, move its length. It succeeds when
//!      the goal cell becomes known, and fails on a bump into scenery or when its iteration budget
//!      runs out; a failed goal is never chosen again.
//!
//!    No reachable frontier left is completion; so are [`SpaceFillParams::max_attempts`] failed
//!    FindRegion/MoveTo rounds in a row.
//! 3. **Collisions** (§3.3.1, modified Singh–Fujimura): no intended moves are broadcast. A move
//!    that bumps into something where the global map says the space just beyond the front half of
//!    the body is known free (so not mapped scenery: likely another robot) backs off a random
//!    0.5–1.5 radii, waits a random 0–3 iterations and then tries again; after
//!    [`SpaceFillParams::max_backoffs`] such back-offs in a row the obstacle is treated as
//!    scenery.
//!
//! Besides Table 6's deadlock test, space-fill also looks for a new region when
//! [`SpaceFillParams::idle_limit`] iterations in a row added nothing to the global map, so a sweep
//! over space another robot has already mapped does not go on for ever.
//!
//! 4. **Tunnels** (§3.3, CheckForTunnels and EnQueue): at every FindRegion the robot also plans
//!    as if it were a small robot ([`SpaceFillParams::tunnel_probe_radius`]). When that finds a
//!    frontier the robot's own body cannot reach by any way, the passage to it is a tunnel: the
//!    robot puts it on the team's tunnel queue ([`MappingAgent::report_tunnel`]) with the widest
//!    body that gets through on its map (a binary search over planning radii), its own radius,
//!    and the first place on the small body's way where its own body does not fit; it opens onto
//!    at least 100 unknown cells, or it is a pocket, not a tunnel. The queue travels by broadcast
//!    with the maps. A robot smaller than a tunnel's finder is in tunnel exploration mode: it
//!    goes to look at the tunnel once (its width on the finder's map is only a hint: echo arcs
//!    narrow passages on maps), then its FindRegion first picks the frontier nearest, by path
//!    length, to the tunnel (within [`SpaceFillParams::tunnel_reach`]), and only then the one
//!    nearest to itself. A robot with nothing left to map first moves clear of the queued
//!    tunnels, so it does not block the robot sent there, and while the team may still report
//!    tunnels (it heard from someone) it waits up to [`SpaceFillParams::tunnel_wait`]
//!    iterations, listening, before it finishes.
//!
//! Everything the program decides is from perceived values: the corrected pose
//! ([`MappingAgent::pose`]), sonar ranges, encoder counts, waypoint answers and the global map.
//! Random choices come from the robot's own `Program` stream.

use serde::{Deserialize, Serialize};

use mdl_core::bounds::Bound;
use mdl_core::grid::{MapView, OCCUPIED_THRESHOLD};
use mdl_core::WaypointAnswer;
use mdl_sim::rng::{Stream, StreamRng};

use super::{Program, ProgramStatus, StepFuture};
use crate::agent::MappingAgent;
use crate::robot::Robot;
use crate::tunnel::Tunnel;
use mdl_core::math;

/// Parameters of the space-fill, world units unless a name says radii.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpaceFillParams {
    /// Drop a waypoint once the nearest locked waypoint answers from at least this far.
    pub deploy_spacing: f64,
    /// Iterations of the deployment phase at most; 0 skips it.
    pub deploy_moves: u32,
    /// Length of one deployment move.
    pub deploy_step: f64,
    /// While deploying, turn away from anything the front sonars show this close.
    pub deploy_clearance: f64,
    /// A waypoint this close (by its measured range) is used as a registry point.
    pub fix_range: f64,
    /// Space-fill move ahead, in robot radii (Table 6: 4).
    pub fill_step_radii: f64,
    /// Space-fill sideways shift of the boustrophedon, in robot radii (Table 6: 3).
    pub fill_shift_radii: f64,
    /// Stop short of an echo ahead by this gap.
    pub gap: f64,
    /// Stuck more often than this in a row is a dead end (Table 6: `Stuck > 1`).
    pub stuck_limit: u32,
    /// This many space-fill iterations in a row without a new known cell in the global map also
    /// end the sweep; 0 turns this off (Table 6's deadlock test alone).
    pub idle_limit: u32,
    /// FindRegion/MoveTo failing this many times in a row ends the program.
    pub max_attempts: u32,
    /// Longest straight segment of a MoveTo path.
    pub segment_max: f64,
    /// Back-offs in a row before a bump counts as scenery.
    pub max_backoffs: u32,
    /// For planning, a known occupied cell with known free cells this close on both sides along
    /// two or more of the four grid axes (a thin line in open space) is read as sonar smear, not
    /// an obstacle; 0 reads every occupied cell as one.
    pub smear_reach: f64,
    /// Radius of the small body the tunnel check plans with; 0 turns the check off (a robot this
    /// small or smaller never reports tunnels).
    pub tunnel_probe_radius: f64,
    /// In tunnel exploration mode, a frontier counts as the tunnel's when it is at most this far
    /// (path length) from the tunnel's narrow place.
    pub tunnel_reach: f64,
    /// Iterations a robot with nothing left to map keeps listening for tunnels before it
    /// finishes, when it has heard from a teammate; 0 finishes at once.
    pub tunnel_wait: u32,
    /// Seconds each of those iterations listens before it plans again.
    pub listen_wait: f64,
    /// Seconds per iteration of the random back-off wait after a bump into a teammate (§3.3.1:
    /// 0 to 3 iterations).
    pub backoff_wait: f64,
}

impl Default for SpaceFillParams {
    fn default() -> Self {
        SpaceFillParams {
            deploy_spacing: 18.0,
            deploy_moves: 30,
            deploy_step: 8.0,
            deploy_clearance: 5.0,
            fix_range: 15.0,
            fill_step_radii: 4.0,
            fill_shift_radii: 3.0,
            gap: 1.0,
            stuck_limit: 1,
            idle_limit: 8,
            max_attempts: 5,
            segment_max: 20.0,
            max_backoffs: 3,
            smear_reach: 3.0,
            // Off by default: Table 6 has no tunnel check, and a team of equal robots has no one to
            // send through a tunnel (the paper's experiments are reproduced without it).
            tunnel_probe_radius: 0.0,
            tunnel_reach: 30.0,
            tunnel_wait: 0,
            listen_wait: 10.0,
            backoff_wait: 2.0,
        }
    }
}

impl SpaceFillParams {
    /// Every length must lie in (0, 1e6] (`smear_reach` and `tunnel_probe_radius` may be 0),
    /// the steps in radii in (0, 1000] and `max_attempts` must be at least 1, so every move and
    /// every reach stays finite ([`mdl_core::bounds`]); the error names the scenario key.
    pub fn validate(&self) -> Result<(), crate::ScenarioError> {
        for (field, v, bound) in [
            ("deploy_spacing", self.deploy_spacing, Bound::LENGTH),
            ("deploy_step", self.deploy_step, Bound::LENGTH),
            ("deploy_clearance", self.deploy_clearance, Bound::LENGTH),
            ("fix_range", self.fix_range, Bound::LENGTH),
            ("fill_step_radii", self.fill_step_radii, Bound::FACTOR),
            ("fill_shift_radii", self.fill_shift_radii, Bound::FACTOR),
            ("gap", self.gap, Bound::LENGTH),
            ("segment_max", self.segment_max, Bound::LENGTH),
            ("tunnel_reach", self.tunnel_reach, Bound::LENGTH),
            (
                "tunnel_probe_radius",
                self.tunnel_probe_radius,
                Bound::LENGTH_OR_ZERO,
            ),
            ("smear_reach", self.smear_reach, Bound::LENGTH_OR_ZERO),
            ("listen_wait", self.listen_wait, Bound::COMMAND_SECONDS),
            ("backoff_wait", self.backoff_wait, Bound::COMMAND_SECONDS),
        ] {
            bound
                .check(v)
                .map_err(|why| crate::ScenarioError::Invalid {
                    field: format!("program.space_fill.{field}"),
                    value: mdl_core::bounds::show(v),
                    why,
                })?;
        }
        if self.max_attempts == 0 {
            return Err(crate::ScenarioError::Invalid {
                field: "program.space_fill.max_attempts".into(),
                value: "0".into(),
                why: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Phase {
    Deploy,
    Fill,
    /// Driving to a frontier cell along straight segments (world points, next first).
    MoveTo {
        goal: (u32, u32),
        segments: Vec<(f64, f64)>,
        /// Iterations left before the move is given up.
        budget: u32,
        /// Going to look at a tunnel: the move succeeds on arrival at `goal`, a known cell.
        visit: bool,
    },
    /// Nothing left to map for this body: listening for a teammate's tunnel report.
    WaitForTunnels,
    Done,
}

pub struct SpaceFill {
    p: SpaceFillParams,
    phase: Phase,
    rng: StreamRng,
    /// Deployment iterations so far.
    deploy_iterations: u32,
    /// A waypoint has answered during deployment.
    seen_waypoint: bool,
    /// The heading the robot fans out along: its heading at the start.
    fan_heading: Option<f64>,
    toggle: bool,
    stuck: u32,
    /// Space-fill iterations in a row without a new known cell.
    idle: u32,
    known_before: usize,
    /// Failed FindRegion/MoveTo rounds in a row.
    attempts: u32,
    /// Frontier cells a MoveTo failed to reveal: never chosen again.
    failed_goals: Vec<(u32, u32)>,
    backoffs: u32,
    /// Iterations still to wait after a back-off.
    wait: u32,
    last_fix_waypoint: Option<u32>,
    /// Iterations spent waiting for tunnels with nothing left to map (over the mission).
    tunnel_waited: u32,
    /// Narrow places of the tunnels this robot has gone to look at (or could not reach).
    visited_tunnels: Vec<(f64, f64)>,
    /// The cell of the tunnel looked at last: FindRegion tries the frontier nearest it first.
    tunnel_cell: Option<(u32, u32)>,
    /// The robot has moved clear of the queued tunnels (or found it need not) once.
    cleared_tunnels: bool,
    /// While waiting for tunnels: what the last FindRegion planned on, so the next one is skipped
    /// when nothing it depends on has changed (it would plan the same nothing again).
    waited_on: Option<WaitSignature>,
}

/// Everything FindRegion's outcome depends on while the robot waits for tunnels: the maps it
/// plans on (checksummed), its pose, the tunnel queue and whom it has heard from. A waiting robot
/// issues no commands, so only fusion, the radio and the queue can change these.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct WaitSignature {
    planning: u32,
    own: u32,
    pose: [u64; 3],
    tunnels: usize,
    heard_from: usize,
}

impl WaitSignature {
    fn of(agent: &MappingAgent) -> Self {
        let checksum = |view: MapView<'_>| {
            let mut h = crc32fast::Hasher::new();
            h.update(view.occupancy);
            h.update(view.known);
            h.finalize()
        };
        let pose = agent.pose();
        WaitSignature {
            planning: checksum(planning_map(agent)),
            own: checksum(agent.corrected_map().view()),
            pose: [pose.x.to_bits(), pose.y.to_bits(), pose.heading.to_bits()],
            tunnels: agent.tunnels().len(),
            heard_from: agent.heard_from().len(),
        }
    }
}

/// Index of the sonar nearest to `deg` degrees off the robot's heading, in a ring of `n`.
fn sonar_at(n: usize, deg: f64) -> usize {
    ((deg / 360.0 * n as f64).round() as isize).rem_euclid(n as isize) as usize
}

/// `a` wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

/// The map the program plans on: the global map, or the robot's own corrected map while the
/// global one is still empty (no exchange yet, or exchange turned off).
fn planning_map(agent: &MappingAgent) -> MapView<'_> {
    let g = agent.global_map();
    if g.known_cells() > 0 {
        g.view()
    } else {
        agent.corrected_map().view()
    }
}

fn known_cells(view: &MapView<'_>) -> usize {
    view.known.iter().map(|&k| k as usize).sum()
}

/// Whether cell `c` is known in the planning map, or already in the robot's own corrected map
/// (which is current; the global map is fused after the step).
fn goal_known(agent: &MappingAgent, c: (u32, u32)) -> bool {
    let view = planning_map(agent);
    let own = agent.corrected_map().view();
    let i = view.spec.index(c.0, c.1);
    view.known[i] == 1 || own.known[i] == 1
}

/// Whether the cell at world point (x, y) is known free in `view`.
fn known_free_at(view: &MapView<'_>, x: f64, y: f64) -> bool {
    view.spec.cell_of(x, y).is_some_and(|(ix, iy)| {
        let i = view.spec.index(ix, iy);
        view.known[i] == 1 && view.occupancy[i] < OCCUPIED_THRESHOLD
    })
}

/// The planning grid: the known-free cells of a map inflated by the robot radius.
///
/// A cell is *blocked* when its centre lies within the robot radius of a known occupied cell (one
/// that is not sonar smear, see [`SpaceFillParams::smear_reach`]) or of the map's edge (the world's
/// bounds, outside which everything is occupied). Paths run over known-free cells that are not
/// blocked, and end on an unknown cell that is not blocked (a frontier cell), entered from such a
/// cell. Near the start (within two radii) any known cell may be crossed, at a cost, so a robot
/// that stopped against something — or believes it did — can leave.
struct Planner<'a> {
    view: MapView<'a>,
    blocked: Vec<bool>,
    start: (u32, u32),
    /// Squared radius of the start zone, in cells².
    zone2: f64,
}

/// Step costs: straight, diagonal; and the factors for crossing blocked known-free and occupied
/// cells in the start zone.
const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;
const ZONE_BLOCKED: u32 = 3;
const ZONE_OCCUPIED: u32 = 10;

/// Unknown cells a tunnel must lead to (4-connected, from its frontier cell) to be worth
/// reporting: a pocket in a corner that only a small body reaches is not a tunnel.
const MIN_TUNNEL_REGION: usize = 100;

/// Whether at least `min` unknown cells are 4-connected to `start` through unknown cells.
fn unknown_region_at_least(view: &MapView<'_>, start: (u32, u32), min: usize) -> bool {
    let spec = view.spec;
    let unknown = |c: (u32, u32)| view.known[spec.index(c.0, c.1)] == 0;
    if !unknown(start) {
        return false;
    }
    let mut seen = std::collections::BTreeSet::from([start]);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some((x, y)) = queue.pop_front() {
        if seen.len() >= min {
            return true;
        }
        let (x, y) = (x as i64, y as i64);
        for (nx, ny) in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)] {
            if nx < 0 || ny < 0 || nx >= spec.width as i64 || ny >= spec.height as i64 {
                continue;
            }
            let n = (nx as u32, ny as u32);
            if unknown(n) && seen.insert(n) {
                queue.push_back(n);
            }
        }
    }
    seen.len() >= min
}

/// Whether `c` lies within two cells of any of `cells`.
fn near_any(cells: &[(u32, u32)], c: &(u32, u32)) -> bool {
    cells
        .iter()
        .any(|f| (f.0 as i64 - c.0 as i64).abs() <= 2 && (f.1 as i64 - c.1 as i64).abs() <= 2)
}

impl<'a> Planner<'a> {
    /// `own` is the robot's own corrected map: what it has itself seen free is free for planning,
    /// whatever others' echoes left in the global map (a narrow gap another robot's sonar smeared
    /// shut stays open to the robot that looked through it).
    fn new(
        view: MapView<'a>,
        own: Option<MapView<'_>>,
        radius: f64,
        smear_reach: f64,
        from: (f64, f64),
    ) -> Self {
        let spec = *view.spec;
        let res = spec.resolution;
        let (w, h) = (spec.width as i64, spec.height as i64);
        // A believed pose off the grid plans from the nearest cell on it.
        let clamp = |v: f64, lo: f64, cells: i64| {
            (((v - lo) / res).floor() as i64).clamp(0, cells - 1) as u32
        };
        let start = (
            clamp(from.0, spec.origin_x, w),
            clamp(from.1, spec.origin_y, h),
        );
        let free = |x: i64, y: i64| {
            x >= 0 && y >= 0 && x < w && y < h && {
                let i = spec.index(x as u32, y as u32);
                view.known[i] == 1 && view.occupancy[i] < OCCUPIED_THRESHOLD
            }
        };
        // No cell beyond the grid is free, so looking farther than the grid's longer side finds
        // nothing more: the reach in cells is bounded by the grid, whatever smear_reach says.
        let smear = ((smear_reach / res).ceil() as i64).min(w.max(h));
        // An echo arc is painted across the beam's whole width, so it leaves thin occupied lines
        // in open space; such a cell has known free space on both sides across the line and
        // along both diagonals. A real edge has free space on one side only (an object's inside
        // is never seen), and the tip of a convex corner on one diagonal at most.
        let smeared = |ix: i64, iy: i64| {
            [(1, 0), (0, 1), (1, 1), (1, -1)]
                .iter()
                .filter(|&&(ax, ay)| {
                    (1..=smear).any(|k| free(ix + k * ax, iy + k * ay))
                        && (1..=smear).any(|k| free(ix - k * ax, iy - k * ay))
                })
                .count()
                >= 2
        };
        let rc = radius / res;
        let reach = rc.ceil() as i64;
        let r2 = rc * rc;
        // The disc of cell offsets within the radius, as one span per row: `half[dy + reach]` is
        // the largest |dx| with dx² + dy² < r², or `None` where no cell of that row qualifies.
        // Stamping spans instead of testing every offset keeps a fine grid (50-cell radii) cheap.
        let half: Vec<Option<i64>> = (-reach..=reach)
            .map(|dy| {
                (0..=reach)
                    .take_while(|dx| ((dx * dx + dy * dy) as f64) < r2)
                    .last()
            })
            .collect();
        let mut blocked = vec![false; spec.cells()];
        for iy in 0..h {
            for ix in 0..w {
                // The bounds: the centre is within the radius of the map's edge.
                let edge = (ix.min(w - 1 - ix).min(iy).min(h - 1 - iy) as f64) + 0.5;
                if edge < rc {
                    blocked[spec.index(ix as u32, iy as u32)] = true;
                }
                let i = spec.index(ix as u32, iy as u32);
                let own_free =
                    own.is_some_and(|o| o.known[i] == 1 && o.occupancy[i] < OCCUPIED_THRESHOLD);
                if view.known[i] == 0
                    || view.occupancy[i] < OCCUPIED_THRESHOLD
                    || own_free
                    || (smear > 0 && smeared(ix, iy))
                {
                    continue;
                }
                for (dy, span) in (-reach..=reach).zip(&half) {
                    let y = iy + dy;
                    let Some(hw) = *span else { continue };
                    if y < 0 || y >= h {
                        continue;
                    }
                    let (x0, x1) = ((ix - hw).max(0), (ix + hw).min(w - 1));
                    let row = spec.index(0, y as u32);
                    blocked[row + x0 as usize..=row + x1 as usize].fill(true);
                }
            }
        }
        Planner {
            view,
            blocked,
            start,
            zone2: 4.0 * r2,
        }
    }

    fn in_zone(&self, c: (u32, u32)) -> bool {
        let (dx, dy) = (
            c.0 as f64 - self.start.0 as f64,
            c.1 as f64 - self.start.1 as f64,
        );
        dx * dx + dy * dy <= self.zone2
    }

    /// The factor on the cost of entering `c`, or `None` where a path may not run through it.
    fn through(&self, c: (u32, u32)) -> Option<u32> {
        let i = self.view.spec.index(c.0, c.1);
        let known = self.view.known[i] == 1;
        let occupied = self.view.occupancy[i] >= OCCUPIED_THRESHOLD;
        if c == self.start || (known && !occupied && !self.blocked[i]) {
            Some(1)
        } else if known && self.in_zone(c) {
            Some(if occupied {
                ZONE_OCCUPIED
            } else {
                ZONE_BLOCKED
            })
        } else {
            None
        }
    }

    /// A frontier cell: unknown, and the robot's body fits on it.
    fn frontier(&self, c: (u32, u32)) -> bool {
        let i = self.view.spec.index(c.0, c.1);
        self.view.known[i] == 0 && !self.blocked[i] && c != self.start
    }

    fn neighbours(&self, c: (u32, u32)) -> Vec<((u32, u32), u32)> {
        if self.through(c).is_none() {
            // A frontier cell is a goal, never a way through.
            return Vec::new();
        }
        let spec = self.view.spec;
        let (w, h) = (spec.width as i64, spec.height as i64);
        let enter = |x: i64, y: i64| -> Option<u32> {
            if x < 0 || y < 0 || x >= w || y >= h {
                return None;
            }
            let n = (x as u32, y as u32);
            self.through(n).or_else(|| self.frontier(n).then_some(1))
        };
        let (cx, cy) = (c.0 as i64, c.1 as i64);
        let mut out = Vec::with_capacity(8);
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let Some(k) = enter(cx + dx, cy + dy) else {
                continue;
            };
            let n = ((cx + dx) as u32, (cy + dy) as u32);
            if dx != 0 && dy != 0 {
                // No squeezing diagonally between two closed cells.
                if enter(cx + dx, cy).is_none() || enter(cx, cy + dy).is_none() {
                    continue;
                }
                out.push((n, k * DIAGONAL));
            } else {
                out.push((n, k * STRAIGHT));
            }
        }
        out
    }

    /// The frontier cell nearest by path length and the cell path to it, skipping cells near
    /// `excluded` ones.
    fn nearest_frontier(&self, excluded: &[(u32, u32)]) -> Option<Vec<(u32, u32)>> {
        pathfinding::prelude::dijkstra(
            &self.start,
            |&c| self.neighbours(c),
            |c| self.frontier(*c) && !near_any(excluded, c),
        )
        .map(|(path, _)| path)
    }

    /// The cell path from the start to `goal`, if the body can get there.
    fn path_to(&self, goal: (u32, u32)) -> Option<Vec<(u32, u32)>> {
        pathfinding::prelude::dijkstra(&self.start, |&c| self.neighbours(c), |&c| c == goal)
            .map(|(path, _)| path)
    }

    /// The frontier cell nearest by path length to `from` (a cell the body fits on), at most
    /// `max_cost` (in step-cost units) away, skipping cells near `excluded` ones.
    fn frontier_near(
        &self,
        from: (u32, u32),
        max_cost: u32,
        excluded: &[(u32, u32)],
    ) -> Option<(u32, u32)> {
        // A body that does not fit at `from` cannot search from there.
        self.through(from)?;
        pathfinding::prelude::dijkstra_reach(&from, |&c| self.neighbours(c))
            .take_while(|item| item.total_cost <= max_cost)
            .map(|item| item.node)
            .find(|c| self.frontier(*c) && !near_any(excluded, c))
    }

    /// Whether the straight line from `a` to `b` (world points) crosses only cells a path may run
    /// through, or the goal cell `goal`.
    fn line_clear(&self, a: (f64, f64), b: (f64, f64), goal: (u32, u32)) -> bool {
        let spec = self.view.spec;
        let len = math::hypot(b.0 - a.0, b.1 - a.1);
        let n = (len / (0.25 * spec.resolution)).ceil().max(1.0) as usize;
        (1..=n).all(|k| {
            let t = k as f64 / n as f64;
            spec.cell_of(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                .is_some_and(|c| c == goal || self.through(c).is_some())
        })
    }

    /// The cell path as straight segments from `from`: each segment reaches the furthest path
    /// cell in line of sight, at most `max_len` long.
    fn segments(&self, from: (f64, f64), path: &[(u32, u32)], max_len: f64) -> Vec<(f64, f64)> {
        let spec = self.view.spec;
        let goal = *path.last().expect("a path has its goal");
        let centres: Vec<(f64, f64)> = path.iter().map(|&(x, y)| spec.cell_center(x, y)).collect();
        let mut out = Vec::new();
        let mut here = from;
        let mut i = 0;
        while i + 1 < centres.len() {
            let mut best = i + 1;
            for (j, &c) in centres.iter().enumerate().skip(i + 1) {
                if math::hypot(c.0 - here.0, c.1 - here.1) > max_len {
                    break;
                }
                if self.line_clear(here, c, goal) {
                    best = j;
                }
            }
            here = centres[best];
            out.push(here);
            i = best;
        }
        out
    }
}

/// CheckForTunnels on a map: for a body of `radius` at `from`, the tunnel to the frontier a
/// body of `probe_radius` would map next, if this body cannot reach that frontier by any way
/// and it opens onto a real unknown region. `finder` is left 0.
fn find_tunnel(
    view: MapView<'_>,
    own: Option<MapView<'_>>,
    from: (f64, f64),
    radius: f64,
    probe_radius: f64,
    smear_reach: f64,
    failed_goals: &[(u32, u32)],
) -> Option<Tunnel> {
    if probe_radius <= 0.0 || probe_radius >= radius {
        return None;
    }
    let plan = |r: f64| Planner::new(view, own, r, smear_reach, from);
    let path = plan(probe_radius).nearest_frontier(failed_goals)?;
    let goal = *path.last().expect("a path has its goal");
    let body = plan(radius);
    if body.path_to(goal).is_some() || !unknown_region_at_least(&view, goal, MIN_TUNNEL_REGION) {
        return None;
    }
    // The first place on the small body's way where this body does not fit (the start zone's
    // leniency aside).
    let narrow = path
        .iter()
        .copied()
        .find(|&c| body.blocked[view.spec.index(c.0, c.1)])?;
    // The widest planning radius that still reaches the goal, to a 32nd of the difference
    // between the probe and the body.
    let (mut fits, mut blocked) = (probe_radius, radius);
    for _ in 0..5 {
        let mid = 0.5 * (fits + blocked);
        if plan(mid).path_to(goal).is_some() {
            fits = mid;
        } else {
            blocked = mid;
        }
    }
    let (x, y) = view.spec.cell_center(narrow.0, narrow.1);
    Some(Tunnel {
        finder: 0,
        x,
        y,
        width: 2.0 * fits,
        finder_radius: radius,
    })
}

impl SpaceFill {
    pub fn new(p: SpaceFillParams, seed: u64, robot: u32) -> Self {
        let phase = if p.deploy_moves > 0 {
            Phase::Deploy
        } else {
            Phase::Fill
        };
        SpaceFill {
            p,
            phase,
            rng: StreamRng::new(seed, robot, Stream::Program),
            deploy_iterations: 0,
            seen_waypoint: false,
            fan_heading: None,
            toggle: false,
            stuck: 0,
            idle: 0,
            known_before: 0,
            attempts: 0,
            failed_goals: Vec::new(),
            backoffs: 0,
            wait: 0,
            last_fix_waypoint: None,
            tunnel_waited: 0,
            visited_tunnels: Vec::new(),
            tunnel_cell: None,
            cleared_tunnels: false,
            waited_on: None,
        }
    }

    /// FindRegistryPoint (Table 6, lines 2–12): a close waypoint other than the last one used
    /// fixes the position. Returns the answer, if any.
    async fn registry_point(&mut self, robot: &Robot) -> Option<WaypointAnswer> {
        let (at, answer) = robot.query_waypoint().await?;
        if answer.range <= self.p.fix_range && self.last_fix_waypoint != Some(answer.waypoint) {
            let mut agent = robot.agent_mut();
            let fixed = agent.position_from(&answer);
            if agent.apply_fix(at, fixed).is_ok() {
                self.last_fix_waypoint = Some(answer.waypoint);
            }
        }
        Some(answer)
    }

    /// After a bump: if the space just ahead (across the front of the body, ±60°) is known free
    /// in the global map, the obstacle is
    /// probably another robot: back off a random distance and wait a random number of iterations
    /// (§3.3.1). Returns whether it backed off.
    async fn maybe_back_off(&mut self, robot: &Robot) -> bool {
        if self.backoffs >= self.p.max_backoffs {
            return false;
        }
        let (radius, clear) = {
            let agent = robot.agent();
            let radius = agent.spec().configs[0].radius;
            let pose = agent.pose();
            let view = agent.global_map().view();
            let ahead = radius + view.spec.resolution;
            // Just beyond the front half of the body, where it could have touched something.
            let clear = (-4..=4).all(|k| {
                let a = pose.heading + (k as f64 * 15.0).to_radians();
                known_free_at(
                    &view,
                    pose.x + ahead * math::cos(a),
                    pose.y + ahead * math::sin(a),
                )
            });
            (radius, clear)
        };
        if !clear {
            return false;
        }
        let back = radius * (0.5 + self.rng.next_f64());
        robot.move_by(-back).await;
        self.wait = ((self.rng.next_f64() * 4.0) as u32).min(3);
        self.backoffs += 1;
        true
    }

    /// Range of the sonar nearest `deg` off the heading; no echo reads as infinitely far.
    fn range_at(ranges: &[Option<f64>], deg: f64) -> f64 {
        if ranges.is_empty() {
            return f64::INFINITY;
        }
        ranges[sonar_at(ranges.len(), deg)].unwrap_or(f64::INFINITY)
    }

    /// How far the way `deg` off the heading looks open: the sonar there, and the ones 45° either
    /// side of it (which see what the body's flank would run into) a little further.
    fn open_towards(ranges: &[Option<f64>], deg: f64) -> f64 {
        Self::range_at(ranges, deg)
            .min(Self::range_at(ranges, deg + 45.0) + 1.0)
            .min(Self::range_at(ranges, deg - 45.0) + 1.0)
    }

    /// +1 when the left looks freer than the right, −1 otherwise.
    fn freer_side(ranges: &[Option<f64>]) -> f64 {
        let left = Self::range_at(ranges, 45.0).min(Self::range_at(ranges, 90.0));
        let right = Self::range_at(ranges, -45.0).min(Self::range_at(ranges, -90.0));
        if left >= right {
            1.0
        } else {
            -1.0
        }
    }

    /// One deployment iteration (§5.2.2).
    async fn deploy_step(&mut self, robot: &Robot) {
        self.deploy_iterations += 1;
        if self.deploy_iterations >= self.p.deploy_moves {
            self.phase = Phase::Fill;
        }
        let mut ranges = robot.sonar().await;
        // Back to the fan-out heading whenever the way there is open.
        let heading = robot.pose().heading;
        let fan = *self.fan_heading.get_or_insert(heading);
        let back = wrap(fan - heading);
        if back.abs() > 1f64.to_radians()
            && Self::open_towards(&ranges, back.to_degrees())
                >= self.p.deploy_clearance + self.p.deploy_step
        {
            robot.rotate_by(back).await;
            ranges = robot.sonar().await;
        }
        let front = Self::open_towards(&ranges, 0.0);
        let side = Self::freer_side(&ranges);
        if front < self.p.deploy_clearance {
            robot.rotate_by(side * std::f64::consts::FRAC_PI_4).await;
            return;
        }
        let d = self
            .p
            .deploy_step
            .min(Self::range_at(&ranges, 0.0) - self.p.gap);
        if d <= 0.0 {
            robot.rotate_by(side * std::f64::consts::FRAC_PI_4).await;
            return;
        }
        let (reported, bumped) = robot.move_by(d).await;
        if bumped && !self.maybe_back_off(robot).await {
            robot.rotate_by(side * std::f64::consts::FRAC_PI_2).await;
        } else if !bumped {
            self.backoffs = 0;
        }
        match self.registry_point(robot).await {
            Some(a) => {
                self.seen_waypoint = true;
                if a.range >= self.p.deploy_spacing {
                    self.drop_waypoint(robot).await;
                }
            }
            None if self.seen_waypoint && reported > 0.0 => {
                // Visibility lost: back to where a waypoint answered, drop one there if it is not
                // too close to that one, and head another way.
                robot.move_by(-reported).await;
                if self
                    .registry_point(robot)
                    .await
                    .is_some_and(|a| a.range >= 0.5 * self.p.deploy_spacing)
                {
                    self.drop_waypoint(robot).await;
                }
                robot.rotate_by(side * std::f64::consts::FRAC_PI_2).await;
            }
            None => {}
        }
    }

    async fn drop_waypoint(&mut self, robot: &Robot) {
        if robot.deploy_waypoint().await.is_none() {
            // It carries none (any more).
            self.phase = Phase::Fill;
        }
    }

    /// One space-fill iteration (Table 6, lines 2–49).
    async fn fill_step(&mut self, robot: &Robot) -> ProgramStatus {
        let radius = robot.agent().spec().configs[0].radius;
        self.registry_point(robot).await;
        let ranges = robot.sonar().await;
        let step = self.p.fill_step_radii * radius;
        let front = Self::range_at(&ranges, 0.0);
        let planned = step.min(front - self.p.gap).max(0.0);
        let (reported, bumped) = if planned > 0.0 {
            robot.move_by(planned).await
        } else {
            (0.0, false)
        };
        if bumped && self.maybe_back_off(robot).await {
            return ProgramStatus::Running;
        }
        if !bumped {
            self.backoffs = 0;
        }
        if bumped || reported < step - 1e-9 {
            // Lines 21–38: the boustrophedon turn.
            let turn = if self.toggle { 90f64 } else { -90f64 }.to_radians();
            robot.rotate_by(turn).await;
            let (shifted, _) = robot.move_by(self.p.fill_shift_radii * radius).await;
            if shifted.abs() < 0.1 * radius {
                self.stuck += 1;
            } else {
                self.stuck = 0;
            }
            robot.rotate_by(turn).await;
            self.toggle = !self.toggle;
        }
        let known = known_cells(&planning_map(&robot.agent()));
        if known > self.known_before {
            self.idle = 0;
        } else {
            self.idle += 1;
        }
        self.known_before = known;
        let idle = self.p.idle_limit > 0 && self.idle >= self.p.idle_limit;
        if self.stuck > self.p.stuck_limit || idle {
            // Lines 40–49: a dead end; find a new region to map.
            self.stuck = 0;
            self.idle = 0;
            return self.find_region(robot);
        }
        ProgramStatus::Running
    }

    /// A move to the nearest place (by path) at least three radii plus the tunnel's width from
    /// every queued tunnel, when the robot is nearer than that to one; `None` when it is clear
    /// already or no such place is reachable.
    fn clear_of_tunnels(&self, agent: &MappingAgent) -> Option<Phase> {
        let radius = agent.spec().configs[0].radius;
        let tunnels = agent.tunnels();
        let pose = agent.pose();
        let clear_of = |x: f64, y: f64| {
            tunnels
                .iter()
                .all(|t| math::hypot(t.x - x, t.y - y) >= 3.0 * radius + t.width)
        };
        if clear_of(pose.x, pose.y) {
            return None;
        }
        let view = planning_map(agent);
        let own = Some(agent.corrected_map().view());
        let planner = Planner::new(view, own, radius, self.p.smear_reach, (pose.x, pose.y));
        let spec = view.spec;
        let (goal, _) =
            pathfinding::prelude::dijkstra_reach(&planner.start, |&c| planner.neighbours(c))
                .map(|item| item.node)
                .filter(|&c| planner.through(c) == Some(1))
                .map(|c| (c, spec.cell_center(c.0, c.1)))
                .find(|&(_, (x, y))| clear_of(x, y))?;
        let path = planner.path_to(goal)?;
        let mut segments = planner.segments((pose.x, pose.y), &path, self.p.segment_max);
        segments.reverse();
        Some(Phase::MoveTo {
            goal,
            budget: 3 * segments.len() as u32 + 4,
            segments,
            visit: true,
        })
    }

    /// CheckForTunnels (§3.3): a frontier a small body reaches but this robot's body cannot, by
    /// any way, lies behind a tunnel. Returns it with the widest body that gets through and the
    /// first place on the small body's way where this robot does not fit.
    fn check_for_tunnel(&self, agent: &MappingAgent) -> Option<Tunnel> {
        let pose = agent.pose();
        let mut tunnel = find_tunnel(
            planning_map(agent),
            Some(agent.corrected_map().view()),
            (pose.x, pose.y),
            agent.spec().configs[0].radius,
            self.p.tunnel_probe_radius,
            self.p.smear_reach,
            &self.failed_goals,
        )?;
        tunnel.finder = agent.id();
        Some(tunnel)
    }

    /// FindRegion: plans a path to the nearest reachable frontier cell, first near a tunnel this
    /// robot fits through, and starts MoveTo; with none left the map is complete (after waiting
    /// for tunnels, in a team).
    fn find_region(&mut self, robot: &Robot) -> ProgramStatus {
        let tunnel = self.check_for_tunnel(&robot.agent());
        if let Some(tunnel) = tunnel {
            robot.agent_mut().report_tunnel(tunnel);
        }
        let agent = robot.agent();
        let agent = &*agent;
        let radius = agent.spec().configs[0].radius;
        let pose = agent.pose();
        let view = planning_map(agent);
        let own = Some(agent.corrected_map().view());
        let planner = Planner::new(view, own, radius, self.p.smear_reach, (pose.x, pose.y));
        // Tunnel exploration mode: go and look at a tunnel a larger teammate could not take;
        // once there, map the frontier nearest to it first.
        let unvisited = agent.tunnels().iter().find(|t| {
            t.for_body(radius)
                && !self
                    .visited_tunnels
                    .iter()
                    .any(|&(x, y)| math::hypot(t.x - x, t.y - y) < 1e-9)
        });
        if let Some(t) = unvisited.copied() {
            self.visited_tunnels.push((t.x, t.y));
            if let Some(cell) = view.spec.cell_of(t.x, t.y) {
                if let Some(path) = planner.path_to(cell) {
                    let mut segments =
                        planner.segments((pose.x, pose.y), &path, self.p.segment_max);
                    segments.reverse();
                    self.tunnel_cell = Some(cell);
                    self.phase = Phase::MoveTo {
                        goal: cell,
                        budget: 3 * segments.len() as u32 + 4,
                        segments,
                        visit: true,
                    };
                    return ProgramStatus::Running;
                }
            }
        }
        let reach = (self.p.tunnel_reach / view.spec.resolution * STRAIGHT as f64).ceil() as u32;
        let near_tunnel = self
            .tunnel_cell
            .and_then(|c| planner.frontier_near(c, reach, &self.failed_goals))
            .and_then(|goal| planner.path_to(goal));
        let planned = near_tunnel
            .or_else(|| planner.nearest_frontier(&self.failed_goals))
            .map(|path| {
                let segments = planner.segments((pose.x, pose.y), &path, self.p.segment_max);
                (*path.last().expect("a path has its goal"), segments)
            });
        match planned {
            Some((goal, mut segments)) => {
                segments.reverse();
                let budget = 3 * segments.len() as u32 + 4;
                self.phase = Phase::MoveTo {
                    goal,
                    segments,
                    budget,
                    visit: false,
                };
                ProgramStatus::Running
            }
            None => {
                self.tunnel_cell = None;
                self.nothing_left(agent)
            }
        }
    }

    /// Nothing left to map for this body. A robot parked in front of a tunnel would block the
    /// smaller robot sent to it, so it first moves clear of every queued tunnel (once); in a
    /// team it then listens a while for a tunnel report before it finishes.
    fn nothing_left(&mut self, agent: &MappingAgent) -> ProgramStatus {
        if !self.cleared_tunnels {
            self.cleared_tunnels = true;
            if let Some(phase) = self.clear_of_tunnels(agent) {
                self.phase = phase;
                return ProgramStatus::Running;
            }
        }
        if !agent.heard_from().is_empty() && self.tunnel_waited < self.p.tunnel_wait {
            self.tunnel_waited += 1;
            self.phase = Phase::WaitForTunnels;
            ProgramStatus::Running
        } else {
            self.phase = Phase::Done;
            ProgramStatus::Done
        }
    }

    /// Ends a MoveTo: success when the goal became known, otherwise one more failed attempt.
    fn finish_move_to(
        &mut self,
        agent: &MappingAgent,
        goal: (u32, u32),
        arrived: bool,
    ) -> ProgramStatus {
        let view = planning_map(agent);
        if arrived || goal_known(agent, goal) {
            self.attempts = 0;
        } else {
            self.attempts += 1;
            self.failed_goals.push(goal);
        }
        self.stuck = 0;
        self.idle = 0;
        self.known_before = known_cells(&view);
        if self.attempts >= self.p.max_attempts {
            self.nothing_left(agent)
        } else {
            self.phase = Phase::Fill;
            ProgramStatus::Running
        }
    }

    /// One MoveTo segment: registry point, scan, turn towards the next point and drive to it.
    async fn move_to_step(&mut self, robot: &Robot) -> ProgramStatus {
        let Phase::MoveTo {
            goal,
            mut segments,
            budget,
            visit,
        } = std::mem::replace(&mut self.phase, Phase::Fill)
        else {
            unreachable!("only called in MoveTo");
        };
        self.registry_point(robot).await;
        robot.sonar().await;
        if visit && segments.is_empty() {
            // At the tunnel, having looked: map what the close look opened up.
            self.finish_move_to(&robot.agent(), goal, true);
            return self.find_region(robot);
        }
        if (!visit && goal_known(&robot.agent(), goal)) || budget == 0 {
            return self.finish_move_to(&robot.agent(), goal, false);
        }
        let Some(&target) = segments.last() else {
            return self.finish_move_to(&robot.agent(), goal, false);
        };
        let pose = robot.pose();
        let (dx, dy) = (target.0 - pose.x, target.1 - pose.y);
        let dist = math::hypot(dx, dy);
        let mut bumped = false;
        if dist > 1e-6 {
            let turn = wrap(math::atan2(dy, dx) - pose.heading);
            if turn.abs() > 1e-6 {
                robot.rotate_by(turn).await;
            }
            bumped = robot.move_by(dist).await.1;
        }
        if bumped {
            if !self.maybe_back_off(robot).await {
                // Something unmapped or mis-mapped is in the way (the contact is on the map now):
                // get clear of it and give up this region.
                let radius = robot.agent().spec().configs[0].radius;
                robot.move_by(-0.5 * radius).await;
                robot.sonar().await;
                return self.finish_move_to(&robot.agent(), goal, false);
            }
        } else {
            self.backoffs = 0;
            segments.pop();
        }
        self.phase = Phase::MoveTo {
            goal,
            segments,
            budget: budget - 1,
            visit,
        };
        ProgramStatus::Running
    }
}

impl Program for SpaceFill {
    fn name(&self) -> &'static str {
        "space_fill"
    }

    fn step<'a>(&'a mut self, robot: &'a Robot) -> StepFuture<'a> {
        Box::pin(self.iterate(robot))
    }
}

impl SpaceFill {
    async fn iterate(&mut self, robot: &Robot) -> ProgramStatus {
        if robot
            .agent()
            .spec()
            .configs
            .first()
            .is_none_or(|c| c.sonars.is_empty())
        {
            self.phase = Phase::Done;
        }
        if self.wait > 0 && self.phase != Phase::Done {
            // Random back-off delay (§3.3.1): `wait` iterations of `backoff_wait` seconds.
            robot.wait(f64::from(self.wait) * self.p.backoff_wait).await;
            self.wait = 0;
            return ProgramStatus::Running;
        }
        match self.phase {
            Phase::Deploy => {
                self.deploy_step(robot).await;
                ProgramStatus::Running
            }
            Phase::Fill => self.fill_step(robot).await,
            Phase::MoveTo { .. } => self.move_to_step(robot).await,
            Phase::WaitForTunnels => {
                // Listen a while for a tunnel report before planning again.
                robot.wait(self.p.listen_wait).await;
                // Planning costs O(cells × radius²); with nothing changed it would find nothing
                // again, so a long tunnel_wait costs a checksum an iteration, not a plan.
                let signature = WaitSignature::of(&robot.agent());
                if self.waited_on == Some(signature) {
                    self.nothing_left(&robot.agent())
                } else {
                    self.waited_on = Some(signature);
                    self.find_region(robot)
                }
            }
            Phase::Done => ProgramStatus::Done,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mdl_core::{GlobalMap, GridSpec};

    /// A 40 × 40 map, known free left of x = 30 and unknown from there on.
    fn open_map() -> GlobalMap {
        let spec = GridSpec::new(40, 40, 1.0, 0.0, 0.0).unwrap();
        let mut m = GlobalMap::new(spec).unwrap();
        for iy in 0..40 {
            for ix in 0..30 {
                m.known[spec.index(ix, iy)] = 1;
            }
        }
        m
    }

    fn set_occupied(m: &mut GlobalMap, ix: u32, iy: u32) {
        let i = m.spec.index(ix, iy);
        m.known[i] = 1;
        m.occupancy[i] = 255;
    }

    fn frontier(m: &GlobalMap, smear: f64) -> Option<Vec<(u32, u32)>> {
        Planner::new(m.view(), None, 5.0, smear, (5.5, 20.5)).nearest_frontier(&[])
    }

    /// A wall across `open_map` at x = 20 (x in [20, 23]), solid but for a gap in y in [gap_lo,
    /// gap_hi); everything east of the wall unknown.
    fn wall_with_gap(gap_lo: u32, gap_hi: u32) -> GlobalMap {
        let mut m = open_map();
        for iy in 0..40 {
            for ix in 20..40 {
                let i = m.spec.index(ix, iy);
                m.known[i] = 0;
            }
            if !(gap_lo..gap_hi).contains(&iy) {
                for ix in 20..24 {
                    set_occupied(&mut m, ix, iy);
                }
            }
        }
        for iy in gap_lo..gap_hi {
            for ix in 20..24 {
                m.known[m.spec.index(ix, iy)] = 1;
            }
        }
        m
    }

    #[test]
    fn a_gap_too_narrow_for_the_body_is_a_tunnel_with_its_width() {
        // A 10-cell gap: the probe (radius 1) gets through, a radius-8 body does not.
        let m = wall_with_gap(15, 25);
        let t = find_tunnel(m.view(), None, (8.5, 20.5), 8.0, 1.0, 0.0, &[]).expect("a tunnel");
        // Cells are blocked within the radius of an occupied cell's centre, so a 10-cell gap
        // passes planning radii up to 5 (cell centres 5 from the walls' rows 14 and 25).
        assert!(
            t.width > 8.0 && t.width <= 10.0,
            "width {} of a 10-wide gap",
            t.width
        );
        assert_eq!(t.finder_radius, 8.0);
        assert!(t.for_body(2.5) && !t.for_body(8.0));
        // The narrow place lies on the way to the gap, where the body stops fitting.
        assert!(
            t.x < 20.0 && t.x > 8.5 && (15.0..25.0).contains(&t.y),
            "{t:?}"
        );
    }

    #[test]
    fn no_tunnel_where_the_body_fits_or_nothing_lies_behind() {
        // A wide gap: the body gets through itself.
        let m = wall_with_gap(8, 32);
        assert_eq!(
            find_tunnel(m.view(), None, (8.5, 20.5), 5.0, 1.0, 0.0, &[]),
            None
        );
        // A narrow gap to a pocket of unknown cells too small to be a region.
        let mut m = wall_with_gap(15, 25);
        for iy in 0..40 {
            for ix in 24..40 {
                if !(18..22).contains(&iy) || ix > 26 {
                    set_occupied(&mut m, ix, iy);
                }
            }
        }
        assert_eq!(
            find_tunnel(m.view(), None, (8.5, 20.5), 8.0, 1.0, 0.0, &[]),
            None
        );
        // The tunnel check is off with a zero probe, or a probe as large as the body.
        let m = wall_with_gap(15, 25);
        assert_eq!(
            find_tunnel(m.view(), None, (8.5, 20.5), 8.0, 0.0, 0.0, &[]),
            None
        );
        assert_eq!(
            find_tunnel(m.view(), None, (8.5, 20.5), 8.0, 8.0, 0.0, &[]),
            None
        );
    }

    #[test]
    fn the_nearest_frontier_is_found_through_open_space() {
        let path = frontier(&open_map(), 3.0).expect("a frontier");
        assert_eq!(path.first(), Some(&(5, 20)));
        assert_eq!(path.last(), Some(&(30, 20)));
        assert_eq!(path.len(), 26);
    }

    #[test]
    fn a_thin_echo_line_in_open_space_is_smear_but_a_solid_edge_is_not() {
        let mut m = open_map();
        for iy in 0..40 {
            set_occupied(&mut m, 15, iy);
        }
        assert!(frontier(&m, 3.0).is_some());
        assert!(frontier(&m, 0.0).is_none());
        // The same line with the object's unseen inside behind it.
        for iy in 0..40 {
            for ix in 16..19 {
                let i = m.spec.index(ix, iy);
                m.known[i] = 0;
            }
            set_occupied(&mut m, 19, iy);
        }
        assert!(frontier(&m, 3.0).is_none());
    }

    #[test]
    fn a_gap_narrower_than_the_robot_is_closed_and_a_wide_one_open() {
        let wall = |gap: std::ops::Range<u32>| {
            let mut m = open_map();
            for iy in (0..40).filter(|y| !gap.contains(y)) {
                set_occupied(&mut m, 15, iy);
                set_occupied(&mut m, 19, iy);
                for ix in 16..19 {
                    m.known[m.spec.index(ix, iy)] = 0;
                }
            }
            m
        };
        assert!(frontier(&wall(18..24), 3.0).is_none());
        let path = frontier(&wall(12..28), 3.0).expect("through the gap");
        assert!(path.iter().all(|&(_, y)| (15..25).contains(&y)));
    }

    #[test]
    fn segments_shortcut_the_cell_path_within_the_length_limit() {
        let m = open_map();
        let p = Planner::new(m.view(), None, 5.0, 3.0, (5.5, 20.5));
        let path = p.nearest_frontier(&[]).unwrap();
        let segs = p.segments((5.5, 20.5), &path, 20.0);
        assert_eq!(segs, vec![(25.5, 20.5), (30.5, 20.5)]);
    }

    #[test]
    fn wrap_keeps_angles_in_the_half_open_circle() {
        use std::f64::consts::PI;
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }
}
