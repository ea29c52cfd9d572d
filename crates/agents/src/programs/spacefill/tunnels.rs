//! Tunnels (§3.3, CheckForTunnels and EnQueue): finding a passage the robot's body cannot take
//! but a smaller one can, tunnel exploration mode (going to look at a tunnel a larger teammate
//! found), moving clear of queued tunnels and listening for reports once nothing is left to map.

use mdl_core::grid::MapView;
use mdl_core::math;

use super::planner::{Planner, STRAIGHT};
use super::{planning_map, Phase, SpaceFill, WaitSignature};
use crate::agent::MappingAgent;
use crate::programs::ProgramStatus;
use crate::robot::Robot;
use crate::tunnel::Tunnel;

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
    /// One iteration of waiting for tunnels: listen a while for a tunnel report, then plan again.
    pub(super) async fn wait_for_tunnels_step(&mut self, robot: &Robot) -> ProgramStatus {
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
        let segments = planner.segments((pose.x, pose.y), &path, self.p.segment_max);
        Some(Phase::move_to(goal, segments, true))
    }

    /// CheckForTunnels (§3.3): a frontier a small body reaches but this robot's body cannot, by
    /// any way, lies behind a tunnel. Returns it with the widest body that gets through and the
    /// first place on the small body's way where this robot does not fit.
    pub(super) fn check_for_tunnel(&self, agent: &MappingAgent) -> Option<Tunnel> {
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

    /// Tunnel exploration mode: a MoveTo to look at the first queued tunnel this body fits
    /// through that it has not looked at yet (a larger teammate could not take it), so FindRegion
    /// can then map the frontier nearest to it first. Each tunnel is tried once, reached or not.
    pub(super) fn visit_tunnel(
        &mut self,
        agent: &MappingAgent,
        planner: &Planner<'_>,
    ) -> Option<Phase> {
        let radius = agent.spec().configs[0].radius;
        let pose = agent.pose();
        let t = *agent.tunnels().iter().find(|t| {
            t.for_body(radius)
                && !self
                    .visited_tunnels
                    .iter()
                    .any(|&(x, y)| math::hypot(t.x - x, t.y - y) < 1e-9)
        })?;
        self.visited_tunnels.push((t.x, t.y));
        let cell = planner.view.spec.cell_of(t.x, t.y)?;
        let path = planner.path_to(cell)?;
        let segments = planner.segments((pose.x, pose.y), &path, self.p.segment_max);
        self.tunnel_cell = Some(cell);
        Some(Phase::move_to(cell, segments, true))
    }

    /// The path to the frontier nearest (by path length, within `tunnel_reach`) to the tunnel
    /// looked at last, if any.
    pub(super) fn path_near_tunnel(&self, planner: &Planner<'_>) -> Option<Vec<(u32, u32)>> {
        let reach =
            (self.p.tunnel_reach / planner.view.spec.resolution * STRAIGHT as f64).ceil() as u32;
        let goal = planner.frontier_near(self.tunnel_cell?, reach, &self.failed_goals)?;
        planner.path_to(goal)
    }

    /// Nothing left to map for this body. A robot parked in front of a tunnel would block the
    /// smaller robot sent to it, so it first moves clear of every queued tunnel (once); in a
    /// team it then listens a while for a tunnel report before it finishes.
    pub(super) fn nothing_left(&mut self, agent: &MappingAgent) -> ProgramStatus {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::programs::spacefill::planner::tests::{open_map, set_occupied};
    use mdl_core::GlobalMap;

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
}
