//! Deployment (§5.2.2): fanning out along the start heading and dropping waypoints before
//! visibility to the last one is lost.

use super::{wrap, Phase, SpaceFill};
use crate::robot::Robot;

impl SpaceFill {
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
    pub(super) async fn deploy_step(&mut self, robot: &Robot) {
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
}
