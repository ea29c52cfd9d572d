//! Plane geometry on plain `[f64; 2]` points and polygons (vertex lists, closed implicitly): signed
//! area, orientation, point-in-polygon, segment crossing, simplicity and rigid transforms. The world
//! description uses it to validate and rasterise outlines; it holds no physics and no Rapier types.

/// A point or vector in world (or shape-local) coordinates.
pub type Point = [f64; 2];

/// Twice the signed area of triangle (a, b, c): positive when a → b → c turns counter-clockwise.
#[inline]
pub fn cross(a: Point, b: Point, c: Point) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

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
    let (s, c) = angle.sin_cos();
    [c * p[0] - s * p[1] + dx, s * p[0] + c * p[1] + dy]
}

/// [`transform`] applied to every vertex.
pub fn transform_all(poly: &[Point], angle: f64, dx: f64, dy: f64) -> Vec<Point> {
    poly.iter().map(|&p| transform(p, angle, dx, dy)).collect()
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BBox {
    pub min: Point,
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
/// edge loop runs, which is what makes rasterising large truth grids cheap.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedPolygon {
    pub points: Vec<Point>,
    pub bbox: BBox,
}

impl PreparedPolygon {
    pub fn new(points: Vec<Point>) -> Self {
        let bbox = BBox::of(&points);
        PreparedPolygon { points, bbox }
    }

    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.bbox.contains(x, y) && point_in_polygon(&self.points, x, y)
    }
}

/// Whether the closed segments ab and cd share at least one point (crossing, touching or
/// overlapping collinearly).
pub fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

/// Whether p, known to be collinear with ab, lies within the segment's extent.
fn on_segment(a: Point, b: Point, p: Point) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// The first pair of edges (i, j), i < j, that makes the polygon non-simple, or `None` if it is
/// simple. Edge i runs from vertex i to vertex i + 1 (cyclically). Non-adjacent edges must not
/// touch at all; adjacent edges may share only their common vertex, so an outline that doubles
/// back on itself along a line is caught as well. O(n²), which is fine for hand-written outlines.
pub fn first_self_intersection(poly: &[Point]) -> Option<(usize, usize)> {
    let n = poly.len();
    let edge = |i: usize| (poly[i], poly[(i + 1) % n]);
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = edge(i);
            let (c, d) = edge(j);
            let adjacent_next = j == i + 1; // edge i ends where edge j starts (b == c)
            let adjacent_wrap = i == 0 && j == n - 1; // edge j ends where edge i starts (d == a)
            if adjacent_next || adjacent_wrap {
                // Sharing the vertex is expected; a fold-back (the far end of one edge lying on
                // the other, collinear) is not. With n == 3 the edge pairs are all adjacent.
                let (shared_far_1, shared_far_2, seg_1, seg_2) = if adjacent_next {
                    (a, d, (c, d), (a, b))
                } else {
                    (b, c, (c, d), (a, b))
                };
                let folds = (cross(seg_1.0, seg_1.1, shared_far_1) == 0.0
                    && on_segment(seg_1.0, seg_1.1, shared_far_1))
                    || (cross(seg_2.0, seg_2.1, shared_far_2) == 0.0
                        && on_segment(seg_2.0, seg_2.1, shared_far_2));
                if folds {
                    return Some((i, j));
                }
            } else if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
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

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [Point; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];

    #[test]
    fn shoelace_sign_follows_orientation() {
        assert_eq!(signed_area(&SQUARE), 4.0);
        let mut cw = SQUARE.to_vec();
        cw.reverse();
        assert_eq!(signed_area(&cw), -4.0);
        make_ccw(&mut cw);
        assert_eq!(signed_area(&cw), 4.0);
    }

    #[test]
    fn point_in_square() {
        assert!(point_in_polygon(&SQUARE, 1.0, 1.0));
        assert!(point_in_polygon(&SQUARE, 0.1, 1.9));
        assert!(!point_in_polygon(&SQUARE, 2.1, 1.0));
        assert!(!point_in_polygon(&SQUARE, 1.0, -0.1));
        // A ray through the vertex (2, 2) must not be counted twice.
        assert!(!point_in_polygon(&SQUARE, -1.0, 2.0));
    }

    #[test]
    fn segment_cases() {
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        // T-junction touches.
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0]
        ));
        // Collinear, disjoint.
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0]
        ));
    }

    #[test]
    fn simplicity() {
        assert_eq!(first_self_intersection(&SQUARE), None);
        let bow_tie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert_eq!(first_self_intersection(&bow_tie), Some((0, 2)));
        // Doubles back along the x axis: edges 1 and 2 overlap.
        let fold = [[0.0, 0.0], [3.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(first_self_intersection(&fold).is_some());
        // A reflex vertex is fine.
        let arrow = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]];
        assert_eq!(first_self_intersection(&arrow), None);
        assert_eq!(reflex_vertices(&arrow), vec![3]);
    }

    #[test]
    fn distances() {
        assert_eq!(
            point_segment_distance([1.0, 3.0], [0.0, 0.0], [2.0, 0.0]),
            3.0
        );
        let far: Vec<Point> = SQUARE.iter().map(|p| [p[0] + 5.0, p[1]]).collect();
        assert_eq!(outline_distance(&SQUARE, &far), 3.0);
        let overlapping: Vec<Point> = SQUARE.iter().map(|p| [p[0] + 1.0, p[1]]).collect();
        assert_eq!(outline_distance(&SQUARE, &overlapping), 0.0);
    }
}
