//! The world's parts as plain serde data: the world itself, obstacle shapes and their outlines,
//! terrain patches and moving obstacles on timed paths. Every other file of the world reads these
//! types, so they stand alone, below what is computed from them.

use crate::geometry::{make_ccw, transform_all, Point};
use mdl_core::math;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Vertices of the polygon that stands for an ellipse or a potato.
pub const CURVE_VERTICES: usize = 64;
/// Short semi-axis of a potato as a fraction of its radius (the long semi-axis).
pub const POTATO_ASPECT: f64 = 0.7;
/// Half-width of a potato's dent as a fraction of its radius.
pub const POTATO_DENT_HALF_WIDTH: f64 = 0.5;
/// Default depth of a potato's dent as a fraction of its radius.
pub const DEFAULT_POTATO_DENT: f64 = 0.3;
/// Dents must stay below this, which keeps the potato at least 0.1 × radius thick at the dent (a
/// dent of [`POTATO_ASPECT`] would reach its long axis).
pub const MAX_POTATO_DENT: f64 = 0.6;

/// The whole world: bounds, wall, static obstacles, terrain and moving obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Extent along x, world units: the world is `[0, width]`.
    pub width: f64,
    /// Extent along y, world units: the world is `[0, height]`.
    pub height: f64,
    /// Thickness of the bounding wall, which fills the band of this thickness just inside the
    /// bounds; 0 means no wall (the outside of the bounds is still occupied).
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness: f64,
    /// The static obstacles; none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The terrain patches, a later one painting over an earlier one where they overlap; none by
    /// default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub terrain: Vec<TerrainPatch>,
    /// The moving obstacles; none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving: Vec<MovingObstacle>,
}

fn default_wall_thickness() -> f64 {
    1.0
}

/// A static obstacle: `shape`'s local outline rotated by `rotation_deg` (counter-clockwise) about
/// the local origin, then translated to `(x, y)`.
///
/// In files the shape's fields are flattened into the obstacle (`shape = "ellipse"`, `rx = ...`
/// beside `x = ...`). Serde cannot combine `deny_unknown_fields` with `flatten`, but unknown keys
/// are still rejected: every key the obstacle does not claim is handed to [`Shape`], which denies
/// what it does not know.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSpec {
    /// The outline in local coordinates.
    #[serde(flatten)]
    pub shape: Shape,
    /// x the local origin is moved to, world units.
    pub x: f64,
    /// y the local origin is moved to, world units.
    pub y: f64,
    /// Rotation about the local origin, degrees counter-clockwise; 0 by default.
    #[serde(default)]
    pub rotation_deg: f64,
}

/// The outline of an obstacle in its own coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Centred on the local origin.
    Rectangle {
        /// Extent along local x, world units, > 0.
        width: f64,
        /// Extent along local y, world units, > 0.
        height: f64,
    },
    /// Three corners in local coordinates, either orientation.
    Triangle {
        /// The corners, world units; they must not be collinear.
        points: [[f64; 2]; 3],
    },
    /// Centred on the local origin, semi-axes along local x and y.
    Ellipse {
        /// Semi-axis along local x, world units, > 0.
        rx: f64,
        /// Semi-axis along local y, world units, > 0.
        ry: f64,
    },
    /// The dissertation's potato (§5.2.1): an elongated ellipsoid with one concave side. `radius`
    /// is the long semi-axis (local x), the short one is [`POTATO_ASPECT`] × `radius`, and the +y
    /// side carries a smooth dent `dent × radius` deep and `2 × POTATO_DENT_HALF_WIDTH × radius`
    /// wide. `dent` is in `[0, MAX_POTATO_DENT)`; 0 gives a plain ellipse.
    Potato {
        /// The long semi-axis, world units, > 0.
        radius: f64,
        /// Depth of the dent as a fraction of `radius`; [`DEFAULT_POTATO_DENT`] by default.
        #[serde(default = "default_dent")]
        dent: f64,
    },
    /// At least three points in local coordinates, either orientation, forming a simple polygon.
    Polygon {
        /// The vertices in order round the outline, world units; the last joins the first.
        points: Vec<[f64; 2]>,
    },
}

