//! The Rapier2D scene behind the world: walls, obstacles and robot discs as colliders, queried by
//! ray and shape casts. Private to the crate: no Rapier type leaves this module.
//!
//! Nothing here is simulated dynamically. Robots are moved kinematically by the simulator (a shape
//! cast tells how far a disc can go before it touches something), so the scene is a set of
//! colliders without bodies and a BVH broad phase kept current with `set_aabb` after each change
//! and refitted once per simulated second ([`Physics::maintain`]).
//! Obstacles are closed polylines (their outline), which handles concave shapes exactly; walls are
//! boxes filling the wall band. Everything runs in f64 (`rapier2d-f64`) with Rapier's
//! `enhanced-determinism`, so the same calls give the same answers on every machine.

use mdl_core::math;
use rapier2d_f64::parry::query::{DefaultQueryDispatcher, ShapeCastOptions};
use rapier2d_f64::prelude::*;

/// Collision group of walls and obstacles.
const SCENERY: Group = Group::GROUP_1;
/// Collision group of robots.
const ROBOTS: Group = Group::GROUP_2;

/// What a cast may hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Hits {
    /// Walls and obstacles only (line of sight between waypoints).
    Scenery,
    /// Walls, obstacles and every robot but the caster.
    Everything,
}

pub(crate) struct Physics {
    params: IntegrationParameters,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    broad_phase: BroadPhaseBvh,
    robots: Vec<ColliderHandle>,
    moving: Vec<ColliderHandle>,
}

fn vec2(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

/// A closed polyline through `outline` (world coordinates, implicitly closed).
fn closed_polyline(outline: &[[f64; 2]]) -> ColliderBuilder {
    let n = outline.len() as u32;
    let vertices = outline.iter().copied().map(vec2).collect();
    let indices = (0..n).map(|i| [i, (i + 1) % n]).collect();
    ColliderBuilder::polyline(vertices, Some(indices))
}

/// The colliders a bundle of rays can hit ([`Physics::ray_scope`]). A ray cast here gives what
/// [`Physics::cast_ray`] gives, bit for bit, as long as it stays within the scope's square: the
/// same shapes, each cast the same way, the nearest hit kept, and one exactly at `max` dropped as
/// the query pipeline drops it. The broad phase only prunes; gathering once spares every ray a
/// walk down the tree of every collider.
pub(crate) struct RayScope<'a> {
    parts: Vec<(&'a Pose, &'a dyn Shape)>,
}

impl RayScope<'_> {
    /// As [`Physics::cast_ray`].
    pub(crate) fn cast_ray(&self, from: (f64, f64), dir: (f64, f64), max: f64) -> Option<f64> {
        let ray = Ray::new(Vector::new(from.0, from.1), Vector::new(dir.0, dir.1));
        let mut best = max;
        let mut hit = false;
        for (pose, shape) in &self.parts {
            if let Some(t) = shape.cast_ray(pose, &ray, best, true) {
                if t < best || !hit {
                    best = t;
                    hit = true;
                }
            }
        }
        (hit && best < max).then_some(best)
    }
}

