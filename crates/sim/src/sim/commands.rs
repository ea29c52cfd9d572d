//! Commands from start to completion: giving a robot one, serving the sensor reads and the
//! commands that act at once (waypoints, reconfiguration), and handing back what each robot
//! perceived. Apart from the state it changes, so a command reads in one place from `begin` to
//! `take_completed`; moves are started here and carried on by `motion`.

use mdl_core::RobotSpec;

use super::{Activity, RobotState, Sim, SimError, Work, SKIN};
use crate::io::{Command, Reading, Refusal, RobotId};
use crate::physics::{Hits, Physics};
use mdl_core::math;

/// Rays per sonar cone: the reading is the nearest of them (the cone's first echo).
const SONAR_RAYS: usize = 5;

impl Sim {
    /// Gives `robot` a command, starting now. A sensor reads the world at once and reports when
    /// the command completes; a move starts driving. Refused while the robot is busy.
    pub fn begin(&mut self, robot: RobotId, command: &Command) -> Result<(), SimError> {
        let i = robot.0 as usize;
        if self.activities[i].is_some() {
            return Err(SimError::Busy { robot: robot.0 });
        }
        let until = self
            .now
            .saturating_add(self.command_duration(robot, command));
        let timed = |reading: Reading| Work::Timed { reading, turn: 0.0 };
        let work = if !self.robots[i].alive {
            timed(Reading::Refused { why: Refusal::Dead })
        } else if is_sensor(command) {
            let spec = &self.config.robots[i].spec;
            let mut reading = Reading::Idle;
            sense(
                &self.physics,
                spec,
                i,
                &mut self.robots[i],
                command,
                &mut reading,
            );
            timed(reading)
        } else {
            match *command {
                Command::Move { distance } => Work::Move(self.start_move(i, distance, until)),
                Command::Rotate { angle } => {
                    let r = &mut self.robots[i];
                    let err = r.errors.rotation_error(&mut r.streams.rotation);
                    Work::Timed {
                        reading: Reading::Rotated {
                            commanded: angle,
                            reported: angle,
                        },
                        turn: angle + err,
                    }
                }
                _ => timed(self.act(i, command)),
            }
        };
        let until = match &work {
            Work::Move(m) => match m.resolved {
                // A bump ends the move when the body stops.
                Some((stop, true)) if m.target > 0.0 => {
                    let f = stop / m.target;
                    let t = (f * (m.end - m.start) as f64).ceil() as u64;
                    m.start + t.clamp(1, m.end - m.start)
                }
                _ => m.end,
            },
            Work::Timed { .. } => until,
        };
        self.activities[i] = Some(Activity { until, work });
        Ok(())
    }

    /// The robots whose commands have completed by now, in id order, with what each perceived;
    /// each is then free for its next command.
    pub fn take_completed(&mut self) -> Vec<(RobotId, Reading)> {
        let mut done = Vec::new();
        for i in 0..self.robots.len() {
            if self.activities[i]
                .as_ref()
                .is_none_or(|a| a.until > self.now)
            {
                continue;
            }
            let a = self.activities[i].take().expect("checked above");
            let reading = match a.work {
                Work::Timed { reading, turn } => {
                    self.robots[i].heading += turn;
                    reading
                }
                Work::Move(m) => m.reading(),
            };
            done.push((RobotId(i as u32), reading));
        }
        done
    }

    /// Gives every robot one command at once (`commands[i]` for robot i; `Idle` for none) and runs
    /// the clock until every one has completed. Returns the readings in robot order. For tests and
    /// benchmarks that drive robots in lock-step.
    pub fn run_together(&mut self, commands: &[Command]) -> Result<Vec<Reading>, SimError> {
        if commands.len() != self.robots.len() {
            return Err(SimError::CommandCount {
                given: commands.len(),
                robots: self.robots.len(),
            });
        }
        for (i, c) in commands.iter().enumerate() {
            self.begin(RobotId(i as u32), c)?;
        }
        let mut readings = vec![Reading::Idle; commands.len()];
        while self.activities.iter().any(Option::is_some) {
            self.advance(u64::MAX);
            for (robot, reading) in self.take_completed() {
                readings[robot.0 as usize] = reading;
            }
        }
        Ok(readings)
    }