fn default_dent() -> f64 {
    DEFAULT_POTATO_DENT
}

impl Shape {
    /// The outline in local coordinates, counter-clockwise: 4 vertices for a rectangle, 3 for a
    /// triangle, [`CURVE_VERTICES`] for an ellipse or potato, the given points for a polygon.
    /// Clockwise input is reversed.
    pub fn local_outline(&self) -> Vec<Point> {
        match *self {
            Shape::Rectangle { width, height } => {
                let (hw, hh) = (width / 2.0, height / 2.0);
                vec![[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]]
            }
            Shape::Triangle { points } => {
                let mut p = points.to_vec();
                make_ccw(&mut p);
                p
            }
            Shape::Ellipse { rx, ry } => (0..CURVE_VERTICES)
                .map(|k| {
                    let (s, c) = math::sin_cos(TAU * k as f64 / CURVE_VERTICES as f64);
                    [rx * c, ry * s]
                })
                .collect(),
            Shape::Potato { radius, dent } => (0..CURVE_VERTICES)
                .map(|k| {
                    let (s, c) = math::sin_cos(TAU * k as f64 / CURVE_VERTICES as f64);
                    [radius * c, radius * potato_y(s, c, dent)]
                })
                .collect(),
            Shape::Polygon { ref points } => {
                let mut p = points.clone();
                make_ccw(&mut p);
                p
            }
        }
    }
}

/// y of the unit potato at parameter angle φ (given as sin φ, cos φ), before scaling by the radius.
/// The lower half is the ellipse `y = −a·sin φ`; the upper half subtracts the bump
/// `dent·(1 − (x/w)²)³` over `|x| < w`, which is C² at its ends, so the outline stays smooth.
/// Because x = cos φ is monotone on each half and the upper half stays above the axis (the bump
/// lives where `a·sin φ ≥ a·√(1 − w²) ≈ 0.61 > MAX_POTATO_DENT`), the outline is simple by
/// construction. The dent is concave once `dent > a·w²/6 ≈ 0.03`.
fn potato_y(s: f64, c: f64, dent: f64) -> f64 {
    let y = POTATO_ASPECT * s;
    if s <= 0.0 {
        return y;
    }
    let u = c / POTATO_DENT_HALF_WIDTH;
    let bump = (1.0 - u * u).max(0.0).powi(3);
    y - dent * bump
}

/// An axis-aligned terrain rectangle `[x0, x1) × [y0, y1)` (half-open, so patches that share an
/// edge do not overlap) whose `traction` multiplies the movement (traction-loss) error of robots on
/// it: 1 is normal, 2 slips twice as much, 0 never slips.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainPatch {
    /// Left edge (included), world units.
    pub x0: f64,
    /// Bottom edge (included), world units.
    pub y0: f64,
    /// Right edge (excluded), world units, greater than `x0`.
    pub x1: f64,
    /// Top edge (excluded), world units, greater than `y0`.
    pub y1: f64,
    /// The factor on the distance-proportional traction loss of moves started on the patch, ≥ 0.
    pub traction: f64,
}

impl TerrainPatch {
    /// Whether (x, y) lies in the half-open rectangle `[x0, x1) × [y0, y1)`.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// An obstacle that follows a timed path. Between path points the pose (position and rotation) is
/// interpolated linearly; rotation is interpolated as written, so 0 → 720 spins twice.
///
/// Before the first point and after the last the pose is held. A `looped` path instead repeats
/// with period `t_last − t_first` for all t (including before `t_first`); at the end of each period
/// it jumps to the first pose, so list the first pose again at the end for a seamless cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MovingObstacle {
    /// Flattened like [`ObstacleSpec::shape`]; unknown keys are rejected by [`Shape`].
    #[serde(flatten)]
    pub shape: Shape,
    /// The timed poses, at least one (two if `looped`), times strictly increasing.
    pub path: Vec<PathPoint>,
    /// Whether the path repeats for ever instead of holding its end poses; false by default.
    #[serde(default)]
    pub looped: bool,
}

