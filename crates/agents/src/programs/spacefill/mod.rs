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

// Each phase's iterations live in a file of their own (deploy, fill, tunnels), as `impl SpaceFill`
// blocks over the state kept here; what more than one phase uses (the registry point, the
// collision back-off, the sonar and map readings) stays in this file.
mod deploy;
mod fill;
mod params;
mod planner;
mod tunnels;

pub use params::SpaceFillParams;

use mdl_core::grid::{MapView, OCCUPIED_THRESHOLD};
use mdl_core::math;
use mdl_core::WaypointAnswer;
use mdl_sim::rng::{Stream, StreamRng};

use super::{Program, ProgramStatus, StepFuture};
use crate::agent::MappingAgent;
use crate::robot::Robot;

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

impl Phase {
    /// A MoveTo to `goal` along `segments` (driving order), with three iterations a segment and
    /// four more before it is given up.
    fn move_to(goal: (u32, u32), mut segments: Vec<(f64, f64)>, visit: bool) -> Phase {
        segments.reverse();
        Phase::MoveTo {
            goal,
            budget: 3 * segments.len() as u32 + 4,
            segments,
            visit,
        }
    }
}

/// Multi-agent space-fill (Table 6): deployment, space-fill and collision handling, and the
/// tunnel queue, in the phases of the module docs.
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
    /// Where the robot believed it was at its last fix.
    last_fix_at: Option<(f64, f64)>,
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

/// Whether the cell at world point (x, y) is known free in `view`.
fn known_free_at(view: &MapView<'_>, x: f64, y: f64) -> bool {
    view.spec.cell_of(x, y).is_some_and(|(ix, iy)| {
        let i = view.spec.index(ix, iy);
        view.known[i] == 1 && view.occupancy[i] < OCCUPIED_THRESHOLD
    })
}

impl SpaceFill {
    /// Space-fill with parameters `p`, starting with deployment unless `p.deploy_moves` is 0. Its
    /// random choices (a collision's back-off and wait) come from its own stream of the mission
    /// seed `seed` for robot `robot`.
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
            last_fix_at: None,
            tunnel_waited: 0,
            visited_tunnels: Vec::new(),
            tunnel_cell: None,
            cleared_tunnels: false,
            waited_on: None,
        }
    }

    /// FindRegistryPoint (Table 6, lines 2–12): a close waypoint other than the last one used
    /// fixes the position (or the last one again, `refix_distance` after its fix). Returns the
    /// answer, if any.
    async fn registry_point(&mut self, robot: &Robot) -> Option<WaypointAnswer> {
        let (at, answer) = robot.query_waypoint().await?;
        let moved_on = |here: (f64, f64)| {
            self.p.refix_distance > 0.0
                && self.last_fix_at.is_some_and(|(x, y)| {
                    math::hypot(here.0 - x, here.1 - y) >= self.p.refix_distance
                })
        };
        let here = {
            let p = robot.agent().pose();
            (p.x, p.y)
        };
        if answer.range <= self.p.fix_range
            && (self.last_fix_waypoint != Some(answer.waypoint) || moved_on(here))
        {
            let mut agent = robot.agent_mut();
            let fixed = agent.position_from(&answer);
            if agent.apply_fix(at, fixed).is_ok() {
                self.last_fix_waypoint = Some(answer.waypoint);
                let p = agent.pose();
                self.last_fix_at = Some((p.x, p.y));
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
                robot.set_deploying(true);
                self.deploy_step(robot).await;
                robot.set_deploying(self.phase == Phase::Deploy);
                ProgramStatus::Running
            }
            Phase::Fill => self.fill_step(robot).await,
            Phase::MoveTo { .. } => self.move_to_step(robot).await,
            Phase::WaitForTunnels => self.wait_for_tunnels_step(robot).await,
            Phase::Done => ProgramStatus::Done,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_angles_in_the_half_open_circle() {
        use std::f64::consts::PI;
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }
}
