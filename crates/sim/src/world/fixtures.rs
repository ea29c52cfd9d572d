//! Small constructors the world's test modules share, so each test reads as the world it builds.

use super::spec::{ObstacleSpec, PathPoint, Shape, WorldSpec};

pub(super) fn rect(width: f64, height: f64) -> Shape {
    Shape::Rectangle { width, height }
}

pub(super) fn at(shape: Shape, x: f64, y: f64) -> ObstacleSpec {
    ObstacleSpec {
        shape,
        x,
        y,
        rotation_deg: 0.0,
    }
}

pub(super) fn world_with(obstacles: Vec<ObstacleSpec>) -> WorldSpec {
    WorldSpec {
        obstacles,
        ..WorldSpec::new(100.0, 100.0)
    }
}

pub(super) fn path_point(t: f64, x: f64, y: f64, rotation_deg: f64) -> PathPoint {
    PathPoint {
        t,
        x,
        y,
        rotation_deg,
    }
}