impl Physics {
    /// `walls` are axis-aligned boxes `[x0, y0, x1, y1]`, `obstacles` closed outlines, `moving` the
    /// outlines of moving obstacles in their local frame, `robots` the discs `(x, y, radius)`.
    pub(crate) fn new(
        walls: &[[f64; 4]],
        obstacles: &[Vec<[f64; 2]>],
        moving: &[(Vec<[f64; 2]>, [f64; 3])],
        robots: &[(f64, f64, f64)],
    ) -> Self {
        let scenery = InteractionGroups::new(SCENERY, Group::ALL, InteractionTestMode::And);
        let robot_groups = InteractionGroups::new(ROBOTS, Group::ALL, InteractionTestMode::And);
        let mut colliders = ColliderSet::new();
        for w in walls {
            let (hx, hy) = ((w[2] - w[0]) / 2.0, (w[3] - w[1]) / 2.0);
            colliders.insert(
                ColliderBuilder::cuboid(hx, hy)
                    .translation(Vector::new(w[0] + hx, w[1] + hy))
                    .collision_groups(scenery),
            );
        }
        for outline in obstacles {
            colliders.insert(closed_polyline(outline).collision_groups(scenery));
        }
        let moving = moving
            .iter()
            .map(|(outline, pose)| {
                colliders.insert(
                    closed_polyline(outline)
                        .position(Pose::new(Vector::new(pose[0], pose[1]), pose[2]))
                        .collision_groups(scenery),
                )
            })
            .collect();
        let robots = robots
            .iter()
            .map(|&(x, y, r)| {
                colliders.insert(
                    ColliderBuilder::ball(r)
                        .translation(Vector::new(x, y))
                        .collision_groups(robot_groups),
                )
            })
            .collect();
        let mut physics = Physics {
            // A length unit of 0 turns off the broad phase's fattened leaves. With them, a leaf
            // that moves within its fattened box is "unchanged" and its ancestors are not grown,
            // although they were only ever grown to the unfattened box: a robot or moving
            // obstacle could then sit up to 0.04 units outside its ancestors' boxes, where shape
            // casts, sensors and overlap tests skip it (two robots overlapped by 0.006 so). Only
            // queries use these parameters; the pipeline never steps.
            params: IntegrationParameters {
                length_unit: 0.0,
                ..IntegrationParameters::default()
            },
            bodies: RigidBodySet::new(),
            colliders,
            broad_phase: BroadPhaseBvh::new(),
            robots,
            moving,
        };
        let handles: Vec<ColliderHandle> = physics.colliders.iter().map(|(h, _)| h).collect();
        for h in handles {
            physics.refresh(h);
        }
        physics
    }

    /// Brings the broad phase's tree up to date after a round of `set_aabb` calls: drains its list
    /// of changed leaves (which `set_aabb` alone only grows) and refits and re-optimises the
    /// tree, so that parent boxes shrink back around leaves that moved away and casts stay as
    /// cheap late in a mission as early. The pair events an update reports are not used (nothing
    /// here is simulated dynamically). Queries answer the same either way: a tree's shape
    /// changes which nodes a query visits, never what it finds.
    pub(crate) fn maintain(&mut self) {
        let mut events = Vec::new();
        self.broad_phase.update(
            &self.params,
            &self.colliders,
            &self.bodies,
            &[],
            &[],
            &mut events,
        );
    }

    fn refresh(&mut self, h: ColliderHandle) {
        let aabb = self.colliders[h].compute_aabb();
        self.broad_phase.set_aabb(&self.params, h, aabb);
    }

