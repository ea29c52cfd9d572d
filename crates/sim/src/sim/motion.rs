//! Moves under way and the clock that carries them: starting a move, resolving it at once by one
//! shape cast or sub-stepping it, and setting the time, which slides every moving body to where it
//! is then. Apart from the commands because only this changes the world between the instants at
//! which commands complete (the `Motion` record sits with the robot state it is part of).

use super::{Activity, Motion, Sim, Work, SKIN};
use crate::clock::{seconds, MICROS_PER_SECOND};
use crate::io::Reading;
use crate::noise::moved_distance;
use mdl_core::math;

impl Motion {
    /// How far the body should be along by `t` if nothing stops it.
    fn planned(&self, t: u64) -> f64 {
        if t >= self.end {
            return self.target;
        }
        // f < 1 here, so this never passes the target.
        let f = (t - self.start) as f64 / (self.end - self.start) as f64;
        self.target * f
    }

    pub(super) fn reading(&self) -> Reading {
        // The wheels turn the commanded distance unless the body is stopped; then they stop in
        // proportion to how far the body got.
        let reported = if self.bumped && self.target > 0.0 {
            self.commanded * (self.moved / self.target)
        } else {
            self.commanded
        };
        Reading::Moved {
            commanded: self.commanded,
            reported,
            bumped: self.bumped,
            traction: self.sensed_traction,
        }
    }
}

/// Distance from `p` to the segment from `a` along `dir` (a unit vector) for `len`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), dir: (f64, f64), len: f64) -> f64 {
    let (px, py) = (p.0 - a.0, p.1 - a.1);
    let along = (px * dir.0 + py * dir.1).clamp(0.0, len);
    math::hypot(px - along * dir.0, py - along * dir.1)
}

impl Sim {
    pub(super) fn start_move(&mut self, i: usize, distance: f64, end: u64) -> Motion {
        let traction = {
            let r = &self.robots[i];
            self.config.world.traction_at(r.x, r.y)
        };
        let radius = self.radius(i);
        let sensor = self.config.robots[i]
            .spec
            .config(Some(self.robots[i].config))
            .and_then(|c| c.traction);
        let r = &mut self.robots[i];
        let loss = r
            .errors
            .movement_loss(&mut r.streams.movement, distance.abs(), traction);
        // Drawn from a stream of its own, so a sensor changes no other draw.
        let sensed_traction = sensor.map(|s| {
            let u = r.streams.traction.next_f64();
            traction * (1.0 + s.noise * (2.0 * u - 1.0))
        });
        let target = moved_distance(distance, loss).abs();
        let sign = if distance < 0.0 { -1.0 } else { 1.0 };
        let (sin, cos) = math::sin_cos(r.heading);
        let dir = (sign * cos, sign * sin);
        let from = (r.x, r.y);
        let mut motion = Motion {
            commanded: distance,
            target,
            from,
            dir,
            radius,
            start: self.now,
            end,
            moved: 0.0,
            resolved: None,
            bumped: false,
            sensed_traction,
        };
        if self.alone_on(i, &motion) {
            let hit = if target > 0.0 {
                self.physics.cast_disc(i, from, radius, dir, target, SKIN)
            } else {
                None
            };
            motion.resolved = Some(match hit {
                Some(t) => (t.clamp(0.0, target), true),
                None => (target, false),
            });
        }
        motion
    }

    /// Whether nothing that moves can touch the disc anywhere along `m`'s path before it ends:
    /// no moving obstacles, and every other live robot farther from the path than the two radii
    /// (its largest) plus the distance it could drive at its speed in the time.
    fn alone_on(&self, i: usize, m: &Motion) -> bool {
        if !self.config.world.moving.is_empty() {
            return false;
        }
        let secs = seconds(m.end - m.start);
        self.robots.iter().enumerate().all(|(j, r)| {
            if j == i || !r.alive {
                return true;
            }
            let reach =
                m.radius + self.reach_radius[j] + self.config.robots[j].speed * secs + 4.0 * SKIN;
            distance_to_segment((r.x, r.y), m.from, m.dir, m.target) > reach
        })
    }

    /// Moves the clock on to the first instant at which some robot's command completes, or to
    /// `limit` if that comes first (never back: a `limit` before now changes nothing). Moves in
    /// progress advance on the way; returns the new time, microseconds.
    pub fn advance(&mut self, limit: u64) -> u64 {
        while self.now < limit {
            let mut next = limit;
            let mut stepped = false;
            for a in self.activities.iter().flatten() {
                next = next.min(a.until);
                stepped |= matches!(&a.work, Work::Move(m) if m.resolved.is_none());
            }
            if stepped {
                next = next.min((self.now / self.substep + 1).saturating_mul(self.substep));
            }
            self.set_time(next);
            if self.activities.iter().flatten().any(|a| a.until <= next) {
                break;
            }
        }
        self.now
    }

    /// Sets the clock to `t` and everything that moves to where it is then: the moving obstacles,
    /// every resolved move, then every sub-stepped move in robot order.
    fn set_time(&mut self, t: u64) {
        // The broad phase is refitted once per simulated second, when the clock enters a new
        // one: often enough that its boxes stay tight as robots roam, rarely enough to cost
        // nothing beside the casts it saves (see `Physics::maintain`).
        if t / MICROS_PER_SECOND != self.now / MICROS_PER_SECOND {
            self.physics.maintain();
        }
        self.now = t;
        let secs = seconds(t);
        for (k, m) in self.config.world.moving.iter().enumerate() {
            let (x, y, rot) = m.pose_at(secs);
            self.physics.set_moving_pose(k, x, y, rot);
        }
        for pass in [true, false] {
            for i in 0..self.robots.len() {
                let Some(Activity {
                    until,
                    work: Work::Move(m),
                }) = &mut self.activities[i]
                else {
                    continue;
                };
                if m.resolved.is_some() != pass {
                    continue;
                }
                let r = &mut self.robots[i];
                match m.resolved {
                    Some((stop, bumps)) => {
                        m.moved = m.planned(t).min(stop);
                        if t >= *until {
                            m.moved = stop;
                            m.bumped = bumps;
                        }
                    }
                    None => {
                        let want = m.planned(t) - m.moved;
                        if want <= 0.0 {
                            continue;
                        }
                        match self
                            .physics
                            .cast_disc(i, (r.x, r.y), m.radius, m.dir, want, SKIN)
                        {
                            Some(hit) => {
                                m.moved += hit.clamp(0.0, want);
                                m.bumped = true;
                                *until = t;
                            }
                            None => m.moved += want,
                        }
                    }
                }
                r.x = m.from.0 + m.moved * m.dir.0;
                r.y = m.from.1 + m.moved * m.dir.1;
                self.physics.set_robot_position(i, r.x, r.y);
            }
        }
        if self.unlocked_waypoints > 0 {
            self.lock_waypoints();
        }
    }
}
