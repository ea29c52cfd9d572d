//! The world *description*: bounds and bounding wall, static obstacles (rectangle, triangle,
//! ellipse, concave "potato", arbitrary simple polygon), terrain patches with a traction factor and
//! moving obstacles on timed paths. It is plain serde data, loadable from TOML, validated with
//! errors that name the offending field, and rasterised to a ground-truth grid at any resolution.
//!
//! This module owns the geometry of the world and nothing else: the physics scene is built *from*
//! these outlines elsewhere, and no Rapier type appears here. Every curved shape is a fixed
//! 64-vertex polygon, so the truth grid, the physics and the viewer all see exactly the same
//! outline.
//!
//! Conventions: world coordinates are continuous `f64` over `[0, width] × [0, height]`, y up (row 0
//! of a grid is at the bottom); angles are degrees in files and radians in code, counter-clockwise
//! positive; time is in seconds of the mission clock.
//!
//! A world in TOML. The shape's fields sit beside the obstacle's own (`shape = "..."` selects the
//! kind); unknown keys are rejected everywhere:
//!
//! ```
//! # use mdl_sim::world::WorldSpec;
//! let world = WorldSpec::from_toml_str(r#"
//! width = 100.0
//! height = 100.0
//! wall_thickness = 1.0          # optional, default 1; 0 = no wall
//!
//! [[obstacles]]
//! shape = "rectangle"           # centred on (x, y)
//! width = 20.0
//! height = 10.0
//! x = 30.0
//! y = 30.0
//! rotation_deg = 15.0           # optional, default 0
//!
//! [[obstacles]]
//! shape = "potato"              # dent optional, default 0.3
//! radius = 12.0
//! x = 70.0
//! y = 65.0
//!
//! [[obstacles]]
//! shape = "polygon"             # local coordinates, rotated about (0, 0) then moved to (x, y)
//! points = [[0, 0], [10, 0], [10, 10], [5, 4], [0, 10]]
//! x = 20.0
//! y = 70.0
//!
//! [[terrain]]                   # axis-aligned; the last listed patch containing a point wins
//! x0 = 40.0
//! y0 = 5.0
//! x1 = 95.0
//! y1 = 25.0
//! traction = 2.0                # multiplies traction loss; 1 = normal
//!
//! [[moving]]
//! shape = "ellipse"
//! rx = 3.0
//! ry = 2.0
//! looped = true                 # optional, default false
//! path = [
//!   { t = 0, x = 60, y = 40 },
//!   { t = 200, x = 90, y = 40, rotation_deg = 90 },
//!   { t = 400, x = 60, y = 40 },
//! ]
//! "#).unwrap();
//! assert!(world.is_occupied(30.0, 30.0, 0.0));
//! assert_eq!(world.traction_at(50.0, 10.0), 2.0);
//! ```

use crate::geometry::{
    cross, first_self_intersection, make_ccw, signed_area, transform_all, Point, PreparedPolygon,
};
use crate::raster::Scanline;
use mdl_core::bounds::{Bound, MAX_PATH_TIME};
use mdl_core::math;
use mdl_core::{GridError, GridSpec, TruthGrid, FREE, OCCUPIED};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use thiserror::Error;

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

/// A world description that failed to parse or validate: which field, and why. Displays as one line,
/// `field: why`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {why}")]
pub struct WorldError {
    /// Path of the offending field as written in a world file, e.g. `obstacles[2].x`, or the TOML
    /// line and column of a parse error.
    pub field: String,
    pub why: String,
}

impl WorldError {
    fn new(field: impl Into<String>, why: impl Into<String>) -> Self {
        WorldError {
            field: field.into(),
            why: why.into(),
        }
    }
}

/// The whole world: bounds, wall, static obstacles, terrain and moving obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    pub width: f64,
    pub height: f64,
    /// Thickness of the bounding wall, which fills the band of this thickness just inside the
    /// bounds; 0 means no wall (the outside of the bounds is still occupied).
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub terrain: Vec<TerrainPatch>,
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
    #[serde(flatten)]
    pub shape: Shape,
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub rotation_deg: f64,
}

/// The outline of an obstacle in its own coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Centred on the local origin.
    Rectangle { width: f64, height: f64 },
    /// Three corners in local coordinates, either orientation.
    Triangle { points: [[f64; 2]; 3] },
    /// Centred on the local origin, semi-axes along local x and y.
    Ellipse { rx: f64, ry: f64 },
    /// The dissertation's potato (§5.2.1): an elongated ellipsoid with one concave side. `radius`
    /// is the long semi-axis (local x), the short one is [`POTATO_ASPECT`] × `radius`, and the +y
    /// side carries a smooth dent `dent × radius` deep and `2 × POTATO_DENT_HALF_WIDTH × radius`
    /// wide. `dent` is in `[0, MAX_POTATO_DENT)`; 0 gives a plain ellipse.
    Potato {
        radius: f64,
        #[serde(default = "default_dent")]
        dent: f64,
    },
    /// At least three points in local coordinates, either orientation, forming a simple polygon.
    Polygon { points: Vec<[f64; 2]> },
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
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    pub traction: f64,
}

impl TerrainPatch {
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
    pub path: Vec<PathPoint>,
    #[serde(default)]
    pub looped: bool,
}

/// One timed pose of a moving obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPoint {
    /// Seconds of the mission clock; strictly increasing along a path.
    pub t: f64,
    pub x: f64,
    pub y: f64,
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

