//! Object trace (Table 5, §5.2.1): find the object, get parallel to it (Eq. 42, Fig. 34), follow its
//! contour counter-clockwise at a set distance through concave and convex corners, and stop back
//! at the start after one loop, correcting at the registry points on the way.
//!
//! Counter-clockwise round an object keeps it on the robot's left, so the controller reads the left
//! (90°), front-left (45°) and front (0°) sonars of the ring. Each iteration scans, looks for a
//! registry point, then either turns away from an object ahead (concave corner), turns towards the
//! object it lost (convex corner), or steers parallel to the edge the left and front-left echoes
//! lie on while holding the stand-off distance, and moves one step. A step that bumps is followed
//! by a back-off and a turn away (below).
//!
//! # Where this departs from Table 5, and why
//!
//! - **Corners turn [`TraceParams::max_turn_deg`] (35°) per iteration, not 90°, and a concave
//!   corner does not back off.** Table 5 backs off, turns −90° and moves at a concave corner (lines
//!   46–57), and moves, turns +90° and moves towards the object at a convex one (lines 66–75). Here
//!   a concave corner (an echo ahead nearer than stand-off + step) turns −35° in place, and a convex
//!   one (left and front-left echoes both beyond three stand-offs) steps and turns +35°; the next
//!   iteration scans again and turns again if the corner needs it, so the turns add up to what the
//!   corner takes: 90° at the rectangle, 150° round the triangle's 30° tip, a few degrees at a time
//!   on the ellipse and the potato. A single 90° turn fits only right angles, and it swings the
//!   45°-spaced, 30°-wide beams off the edge that Eq. 42 needs both the left and front-left echoes
//!   of. No back-off is needed at a corner seen coming: the robot turns while the echo ahead is still
//!   a step beyond its stand-off.
//! - **A bump backs off and turns away.** Table 5 reads the contact sensor every iteration (lines
//!   25–27) but does not say what to do when it fires; here the contact is the bump that ends a
//!   move (the agent records it then). A bump means the contour came across the path nearer than
//!   the sonars showed (a tip between the beams, or between the rays of one beam), and the program
//!   answers with Table 5's own concave-corner response: it backs off one stand-off, turns clockwise
//!   one `max_turn_deg`, and re-approaches turning only away from the object (never towards it)
//!   until it has driven two clear steps. Without that, a robot pressed against a tip bumped on
//!   every iteration, in place, until the time limit. Bumps in a row escalate (the robot has not
//!   yet got clear): each backs off half a stand-off further, to two stand-offs, and turns one more
//!   `max_turn_deg`, to a right angle, so the robot cannot bump twice in the same place and, boxed
//!   in, tries every way in turn. A bump on the approach backs off before following begins. The
//!   back-off only acts on a bump, so a trace that never bumps (the experiment-one missions on the
//!   paper's four objects, whose results the tests pin) is the same command for command as before.
//! - **The loop closes by the origin waypoint or the navigation pose, and without a waypoint by
//!   §4.9's return-to-start reasoning** (`geometric_fix`); Table 5 leaves "Loop Complete"
//!   undefined.

use serde::{Deserialize, Serialize};

use mdl_core::log::FixedPose;

use super::{Program, ProgramStatus, StepFuture};
use crate::agent::Pose;
use crate::robot::Robot;
use mdl_core::math;

/// Parameters of the trace, world units and degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraceParams {
    /// Gap to keep between the body and the object.
    pub standoff: f64,
    /// Length of one step along the contour.
    pub step: f64,
    /// A waypoint this close (by its measured range) is used as a registry point.
    pub fix_range: f64,
    /// Distance to travel before the start may count as reached again.
    pub min_loop: f64,
    /// How close to the start (by the navigation pose) ends the loop.
    pub close_radius: f64,
    /// The origin waypoint answering from within this much of its range at the loop start also
    /// ends the loop: a physical sign of being back, immune to drift.
    pub close_waypoint_margin: f64,
    /// Steering gain on the stand-off error, degrees per world unit.
    pub gain_deg: f64,
    /// Largest single steering turn, degrees.
    pub max_turn_deg: f64,
    /// Heading, degrees, in which the robot looks for the object at the start.
    pub approach_heading_deg: f64,
}

