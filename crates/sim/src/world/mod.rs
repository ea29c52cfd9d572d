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

// Each part is a private module and everything public is re-exported here, so the public paths
// stay `world::*`.
mod occupancy;
mod paper;
mod parse;
mod spec;
mod validate;

#[cfg(test)]
mod fixtures;

pub use occupancy::Occupancy;
pub use paper::PaperShape;
pub use spec::{
    MovingObstacle, ObstacleSpec, PathPoint, Shape, TerrainPatch, WorldSpec, CURVE_VERTICES,
    DEFAULT_POTATO_DENT, MAX_POTATO_DENT, POTATO_ASPECT, POTATO_DENT_HALF_WIDTH,
};
pub use validate::WorldError;
