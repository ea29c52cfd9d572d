//! Plane geometry on plain `[f64; 2]` points and polygons (vertex lists, closed implicitly): signed
//! area, orientation, point-in-polygon, segment crossing, simplicity and rigid transforms. The world
//! description uses it to validate and rasterise outlines; it holds no physics and no Rapier types.

// Each part is a private module and everything public is re-exported here, so the public paths
// stay `geometry::*`. `predicates` (points and exact orientation) is the ground floor; `polygon`
// and `simplicity` stand on it, and `simplicity` also on the `treap` its sweep keeps edges in.
mod polygon;
mod predicates;
mod simplicity;
mod treap;

#[cfg(test)]
mod tests;

pub use polygon::{
    make_ccw, outline_distance, point_in_polygon, point_segment_distance, reflex_vertices,
    signed_area, transform, transform_all, BBox, PreparedPolygon,
};
pub use predicates::{cross, orient, segments_intersect, Point};
pub use simplicity::first_self_intersection;