impl Default for TraceParams {
    fn default() -> Self {
        TraceParams {
            standoff: 4.0,
            step: 4.0,
            fix_range: 15.0,
            min_loop: 60.0,
            close_radius: 6.0,
            close_waypoint_margin: 4.0,
            gain_deg: 8.0,
            max_turn_deg: 35.0,
            approach_heading_deg: 90.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Start,
    Approach,
    Follow,
    Return,
    Done,
}

/// Index of the sonar nearest to `deg` degrees off the robot's heading, in a ring of `n`.
fn sonar_at(n: usize, deg: f64) -> usize {
    ((deg / 360.0 * n as f64).round() as isize).rem_euclid(n as isize) as usize
}

/// Object trace (Table 5): one robot follows one object's contour once round, counter-clockwise,
/// and stops back at its start.
pub struct Trace {
    p: TraceParams,
    phase: Phase,
    /// Where the robot started (the origin it returns to).
    start: Option<Pose>,
    /// Where it began following the contour: the loop closes here.
    loop_start: Option<Pose>,
    travelled: f64,
    last_fix_waypoint: Option<u32>,
    /// The waypoint of the first fix, at the start.
    origin_waypoint: Option<u32>,
    /// Its measured range where following began.
    origin_range_at_loop_start: Option<f64>,
    /// Bumps since the robot last drove [`CLEAR_RUN`] steps' worth along the contour without one:
    /// how hard the next recovery backs off and turns away.
    bumps_in_row: u32,
    /// Distance driven ahead, by the encoders, since the last bump.
    since_bump: f64,
}

/// A recovery backs off one stand-off, half a stand-off more for each further bump in a row, up to
/// this many stand-offs. One stand-off, not less: a move can fall short by a fixed start-up slip
/// (§5.1.2, up to 2 units under the paper's full error set), and a back-off it swallowed would leave
/// the robot where it bumped.
const MAX_BACKOFF: f64 = 2.0;
/// Steps' worth of bump-free driving after which a bump counts as the first in a row again.
const CLEAR_RUN: f64 = 2.0;

impl Trace {
    /// A trace with parameters `p`, not yet started: its first iteration takes the origin's
    /// registry point and turns to [`TraceParams::approach_heading_deg`], along which it then
    /// looks for the object.
    pub fn new(p: TraceParams) -> Self {
        Trace {
            p,
            phase: Phase::Start,
            start: None,
            loop_start: None,
            travelled: 0.0,
            last_fix_waypoint: None,
            origin_waypoint: None,
            origin_range_at_loop_start: None,
            bumps_in_row: 0,
            since_bump: 0.0,
        }
    }

    /// Queries for a waypoint. A close one not used last is a registry point (Table 5, lines
    /// 15–19); with `force` any close one is. Returns the answer's waypoint and whether a fix was
    /// applied.
    async fn registry_point(&mut self, robot: &Robot, force: bool) -> Option<(u32, f64, bool)> {
        let (at, answer) = robot.query_waypoint().await?;
        let new = self.last_fix_waypoint != Some(answer.waypoint);
        let mut fixed = false;
        if answer.range <= self.p.fix_range && (new || force) {
            let mut agent = robot.agent_mut();
            let pose = agent.position_from(&answer);
            if agent.apply_fix(at, pose).is_ok() {
                self.last_fix_waypoint = Some(answer.waypoint);
                fixed = true;
            }
        }
        Some((answer.waypoint, answer.range, fixed))
    }

    /// Uses the answer as a registry point whatever its range (the loop has closed beside it).
    fn fix_now(&mut self, robot: &Robot) {
        let mut agent = robot.agent_mut();
        let Some((at, Some(answer))) =
            agent
                .log()
                .statements()
                .iter()
                .enumerate()
                .next_back()
                .map(|(i, m)| match &m.action_reaction {
                    Some(mdl_core::ActionReaction::WaypointFix { answer }) => (i, *answer),
                    _ => (i, None),
                })
        else {
            return;
        };
        let pose = agent.position_from(&answer);
        if agent.apply_fix(at, pose).is_ok() {
            self.last_fix_waypoint = Some(answer.waypoint);
        }
    }

    /// §4.9's return-to-start reasoning, for when no waypoint answers: facing the object along the
    /// approach heading at the stand-off, the robot is as far along that heading as it was at the
    /// start (the object's edge has not moved). That fixes the position along the approach axis;
    /// across it nothing is known, so the perceived coordinate is kept.
    async fn geometric_fix(&mut self, robot: &Robot, start: Pose, front: usize) {
        let heading = self.p.approach_heading_deg.to_radians();
        let turn = heading - robot.pose().heading;
        let turn =
            (turn + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        robot.rotate_by(turn).await;
        let Some(r) = robot.sonar().await.get(front).copied().flatten() else {
            return;
        };
        robot.move_by(r - self.p.standoff).await;
        // A scan here gives the fix a statement recorded at this pose.
        robot.sonar().await;
        let mut agent = robot.agent_mut();
        let here = agent.pose();
        let u = (math::cos(heading), math::sin(heading));
        let along = (start.x - here.x) * u.0 + (start.y - here.y) * u.1;
        let at = agent.log().len() - 1;
        let _ = agent.apply_fix(
            at,
            FixedPose {
                x: here.x + along * u.0,
                y: here.y + along * u.1,
                rotation: None,
            },
        );
    }

    /// Turns the object to the left side and starts following from here.
    async fn begin_following(&mut self, robot: &Robot) {
        robot.rotate_by(-std::f64::consts::FRAC_PI_2).await;
        self.loop_start = Some(robot.pose());
        self.origin_range_at_loop_start = robot
            .query_waypoint()
            .await
            .filter(|(_, a)| Some(a.waypoint) == self.origin_waypoint)
            .map(|(_, a)| a.range);
        self.travelled = 0.0;
        self.phase = Phase::Follow;
    }

    async fn step_ahead(&mut self, robot: &Robot, d: f64) -> bool {
        let (reported, bumped) = robot.move_by(d).await;
        self.travelled += reported.abs();
        if bumped {
            self.since_bump = 0.0;
        } else {
            self.since_bump += reported.abs();
            if self.since_bump >= CLEAR_RUN * self.p.step {
                self.bumps_in_row = 0;
            }
        }
        bumped
    }

    /// Reverses straight back, the further the more bumps in a row ([`MAX_BACKOFF`]). A back-off
    /// that bumps (something behind) still leaves the turn that follows it to find another way.
    async fn back_off(&mut self, robot: &Robot) {
        let extra = 0.5 * f64::from(self.bumps_in_row.saturating_sub(1));
        robot
            .move_by(-self.p.standoff * (1.0 + extra).min(MAX_BACKOFF))
            .await;
    }

    /// After a bump while following: back off and turn away from the object, so the next step
    /// meets the contour somewhere else (Table 5's concave-corner response, lines 46–57, which is
    /// what a bump means: the contour turned across the path closer than the sonars showed). Each
    /// bump in a row (without [`CLEAR_RUN`] steps of clear driving between) backs off half a
    /// stand-off further (see [`MAX_BACKOFF`]), and turns one more
    /// [`TraceParams::max_turn_deg`], up to a right angle: at a sharp tip the beams slip past, a
    /// glancing turn can bring the robot back onto the same tip, and a wider one clears it. The
    /// back-off is not counted as travel along the loop.
    async fn recover_from_bump(&mut self, robot: &Robot) {
        self.bumps_in_row = self.bumps_in_row.saturating_add(1);
        self.back_off(robot).await;
        let turn = (self.p.max_turn_deg * f64::from(self.bumps_in_row))
            .min(90.0)
            .to_radians();
        robot.rotate_by(-turn).await;
    }
}

impl Program for Trace {
    fn name(&self) -> &'static str {
        "trace"
    }

    fn step<'a>(&'a mut self, robot: &'a Robot) -> StepFuture<'a> {
        Box::pin(self.iterate(robot))
    }
}

impl Trace {
    async fn iterate(&mut self, robot: &Robot) -> ProgramStatus {
        let n = robot
            .agent()
            .spec()
            .configs
            .first()
            .map_or(0, |c| c.sonars.len());
        if n == 0 {
            // Nothing to trace with.
            self.phase = Phase::Done;
            return ProgramStatus::Done;
        }
        let sonars = [sonar_at(n, 0.0), sonar_at(n, 45.0), sonar_at(n, 90.0)];
        match self.phase {
            Phase::Start => self.start_step(robot).await,
            Phase::Approach => self.approach_step(robot, sonars[0]).await,
            Phase::Follow => self.follow_step(robot, sonars).await,
            Phase::Return => self.return_step(robot, sonars[0]).await,
            Phase::Done => {}
        }
        if self.phase == Phase::Done {
            ProgramStatus::Done
        } else {
            ProgramStatus::Running
        }
    }

    /// Find Registry Point, Remember Origin (Table 5, lines 3–7), then face the approach heading.
    async fn start_step(&mut self, robot: &Robot) {
        self.origin_waypoint = self.registry_point(robot, true).await.map(|(w, _, _)| w);
        self.start = Some(robot.pose());
        let turn = self.p.approach_heading_deg.to_radians() - robot.pose().heading;
        if turn.abs() > 1e-9 {
            robot.rotate_by(turn).await;
        }
        self.phase = Phase::Approach;
    }

    /// Drive towards the object until it is within the standoff, then start following it.
    async fn approach_step(&mut self, robot: &Robot, front: usize) {
        let d = self.p.standoff;
        let ranges = robot.sonar().await;
        match ranges.get(front).copied().flatten() {
            Some(r) if r <= d + 0.5 => {
                // Turn the object to the left side and start following.
                self.begin_following(robot).await;
            }
            Some(r) => {
                if self.step_ahead(robot, (r - d).min(3.0 * self.p.step)).await {
                    // It met the object before its front sonar showed it within the stand-off (a
                    // tip between the beams): back off before turning, so that following starts
                    // clear of it, and re-approach as after any bump.
                    self.bumps_in_row = 1;
                    self.back_off(robot).await;
                    self.begin_following(robot).await;
                }
            }
            None => {
                self.step_ahead(robot, 2.0 * self.p.step).await;
            }
        }
    }

    /// One step along the object's contour (Eq. 42), ending the loop back at the origin waypoint or
    /// near where following began. `sonars` are the front, front-left and left sonars.
    async fn follow_step(&mut self, robot: &Robot, [front, front_left, left]: [usize; 3]) {
        let radius = robot.agent().spec().configs[0].radius;
        let d = self.p.standoff;
        let ranges = robot.sonar().await;
        let seen = self.registry_point(robot, false).await;
        if let Some((w, range, fixed)) = seen {
            let close = self
                .origin_range_at_loop_start
                .is_some_and(|r0| range <= r0 + self.p.close_waypoint_margin);
            if Some(w) == self.origin_waypoint && self.travelled > self.p.min_loop && close {
                if !fixed {
                    self.fix_now(robot);
                }
                self.phase = Phase::Return;
                return;
            }
        }
        let get = |i: usize| ranges.get(i).copied().flatten();
        let (f, fl, l) = (get(front), get(front_left), get(left));
        let max_turn = self.p.max_turn_deg.to_radians();
        if f.is_some_and(|f| f < d + self.p.step) {
            // Concave corner: something ahead, turn clockwise away from it.
            robot.rotate_by(-max_turn).await;
        } else if l.is_none_or(|l| l > 3.0 * d) && fl.is_none_or(|fl| fl > 3.0 * d) {
            // Convex corner: the object fell away on the left; swing round it.
            if self.step_ahead(robot, self.p.step).await {
                self.recover_from_bump(robot).await;
            } else {
                robot.rotate_by(max_turn).await;
            }
        } else {
            // Eq. 42: the edge runs from A (left echo) to B (front-left echo).
            let mut turn = 0.0;
            if let (Some(l), Some(fl)) = (l, fl) {
                let s = std::f64::consts::FRAC_1_SQRT_2;
                let a = (0.0, radius + l);
                let b = ((radius + fl) * s, (radius + fl) * s);
                let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                if dx > 0.0 {
                    turn += math::atan2(dy, dx);
                }
            }
            let gap = l.or(fl.map(|fl| fl * std::f64::consts::FRAC_1_SQRT_2));
            if let Some(g) = gap {
                turn += (self.p.gain_deg * (g - d)).to_radians();
            }
            let mut turn = turn.clamp(-max_turn, max_turn);
            if self.bumps_in_row > 0 {
                // Re-approaching after a bump: the echoes that steered it into the contour would
                // steer it back there, so it turns only away until it has driven clear.
                turn = turn.min(0.0);
            }
            if turn.abs() > 1f64.to_radians() {
                robot.rotate_by(turn).await;
            }
            if self.step_ahead(robot, self.p.step).await {
                self.recover_from_bump(robot).await;
            }
        }
        let start = self.loop_start.expect("set when following begins");
        let here = robot.pose();
        if self.travelled > self.p.min_loop
            && math::hypot(here.x - start.x, here.y - start.y) < self.p.close_radius
        {
            self.phase = Phase::Return;
        }
    }

    /// Move To Origin, Find Registry Point, Adjust Correction Factors, Halt (lines 10–13).
    async fn return_step(&mut self, robot: &Robot, front: usize) {
        let start = self.start.expect("start is remembered first");
        let here = robot.pose();
        let (dx, dy) = (start.x - here.x, start.y - here.y);
        let dist = math::hypot(dx, dy);
        if dist > 0.5 {
            let turn = math::atan2(dy, dx) - here.heading;
            let turn = (turn + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            robot.rotate_by(turn).await;
            robot.move_by(dist).await;
        }
        if !self
            .registry_point(robot, true)
            .await
            .is_some_and(|(_, _, fixed)| fixed)
        {
            self.geometric_fix(robot, start, front).await;
        }
        self.phase = Phase::Done;
    }
}