    fn query(&self, hits: Hits, except_robot: Option<usize>) -> QueryPipeline<'_> {
        let groups = match hits {
            Hits::Scenery => InteractionGroups::new(Group::ALL, SCENERY, InteractionTestMode::And),
            Hits::Everything => InteractionGroups::all(),
        };
        let mut filter = QueryFilter::new().groups(groups);
        if let Some(r) = except_robot {
            filter = filter.exclude_collider(self.robots[r]);
        }
        self.broad_phase.as_query_pipeline(
            &DefaultQueryDispatcher,
            &self.bodies,
            &self.colliders,
            filter,
        )
    }

    pub(crate) fn set_robot_position(&mut self, robot: usize, x: f64, y: f64) {
        let h = self.robots[robot];
        self.colliders[h].set_translation(Vector::new(x, y));
        self.refresh(h);
    }

    pub(crate) fn set_robot_radius(&mut self, robot: usize, radius: f64) {
        let h = self.robots[robot];
        self.colliders[h].set_shape(SharedShape::ball(radius));
        self.refresh(h);
    }

    /// Takes a robot out of the scene (a dead robot no longer blocks anyone).
    pub(crate) fn disable_robot(&mut self, robot: usize) {
        let h = self.robots[robot];
        // Queries filter by collision groups; a collider in no group is never hit.
        self.colliders[h].set_collision_groups(InteractionGroups::none());
        self.refresh(h);
    }

    pub(crate) fn set_moving_pose(&mut self, index: usize, x: f64, y: f64, rotation: f64) {
        let h = self.moving[index];
        self.colliders[h].set_position(Pose::new(Vector::new(x, y), rotation));
        self.refresh(h);
    }

    /// Distance along the unit direction `dir` from `from` to the first thing hit, within `max`.
    pub(crate) fn cast_ray(
        &self,
        from: (f64, f64),
        dir: (f64, f64),
        max: f64,
        hits: Hits,
        except_robot: Option<usize>,
    ) -> Option<f64> {
        let ray = Ray::new(Vector::new(from.0, from.1), Vector::new(dir.0, dir.1));
        self.query(hits, except_robot)
            .cast_ray(&ray, max, true)
            .map(|(_, toi)| toi)
    }

    /// Everything a ray from within `reach` of `centre` can hit within `reach` of it, gathered
    /// once for many rays (a sonar ring's): the colliders `cast_ray` would test, filtered alike,
    /// whose broad-phase boxes meet the square of half-side `reach` about `centre`.
    pub(crate) fn ray_scope(
        &self,
        centre: (f64, f64),
        reach: f64,
        hits: Hits,
        except_robot: Option<usize>,
    ) -> RayScope<'_> {
        let aabb = Aabb::new(
            Vector::new(centre.0 - reach, centre.1 - reach),
            Vector::new(centre.0 + reach, centre.1 + reach),
        );
        // The pipeline lends its colliders only for its own life; the scope takes them from the
        // set itself, by handle.
        let parts = self
            .query(hits, except_robot)
            .intersect_aabb_conservative(aabb)
            .map(|(h, _)| {
                let co = &self.colliders[h];
                (co.position(), co.shape())
            })
            .collect();
        RayScope { parts }
    }

    /// How far the disc of `radius` at `from` can travel along the unit direction `dir` (at most
    /// `max`) before it comes within `skin` of anything but itself; `None` if nothing is in the way.
    pub(crate) fn cast_disc(
        &self,
        robot: usize,
        from: (f64, f64),
        radius: f64,
        dir: (f64, f64),
        max: f64,
        skin: f64,
    ) -> Option<f64> {
        let options = ShapeCastOptions {
            max_time_of_impact: max,
            target_distance: skin,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        let cast = self
            .query(Hits::Everything, Some(robot))
            .cast_shape(
                &Pose::translation(from.0, from.1),
                Vector::new(dir.0, dir.1),
                &Ball::new(radius),
                options,
            )
            .map(|(_, hit)| hit.time_of_impact);
        // A disc that starts within `skin` of a collider (it stopped against it last move) can be
        // missed by the cast even when it moves into that collider: the shape cast treats the
        // start as a penetration and drops the hit. Then walk the motion in half-radius steps
        // (a disc cannot pass a segment between two samples without overlapping it at one) and
        // bisect for the last free distance before the first overlap.
        if !self.disc_touches(
            from.0,
            from.1,
            radius + 4.0 * skin,
            Hits::Everything,
            Some(robot),
        ) {
            return cast;
        }
        let end = cast.unwrap_or(max);
        let overlaps = |t: f64| {
            self.disc_touches(
                from.0 + t * dir.0,
                from.1 + t * dir.1,
                radius,
                Hits::Everything,
                Some(robot),
            )
        };
        if overlaps(0.0) {
            return Some(0.0);
        }
        let step = 0.5 * radius;
        let mut free = 0.0;
        let blocked = loop {
            if free >= end {
                return cast;
            }
            let next = (free + step).min(end);
            if overlaps(next) {
                break next;
            }
            free = next;
        };
        let mut blocked = blocked;
        // 48 halvings take any world-sized interval below 1e-12.
        for _ in 0..48 {
            let mid = 0.5 * (free + blocked);
            if overlaps(mid) {
                blocked = mid;
            } else {
                free = mid;
            }
        }
        Some((free - skin).max(0.0))
    }

    /// Whether a disc at `(x, y)` would touch anything `hits` names, other than `except_robot`.
    pub(crate) fn disc_touches(
        &self,
        x: f64,
        y: f64,
        radius: f64,
        hits: Hits,
        except_robot: Option<usize>,
    ) -> bool {
        let ball = Ball::new(radius);
        let query = self.query(hits, except_robot);
        let touches = query
            .intersect_shape(Pose::translation(x, y), &ball)
            .next()
            .is_some();
        touches
    }

    /// Whether the segment from `a` to `b` is clear of walls and obstacles.
    pub(crate) fn line_of_sight(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = math::hypot(dx, dy);
        if len == 0.0 {
            return true;
        }
        self.cast_ray(a, (dx / len, dy / len), len, Hits::Scenery, None)
            .is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 100 × 100 box with a 1-thick wall band, a concave "U" obstacle and two robots.
    fn scene() -> Physics {
        let walls = [
            [-1.0, -1.0, 101.0, 1.0],
            [-1.0, 99.0, 101.0, 101.0],
            [-1.0, -1.0, 1.0, 101.0],
            [99.0, -1.0, 101.0, 101.0],
        ];
        // A U opening upwards: x in [40, 60], y in [40, 60], notch x in [45, 55], y above 45.
        let u = vec![
            [40.0, 40.0],
            [60.0, 40.0],
            [60.0, 60.0],
            [55.0, 60.0],
            [55.0, 45.0],
            [45.0, 45.0],
            [45.0, 60.0],
            [40.0, 60.0],
        ];
        Physics::new(&walls, &[u], &[], &[(20.0, 20.0, 5.0), (80.0, 20.0, 5.0)])
    }

    #[test]
    fn a_ray_scope_casts_exactly_as_the_query_pipeline() {
        // Rays from about robot 0 and about the U, in every direction, at several ranges (some
        // ending short of everything, some exactly on a surface), with and without robots.
        let p = scene();
        let mut rng = crate::rng::StreamRng::new(7, 0, crate::rng::Stream::Program);
        let mut hits = 0;
        for (centre, caster) in [((20.0, 20.0), Some(0)), ((50.0, 52.0), None)] {
            for kind in [Hits::Everything, Hits::Scenery] {
                for max in [3.0, 10.0, 25.0, 30.0, 55.0] {
                    let scope = p.ray_scope(centre, max + 2.0, kind, caster);
                    for _ in 0..200 {
                        let from = (
                            centre.0 + 4.0 * (rng.next_f64() - 0.5),
                            centre.1 + 4.0 * (rng.next_f64() - 0.5),
                        );
                        let a = std::f64::consts::TAU * rng.next_f64();
                        let dir = (math::cos(a), math::sin(a));
                        let want = p.cast_ray(from, dir, max, kind, caster);
                        let got = scope.cast_ray(from, dir, max);
                        assert_eq!(
                            got.map(f64::to_bits),
                            want.map(f64::to_bits),
                            "from {from:?} at {a} rad, max {max}"
                        );
                        hits += usize::from(want.is_some());
                    }
                }
            }
        }
        // Straight at robot 1's surface, 55 away: a hit exactly at the limit is no hit, as the
        // pipeline has it.
        let scope = p.ray_scope((20.0, 20.0), 60.0, Hits::Everything, Some(0));
        assert_eq!(scope.cast_ray((20.0, 20.0), (1.0, 0.0), 55.0), None);
        assert_eq!(
            p.cast_ray((20.0, 20.0), (1.0, 0.0), 55.0, Hits::Everything, Some(0)),
            None
        );
        assert!(hits > 1000, "{hits} of 4000 rays hit");
    }

    #[test]
    fn rays_hit_walls_obstacles_and_robots_but_not_the_caster() {
        let p = scene();
        // From robot 0's centre east: robot 1's near side is at x = 75.
        let d = p.cast_ray((20.0, 20.0), (1.0, 0.0), 200.0, Hits::Everything, Some(0));
        assert!((d.unwrap() - 55.0).abs() < 1e-9, "{d:?}");
        // Scenery only: through robot 1 to the wall surface at x = 99.
        let d = p.cast_ray((20.0, 20.0), (1.0, 0.0), 200.0, Hits::Scenery, None);
        assert!((d.unwrap() - 79.0).abs() < 1e-9, "{d:?}");
        // Down into the U's notch: the floor of the notch is at y = 45.
        let d = p.cast_ray((50.0, 90.0), (0.0, -1.0), 200.0, Hits::Everything, None);
        assert!((d.unwrap() - 45.0).abs() < 1e-9, "{d:?}");
        assert_eq!(
            p.cast_ray((50.0, 90.0), (0.0, 1.0), 5.0, Hits::Everything, None),
            None
        );
    }

    #[test]
    fn a_disc_resting_against_a_wall_cannot_move_into_it() {
        let p = scene();
        // Walls of `scene()` bound [0, 100]²; rest a disc of radius 8 just above the floor's top
        // (y = 1) and drive it down-left into the floor and along it.
        // (The first case is a motion seen to go through the floor before the end check.)
        let from = (24.34454233255137, 9.000001);
        for dir in [
            (-0.23759293023999825, -0.971364812776318),
            (0.0, -1.0),
            (0.6, -0.8),
        ] {
            let t = p
                .cast_disc(0, from, 8.0, dir, 23.659158052402276, 1e-6)
                .expect("the floor is in the way");
            let y = from.1 + t * dir.1;
            assert!(y >= 9.0 - 1e-9, "went into the floor: t {t}, y {y}");
        }
    }

    #[test]
    fn a_disc_cast_stops_short_of_contact() {
        let p = scene();
        let t = p
            .cast_disc(0, (20.0, 20.0), 5.0, (0.0, -1.0), 100.0, 1e-6)
            .unwrap();
        // Centre 20, radius 5, wall surface at y = 1: 14 of travel, minus the skin.
        assert!((t - 14.0).abs() < 1e-5, "{t}");
        assert!(p
            .cast_disc(0, (20.0, 20.0), 5.0, (0.0, 1.0), 10.0, 1e-6)
            .is_none());
    }

    #[test]
    fn line_of_sight_is_blocked_by_the_concave_obstacle() {
        let p = scene();
        assert!(p.line_of_sight((30.0, 70.0), (70.0, 70.0)));
        assert!(!p.line_of_sight((30.0, 50.0), (70.0, 50.0)));
        // Into the notch from above is clear; through its floor is not.
        assert!(p.line_of_sight((50.0, 90.0), (50.0, 50.0)));
        assert!(!p.line_of_sight((50.0, 90.0), (50.0, 30.0)));
    }

    #[test]
    fn moved_robots_are_found_where_they_went() {
        let mut p = scene();
        p.set_robot_position(1, 20.0, 50.0);
        let d = p.cast_ray((20.0, 20.0), (0.0, 1.0), 200.0, Hits::Everything, Some(0));
        assert!((d.unwrap() - 25.0).abs() < 1e-9, "{d:?}");
        assert!(p.disc_touches(20.0, 57.0, 3.0, Hits::Everything, None));
        assert!(!p.disc_touches(20.0, 57.0, 3.0, Hits::Scenery, None));
        p.disable_robot(1);
        assert!(!p.disc_touches(20.0, 57.0, 3.0, Hits::Everything, None));
    }

    /// A fan of rays from robot 0's centre, each the distance to the first thing it meets.
    fn fan(p: &Physics) -> Vec<Option<f64>> {
        (0..360)
            .map(|k| {
                let a = (k as f64).to_radians();
                let (s, c) = math::sin_cos(a);
                p.cast_ray((20.0, 20.0), (c, s), 200.0, Hits::Everything, Some(0))
            })
            .collect()
    }

    #[test]
    fn maintaining_the_tree_changes_no_answer() {
        // Robot 1 wanders, the tree maintained now and then; every ray then answers as in a
        // scene built with robot 1 where it ended.
        let mut p = scene();
        for step in 0..200 {
            let t = step as f64 * 0.37;
            let (s, c) = math::sin_cos(t);
            p.set_robot_position(1, 70.0 + 15.0 * c, 75.0 + 15.0 * s);
            if step % 7 == 0 {
                p.maintain();
            }
        }
        let (s, c) = math::sin_cos(199.0 * 0.37);
        let end = (70.0 + 15.0 * c, 75.0 + 15.0 * s);
        p.maintain();
        let fresh = {
            let mut f = scene();
            f.set_robot_position(1, end.0, end.1);
            f
        };
        let (got, want) = (fan(&p), fan(&fresh));
        assert_eq!(got, want);
        // Robot 1 is in some ray's way: the fan is not only walls and the obstacle.
        let at_start = fan(&scene());
        assert_ne!(got, at_start);
    }
}