/// One timed pose of a moving obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPoint {
    /// Seconds of the mission clock; strictly increasing along a path.
    pub t: f64,
    /// x of the shape's local origin at `t`, world units.
    pub x: f64,
    /// y of the shape's local origin at `t`, world units.
    pub y: f64,
    /// Rotation about the local origin at `t`, degrees counter-clockwise; 0 by default.
    #[serde(default)]
    pub rotation_deg: f64,
}

impl MovingObstacle {
    /// Pose `(x, y, rotation in radians)` at time `t` (see the type docs for the end and loop
    /// rules; a NaN time gives the first pose).
    ///
    /// # Panics
    /// If the path is empty, which [`WorldSpec::validate`] rejects.
    pub fn pose_at(&self, t: f64) -> (f64, f64, f64) {
        let path = &self.path;
        let first = path.first().expect("moving obstacle with an empty path");
        let last = path[path.len() - 1];
        let t = if self.looped && path.len() >= 2 {
            first.t + (t - first.t).rem_euclid(last.t - first.t)
        } else {
            t
        };
        let pose = |p: &PathPoint| (p.x, p.y, p.rotation_deg.to_radians());
        if t.is_nan() || t <= first.t {
            return pose(first);
        }
        if t >= last.t {
            return pose(&last);
        }
        // First point strictly after t; it exists and is not the first point, by the checks above.
        let k = path.partition_point(|p| p.t <= t);
        let (a, b) = (path[k - 1], path[k]);
        let f = (t - a.t) / (b.t - a.t);
        let lerp = |u: f64, v: f64| u + f * (v - u);
        (
            lerp(a.x, b.x),
            lerp(a.y, b.y),
            lerp(a.rotation_deg, b.rotation_deg).to_radians(),
        )
    }

    /// World-space counter-clockwise outline at time `t`.
    pub fn outline_at(&self, t: f64) -> Vec<Point> {
        let (x, y, angle) = self.pose_at(t);
        transform_all(&self.shape.local_outline(), angle, x, y)
    }
}

impl WorldSpec {
    /// An empty `width × height` world with the default wall of thickness 1.
    pub fn new(width: f64, height: f64) -> Self {
        WorldSpec {
            width,
            height,
            wall_thickness: default_wall_thickness(),
            obstacles: Vec::new(),
            terrain: Vec::new(),
            moving: Vec::new(),
        }
    }

