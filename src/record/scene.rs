//! A robot drawn for Foxglove's 3D panel: `/robot<i>/scene` (its body, true and believed, the paths
//! it has driven, the fixes it has applied and the waypoints that have answered it, each message
//! the whole picture at its instant, so a player that jumps to a time needs only the last message
//! before it) and `/robot<i>/sonar` (the cones of each sonar ring scan, from the robot's true pose,
//! so the echoes meet the walls of `/truth`). Laser rays, bumps and other readings are not drawn.

use mdl_agents::recording::{log_time_ns_of_micros, RobotTopic};
use mdl_agents::{PathSample, RobotResult};
use mdl_core::{math, ActionReaction, RobotSpec};
use mdl_sim::clock::micros;
use serde_json::Value;

use super::foxglove::{point, pose, scene_update, Entity, LineType};

/// The most points a drawn path keeps: a longer one is thinned evenly (first and last kept), so a
/// message's size does not grow with the mission.
pub(super) const MAX_PATH_POINTS: usize = 256;
/// Straight pieces of each sonar cone's arc.
const ARC_STEPS: usize = 4;

const TRUE: [f64; 4] = [0.12, 0.47, 0.71, 1.0];
const BELIEVED: [f64; 4] = [1.0, 0.5, 0.05, 0.6];
const DEAD: [f64; 4] = [0.5, 0.5, 0.5, 1.0];
const FIX: [f64; 4] = [0.17, 0.63, 0.17, 1.0];
const WAYPOINT: [f64; 4] = [0.58, 0.4, 0.74, 1.0];
const ECHO: [f64; 4] = [0.84, 0.15, 0.16, 0.9];
const NO_ECHO: [f64; 4] = [0.6, 0.6, 0.6, 0.5];

/// One message to write: log time (nanoseconds from the Unix epoch) and body.
pub(super) type Timed = (u64, Value);

/// What robot `i` shows at instants of its mission: its path samples, and its fixes and waypoint
/// answers with the instants (microseconds) they came at.
struct Track<'a> {
    i: usize,
    spec: &'a RobotSpec,
    path: &'a [PathSample],
    /// Each fixed position with its instant.
    fixes: Vec<(u64, f64, f64)>,
    /// Each waypoint's first answer: instant, id, locked position.
    waypoints: Vec<(u64, u32, f64, f64)>,
}

impl Track<'_> {
    /// The path samples up to `us` (microseconds).
    fn samples_until(&self, us: u64) -> &[PathSample] {
        &self.path[..self.path.partition_point(|p| micros(p.time) <= us)]
    }

    /// Body radius in configuration `config` (the first configuration's when it has no such).
    fn radius(&self, config: usize) -> f64 {
        let c = self.spec.configs.get(config).or(self.spec.configs.first());
        c.map_or(1.0, |c| c.radius)
    }

    /// The whole picture at `us`: body, paths, fixes, waypoints.
    fn scene_at(&self, us: u64) -> Option<Value> {
        let samples = self.samples_until(us);
        let last = samples.last()?;
        let (t, b) = (last.true_pose, last.believed);
        let r = self.radius(t.config.0 as usize);
        let log_time = log_time_ns_of_micros(us);
        let mut body = Entity::default();
        let true_colour = if t.alive { TRUE } else { DEAD };
        body.cylinders = vec![
            Entity::disc(pose(t.x, t.y, 0.1 * r, t.heading), r, 0.2 * r, true_colour),
            Entity::disc(pose(b.x, b.y, 0.05 * r, b.heading), r, 0.1 * r, BELIEVED),
        ];
        body.arrows = vec![
            Entity::arrow(pose(t.x, t.y, 0.25 * r, t.heading), 1.5 * r, true_colour),
            Entity::arrow(pose(b.x, b.y, 0.2 * r, b.heading), 1.5 * r, BELIEVED),
        ];
        body.texts = vec![Entity::text(
            t.x,
            t.y,
            format!("robot{}", self.i),
            14.0,
            true_colour,
        )];
        let mut paths = Entity::default();
        let origin = pose(0.0, 0.0, 0.0, 0.0);
        let true_path = path_points(samples.iter().map(|p| (p.true_pose.x, p.true_pose.y)));
        let believed = path_points(samples.iter().map(|p| (p.believed.x, p.believed.y)));
        paths.lines = vec![
            Entity::line(LineType::Strip, origin.clone(), 0.15 * r, true_path, TRUE),
            Entity::line(LineType::Strip, origin, 0.1 * r, believed, BELIEVED),
        ];
        let mut fixes = Entity::default();
        fixes.spheres = (self.fixes.iter().take_while(|f| f.0 <= us))
            .map(|&(_, x, y)| Entity::marker(x, y, 0.6 * r, FIX))
            .collect();
        let mut waypoints = Entity::default();
        for &(_, id, x, y) in self.waypoints.iter().filter(|w| w.0 <= us) {
            waypoints.cubes.push(Entity::marker(x, y, r, WAYPOINT));
            waypoints
                .texts
                .push(Entity::text(x, y, format!("w{id}"), 12.0, WAYPOINT));
        }
        let id = |part: &str| format!("robot{}/{part}", self.i);
        Some(scene_update(vec![
            body.into_json(log_time, &id("body")),
            paths.into_json(log_time, &id("paths")),
            fixes.into_json(log_time, &id("fixes")),
            waypoints.into_json(log_time, &id("waypoints")),
        ]))
    }
}