/// The objects of the dissertation's experiment one (Fig. 33; §5.2.1 names the potato, triangle
/// and rectangle, and its results also mention an ellipsoid).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PaperShape {
    Rectangle,
    Ellipse,
    Triangle,
    Potato,
}

impl PaperShape {
    pub const ALL: [PaperShape; 4] = [
        PaperShape::Rectangle,
        PaperShape::Ellipse,
        PaperShape::Triangle,
        PaperShape::Potato,
    ];

    /// This project's dimensions for the object (the dissertation gives none): about 40 units
    /// across, leaving a clearance of 20 or more to the wall so a radius-5 robot can circle it.
    pub fn shape(self) -> Shape {
        match self {
            PaperShape::Rectangle => Shape::Rectangle {
                width: 40.0,
                height: 24.0,
            },
            PaperShape::Ellipse => Shape::Ellipse { rx: 20.0, ry: 13.0 },
            // 35 wide, centroid at the origin, corners of about 30°, 78° and 72°: the acute one
            // points along +x.
            PaperShape::Triangle => Shape::Triangle {
                points: [[-13.0, -6.0], [22.0, -6.0], [-9.0, 12.0]],
            },
            PaperShape::Potato => Shape::Potato {
                radius: 18.0,
                dent: DEFAULT_POTATO_DENT,
            },
        }
    }
}

/// A frozen view of which points are occupied at one instant: wall, bounds and every obstacle's
/// outline with its bounding box, computed once so many queries (a truth grid, placement checks)
/// cost a few comparisons each.
#[derive(Debug, Clone)]
pub struct Occupancy {
    width: f64,
    height: f64,
    wall: f64,
    polygons: Vec<PreparedPolygon>,
}

impl Occupancy {
    /// Whether (x, y) is outside the bounds, in the wall band or inside an obstacle. A point on the
    /// wall's inner face is free; a NaN coordinate counts as occupied.
    #[inline]
    pub fn is_occupied(&self, x: f64, y: f64) -> bool {
        if !(x >= 0.0 && x <= self.width && y >= 0.0 && y <= self.height) {
            return true;
        }
        let w = self.wall;
        if w > 0.0 && (x < w || x > self.width - w || y < w || y > self.height - w) {
            return true;
        }
        self.polygons.iter().any(|p| p.contains(x, y))
    }

    /// The part of [`Occupancy::is_occupied`]'s bounds and wall rules that looks at x alone: `x` is
    /// outside `[0, width]` or in the left or right wall band. Together with
    /// [`Occupancy::frame_y`] it is exactly the rule there, split because
    /// `!(a && b) == !a || !b` and `w > 0 && (p || q) == (w > 0 && p) || (w > 0 && q)`.
    fn frame_x(&self, x: f64) -> bool {
        let w = self.wall;
        !(x >= 0.0 && x <= self.width) || (w > 0.0 && (x < w || x > self.width - w))
    }

    /// [`Occupancy::frame_x`] for y: outside `[0, height]` or in the bottom or top wall band.
    fn frame_y(&self, y: f64) -> bool {
        let w = self.wall;
        !(y >= 0.0 && y <= self.height) || (w > 0.0 && (y < w || y > self.height - w))
    }

