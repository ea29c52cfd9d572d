//! The dissertation's worlds: experiment one's four objects and the two preset worlds built from
//! them. The paper gives no dimensions, so this project's choices live here, apart from the
//! general world types they are made of.

use super::spec::{ObstacleSpec, Shape, WorldSpec, DEFAULT_POTATO_DENT};
use serde::{Deserialize, Serialize};

/// The objects of the dissertation's experiment one (Fig. 33; §5.2.1 names the potato, triangle
/// and rectangle, and its results also mention an ellipsoid).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PaperShape {
    /// A rectangle 40 × 24 world units.
    Rectangle,
    /// An ellipse of semi-axes 20 and 13 world units.
    Ellipse,
    /// A triangle 35 world units wide, its acute corner pointing along +x.
    Triangle,
    /// The dissertation's potato: radius 18 world units, the default dent.
    Potato,
}

impl PaperShape {
    /// Every object, in declaration order.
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

impl WorldSpec {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{outline_distance, BBox, Point};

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
}
