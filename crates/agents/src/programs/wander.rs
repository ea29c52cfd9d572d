//! Wander and attracted wander (UROSYS algorithms 1 and 2, §5.1.2): test programs that drive about
//! collecting sensor data. Wander turns a uniformly random way when it bumps or sees something
//! close ahead; attracted wander turns towards the direction whose sonar cone leads into the most
//! unknown cells of its own local map.

use serde::{Deserialize, Serialize};

use mdl_sim::rng::{Stream, StreamRng};

use super::{Program, ProgramStatus, StepFuture};
use crate::agent::MappingAgent;
use crate::robot::Robot;
use mdl_core::math;

/// Parameters of wander and attracted wander (`[program.wander]`), world units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WanderParams {
    /// Length of one move.
    pub step: f64,
    /// Turn instead of moving when the front sonar shows something this close ahead.
    pub clearance: f64,
}

impl Default for WanderParams {
    fn default() -> Self {
        WanderParams {
            step: 4.0,
            clearance: 3.0,
        }
    }
}

/// Wander or attracted wander. Each iteration fires the sonar ring and, unless the front sonar
/// shows something within [`WanderParams::clearance`], moves one step. Blocked or bumped, it
/// turns: wander a uniformly random angle in [−π, π), attracted wander towards the open sonar
/// direction whose line leads into the most unknown cells of its raw local map within 30 units
/// (or about, when none is open). Neither ever finishes by itself.
pub struct Wander {
    p: WanderParams,
    attracted: bool,
    /// The program's own stream: its choices never disturb the world's noise.
    rng: StreamRng,
}

impl Wander {
    /// Wander with parameters `p` (attracted wander when `attracted`); its random turns come from
    /// its own stream of the mission seed `seed` for robot `robot`.
    pub fn new(p: WanderParams, attracted: bool, seed: u64, robot: u32) -> Self {
        Wander {
            p,
            attracted,
            rng: StreamRng::new(seed, robot, Stream::Program),
        }
    }

    /// Unknown cells of the agent's own map along direction `a` (world radians) up to `reach`.
    fn unknown_along(agent: &MappingAgent, a: f64, reach: f64) -> usize {
        let map = agent.raw_map();
        let spec = *map.spec();
        let here = agent.pose();
        let (s, c) = math::sin_cos(a);
        let steps = (reach / spec.resolution).ceil() as usize;
        (1..=steps)
            .filter_map(|k| {
                let t = k as f64 * spec.resolution;
                spec.cell_of(here.x + t * c, here.y + t * s)
            })
            .filter(|&(ix, iy)| map.known()[spec.index(ix, iy)] == 0)
            .count()
    }
}

impl Program for Wander {
    fn name(&self) -> &'static str {
        if self.attracted {
            "attracted_wander"
        } else {
            "wander"
        }
    }

    fn step<'a>(&'a mut self, robot: &'a Robot) -> StepFuture<'a> {
        Box::pin(self.iterate(robot))
    }
}

impl Wander {
    async fn iterate(&mut self, robot: &Robot) -> ProgramStatus {
        let ranges = robot.sonar().await;
        let blocked = ranges
            .first()
            .copied()
            .flatten()
            .is_some_and(|r| r < self.p.clearance);
        let bumped = !blocked && robot.move_by(self.p.step).await.1;
        if blocked || bumped {
            let turn = if self.attracted {
                // Towards the open cone with the most unknown space behind it.
                let n = ranges.len().max(1);
                let agent = robot.agent();
                let heading = agent.pose().heading;
                let best = (1..n)
                    .filter(|&k| ranges[k].is_none_or(|r| r > self.p.clearance))
                    .max_by_key(|&k| {
                        let a = heading + std::f64::consts::TAU * k as f64 / n as f64;
                        (Self::unknown_along(&agent, a, 30.0), std::cmp::Reverse(k))
                    });
                best.map_or(std::f64::consts::PI, |k| {
                    std::f64::consts::TAU * k as f64 / n as f64
                })
            } else {
                std::f64::consts::PI * (2.0 * self.rng.next_f64() - 1.0)
            };
            robot.rotate_by(turn).await;
        }
        ProgramStatus::Running
    }
}