    /// World-space counter-clockwise outline of static obstacle `i`.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn obstacle_outline(&self, i: usize) -> Vec<Point> {
        let o = &self.obstacles[i];
        transform_all(
            &o.shape.local_outline(),
            o.rotation_deg.to_radians(),
            o.x,
            o.y,
        )
    }

    /// World-space outlines of all static obstacles, in order.
    pub fn static_outlines(&self) -> Vec<Vec<Point>> {
        (0..self.obstacles.len())
            .map(|i| self.obstacle_outline(i))
            .collect()
    }

    /// Traction factor at (x, y): that of the *last* listed terrain patch containing the point (so a
    /// later patch paints over an earlier one), 1.0 where no patch does.
    pub fn traction_at(&self, x: f64, y: f64) -> f64 {
        self.terrain
            .iter()
            .rev()
            .find(|p| p.contains(x, y))
            .map_or(1.0, |p| p.traction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{first_self_intersection, reflex_vertices, signed_area};
    use crate::world::fixtures::{at, path_point, rect, world_with};
    use crate::world::PaperShape;
    use mdl_core::GridSpec;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn outlines_are_ccw_with_analytic_areas() {
        let r = rect(40.0, 24.0).local_outline();
        assert_eq!(r.len(), 4);
        assert_eq!(signed_area(&r), 960.0);

        let e = Shape::Ellipse { rx: 20.0, ry: 13.0 }.local_outline();
        assert_eq!(e.len(), CURVE_VERTICES);
        let exact = PI * 20.0 * 13.0;
        let a = signed_area(&e);
        assert!(
            a > 0.0 && (a - exact).abs() / exact < 0.005,
            "{a} vs {exact}"
        );

        // Given clockwise: (0,0) → (0,6) → (8,0); area ½·8·6 = 24.
        let t = Shape::Triangle {
            points: [[0.0, 0.0], [0.0, 6.0], [8.0, 0.0]],
        }
        .local_outline();
        assert_eq!(signed_area(&t), 24.0);
        // Already counter-clockwise: kept as given.
        let ccw = [[0.0, 0.0], [8.0, 0.0], [0.0, 6.0]];
        assert_eq!(
            Shape::Triangle { points: ccw }.local_outline(),
            ccw.to_vec()
        );

        // The paper triangle: base 35 at y = −6, apex height 18 above it → 315.
        let pt = PaperShape::Triangle.shape().local_outline();
        assert_eq!(signed_area(&pt), 315.0);

        // A 4 × 4 square given clockwise: area 16 once reoriented.
        let cw_square = vec![[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0]];
        let p = Shape::Polygon { points: cw_square }.local_outline();
        assert_eq!(signed_area(&p), 16.0);

        // Potato: ellipse π·a·R² minus the dent d·R²·w·∫(1−u²)³du = d·R²·w·32/35.
        let (radius, dent) = (18.0, 0.3);
        let po = Shape::Potato { radius, dent }.local_outline();
        assert_eq!(po.len(), CURVE_VERTICES);
        let exact = PI * POTATO_ASPECT * radius * radius
            - dent * radius * radius * POTATO_DENT_HALF_WIDTH * 32.0 / 35.0;
        let a = signed_area(&po);
        assert!(
            a > 0.0 && (a - exact).abs() / exact < 0.01,
            "{a} vs {exact}"
        );
    }

    #[test]
    fn potato_is_simple_and_concave() {
        for dent in [0.1, DEFAULT_POTATO_DENT, 0.45, 0.59] {
            let p = Shape::Potato { radius: 18.0, dent }.local_outline();
            assert_eq!(first_self_intersection(&p), None, "dent {dent}");
            let reflex = reflex_vertices(&p);
            assert!(!reflex.is_empty(), "dent {dent} has no concave side");
            // The concave side is the +y one, around the top vertex (φ = 90°, index 16).
            assert!(reflex.contains(&(CURVE_VERTICES / 4)), "{reflex:?}");
            assert!(reflex.iter().all(|&i| p[i][1] > 0.0));
        }
        let plain = Shape::Potato {
            radius: 18.0,
            dent: 0.0,
        }
        .local_outline();
        assert!(reflex_vertices(&plain).is_empty());
        // The dent is a real notch: the top of the dent is below the shoulders beside it.
        let p = PaperShape::Potato.shape().local_outline();
        let top = p[CURVE_VERTICES / 4][1];
        let shoulder = p.iter().map(|q| q[1]).fold(f64::MIN, f64::max);
        assert!(shoulder - top > 3.0, "dent only {} deep", shoulder - top);
    }

    #[test]
    fn rotation_by_90_degrees_maps_known_points() {
        let mut world = world_with(vec![at(rect(10.0, 4.0), 50.0, 50.0)]);
        world.obstacles[0].rotation_deg = 90.0;
        let outline = world.obstacle_outline(0);
        // Local (5, −2) turns to (2, 5) and (5, 2) to (−2, 5), then shift by (50, 50).
        let has = |x: f64, y: f64| {
            outline
                .iter()
                .any(|p| (p[0] - x).abs() < 1e-9 && (p[1] - y).abs() < 1e-9)
        };
        assert!(has(52.0, 55.0) && has(48.0, 55.0) && has(48.0, 45.0) && has(52.0, 45.0));
        assert!(signed_area(&outline) > 0.0);
        // The long side now runs along y.
        assert!(world.is_occupied(50.0, 54.0, 0.0));
        assert!(!world.is_occupied(54.0, 50.0, 0.0));

        let tri = Shape::Triangle {
            points: [[0.0, 0.0], [6.0, 0.0], [0.0, 3.0]],
        };
        let mut world = world_with(vec![at(tri, 20.0, 20.0)]);
        world.obstacles[0].rotation_deg = 90.0;
        let o = world.obstacle_outline(0);
        // (6, 0) → (0, 6) → world (20, 26); (0, 3) → (−3, 0) → (17, 20).
        assert!(close(o[1][0], 20.0) && close(o[1][1], 26.0), "{o:?}");
        assert!(close(o[2][0], 17.0) && close(o[2][1], 20.0), "{o:?}");
    }

    #[test]
    fn terrain_last_listed_patch_wins() {
        let a = TerrainPatch {
            x0: 0.0,
            y0: 0.0,
            x1: 50.0,
            y1: 50.0,
            traction: 2.0,
        };
        let b = TerrainPatch {
            x0: 25.0,
            y0: 25.0,
            x1: 75.0,
            y1: 75.0,
            traction: 0.5,
        };
        let mut w = WorldSpec::new(100.0, 100.0);
        w.terrain = vec![a.clone(), b.clone()];
        assert_eq!(w.traction_at(30.0, 30.0), 0.5);
        assert_eq!(w.traction_at(10.0, 10.0), 2.0);
        assert_eq!(w.traction_at(60.0, 60.0), 0.5);
        assert_eq!(w.traction_at(90.0, 90.0), 1.0);
        // Half-open: the right edge of `a` is not in `a`.
        assert_eq!(w.traction_at(50.0, 10.0), 1.0);
        assert_eq!(w.traction_at(0.0, 0.0), 2.0);
        w.terrain = vec![b, a];
        assert_eq!(w.traction_at(30.0, 30.0), 2.0);
    }

    #[test]
    fn moving_obstacle_interpolates_and_holds_or_wraps() {
        let mut m = MovingObstacle {
            shape: Shape::Ellipse { rx: 3.0, ry: 2.0 },
            path: vec![
                path_point(10.0, 20.0, 20.0, 0.0),
                path_point(20.0, 40.0, 20.0, 90.0),
                path_point(40.0, 40.0, 60.0, 90.0),
            ],
            looped: false,
        };
        let is = |(x, y, r): (f64, f64, f64), (ex, ey, er): (f64, f64, f64)| {
            assert!(
                close(x, ex) && close(y, ey) && close(r, er),
                "({x}, {y}, {r}) vs ({ex}, {ey}, {er})"
            )
        };
        is(m.pose_at(15.0), (30.0, 20.0, PI / 4.0));
        is(m.pose_at(30.0), (40.0, 40.0, PI / 2.0));
        is(m.pose_at(20.0), (40.0, 20.0, PI / 2.0));
        is(m.pose_at(10.0), (20.0, 20.0, 0.0));
        is(m.pose_at(-5.0), (20.0, 20.0, 0.0));
        is(m.pose_at(40.0), (40.0, 60.0, PI / 2.0));
        is(m.pose_at(1e6), (40.0, 60.0, PI / 2.0));
        is(m.pose_at(f64::NAN), (20.0, 20.0, 0.0));
        // Looped: period 30 from t = 10.
        m.looped = true;
        is(m.pose_at(45.0), (30.0, 20.0, PI / 4.0));
        is(m.pose_at(5.0), (40.0, 50.0, PI / 2.0));
        is(m.pose_at(40.0), (20.0, 20.0, 0.0));
        is(m.pose_at(30.0 + 3.0 * 30.0), (40.0, 40.0, PI / 2.0));

        // The outline goes along: at t = 15 the ellipse is centred at (30, 20), turned 45°.
        m.looped = false;
        let o = m.outline_at(15.0);
        let (cx, cy) = o
            .iter()
            .fold((0.0, 0.0), |(sx, sy), p| (sx + p[0], sy + p[1]));
        assert!(close(cx / o.len() as f64, 30.0) && close(cy / o.len() as f64, 20.0));
        assert!(close(o[0][0], 30.0 + 3.0 / 2f64.sqrt()), "{:?}", o[0]);

        // And the world sees it at that time only.
        let mut w = WorldSpec::new(100.0, 100.0);
        w.moving.push(m);
        assert!(w.validate().is_ok());
        assert!(w.is_occupied(30.0, 20.0, 15.0) && !w.is_occupied(20.0, 20.0, 15.0));
        assert!(w.is_occupied(20.0, 20.0, 10.0) && !w.is_occupied(30.0, 20.0, 10.0));
        let spec = GridSpec::square(100.0, 100).unwrap();
        assert_ne!(w.truth(spec, 10.0).unwrap(), w.truth(spec, 15.0).unwrap());
    }
}
