//! Whole outlines: signed area and orientation, reflex vertices, rigid transforms, bounding boxes,
//! point-in-polygon (plain and prepared) and distances between outlines. Separate from the
//! predicates it uses and from the simplicity sweep: these are the everyday operations the world
//! description calls to build, place and rasterise its shapes.

use super::predicates::{cross, segments_intersect, Point};
use mdl_core::math;

/// Signed area of a polygon by the shoelace formula: positive for counter-clockwise vertex order.
pub fn signed_area(poly: &[Point]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    let mut twice = 0.0;
    for i in 0..n {
        let [x0, y0] = poly[i];
        let [x1, y1] = poly[(i + 1) % n];
        twice += x0 * y1 - x1 * y0;
    }
    twice / 2.0
}

/// Reverses the vertex order if needed so that the polygon runs counter-clockwise.
pub fn make_ccw(poly: &mut [Point]) {
    if signed_area(poly) < 0.0 {
        poly.reverse();
    }
}

/// Indices of the reflex vertices of a counter-clockwise polygon (interior angle above 180°), i.e.
/// where the outline turns clockwise. A convex polygon has none.
pub fn reflex_vertices(poly: &[Point]) -> Vec<usize> {
    let n = poly.len();
    (0..n)
        .filter(|&i| cross(poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]) < 0.0)
        .collect()
}

/// Rotates `p` by `angle` radians counter-clockwise about the origin, then translates it by `(dx, dy)`.
#[inline]
pub fn transform(p: Point, angle: f64, dx: f64, dy: f64) -> Point {
    if angle == 0.0 {
        // Keep unrotated outlines exact: axis-aligned edges then land exactly where written, which
        // the ground-truth rasteriser and its hand-counted tests rely on.
        return [p[0] + dx, p[1] + dy];
    }
    let (s, c) = math::sin_cos(angle);
    [c * p[0] - s * p[1] + dx, s * p[0] + c * p[1] + dy]
}

/// [`transform`] applied to every vertex.
pub fn transform_all(poly: &[Point], angle: f64, dx: f64, dy: f64) -> Vec<Point> {
    poly.iter().map(|&p| transform(p, angle, dx, dy)).collect()
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BBox {
    /// The lower-left corner: the smallest x and the smallest y.
    pub min: Point,
    /// The upper-right corner: the largest x and the largest y.
    pub max: Point,
}

impl BBox {
    /// The bounding box of a non-empty point set (an empty set gives an inverted box that contains
    /// nothing).
    pub fn of(points: &[Point]) -> BBox {
        let mut b = BBox {
            min: [f64::INFINITY; 2],
            max: [f64::NEG_INFINITY; 2],
        };
        for p in points {
            b.min = [b.min[0].min(p[0]), b.min[1].min(p[1])];
            b.max = [b.max[0].max(p[0]), b.max[1].max(p[1])];
        }
        b
    }

    /// Whether (x, y) lies in the closed box.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.min[0] && x <= self.max[0] && y >= self.min[1] && y <= self.max[1]
    }
}

/// Even-odd point-in-polygon test (crossing number). Each edge counts as half-open in y, so a ray
/// through a vertex is counted once; points exactly on an edge may fall either way, which at cell
/// centres and sensor resolution does not matter.
pub fn point_in_polygon(poly: &[Point], x: f64, y: f64) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let [xi, yi] = poly[i];
        let [xj, yj] = poly[j];
        if (yi > y) != (yj > y) {
            let x_cross = xi + (y - yi) * (xj - xi) / (yj - yi);
            if x < x_cross {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// A polygon prepared for many point queries: its bounding box rejects most points before the
/// edge loop runs, which makes single-point queries (starts, waypoints) cheap.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedPolygon {
    /// The vertices, as given to [`PreparedPolygon::new`].
    pub points: Vec<Point>,
    /// The bounding box of `points`.
    pub bbox: BBox,
}

impl PreparedPolygon {
    /// Prepares the polygon with vertices `points`: computes its bounding box once.
    pub fn new(points: Vec<Point>) -> Self {
        let bbox = BBox::of(&points);
        PreparedPolygon { points, bbox }
    }

    /// Whether (x, y) is inside: the answer of [`point_in_polygon`], with points outside the
    /// bounding box rejected before the edge loop.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.bbox.contains(x, y) && point_in_polygon(&self.points, x, y)
    }
}

/// Distance from point p to the closed segment ab.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = vx * vx + vy * vy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (a[0] + t * vx - p[0], a[1] + t * vy - p[1]);
    (dx * dx + dy * dy).sqrt()
}

/// Smallest distance between the outlines of two polygons (0 if their edges touch or cross).
/// It measures boundaries only: a polygon wholly inside another is not reported as 0.
pub fn outline_distance(p: &[Point], q: &[Point]) -> f64 {
    let (n, m) = (p.len(), q.len());
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in 0..m {
            let (c, d) = (q[j], q[(j + 1) % m]);
            if segments_intersect(a, b, c, d) {
                return 0.0;
            }
            best = best
                .min(point_segment_distance(a, c, d))
                .min(point_segment_distance(c, a, b));
        }
    }
    best
}