    /// The commands that change the world at once (not moves, rotations or sensors).
    fn act(&mut self, i: usize, command: &Command) -> Reading {
        match *command {
            Command::QueryWaypoint => Reading::Waypoint {
                answer: self.query_waypoint(i),
            },
            Command::DeployWaypoint => {
                let r = &mut self.robots[i];
                if r.waypoints_left == 0 {
                    return Reading::Refused {
                        why: Refusal::NoWaypointsLeft,
                    };
                }
                r.waypoints_left -= 1;
                let at = [r.x, r.y];
                let id = self.add_waypoint(at, None, Some(RobotId(i as u32)));
                self.lock_waypoints();
                Reading::Deployed { waypoint: id }
            }
            Command::SetConfig { config } => {
                let Some(c) = self.config.robots[i].spec.config(Some(config)) else {
                    return Reading::Refused {
                        why: Refusal::NoSuchConfig,
                    };
                };
                let radius = c.radius;
                let r = &self.robots[i];
                if self
                    .physics
                    .disc_touches(r.x, r.y, radius, Hits::Everything, Some(i))
                {
                    return Reading::Refused {
                        why: Refusal::NoRoomToReconfigure,
                    };
                }
                self.physics.set_robot_radius(i, radius);
                self.robots[i].config = config;
                Reading::Configured { config }
            }
            // Moves, rotations and sensors are served by `begin`.
            _ => Reading::Idle,
        }
    }
}

fn is_sensor(c: &Command) -> bool {
    matches!(c, Command::Sonar | Command::Laser { .. } | Command::Contact)
}

/// Reads a sensor for robot `i` into `out`; leaves `out` alone for commands that are not sensor
/// reads. A sonar reading reuses the range list `out` already holds.
fn sense(
    physics: &Physics,
    spec: &RobotSpec,
    i: usize,
    r: &mut RobotState,
    command: &Command,
    out: &mut Reading,
) {
    if !is_sensor(command) {
        return;
    }
    if !r.alive {
        *out = Reading::Refused { why: Refusal::Dead };
        return;
    }
    let Some(cfg) = spec.config(Some(r.config)) else {
        *out = Reading::Refused {
            why: Refusal::NoSuchConfig,
        };
        return;
    };
    let (sin, cos) = math::sin_cos(r.heading);
    let mount_pose = |ox: f64, oy: f64, heading: f64| {
        let p = (r.x + ox * cos - oy * sin, r.y + ox * sin + oy * cos);
        (p, r.heading + heading)
    };
    *out = match *command {
        Command::Sonar => {
            let mut ranges = match std::mem::replace(out, Reading::Idle) {
                Reading::Sonar { mut ranges } => {
                    ranges.clear();
                    ranges
                }
                _ => Vec::with_capacity(cfg.sonars.len()),
            };
            // Every ray of the ring starts within the mounts' offsets of the body's centre and
            // ends within its range: one gathering of what they can hit serves them all.
            let reach = cfg
                .sonars
                .iter()
                .map(|m| math::hypot(m.offset_x, m.offset_y) + m.max_range)
                .fold(0.0, f64::max);
            let scope = physics.ray_scope((r.x, r.y), reach, Hits::Everything, Some(i));
            for m in &cfg.sonars {
                let (p, axis) = mount_pose(m.offset_x, m.offset_y, m.heading);
                let half = m.beam_width / 2.0;
                let nearest = (0..SONAR_RAYS)
                    .filter_map(|k| {
                        let a = axis - half + m.beam_width * k as f64 / (SONAR_RAYS - 1) as f64;
                        let (s, c) = math::sin_cos(a);
                        scope.cast_ray(p, (c, s), m.max_range)
                    })
                    .min_by(f64::total_cmp);
                // One draw per mount whether or not it echoes: the stream stays aligned.
                let err = r.errors.sonar_error(&mut r.streams.sonar);
                ranges.push(
                    nearest
                        .map(|d| (d + err).max(0.0))
                        .filter(|&d| d <= m.max_range),
                );
            }
            Reading::Sonar { ranges }
        }
        Command::Laser { mount } => {
            let Some(m) = cfg.lasers.get(mount as usize) else {
                *out = Reading::Refused {
                    why: Refusal::NoSuchSensor,
                };
                return;
            };
            let (p, axis) = mount_pose(m.offset_x, m.offset_y, m.heading);
            let (s, c) = math::sin_cos(axis);
            let hit = physics.cast_ray(p, (c, s), m.max_range, Hits::Everything, Some(i));
            let err = r.errors.laser_error(&mut r.streams.laser);
            Reading::Laser {
                mount,
                range: hit
                    .map(|d| (d + err).max(0.0))
                    .filter(|&d| d <= m.max_range),
            }
        }
        Command::Contact => {
            let Some(k) = cfg.contact else {
                *out = Reading::Refused {
                    why: Refusal::NoSuchSensor,
                };
                return;
            };
            let hit = physics
                .cast_disc(i, (r.x, r.y), cfg.radius, (cos, sin), k.depth, SKIN)
                .is_some();
            Reading::Contact { hit }
        }
        _ => return,
    };
}