    /// [`Occupancy::is_occupied`] at every cell centre of `spec`, the same bits as asking cell by
    /// cell, in time proportional to the edges times the rows they cross plus the cells rather
    /// than cells times outline points (see [`crate::raster`]). A row whose centre line is in the
    /// wall or outside the bounds is occupied whole; any other row starts as a copy of the wall and
    /// bounds columns and gets the polygons' inside runs filled in.
    fn rasterise(&self, spec: GridSpec) -> Result<TruthGrid, GridError> {
        spec.validate()?;
        let width = spec.width as usize;
        let frame_row: Vec<u8> = (0..spec.width)
            .map(|ix| {
                if self.frame_x(spec.cell_center(ix, 0).0) {
                    OCCUPIED
                } else {
                    FREE
                }
            })
            .collect();
        let mut occupied = vec![FREE; spec.cells()];
        let mut scanline = Scanline::new(spec, &self.polygons);
        for (iy, row) in (0..spec.height).zip(occupied.chunks_exact_mut(width)) {
            let whole = self.frame_y(spec.cell_center(0, iy).1);
            let runs = scanline.row(iy, !whole);
            if whole {
                row.fill(OCCUPIED);
                continue;
            }
            row.copy_from_slice(&frame_row);
            for &(start, end) in runs {
                row[start as usize..end as usize].fill(OCCUPIED);
            }
        }
        Ok(TruthGrid { spec, occupied })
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

    /// Experiment one (§5.2.1): the 100 × 100 world, wall 1, one object centred at (50, 50),
    /// unrotated. Sizes are in [`PaperShape::shape`].
    pub fn paper_single(shape: PaperShape) -> Self {
        let mut world = WorldSpec::new(100.0, 100.0);
        world.obstacles.push(ObstacleSpec {
            shape: shape.shape(),
            x: 50.0,
            y: 50.0,
            rotation_deg: 0.0,
        });
        world
    }

    /// Experiment two (§5.2.2, Fig. 35): the 100 × 100 world, wall 1, three objects spread over it.
    /// This project's layout (the dissertation gives no numbers): a potato upper left, a rotated
    /// rectangle upper right and a triangle lower middle, with at least 14 units between any two
    /// objects and between each object and the wall, so radius-5 robots pass everywhere. The lower
    /// corners are left open for starting robots.
    pub fn paper_three_objects() -> Self {
        let mut world = WorldSpec::new(100.0, 100.0);
        world.obstacles = vec![
            ObstacleSpec {
                shape: Shape::Potato {
                    radius: 13.0,
                    dent: DEFAULT_POTATO_DENT,
                },
                x: 29.0,
                y: 71.0,
                rotation_deg: -20.0,
            },
            ObstacleSpec {
                shape: Shape::Rectangle {
                    width: 22.0,
                    height: 14.0,
                },
                x: 70.0,
                y: 71.0,
                rotation_deg: 30.0,
            },
            ObstacleSpec {
                shape: Shape::Triangle {
                    points: [[-15.0, -8.0], [18.0, -8.0], [-3.0, 16.0]],
                },
                x: 50.0,
                y: 30.0,
                rotation_deg: 0.0,
            },
        ];
        world
    }

    /// Parses a world from TOML and validates it. Parse errors (unknown key, wrong type, bad
    /// syntax) carry toml's message and its line and column.
    pub fn from_toml_str(s: &str) -> Result<WorldSpec, WorldError> {
        let world: WorldSpec = toml::from_str(s).map_err(|e| toml_error(s, &e))?;
        world.validate()?;
        Ok(world)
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

    /// Occupancy at time `t`, prepared for many queries.
    pub fn occupancy_at(&self, t: f64) -> Occupancy {
        let polygons = self
            .static_outlines()
            .into_iter()
            .chain(self.moving.iter().map(|m| m.outline_at(t)))
            .map(PreparedPolygon::new)
            .collect();
        Occupancy {
            width: self.width,
            height: self.height,
            wall: self.wall_thickness,
            polygons,
        }
    }

    /// Whether (x, y) is occupied at time `t`: outside the bounds, in the wall band, inside a
    /// static obstacle or inside a moving obstacle where it is at `t`. For many points use
    /// [`WorldSpec::occupancy_at`] once instead.
    pub fn is_occupied(&self, x: f64, y: f64, t: f64) -> bool {
        self.occupancy_at(t).is_occupied(x, y)
    }

    /// Ground truth on `spec` at time `t`: each cell is occupied if its centre is (by
    /// [`Occupancy::is_occupied`], bit for bit), computed row by row with a scanline so that
    /// large outlines on large grids stay cheap.
    pub fn truth(&self, spec: GridSpec, t: f64) -> Result<TruthGrid, GridError> {
        self.occupancy_at(t).rasterise(spec)
    }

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

/// toml's error as one line: its message (which names the key for unknown fields) with the line
/// and column and the offending source line, in place of toml's multi-line snippet.
fn toml_error(src: &str, e: &toml::de::Error) -> WorldError {
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    let Some(span) = e.span() else {
        return WorldError::new("TOML", message);
    };
    let start = span.start.min(src.len());
    let line_start = src[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_no = src[..start].matches('\n').count() + 1;
    let column = src[line_start..start].chars().count() + 1;
    let line = src[line_start..].lines().next().unwrap_or("").trim();
    let line: String = if line.chars().count() > 60 {
        line.chars().take(57).chain("...".chars()).collect()
    } else {
        line.to_string()
    };
    // Errors inside a flattened obstacle are reported at its table header, not at the key.
    let place = if line.starts_with('[') {
        "in the table"
    } else {
        "at"
    };
    WorldError::new(
        format!("TOML line {line_no}, column {column}"),
        format!("{message} ({place} `{line}`)"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{outline_distance, reflex_vertices, BBox};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn rect(width: f64, height: f64) -> Shape {
        Shape::Rectangle { width, height }
    }

    fn at(shape: Shape, x: f64, y: f64) -> ObstacleSpec {
        ObstacleSpec {
            shape,
            x,
            y,
            rotation_deg: 0.0,
        }
    }

    fn world_with(obstacles: Vec<ObstacleSpec>) -> WorldSpec {
        WorldSpec {
            obstacles,
            ..WorldSpec::new(100.0, 100.0)
        }
    }

    fn path_point(t: f64, x: f64, y: f64, rotation_deg: f64) -> PathPoint {
        PathPoint {
            t,
            x,
            y,
            rotation_deg,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    /// The validation error, which must name `field` and read as one line.
    fn expect_error(world: &WorldSpec, field: &str) -> WorldError {
        let e = world.validate().expect_err("the world should be rejected");
        assert_eq!(e.field, field, "wrong field in `{e}`");
        let line = e.to_string();
        assert!(line.starts_with(field) && !line.contains('\n'), "{line}");
        e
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
    fn is_occupied_inside_and_outside_each_shape() {
        let single = |s| WorldSpec::paper_single(s);
        type Points = &'static [(f64, f64)];
        let cases: [(PaperShape, Points, Points); 4] = [
            (
                PaperShape::Rectangle,
                &[(50.0, 50.0), (69.0, 61.0), (31.0, 39.0)],
                &[(71.0, 50.0), (50.0, 63.0), (29.0, 37.0)],
            ),
            (
                // (x/20)² + (y/13)²: 0.84 inside, 1.15 outside.
                PaperShape::Ellipse,
                &[(62.0, 59.0), (69.0, 50.0), (50.0, 62.0)],
                &[(65.0, 60.0), (71.0, 50.0), (50.0, 63.5)],
            ),
            (
                // Near the acute corner: the edge from (22, −6) to (−9, 12) passes y = −3.68 at
                // x = 18, so (18, −5) is inside and (18, −3) outside.
                PaperShape::Triangle,
                &[(50.0, 50.0), (68.0, 45.0), (42.0, 60.0)],
                &[(68.0, 47.0), (38.0, 60.0), (50.0, 43.0)],
            ),
            (
                // Dent top at y = R·(0.7 − 0.3) = 7.2, shoulder at x = ±9 near y = 10.9, bottom at
                // −12.6. (50, 58) is inside the plain ellipse but in the dent.
                PaperShape::Potato,
                &[(50.0, 56.0), (41.0, 59.0), (50.0, 38.0), (67.0, 50.0)],
                &[(50.0, 58.0), (50.0, 37.0), (69.0, 50.0)],
            ),
        ];
        for (shape, inside, outside) in cases {
            let w = single(shape);
            for &(x, y) in inside {
                assert!(
                    w.is_occupied(x, y, 0.0),
                    "{shape:?} ({x}, {y}) should be inside"
                );
            }
            for &(x, y) in outside {
                assert!(
                    !w.is_occupied(x, y, 0.0),
                    "{shape:?} ({x}, {y}) should be free"
                );
            }
        }
        // A notched polygon: the notch above (5, 4) is free.
        let notch = Shape::Polygon {
            points: vec![
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 10.0],
                [5.0, 4.0],
                [0.0, 10.0],
            ],
        };
        let w = world_with(vec![at(notch, 20.0, 70.0)]);
        assert!(w.is_occupied(22.0, 72.0, 0.0));
        assert!(w.is_occupied(21.0, 78.0, 0.0));
        assert!(!w.is_occupied(25.0, 78.0, 0.0));
        assert!(!w.is_occupied(31.0, 75.0, 0.0));
    }

    #[test]
    fn wall_band_and_outside_bounds() {
        let mut w = WorldSpec::new(100.0, 50.0);
        w.wall_thickness = 2.0;
        for (x, y) in [(1.0, 25.0), (98.5, 25.0), (50.0, 0.5), (50.0, 49.0)] {
            assert!(w.is_occupied(x, y, 0.0), "({x}, {y}) is in the wall");
        }
        for (x, y) in [(2.5, 25.0), (97.5, 25.0), (50.0, 2.5), (50.0, 47.5)] {
            assert!(!w.is_occupied(x, y, 0.0), "({x}, {y}) is inside the wall");
        }
        for (x, y) in [(-0.1, 25.0), (100.1, 25.0), (50.0, -3.0), (50.0, 51.0)] {
            assert!(w.is_occupied(x, y, 0.0), "({x}, {y}) is outside the bounds");
        }
        assert!(w.is_occupied(f64::NAN, 25.0, 0.0));
        w.wall_thickness = 0.0;
        assert!(!w.is_occupied(0.1, 0.1, 0.0));
        assert!(w.is_occupied(-0.1, 0.1, 0.0));
    }

    #[test]
    fn truth_of_rectangle_counts_cells_by_hand() {
        // 100 × 100 at 0.5 per cell (200 × 200): cell centres at 0.25 + 0.5·i. The wall (x < 1 or
        // x > 99) takes 2 cells on each side: 200² − 196² = 1584 cells. A 10 × 4 rectangle
        // centred at (30, 20) spans x 25..35 (columns 50..=69) and y 18..22 (rows 36..=43):
        // 20 × 8 = 160 cells.
        let w = world_with(vec![at(rect(10.0, 4.0), 30.0, 20.0)]);
        let spec = GridSpec::square(100.0, 200).unwrap();
        let truth = w.truth(spec, 0.0).unwrap();
        let occupied = |ix, iy| truth.occupied[spec.index(ix, iy)] == mdl_core::OCCUPIED;
        let count = truth.occupied.iter().filter(|&&v| v == 255).count();
        assert_eq!(count, 1584 + 160);
        assert!(truth.occupied.iter().all(|&v| v == 0 || v == 255));
        // Corners of the rectangle and the cells just beyond them.
        assert!(occupied(50, 36) && occupied(69, 36) && occupied(50, 43) && occupied(69, 43));
        assert!(!occupied(49, 36) && !occupied(70, 43) && !occupied(50, 35) && !occupied(69, 44));
        // Row 0 is at the bottom: the mirrored rows (156..=163) are free.
        assert!(!occupied(60, 159));
        // Wall band: columns/rows 0, 1 and 198, 199.
        assert!(occupied(1, 100) && !occupied(2, 100) && occupied(198, 100) && !occupied(197, 100));
        assert!(occupied(100, 0) && occupied(100, 199) && !occupied(100, 2));
    }

    #[test]
    fn truth_of_centred_rectangle_at_1000_squared() {
        // 0.1 per cell: the 40 × 24 rectangle at (50, 50) covers columns 300..=699 and rows
        // 380..=619, 400 × 240 = 96000 cells; the wall 10 cells a side, 1000² − 980² = 39600.
        let w = WorldSpec::paper_single(PaperShape::Rectangle);
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let start = std::time::Instant::now();
        let truth = w.truth(spec, 0.0).unwrap();
        eprintln!("1000² truth took {:?}", start.elapsed());
        let count = truth.occupied.iter().filter(|&&v| v == 255).count();
        assert_eq!(count, 96_000 + 39_600);
        assert_eq!(truth.occupied[spec.index(300, 380)], 255);
        assert_eq!(truth.occupied[spec.index(299, 380)], 0);
        assert_eq!(truth.occupied[spec.index(699, 619)], 255);
        assert_eq!(truth.occupied[spec.index(699, 620)], 0);
    }

    /// The truth as it was first computed, and as the scanline must reproduce bit for bit: every
    /// cell centre asked of [`Occupancy::is_occupied`] in turn.
    fn per_cell_truth(w: &WorldSpec, spec: GridSpec, t: f64) -> TruthGrid {
        let occupancy = w.occupancy_at(t);
        TruthGrid::from_fn(spec, |x, y| occupancy.is_occupied(x, y)).unwrap()
    }

    /// Asserts that the scanline truth equals the per-cell one, naming the first cell that differs.
    fn assert_truth_matches_per_cell(w: &WorldSpec, spec: GridSpec, t: f64) {
        let fast = w.truth(spec, t).unwrap();
        let slow = per_cell_truth(w, spec, t);
        if let Some(i) = (0..spec.cells()).find(|&i| fast.occupied[i] != slow.occupied[i]) {
            let (ix, iy) = (
                (i % spec.width as usize) as u32,
                (i / spec.width as usize) as u32,
            );
            let (x, y) = spec.cell_center(ix, iy);
            panic!(
                "cell ({ix}, {iy}) at ({x:?}, {y:?}): scanline {} vs per cell {} on {spec:?}",
                fast.occupied[i], slow.occupied[i]
            );
        }
        assert_eq!(fast, slow);
    }

    #[test]
    fn truth_matches_per_cell_on_paper_worlds_at_their_grid_and_finer() {
        let mut worlds: Vec<WorldSpec> = PaperShape::ALL
            .iter()
            .map(|&s| WorldSpec::paper_single(s))
            .collect();
        worlds.push(WorldSpec::paper_three_objects());
        for w in &worlds {
            for cells in [100, 200, 300, 400] {
                let res = 100.0 / cells as f64;
                // Origin 0 puts centres at odd multiples of res/2; shifting by half a cell puts
                // them on the integers, so on the rectangles' and triangles' edges and corners.
                for origin in [0.0, -res / 2.0] {
                    let spec = GridSpec::new(cells, cells, res, origin, origin).unwrap();
                    assert_truth_matches_per_cell(w, spec, 0.0);
                }
            }
        }
    }

    #[test]
    fn truth_matches_per_cell_on_centres_exactly_on_edges_and_vertices() {
        // Integer outlines, unrotated so they stay exact, sampled at 1, 2 and 4 cells a unit with
        // centres on .5, on the integers and on the quarters: every kind of tie between a centre
        // and an edge, a vertex, a horizontal edge and the wall's faces.
        let notch = Shape::Polygon {
            points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [3.0, 2.0], [0.0, 6.0]],
        };
        let diamond = Shape::Polygon {
            points: vec![[0.0, -3.0], [3.0, 0.0], [0.0, 3.0], [-3.0, 0.0]],
        };
        let comb = Shape::Polygon {
            points: vec![
                [0.0, 0.0],
                [7.0, 0.0],
                [7.0, 5.0],
                [6.0, 5.0],
                [6.0, 1.0],
                [4.0, 1.0],
                [4.0, 5.0],
                [3.0, 5.0],
                [3.0, 1.0],
                [1.0, 1.0],
                [1.0, 5.0],
                [0.0, 5.0],
            ],
        };
        let mut w = WorldSpec::new(30.0, 20.0);
        w.obstacles = vec![
            at(rect(4.0, 2.0), 5.0, 5.0),
            // Overlapping the first, and sharing edges with it.
            at(rect(2.0, 4.0), 7.0, 5.0),
            at(notch, 12.0, 3.0),
            at(diamond, 24.0, 6.0),
            at(comb, 3.0, 11.0),
            at(
                Shape::Triangle {
                    points: [[0.0, 0.0], [5.0, 0.0], [0.0, 3.0]],
                },
                15.0,
                13.0,
            ),
        ];
        assert_eq!(w.validate(), Ok(()));
        for per_unit in [1u32, 2, 4] {
            let res = 1.0 / per_unit as f64;
            for origin in [0.0, -res / 2.0, -res / 4.0, -1.0, -res] {
                for wall in [0.0, 1.0, 0.75] {
                    w.wall_thickness = wall;
                    // One cell more than the world on each side, so rows and columns outside
                    // the bounds and on the bounds themselves are sampled too.
                    let spec = GridSpec::new(
                        32 * per_unit,
                        22 * per_unit,
                        res,
                        origin - 1.0,
                        origin - 1.0,
                    )
                    .unwrap();
                    assert_truth_matches_per_cell(&w, spec, 0.0);
                }
            }
        }
    }

    #[test]
    fn truth_matches_per_cell_on_non_finite_input() {
        // The truth of a world that was never validated, and of grids whose far centres overflow
        // to infinity, still follows is_occupied's rules: a NaN vertex never counts as a
        // crossing, a NaN bound or wall occupies what its comparisons say.
        let mut w = world_with(vec![at(rect(10.0, 10.0), 30.0, 30.0)]);
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [10.0, f64::NAN], [10.0, 10.0], [0.0, 10.0]],
            },
            60.0,
            60.0,
        ));
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [f64::INFINITY, 5.0], [0.0, 10.0]],
            },
            60.0,
            20.0,
        ));
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![
                    [0.0, 0.0],
                    [5.0, f64::NEG_INFINITY],
                    [10.0, 0.0],
                    [5.0, 5.0],
                ],
            },
            10.0,
            80.0,
        ));
        let grids = [
            GridSpec::square(100.0, 50).unwrap(),
            GridSpec::new(40, 40, 1e307, -1e308, -1e308).unwrap(),
            GridSpec::new(40, 40, 4.0, -20.0, -20.0).unwrap(),
        ];
        for spec in grids {
            assert_truth_matches_per_cell(&w, spec, 0.0);
            let mut odd = w.clone();
            odd.wall_thickness = f64::NAN;
            assert_truth_matches_per_cell(&odd, spec, 0.0);
            odd.width = f64::NAN;
            assert_truth_matches_per_cell(&odd, spec, 0.0);
        }
    }

    #[test]
    fn truth_keeps_the_bounding_box_test_where_rounding_puts_a_crossing_beyond_it() {
        // Two triangles (found by search) with an edge whose rounded crossing lands just outside
        // the polygon's x range, one past its right end by two ulps, one past its left end. At a
        // centre between the box and that crossing the crossing number alone says "inside"; the
        // bounding box in front of it (PreparedPolygon::contains) says "outside", and so must the
        // truth.
        let right = vec![
            [63.06461730582791, 67.16999479937711],
            [14.980714288603156, 78.42943062664033],
            [14.0, 50.0],
        ];
        let right_probe = [63.06461730582791f64.next_up(), 67.16999479937711];
        let left = vec![
            [12.27183577765186, 86.146537467723],
            [73.46766845928934, 18.64169346533813],
            [80.0, 88.0],
        ];
        let left_probe = [12.271835777651859, 86.14653746772298];
        for (points, [x, y]) in [(right, right_probe), (left, left_probe)] {
            assert!(crate::geometry::point_in_polygon(&points, x, y));
            let w = world_with(vec![at(Shape::Polygon { points }, 0.0, 0.0)]);
            assert!(!w.is_occupied(x, y, 0.0));
            let res = 1.0 / 1024.0 / 1024.0;
            for n in [1, 3] {
                let half = (n as f64 / 2.0) * res;
                let spec = GridSpec::new(n, n, res, x - half, y - half).unwrap();
                assert_eq!(spec.cell_center(n / 2, n / 2), (x, y));
                assert_truth_matches_per_cell(&w, spec, 0.0);
                assert_eq!(
                    w.truth(spec, 0.0).unwrap().occupied[spec.index(n / 2, n / 2)],
                    0
                );
            }
        }
    }

    #[test]
    fn truth_of_a_large_outline_visits_each_edge_only_on_its_rows() {
        // A 10⁵-point circle over 1000 × 1000 cells: asked cell by cell this is ~10¹¹ steps (the
        // hang of issue 14). The scanline computes one crossing per edge and row it crosses, which
        // for a convex outline is two a row.
        let n = 100_000;
        let radius = 45.0;
        let points: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let (s, c) = math::sin_cos(TAU * k as f64 / n as f64);
                [radius * c, radius * s]
            })
            .collect();
        let w = world_with(vec![at(Shape::Polygon { points }, 50.0, 50.0)]);
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let before = crate::raster::CROSSINGS_COMPUTED.with(|c| c.get());
        let truth = w.truth(spec, 0.0).unwrap();
        let computed = crate::raster::CROSSINGS_COMPUTED.with(|c| c.get()) - before;
        // Rows whose centre lies strictly inside the circle's height: 5.05 ..= 94.95.
        let rows = (0..1000)
            .filter(|&iy| (spec.cell_center(0, iy).1 - 50.0).abs() < radius)
            .count() as u64;
        assert_eq!(computed, 2 * rows);
        // And the cells it marks are those of the circle (area π·45² / 0.01 cells, give or take
        // the cells the outline passes through) plus the wall's 39,600.
        let count = truth.occupied.iter().filter(|&&v| v == OCCUPIED).count() as f64;
        let disc = PI * radius * radius / 0.01;
        assert!(
            (count - 39_600.0 - disc).abs() < 2.0 * TAU * radius / 0.1,
            "{count}"
        );
        // Spot checks against the per-cell rule, near the outline where ties would show.
        let occupancy = w.occupancy_at(0.0);
        for iy in (0..1000).step_by(97) {
            for ix in (0..1000).step_by(13) {
                let (x, y) = spec.cell_center(ix, iy);
                let expect = occupancy.is_occupied(x, y);
                assert_eq!(truth.occupied[spec.index(ix, iy)] == OCCUPIED, expect);
            }
        }
    }

    /// Not a check but a measurement (hence ignored): the scanline against the per-cell path it
    /// replaced, on experiment two's world and on a 10⁵-point circle, both at 1000 × 1000 cells.
    /// The per-cell path on the big circle would take minutes, so it is timed on 10³- and
    /// 10⁴-point circles and scaled by the points, its cost per cell inside the circle's box.
    /// Run with `cargo test --release -p mdl-sim --lib time_truth -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn time_truth_scanline_against_per_cell() {
        use std::time::{Duration, Instant};
        fn best(mut f: impl FnMut()) -> Duration {
            (0..3)
                .map(|_| {
                    let start = Instant::now();
                    f();
                    start.elapsed()
                })
                .min()
                .unwrap()
        }
        let circle = |n: usize| {
            let points = (0..n)
                .map(|k| {
                    let (s, c) = math::sin_cos(TAU * k as f64 / n as f64);
                    [45.0 * c, 45.0 * s]
                })
                .collect();
            world_with(vec![at(Shape::Polygon { points }, 50.0, 50.0)])
        };
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let exp2 = WorldSpec::paper_three_objects();
        let new = best(|| drop(exp2.truth(spec, 0.0).unwrap()));
        let old = best(|| drop(per_cell_truth(&exp2, spec, 0.0)));
        eprintln!("experiment two, 1000²: per cell {old:?}, scanline {new:?}");
        for n in [1_000, 10_000] {
            let w = circle(n);
            let new = best(|| drop(w.truth(spec, 0.0).unwrap()));
            // Seconds each: once is enough.
            let start = Instant::now();
            drop(per_cell_truth(&w, spec, 0.0));
            let old = start.elapsed();
            eprintln!(
                "{n}-point circle, 1000²: per cell {old:?} (so ~{:?} at 10⁵ points), scanline {new:?}",
                old * (100_000 / n) as u32
            );
        }
        let w = circle(100_000);
        let new = best(|| drop(w.truth(spec, 0.0).unwrap()));
        eprintln!("100000-point circle, 1000²: scanline {new:?}");
    }

    /// A shape for the comparison tests: every kind, integer-cornered ones among them so cell
    /// centres land on edges and vertices, and arbitrary vertex lists (simple or not — the crossing
    /// number is defined for any) including repeated points and horizontal edges.
    fn arb_shape() -> impl Strategy<Value = Shape> {
        let int_point = || prop::array::uniform2((-6i8..=6).prop_map(f64::from));
        prop_oneof![
            (1u8..=12, 1u8..=12).prop_map(|(w, h)| rect(f64::from(w), f64::from(h))),
            (0.3f64..12.0, 0.3f64..12.0).prop_map(|(w, h)| rect(w, h)),
            prop::array::uniform3(int_point()).prop_map(|points| Shape::Triangle { points }),
            prop::array::uniform3(prop::array::uniform2(-6.0f64..6.0))
                .prop_map(|points| Shape::Triangle { points }),
            (0.3f64..8.0, 0.3f64..8.0).prop_map(|(rx, ry)| Shape::Ellipse { rx, ry }),
            (1u8..=8, 1u8..=8).prop_map(|(rx, ry)| Shape::Ellipse {
                rx: f64::from(rx),
                ry: f64::from(ry)
            }),
            (0.3f64..8.0, 0.0f64..0.6).prop_map(|(radius, dent)| Shape::Potato { radius, dent }),
            prop::collection::vec(int_point(), 3..14).prop_map(|points| Shape::Polygon { points }),
            prop::collection::vec(prop::array::uniform2(-6.0f64..6.0), 3..14)
                .prop_map(|points| Shape::Polygon { points }),
            // Star-shaped, so simple, with many vertices.
            prop::collection::vec((0.05f64..1.0, 1.0f64..7.0), 5..60).prop_map(|spokes| {
                let total: f64 = spokes.iter().map(|s| s.0).sum();
                let mut angle = 0.0;
                let points = spokes
                    .iter()
                    .map(|&(gap, r)| {
                        angle += TAU * gap / total;
                        [r * math::cos(angle), r * math::sin(angle)]
                    })
                    .collect();
                Shape::Polygon { points }
            }),
        ]
    }

    /// A position: on the integers, on the halves, or anywhere.
    fn arb_coordinate(max: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            (0..=max as i32).prop_map(f64::from),
            (0..=2 * max as i32).prop_map(|k| f64::from(k) / 2.0),
            0.0..max,
        ]
    }

    fn arb_rotation() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(90.0),
            Just(180.0),
            Just(-90.0),
            Just(45.0),
            -360.0f64..360.0,
        ]
    }

    fn arb_obstacle(side: f64) -> impl Strategy<Value = ObstacleSpec> {
        (
            arb_shape(),
            arb_coordinate(side),
            arb_coordinate(side),
            arb_rotation(),
        )
            .prop_map(|(shape, x, y, rotation_deg)| ObstacleSpec {
                shape,
                x,
                y,
                rotation_deg,
            })
    }

    /// A cell size for the comparison tests: 1, 2, 3 or 4 cells a unit, or anything.
    fn arb_resolution() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(1.0),
            Just(0.5),
            Just(0.25),
            Just(1.0 / 3.0),
            0.1f64..2.0
        ]
    }

    /// A grid origin in cells: centres on the halves (0), on the integers (−½), on the quarters
    /// (−¼), or anywhere.
    fn arb_shift() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(-0.5), Just(-0.25), Just(-1.0), -2.0f64..1.0]
    }

    proptest! {
        #[test]
        fn truth_matches_per_cell_on_random_worlds(
            side in (8u8..=30).prop_map(f64::from),
            obstacles in proptest::collection::vec(arb_obstacle(30.0), 0..7),
            wall in prop_oneof![Just(0.0), Just(1.0), Just(0.5), 0.0f64..3.0],
            moving in proptest::option::of((arb_shape(), arb_coordinate(30.0), arb_coordinate(30.0), arb_rotation())),
            t in 0.0f64..10.0,
            res in arb_resolution(),
            shift in (arb_shift(), arb_shift()),
            extra in 0u32..3,
        ) {
            // Obstacles may reach past the bounds or overlap one another: the rule is the same.
            let mut w = WorldSpec::new(side, side);
            w.wall_thickness = wall;
            w.obstacles = obstacles;
            if let Some((shape, x, y, rot)) = moving {
                w.moving.push(MovingObstacle {
                    shape,
                    path: vec![
                        path_point(0.0, side / 2.0, side / 2.0, 0.0),
                        path_point(10.0, x, y, rot),
                    ],
                    looped: false,
                });
            }
            // The grid covers the world and a little beyond, so the bounds and the rows and
            // columns outside them are sampled too.
            let (ox, oy) = (shift.0 * res, shift.1 * res);
            let cells = |o: f64| (((side - o) / res).ceil() as u32 + extra).clamp(1, 200);
            let spec = GridSpec::new(cells(ox), cells(oy), res, ox, oy).unwrap();
            let fast = w.truth(spec, t).unwrap();
            let slow = per_cell_truth(&w, spec, t);
            prop_assert!(fast == slow, "scanline and per-cell truth differ on {:?}", spec);
        }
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

    #[test]
    fn toml_errors_name_the_key_and_line() {
        let cases = [
            ("width = 100.0\nheight = 100.0\ncolour = 3\n", "colour", 3),
            (
                "width = 100.0\nheight = 100.0\n[[obstacles]]\nshape = \"rectangle\"\nwidth = 4.0\nheight = 4.0\nx = 50.0\ny = 50.0\ncolor = \"red\"\n",
                "color",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[terrain]]\nx0 = 0\ny0 = 0\nx1 = 5\ny1 = 5\ntraction = 1\nfriction = 2\n",
                "friction",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[moving]]\nshape = \"ellipse\"\nrx = 1\nry = 1\npath = [{ t = 0, x = 50, y = 50, speed = 1 }]\n",
                "speed",
                0,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[moving]]\nshape = \"ellipse\"\nrx = 1\nry = 1\nspeed = 2\npath = [{ t = 0, x = 50, y = 50 }]\n",
                "speed",
                3,
            ),
            (
                "width = 100.0\nheight = 100.0\n[[obstacles]]\nshape = \"hexagon\"\nx = 50.0\ny = 50.0\n",
                "hexagon",
                0,
            ),
            ("width = \"wide\"\nheight = 100.0\n", "width", 1),
        ];
        for (src, key, line) in cases {
            let e = WorldSpec::from_toml_str(src).expect_err(src);
            let msg = e.to_string();
            assert!(msg.contains(key), "`{msg}` does not name `{key}`");
            assert!(!msg.contains('\n'), "{msg}");
            if line > 0 {
                assert!(e.field.starts_with(&format!("TOML line {line},")), "{msg}");
            }
        }
        // A file that parses but does not validate gives the validation error.
        let e = WorldSpec::from_toml_str("width = -1.0\nheight = 100.0\n").unwrap_err();
        assert_eq!(e.field, "width");
    }

    #[test]
    fn toml_defaults_apply() {
        let w = WorldSpec::from_toml_str(
            "width = 50\nheight = 40\n[[obstacles]]\nshape = \"potato\"\nradius = 5\nx = 25\ny = 20\n",
        )
        .unwrap();
        assert_eq!(w.wall_thickness, 1.0);
        assert_eq!(w.obstacles[0].rotation_deg, 0.0);
        assert_eq!(
            w.obstacles[0].shape,
            Shape::Potato {
                radius: 5.0,
                dent: DEFAULT_POTATO_DENT
            }
        );
        assert!(w.terrain.is_empty() && w.moving.is_empty());
    }

    #[test]
    fn presets_round_trip_through_toml() {
        let mut worlds: Vec<WorldSpec> = PaperShape::ALL
            .iter()
            .map(|&s| WorldSpec::paper_single(s))
            .collect();
        worlds.push(WorldSpec::paper_three_objects());
        let mut busy = WorldSpec::paper_three_objects();
        busy.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [3.0, 2.0], [0.0, 6.0]],
            },
            5.0,
            40.0,
        ));
        busy.terrain.push(TerrainPatch {
            x0: 5.0,
            y0: 5.0,
            x1: 40.0,
            y1: 15.0,
            traction: 2.5,
        });
        busy.moving.push(MovingObstacle {
            shape: Shape::Ellipse { rx: 2.0, ry: 1.5 },
            path: vec![
                path_point(0.0, 10.0, 50.0, 0.0),
                path_point(100.0, 10.0, 90.0, 45.0),
                path_point(200.0, 10.0, 50.0, 0.0),
            ],
            looped: true,
        });
        worlds.push(busy);
        for w in worlds {
            assert_eq!(w.validate(), Ok(()));
            let text = toml::to_string(&w).unwrap();
            let back = WorldSpec::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(back, w, "{text}");
        }
    }

    #[test]
    fn presets_leave_room_for_radius_5_robots() {
        // Distance from a polygon to the wall's inner face: its extremes are at vertices.
        let to_wall = |o: &[Point], w: &WorldSpec| {
            let t = w.wall_thickness;
            o.iter()
                .map(|p| {
                    (p[0] - t)
                        .min(w.width - t - p[0])
                        .min(p[1] - t)
                        .min(w.height - t - p[1])
                })
                .fold(f64::INFINITY, f64::min)
        };
        for s in PaperShape::ALL {
            let w = WorldSpec::paper_single(s);
            assert_eq!(w.validate(), Ok(()));
            assert_eq!((w.width, w.height, w.wall_thickness), (100.0, 100.0, 1.0));
            let o = w.obstacle_outline(0);
            assert!(to_wall(&o, &w) >= 20.0, "{s:?}: {}", to_wall(&o, &w));
            // The object is about 35–40 across.
            let b = BBox::of(&o);
            let across = b.max[0] - b.min[0];
            assert!((34.0..=40.0).contains(&across), "{s:?} is {across} wide");
        }
        let w = WorldSpec::paper_three_objects();
        assert_eq!(w.validate(), Ok(()));
        let outlines = w.static_outlines();
        assert_eq!(outlines.len(), 3);
        for (i, o) in outlines.iter().enumerate() {
            assert!(to_wall(o, &w) >= 14.0, "object {i}: {}", to_wall(o, &w));
            for (j, q) in outlines.iter().enumerate().skip(i + 1) {
                let d = outline_distance(o, q);
                assert!(d >= 14.0, "objects {i} and {j} are {d} apart");
            }
        }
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