/// A path's points, repeats in a row (turns on the spot) dropped and thinned evenly to at most
/// [`MAX_PATH_POINTS`].
fn path_points(xy: impl Iterator<Item = (f64, f64)>) -> Vec<Value> {
    let mut all: Vec<(f64, f64)> = Vec::new();
    for p in xy {
        if all.last() != Some(&p) {
            all.push(p);
        }
    }
    let n = all.len();
    let keep = n.min(MAX_PATH_POINTS);
    (0..keep)
        .map(|j| {
            if keep < 2 {
                j
            } else {
                j * (n - 1) / (keep - 1)
            }
        })
        .map(|k| point(all[k].0, all[k].1))
        .collect()
}

/// Robot `i`'s `/robot<i>/scene` messages: one at every instant its pose changed, a fix was
/// applied or a waypoint answered.
pub(super) fn scene(i: usize, x: &RobotResult) -> Vec<Timed> {
    let log = &x.log;
    let at = |k: usize| log.get(k).map(|m| micros(m.time.0));
    let fixes = (log.applied_fixes().iter())
        .filter_map(|f| Some((at(f.point.at)?, f.point.fixed.x, f.point.fixed.y)))
        .collect();
    let mut waypoints: Vec<(u64, u32, f64, f64)> = Vec::new();
    for m in log.statements() {
        if let Some(ActionReaction::WaypointFix { answer: Some(a) }) = &m.action_reaction {
            if !waypoints.iter().any(|w| w.1 == a.waypoint) {
                waypoints.push((micros(m.time.0), a.waypoint, a.locked_x, a.locked_y));
            }
        }
    }
    let track = Track {
        i,
        spec: &x.spec,
        path: &x.path,
        fixes,
        waypoints,
    };
    let mut instants: Vec<u64> = (x.path.iter().map(|p| micros(p.time)))
        .chain(track.fixes.iter().map(|f| f.0))
        .chain(track.waypoints.iter().map(|w| w.0))
        .collect();
    instants.sort_unstable();
    instants.dedup();
    instants
        .into_iter()
        .filter_map(|us| Some((log_time_ns_of_micros(us), track.scene_at(us)?)))
        .collect()
}

/// Robot `i`'s `/robot<i>/sonar` messages: at each sonar ring scan, its cones (out to the echo,
/// or to the transducer's range where there was none) from where the robot truly was.
pub(super) fn sonar(i: usize, x: &RobotResult) -> Vec<Timed> {
    let mut out = Vec::new();
    for m in x.log.statements() {
        let Some(ActionReaction::SonarRing { ranges }) = &m.action_reaction else {
            continue;
        };
        let us = micros(m.time.0);
        let k = x.path.partition_point(|p| micros(p.time) <= us);
        let Some(t) = k.checked_sub(1).map(|k| x.path[k].true_pose) else {
            continue;
        };
        let config = m.position.config.map_or(0, |c| c.0 as usize);
        let Some(c) = x.spec.configs.get(config) else {
            continue;
        };
        let (mut echo, mut none) = (Vec::new(), Vec::new());
        for (mount, range) in c.sonars.iter().zip(ranges) {
            let hit = range.filter(|&r| r > 0.0 && r <= mount.max_range);
            let points = if hit.is_some() { &mut echo } else { &mut none };
            let apex = (mount.offset_x, mount.offset_y);
            let r = hit.unwrap_or(mount.max_range);
            let half = mount.beam_width / 2.0;
            let arc: Vec<(f64, f64)> = (0..=ARC_STEPS)
                .map(|j| {
                    let a = mount.heading - half + mount.beam_width * j as f64 / ARC_STEPS as f64;
                    let (s, co) = math::sin_cos(a);
                    (apex.0 + r * co, apex.1 + r * s)
                })
                .collect();
            let outline = std::iter::once(apex)
                .chain(arc)
                .chain(std::iter::once(apex));
            let outline: Vec<(f64, f64)> = outline.collect();
            for w in outline.windows(2) {
                points.extend([point(w[0].0, w[0].1), point(w[1].0, w[1].1)]);
            }
        }
        let at = pose(t.x, t.y, 0.02, t.heading);
        let thickness = 0.05 * c.radius;
        let mut cones = Entity::default();
        for (points, colour) in [(echo, ECHO), (none, NO_ECHO)] {
            if !points.is_empty() {
                let line = Entity::line(LineType::List, at.clone(), thickness, points, colour);
                cones.lines.push(line);
            }
        }
        let log_time = log_time_ns_of_micros(us);
        let id = format!("robot{i}/{}", RobotTopic::Sonar.suffix());
        out.push((log_time, scene_update(vec![cones.into_json(log_time, &id)])));
    }
    out
}
