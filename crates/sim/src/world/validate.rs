//! Checking a world description: every field against its bounds, shapes for degeneracy and
//! self-intersection, outlines against the world's bounds, with errors that name the offending
//! field. Kept apart from the types so the rules can be read, and tested, in one place.

use super::spec::{MovingObstacle, Shape, WorldSpec, MAX_POTATO_DENT};
use crate::geometry::{cross, first_self_intersection, signed_area, transform_all, Point};
use mdl_core::bounds::{Bound, MAX_PATH_TIME};
use mdl_core::math;
use thiserror::Error;

/// A world description that failed to parse or validate: which field, and why. Displays as one line,
/// `field: why`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {why}")]
pub struct WorldError {
    /// Path of the offending field as written in a world file, e.g. `obstacles[2].x`, or the TOML
    /// line and column of a parse error.
    pub field: String,
    /// What is wrong with it, in words.
    pub why: String,
}

impl WorldError {
    pub(super) fn new(field: impl Into<String>, why: impl Into<String>) -> Self {
        WorldError {
            field: field.into(),
            why: why.into(),
        }
    }
}

impl WorldSpec {
    /// Checks every field; the first problem found is returned, naming its field.
    pub fn validate(&self) -> Result<(), WorldError> {
        positive("width", self.width)?;
        positive("height", self.height)?;
        // Any coordinate-sized number, then the tighter range below (which names the limit).
        within("wall_thickness", self.wall_thickness, Bound::COORDINATE)?;
        let max_wall = self.width.min(self.height) / 2.0;
        if !(self.wall_thickness >= 0.0 && self.wall_thickness < max_wall) {
            return Err(WorldError::new(
                "wall_thickness",
                format!(
                    "must be in [0, {}) (less than half the shorter side), got {}",
                    show(max_wall),
                    show(self.wall_thickness)
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let at = format!("obstacles[{i}]");
            validate_shape(&at, &o.shape)?;
            within(&format!("{at}.x"), o.x, Bound::COORDINATE)?;
            within(&format!("{at}.y"), o.y, Bound::COORDINATE)?;
            within(
                &format!("{at}.rotation_deg"),
                o.rotation_deg,
                Bound::ANGLE_DEG,
            )?;
            self.within_bounds(&at, &self.obstacle_outline(i), "")?;
        }
        for (i, p) in self.terrain.iter().enumerate() {
            let at = format!("terrain[{i}]");
            for (name, v) in [("x0", p.x0), ("y0", p.y0), ("x1", p.x1), ("y1", p.y1)] {
                within(&format!("{at}.{name}"), v, Bound::COORDINATE)?;
            }
            for (lo, hi, lo_name, hi_name) in [(p.x0, p.x1, "x0", "x1"), (p.y0, p.y1, "y0", "y1")] {
                if hi <= lo {
                    return Err(WorldError::new(
                        format!("{at}.{hi_name}"),
                        format!(
                            "must be greater than {lo_name} = {}, got {}",
                            show(lo),
                            show(hi)
                        ),
                    ));
                }
            }
            let field = format!("{at}.traction");
            within(&field, p.traction, Bound::FACTOR_OR_ZERO)?;
        }
        for (i, m) in self.moving.iter().enumerate() {
            self.validate_moving(i, m)?;
        }
        Ok(())
    }

    fn validate_moving(&self, i: usize, m: &MovingObstacle) -> Result<(), WorldError> {
        let at = format!("moving[{i}]");
        validate_shape(&at, &m.shape)?;
        if m.path.is_empty() {
            return Err(WorldError::new(
                format!("{at}.path"),
                "needs at least one point",
            ));
        }
        if m.looped && m.path.len() < 2 {
            return Err(WorldError::new(
                format!("{at}.looped"),
                "a looped path needs at least two points",
            ));
        }
        for (j, p) in m.path.iter().enumerate() {
            let pt = format!("{at}.path[{j}]");
            for (name, v, bound) in [
                ("t", p.t, Bound::from(-MAX_PATH_TIME, MAX_PATH_TIME)),
                ("x", p.x, Bound::COORDINATE),
                ("y", p.y, Bound::COORDINATE),
                ("rotation_deg", p.rotation_deg, Bound::ANGLE_DEG),
            ] {
                within(&format!("{pt}.{name}"), v, bound)?;
            }
            if j > 0 && p.t <= m.path[j - 1].t {
                return Err(WorldError::new(
                    format!("{pt}.t"),
                    format!(
                        "time {} is not after the previous point's {} (times must strictly increase)",
                        show(p.t),
                        show(m.path[j - 1].t)
                    ),
                ));
            }
        }
        // Translation is linear between points, so checking the outline at each point covers the
        // straight stretches; a rotation in between swings the corners along arcs, so sample it
        // every few degrees as well.
        let local = m.shape.local_outline();
        for (j, p) in m.path.iter().enumerate() {
            let pt = format!("{at}.path[{j}]");
            let outline = transform_all(&local, p.rotation_deg.to_radians(), p.x, p.y);
            self.within_bounds(&pt, &outline, &format!(" at t = {}", show(p.t)))?;
            if let Some(next) = m.path.get(j + 1) {
                let turn = (next.rotation_deg - p.rotation_deg).abs();
                let steps = (turn / 5.0).ceil().min(720.0) as usize;
                for s in 1..steps {
                    let t = p.t + (next.t - p.t) * s as f64 / steps as f64;
                    self.within_bounds(&pt, &m.outline_at(t), &format!(" at t = {}", show(t)))?;
                }
            }
        }
        Ok(())
    }

    /// Errors unless every vertex of `outline` lies in the world's bounds (a polygon lies in a box
    /// exactly when its vertices do). A hair of slack absorbs rounding in rotated outlines.
    fn within_bounds(&self, field: &str, outline: &[Point], when: &str) -> Result<(), WorldError> {
        let slack = 1e-9 * self.width.max(self.height);
        let inside = |p: &Point| {
            p[0] >= -slack
                && p[0] <= self.width + slack
                && p[1] >= -slack
                && p[1] <= self.height + slack
        };
        match outline.iter().find(|p| !inside(p)) {
            None => Ok(()),
            Some(p) => Err(WorldError::new(
                field,
                format!(
                    "obstacle reaches ({}, {}){when}, outside the world [0, {}] × [0, {}]",
                    show(p[0]),
                    show(p[1]),
                    show(self.width),
                    show(self.height)
                ),
            )),
        }
    }
}

/// Checks a shape's own fields; `at` is the obstacle's path, under which the shape's fields sit
/// (they are flattened into the obstacle in files).
fn validate_shape(at: &str, shape: &Shape) -> Result<(), WorldError> {
    match shape {
        Shape::Rectangle { width, height } => {
            positive(&format!("{at}.width"), *width)?;
            positive(&format!("{at}.height"), *height)
        }
        Shape::Ellipse { rx, ry } => {
            positive(&format!("{at}.rx"), *rx)?;
            positive(&format!("{at}.ry"), *ry)
        }
        Shape::Potato { radius, dent } => {
            positive(&format!("{at}.radius"), *radius)?;
            let field = format!("{at}.dent");
            within(&field, *dent, Bound::FACTOR_OR_ZERO)?;
            if !(*dent >= 0.0 && *dent < MAX_POTATO_DENT) {
                return Err(WorldError::new(
                    field,
                    format!("must be in [0, {MAX_POTATO_DENT}), got {}", show(*dent)),
                ));
            }
            Ok(())
        }
        Shape::Triangle { points } => {
            finite_points(at, points)?;
            let [a, b, c] = *points;
            // Relative to the longest side, so the test means the same at any scale.
            let longest = [(a, b), (b, c), (c, a)]
                .iter()
                .map(|(p, q)| math::hypot(q[0] - p[0], q[1] - p[1]))
                .fold(0.0, f64::max);
            if cross(a, b, c).abs() <= 1e-12 * longest * longest {
                return Err(WorldError::new(
                    format!("{at}.points"),
                    "triangle is degenerate (its corners are collinear or coincide, area 0)",
                ));
            }
            Ok(())
        }
        Shape::Polygon { points } => {
            let field = format!("{at}.points");
            if points.len() < 3 {
                return Err(WorldError::new(
                    field,
                    format!("a polygon needs at least 3 points, got {}", points.len()),
                ));
            }
            finite_points(at, points)?;
            let n = points.len();
            if let Some(k) = (0..n).find(|&k| points[k] == points[(k + 1) % n]) {
                return Err(WorldError::new(
                    field,
                    format!(
                        "edge {k} has zero length (points {k} and {} coincide)",
                        (k + 1) % n
                    ),
                ));
            }
            if let Some((i, j)) = first_self_intersection(points) {
                return Err(WorldError::new(
                    field,
                    format!("polygon is self-intersecting (edges {i} and {j} cross or touch)"),
                ));
            }
            // A simple polygon with non-zero edges has positive area; this guards the arithmetic.
            if signed_area(points) == 0.0 {
                return Err(WorldError::new(field, "polygon has zero area"));
            }
            Ok(())
        }
    }
}

fn finite_points(at: &str, points: &[[f64; 2]]) -> Result<(), WorldError> {
    for (j, p) in points.iter().enumerate() {
        if !(Bound::COORDINATE.contains(p[0]) && Bound::COORDINATE.contains(p[1])) {
            return Err(WorldError::new(
                format!("{at}.points[{j}]"),
                format!(
                    "must be finite numbers in {}, got [{}, {}]",
                    Bound::COORDINATE,
                    show(p[0]),
                    show(p[1])
                ),
            ));
        }
    }
    Ok(())
}

/// Errors unless `v` lies in `bound` ([`mdl_core::bounds`]), which also means finite.
fn within(field: &str, v: f64, bound: Bound) -> Result<(), WorldError> {
    if bound.contains(v) {
        Ok(())
    } else {
        Err(WorldError::new(
            field,
            format!("must be a finite number in {bound}, got {}", show(v)),
        ))
    }
}

/// A length: > 0 and at most [`mdl_core::bounds::MAX_LENGTH`].
fn positive(field: &str, v: f64) -> Result<(), WorldError> {
    within(field, v, Bound::LENGTH)
}

/// A number for an error message: at most four decimals, trailing zeros dropped.
fn show(v: f64) -> String {
    // Huge values in full would be hundreds of digits.
    if !v.is_finite() || v.abs() >= 1e9 {
        return mdl_core::bounds::show(v);
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::reflex_vertices;
    use crate::world::fixtures::{at, path_point, rect, world_with};
    use crate::world::TerrainPatch;
    use proptest::prelude::*;
    use std::f64::consts::TAU;

    /// The validation error, which must name `field` and read as one line.
    fn expect_error(world: &WorldSpec, field: &str) -> WorldError {
        let e = world.validate().expect_err("the world should be rejected");
        assert_eq!(e.field, field, "wrong field in `{e}`");
        let line = e.to_string();
        assert!(line.starts_with(field) && !line.contains('\n'), "{line}");
        e
    }

    #[test]
    fn nan_in_any_kind_of_field_is_named() {
        type Poke = fn(&mut WorldSpec);
        let base = || {
            let mut w = world_with(vec![
                at(rect(10.0, 4.0), 20.0, 20.0),
                at(Shape::Ellipse { rx: 3.0, ry: 2.0 }, 50.0, 20.0),
                at(
                    Shape::Potato {
                        radius: 5.0,
                        dent: 0.3,
                    },
                    80.0,
                    20.0,
                ),
                at(
                    Shape::Triangle {
                        points: [[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]],
                    },
                    20.0,
                    50.0,
                ),
                at(
                    Shape::Polygon {
                        points: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]],
                    },
                    50.0,
                    50.0,
                ),
            ]);
            w.terrain.push(TerrainPatch {
                x0: 0.0,
                y0: 0.0,
                x1: 10.0,
                y1: 10.0,
                traction: 1.5,
            });
            w.moving.push(MovingObstacle {
                shape: Shape::Ellipse { rx: 2.0, ry: 2.0 },
                path: vec![
                    path_point(0.0, 70.0, 70.0, 0.0),
                    path_point(10.0, 80.0, 70.0, 0.0),
                ],
                looped: false,
            });
            w
        };
        assert_eq!(base().validate(), Ok(()));
        let cases: [(&str, Poke); 16] = [
            ("width", |w| w.width = f64::NAN),
            ("height", |w| w.height = f64::INFINITY),
            ("wall_thickness", |w| w.wall_thickness = f64::NAN),
            ("obstacles[2].x", |w| w.obstacles[2].x = f64::NAN),
            ("obstacles[0].y", |w| w.obstacles[0].y = f64::NAN),
            ("obstacles[1].rotation_deg", |w| {
                w.obstacles[1].rotation_deg = f64::NAN
            }),
            ("obstacles[0].width", |w| {
                w.obstacles[0].shape = rect(f64::NAN, 4.0)
            }),
            ("obstacles[1].ry", |w| {
                w.obstacles[1].shape = Shape::Ellipse {
                    rx: 3.0,
                    ry: f64::NAN,
                }
            }),
            ("obstacles[2].dent", |w| {
                w.obstacles[2].shape = Shape::Potato {
                    radius: 5.0,
                    dent: f64::NAN,
                }
            }),
            ("obstacles[3].points[1]", |w| {
                w.obstacles[3].shape = Shape::Triangle {
                    points: [[0.0, 0.0], [f64::NAN, 0.0], [0.0, 4.0]],
                }
            }),
            ("obstacles[4].points[2]", |w| {
                if let Shape::Polygon { points } = &mut w.obstacles[4].shape {
                    points[2][1] = f64::NAN;
                }
            }),
            ("terrain[0].y1", |w| w.terrain[0].y1 = f64::NAN),
            ("terrain[0].traction", |w| w.terrain[0].traction = f64::NAN),
            ("moving[0].path[1].t", |w| w.moving[0].path[1].t = f64::NAN),
            ("moving[0].path[0].x", |w| w.moving[0].path[0].x = f64::NAN),
            ("moving[0].rx", |w| {
                w.moving[0].shape = Shape::Ellipse {
                    rx: f64::NAN,
                    ry: 2.0,
                }
            }),
        ];
        for (field, poke) in cases {
            let mut w = base();
            poke(&mut w);
            let e = expect_error(&w, field);
            assert!(e.why.contains("NaN") || e.why.contains("inf"), "{e}");
        }
    }

    #[test]
    fn bad_values_are_named() {
        let e = expect_error(
            &world_with(vec![at(rect(10.0, -3.0), 50.0, 50.0)]),
            "obstacles[0].height",
        );
        assert!(e.why.contains("-3"), "{e}");

        let bow_tie = Shape::Polygon {
            points: vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]],
        };
        let w = world_with(vec![
            at(rect(4.0, 4.0), 20.0, 20.0),
            at(bow_tie, 50.0, 50.0),
        ]);
        let e = expect_error(&w, "obstacles[1].points");
        assert_eq!(
            e.to_string(),
            "obstacles[1].points: polygon is self-intersecting (edges 0 and 2 cross or touch)"
        );

        let flat = Shape::Triangle {
            points: [[0.0, 0.0], [5.0, 5.0], [10.0, 10.0]],
        };
        let e = expect_error(
            &world_with(vec![at(flat, 50.0, 50.0)]),
            "obstacles[0].points",
        );
        assert!(e.why.contains("degenerate"), "{e}");

        let e = expect_error(
            &world_with(vec![at(
                Shape::Potato {
                    radius: 10.0,
                    dent: 0.6,
                },
                50.0,
                50.0,
            )]),
            "obstacles[0].dent",
        );
        assert!(e.why.contains("[0, 0.6)"), "{e}");

        let two = Shape::Polygon {
            points: vec![[0.0, 0.0], [1.0, 0.0]],
        };
        expect_error(
            &world_with(vec![at(two, 50.0, 50.0)]),
            "obstacles[0].points",
        );
        let repeated = Shape::Polygon {
            points: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 0.0], [0.0, 4.0]],
        };
        let e = expect_error(
            &world_with(vec![at(repeated, 50.0, 50.0)]),
            "obstacles[0].points",
        );
        assert!(e.why.contains("edge 1 has zero length"), "{e}");

        let mut w = WorldSpec::new(100.0, 100.0);
        w.terrain.push(TerrainPatch {
            x0: 50.0,
            y0: 0.0,
            x1: 10.0,
            y1: 10.0,
            traction: 1.0,
        });
        let e = expect_error(&w, "terrain[0].x1");
        assert!(e.why.contains("x0 = 50"), "{e}");
        w.terrain[0].x1 = 60.0;
        w.terrain[0].traction = -0.5;
        expect_error(&w, "terrain[0].traction");

        let mut w = WorldSpec::new(100.0, 100.0);
        w.moving.push(MovingObstacle {
            shape: rect(2.0, 2.0),
            path: vec![
                path_point(0.0, 50.0, 50.0, 0.0),
                path_point(10.0, 60.0, 50.0, 0.0),
                path_point(10.0, 70.0, 50.0, 0.0),
            ],
            looped: false,
        });
        let e = expect_error(&w, "moving[0].path[2].t");
        assert!(e.why.contains("strictly increase"), "{e}");
        w.moving[0].path.clear();
        expect_error(&w, "moving[0].path");
        w.moving[0].path.push(path_point(0.0, 50.0, 50.0, 0.0));
        w.moving[0].looped = true;
        expect_error(&w, "moving[0].looped");

        let mut w = WorldSpec::new(10.0, 20.0);
        w.wall_thickness = 5.0;
        expect_error(&w, "wall_thickness");
        w.wall_thickness = -1.0;
        expect_error(&w, "wall_thickness");
        w.wall_thickness = 1.0;
        w.width = 0.0;
        expect_error(&w, "width");
    }

    #[test]
    fn obstacles_outside_the_bounds_are_named() {
        let w = world_with(vec![
            at(rect(10.0, 10.0), 20.0, 20.0),
            at(rect(40.0, 24.0), 90.0, 50.0),
        ]);
        let e = expect_error(&w, "obstacles[1]");
        assert!(
            e.why.contains("(110, 38)") && e.why.contains("[0, 100]"),
            "{e}"
        );
        // Rotation counts: a 10 × 1 bar at x = 96 fits upright but not lying down.
        let mut w = world_with(vec![at(rect(1.0, 10.0), 96.0, 50.0)]);
        assert_eq!(w.validate(), Ok(()));
        w.obstacles[0].rotation_deg = 90.0;
        expect_error(&w, "obstacles[0]");

        // A moving obstacle off the map at a path point…
        let mut w = WorldSpec::new(100.0, 100.0);
        w.moving.push(MovingObstacle {
            shape: rect(4.0, 4.0),
            path: vec![
                path_point(0.0, 50.0, 50.0, 0.0),
                path_point(5.0, 99.0, 50.0, 0.0),
            ],
            looped: false,
        });
        expect_error(&w, "moving[0].path[1]");
        // …and one that only leaves while turning between two points that both fit: a 20 × 20
        // square in a 22 × 22 world fits at 0° and 90° but its corners reach 11 ± 14.1 at 45°.
        let mut w = WorldSpec::new(22.0, 22.0);
        w.moving.push(MovingObstacle {
            shape: rect(20.0, 20.0),
            path: vec![
                path_point(0.0, 11.0, 11.0, 0.0),
                path_point(10.0, 11.0, 11.0, 90.0),
            ],
            looped: false,
        });
        let e = expect_error(&w, "moving[0].path[0]");
        assert!(e.why.contains("at t = "), "{e}");
    }

    /// `n` points on an ellipse at sorted angles (gaps at least 2π·0.05/n·… apart), so they are in
    /// convex position, in counter-clockwise order.
    fn convex_points(gaps: &[f64], rx: f64, ry: f64, phase: f64) -> Vec<[f64; 2]> {
        let total: f64 = gaps.iter().sum();
        let mut angle = phase;
        gaps.iter()
            .map(|g| {
                let p = [rx * math::cos(angle), ry * math::sin(angle)];
                angle += TAU * g / total;
                p
            })
            .collect()
    }

    proptest! {
        #[test]
        fn random_convex_polygons_validate(
            gaps in proptest::collection::vec(0.05f64..1.0, 3..16),
            rx in 1.0f64..20.0,
            ry in 1.0f64..20.0,
            phase in 0.0f64..TAU,
            clockwise in any::<bool>(),
        ) {
            let mut points = convex_points(&gaps, rx, ry, phase);
            if clockwise {
                points.reverse();
            }
            let shape = Shape::Polygon { points };
            let outline = shape.local_outline();
            prop_assert!(signed_area(&outline) > 0.0);
            prop_assert!(reflex_vertices(&outline).is_empty());
            let w = world_with(vec![at(shape, 50.0, 50.0)]);
            prop_assert_eq!(w.validate(), Ok(()));
        }

        #[test]
        fn random_bow_ties_are_rejected(
            gaps in proptest::collection::vec(0.1f64..1.0, 4),
            rx in 1.0f64..20.0,
            ry in 1.0f64..20.0,
            phase in 0.0f64..TAU,
        ) {
            // Swapping two neighbours of a convex quadrilateral makes its diagonals edges.
            let q = convex_points(&gaps, rx, ry, phase);
            let shape = Shape::Polygon { points: vec![q[0], q[2], q[1], q[3]] };
            let w = world_with(vec![at(shape, 50.0, 50.0)]);
            let e = w.validate().unwrap_err();
            prop_assert_eq!(e.field.as_str(), "obstacles[0].points");
            prop_assert!(e.why.contains("self-intersecting"), "{}", e);
        }
    }
}
