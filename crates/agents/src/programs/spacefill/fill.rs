//! The space-fill proper (Table 6): the boustrophedon sweep, and at a dead end FindRegion (a
//! path to the nearest frontier) and MoveTo (driving it segment by segment).

use mdl_core::grid::MapView;
use mdl_core::math;

use super::planner::Planner;
use super::{planning_map, wrap, Phase, SpaceFill};
use crate::agent::MappingAgent;
use crate::programs::ProgramStatus;
use crate::robot::Robot;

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

impl SpaceFill {
    /// One space-fill iteration (Table 6, lines 2–49).
    pub(super) async fn fill_step(&mut self, robot: &Robot) -> ProgramStatus {
        let radius = robot.agent().spec().configs[0].radius;
        let answer = self.registry_point(robot).await;
        if self.p.deploy_while_filling
            && robot.agent().waypoints_left() > 0
            && answer.is_some_and(|a| a.range >= self.p.deploy_spacing)
        {
            robot.deploy_waypoint().await;
        }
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

    /// FindRegion: plans a path to the nearest reachable frontier cell, first near a tunnel this
    /// robot fits through, and starts MoveTo; with none left the map is complete (after waiting
    /// for tunnels, in a team).
    pub(super) fn find_region(&mut self, robot: &Robot) -> ProgramStatus {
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
        if let Some(visit) = self.visit_tunnel(agent, &planner) {
            self.phase = visit;
            return ProgramStatus::Running;
        }
        let planned = self
            .path_near_tunnel(&planner)
            .or_else(|| planner.nearest_frontier(&self.failed_goals))
            .map(|path| {
                let segments = planner.segments((pose.x, pose.y), &path, self.p.segment_max);
                let goal = *path.last().expect("a path has its goal");
                Phase::move_to(goal, segments, false)
            });
        match planned {
            Some(move_to) => {
                self.phase = move_to;
                ProgramStatus::Running
            }
            None => {
                self.tunnel_cell = None;
                self.nothing_left(agent)
            }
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
    pub(super) async fn move_to_step(&mut self, robot: &Robot) -> ProgramStatus {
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
