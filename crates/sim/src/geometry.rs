//! Plane geometry on plain `[f64; 2]` points and polygons (vertex lists, closed implicitly): signed
//! area, orientation, point-in-polygon, segment crossing, simplicity and rigid transforms. The world
//! description uses it to validate and rasterise outlines; it holds no physics and no Rapier types.

use std::cmp::Ordering;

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

/// The exact sign of [`cross`]`(a, b, c)`: `Greater` when a → b → c turns counter-clockwise, `Less`
/// when it turns clockwise, `Equal` when the three points are collinear — for every finite input,
/// however large, small or nearly collinear (the rounded `cross` can overflow to NaN above ~1e154,
/// underflow to 0 below ~1e-154, and get the sign of a nearly collinear triple wrong). Most calls
/// are settled by the rounded value and an error bound; the rest are evaluated exactly.
pub fn orient(a: Point, b: Point, c: Point) -> Ordering {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let (vx, vy) = (c[0] - a[0], c[1] - a[1]);
    let (left, right) = (ux * vy, uy * vx);
    let det = left - right;
    // Shewchuk's bound for this evaluation ("orient2d", stage A) is (3ε + 16ε²)(|left| + |right|)
    // with ε = 2⁻⁵³; 4 · EPSILON = 8ε is more than that. It assumes no underflow: each product that
    // underflows errs by at most 2⁻¹⁰⁷⁵ more (a subtraction that lands in the subnormal range is
    // exact), which the added MIN_POSITIVE (2⁻¹⁰²²) covers. An overflow makes the bound infinite
    // or NaN, and then neither comparison holds.
    let bound = 4.0 * f64::EPSILON * (left.abs() + right.abs()) + f64::MIN_POSITIVE;
    if det > bound {
        Ordering::Greater
    } else if -det > bound {
        Ordering::Less
    } else {
        exact_orient(a, b, c)
    }
}

/// Limbs of the fixed-point accumulator of [`exact_orient`]: the six products span at most
/// 2 · 971 + 2 · 1074 + 106 bits (4,196) and [`exact_orient`] uses span / 64 + 4 limbs, at most 67.
const ORIENT_LIMBS: usize = 68;

/// The sign of (b − a) × (c − a) computed without rounding: expanded into its six products of two
/// coordinates, each coordinate is an integer (< 2⁵³) times a power of two, so each product is a
/// u128 times a power of two, and their signed sum is accumulated exactly in a fixed-point big
/// integer whose lowest bit is the smallest of those powers.
fn exact_orient(a: Point, b: Point, c: Point) -> Ordering {
    // bx·cy − bx·ay − ax·cy − by·cx + by·ax + ay·cx (the ax·ay terms cancel).
    let products = [
        (false, b[0], c[1]),
        (true, b[0], a[1]),
        (true, a[0], c[1]),
        (true, b[1], c[0]),
        (false, b[1], a[0]),
        (false, a[1], c[0]),
    ];
    let mut terms = [(false, 0u128, 0i32); 6];
    let mut count = 0;
    for (negated, x, y) in products {
        let (x_neg, x_man, x_exp) = decompose(x);
        let (y_neg, y_man, y_exp) = decompose(y);
        if x_man != 0 && y_man != 0 {
            terms[count] = (
                negated ^ x_neg ^ y_neg,
                u128::from(x_man) * u128::from(y_man),
                x_exp + y_exp,
            );
            count += 1;
        }
    }
    let terms = &terms[..count];
    let (Some(low), Some(high)) = (
        terms.iter().map(|t| t.2).min(),
        terms.iter().map(|t| t.2).max(),
    ) else {
        return Ordering::Equal; // every product is zero
    };
    // Each term is below 2^(high − low + 106), their sum below 2^(high − low + 109), so this many
    // limbs hold it with its sign and leave the three limbs a shifted term touches in range.
    let len = (((high - low) as usize) / 64 + 4).min(ORIENT_LIMBS);
    let mut acc = [0u64; ORIENT_LIMBS];
    let acc = &mut acc[..len];
    for &(negative, value, exp) in terms {
        add_shifted(acc, value, (exp - low) as usize, negative);
    }
    if acc[len - 1] >> 63 == 1 {
        Ordering::Less
    } else if acc.iter().any(|&limb| limb != 0) {
        Ordering::Greater
    } else {
        Ordering::Equal
    }
}

/// `x` as (negative, mantissa, exponent) with |x| = mantissa · 2^exponent exactly (±0 has
/// mantissa 0).
fn decompose(x: f64) -> (bool, u64, i32) {
    let bits = x.to_bits();
    let negative = bits >> 63 == 1;
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    if biased == 0 {
        (negative, fraction, -1074) // zero or subnormal
    } else {
        (negative, fraction | (1u64 << 52), biased - 1075)
    }
}

/// Adds (or subtracts, if `negative`) `value · 2^shift` to the two's-complement integer `acc`
/// (little-endian limbs), modulo 2^(64 · len); carries stop at the top limb.
fn add_shifted(acc: &mut [u64], value: u128, shift: usize, negative: bool) {
    let (q, r) = (shift / 64, shift % 64);
    let (lo, hi) = (value as u64, (value >> 64) as u64);
    let words = if r == 0 {
        [lo, hi, 0]
    } else {
        [lo << r, (hi << r) | (lo >> (64 - r)), hi >> (64 - r)]
    };
    let mut carry = false; // a carry when adding, a borrow when subtracting
    for (k, limb) in acc.iter_mut().enumerate().skip(q) {
        let word = words.get(k - q).copied().unwrap_or(0);
        let (step, c1) = if negative {
            limb.overflowing_sub(word)
        } else {
            limb.overflowing_add(word)
        };
        let (step, c2) = if negative {
            step.overflowing_sub(u64::from(carry))
        } else {
            step.overflowing_add(u64::from(carry))
        };
        *limb = step;
        carry = c1 || c2;
        if k - q >= 2 && !carry {
            break;
        }
    }
}

/// Whether the closed segments ab and cd share at least one point (crossing, touching or
/// overlapping collinearly). Exact for all finite coordinates (see [`orient`]).
pub fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    (d1 == Ordering::Equal && on_segment(c, d, a))
        || (d2 == Ordering::Equal && on_segment(c, d, b))
        || (d3 == Ordering::Equal && on_segment(a, b, c))
        || (d4 == Ordering::Equal && on_segment(a, b, d))
}

/// Whether two orientation signs are strictly opposite.
fn opposite(p: Ordering, q: Ordering) -> bool {
    matches!(
        (p, q),
        (Ordering::Greater, Ordering::Less) | (Ordering::Less, Ordering::Greater)
    )
}

/// Whether p, known to be collinear with ab, lies within the segment's extent.
fn on_segment(a: Point, b: Point, p: Point) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Whether edges i < j (< n) of the polygon break simplicity: non-adjacent edges may not share any
/// point; adjacent ones (i, i + 1) and (0, n − 1) may share only their common vertex, so a
/// fold-back (the far end of one edge lying on the other, collinear) is caught, and so is an edge
/// of zero length. With n == 3 the edge pairs are all adjacent.
fn edges_offend(poly: &[Point], i: usize, j: usize) -> bool {
    let n = poly.len();
    let edge = |k: usize| (poly[k], poly[(k + 1) % n]);
    let (a, b) = edge(i);
    let (c, d) = edge(j);
    let adjacent_next = j == i + 1; // edge i ends where edge j starts (b == c)
    let adjacent_wrap = i == 0 && j == n - 1; // edge j ends where edge i starts (d == a)
    if adjacent_next || adjacent_wrap {
        let (far_of_i, far_of_j) = if adjacent_next { (a, d) } else { (b, c) };
        (orient(c, d, far_of_i) == Ordering::Equal && on_segment(c, d, far_of_i))
            || (orient(a, b, far_of_j) == Ordering::Equal && on_segment(a, b, far_of_j))
    } else {
        segments_intersect(a, b, c, d)
    }
}

/// The first pair of edges (i, j), i < j, that makes the polygon non-simple, or `None` if it is
/// simple. Edge i runs from vertex i to vertex i + 1 (cyclically). Non-adjacent edges must not
/// touch at all; adjacent edges may share only their common vertex, so an outline that doubles
/// back on itself along a line is caught as well. The predicates are exact (see [`orient`]), so
/// the answer is the true geometric one for every finite input. O(n²), which is fine for
/// hand-written outlines.
pub fn first_self_intersection(poly: &[Point]) -> Option<(usize, usize)> {
    let n = poly.len();
    (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .find(|&(i, j)| edges_offend(poly, i, j))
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
    use proptest::prelude::*;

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

    /// The original self-intersection check, verbatim: every pair, with the rounded `cross`.
    /// Kept to show where exact predicates change the answer (only where rounding decided it).
    fn rounded_brute_force(poly: &[Point]) -> Option<(usize, usize)> {
        fn rounded_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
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
        let n = poly.len();
        let edge = |i: usize| (poly[i], poly[(i + 1) % n]);
        for i in 0..n {
            for j in (i + 1)..n {
                let (a, b) = edge(i);
                let (c, d) = edge(j);
                let adjacent_next = j == i + 1;
                let adjacent_wrap = i == 0 && j == n - 1;
                if adjacent_next || adjacent_wrap {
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
                } else if rounded_intersect(a, b, c, d) {
                    return Some((i, j));
                }
            }
        }
        None
    }

    /// 2^k exactly, for −1074 ≤ k ≤ 1023 (`powi` goes through 1 / 2^−k, which overflows).
    fn pow2(k: i32) -> f64 {
        if k >= -1022 {
            f64::from_bits(((k + 1023) as u64) << 52)
        } else {
            f64::from_bits(1u64 << (k + 1074))
        }
    }

    /// Any finite double, zeros and subnormals included.
    fn finite() -> impl Strategy<Value = f64> {
        use proptest::num::f64 as flags;
        flags::POSITIVE | flags::NEGATIVE | flags::NORMAL | flags::SUBNORMAL | flags::ZERO
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6000))]

        #[test]
        fn orient_is_exact(
            base in -1074i32..960,
            coords in proptest::array::uniform3(proptest::array::uniform2(
                (-(1i64 << 20)..(1i64 << 20), 0u32..40),
            )),
        ) {
            // Coordinates v · 2^(base + s): exact as floats (v < 2^21, exponent ≥ −1074, value
            // < 2^1021), spanning 40 binary orders, from subnormal to near overflow; the integers
            // v · 2^s fit an i128 cross product.
            let int = coords.map(|p| p.map(|(v, s)| i128::from(v) << s));
            let pt = coords.map(|p| p.map(|(v, s)| v as f64 * pow2(base + s as i32)));
            let [a, b, c] = int;
            let expected = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).cmp(&0);
            prop_assert_eq!(orient(pt[0], pt[1], pt[2]), expected);
            prop_assert_eq!(exact_orient(pt[0], pt[1], pt[2]), expected);
        }

        #[test]
        fn orient_sees_one_ulp_off_a_line(x in finite(), y in finite()) {
            // c = (2x, 2y + one ulp) lies just left of the line from the origin through (x, y)
            // when x > 0: cross = x · (c.y − 2y).
            let (x, y) = (if x == 0.0 { 1.0 } else { x / 2.0 }, y / 2.0);
            prop_assume!(x != 0.0); // the halved smallest subnormal
            let (a, b) = ([0.0, 0.0], [x, y]);
            prop_assert_eq!(orient(a, b, [2.0 * x, 2.0 * y]), Ordering::Equal);
            let up = [2.0 * x, (2.0 * y).next_up()];
            let expected = if x > 0.0 { Ordering::Greater } else { Ordering::Less };
            prop_assert_eq!(orient(a, b, up), expected);
        }
    }

    #[test]
    fn exact_predicates_fix_what_rounding_got_wrong() {
        // An arrow (simple, with a reflex vertex) shrunk to 1e-200: every rounded cross product
        // underflows to 0, all four points look collinear, and the old check called it crossing.
        let arrow = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]];
        let tiny: Vec<Point> = arrow
            .iter()
            .map(|p| [p[0] * 1e-200, p[1] * 1e-200])
            .collect();
        assert!(rounded_brute_force(&tiny).is_some());
        assert_eq!(first_self_intersection(&tiny), None);
        // A crossing quadrilateral grown to 1e200: products overflow, inf − inf is NaN, and every
        // comparison with NaN is false, so the old check let it pass.
        let crossing = [[0.0, 0.0], [2.0, 1.0], [1.0, 2.0], [3.0, -1.0]];
        assert!(first_self_intersection(&crossing).is_some());
        let huge: Vec<Point> = crossing
            .iter()
            .map(|p| [p[0] * 1e200, p[1] * 1e200])
            .collect();
        assert_eq!(rounded_brute_force(&huge), None);
        assert_eq!(first_self_intersection(&huge), Some((0, 2)));
        // Nearly collinear: the rounded cross of these three is 0 though c is off the line.
        let (a, b, c) = ([0.1, 0.1], [0.3, 0.3], [0.7, 0.7f64.next_up()]);
        assert_eq!(orient(a, b, c), exact_orient(a, b, c));
    }

    #[test]
    fn orient_on_a_grid_of_ulps() {
        // Kettner et al.'s classroom example: points a few ulps from (0.5, 0.5) against the line
        // y = x through (12, 12) and (24, 24). a lies above it exactly when a.y > a.x; the rounded
        // cross product gets a visible share of these wrong, with a non-zero result.
        let u = f64::EPSILON / 2.0; // the ulp of 0.5
        let (b, c) = ([12.0, 12.0], [24.0, 24.0]);
        let mut rounded_wrong = 0;
        for i in 0..64 {
            for j in 0..64 {
                let a = [0.5 + i as f64 * u, 0.5 + j as f64 * u];
                let truth = j.cmp(&i);
                assert_eq!(orient(a, b, c), truth, "{a:?}");
                let rounded = cross(a, b, c);
                if rounded != 0.0 && (rounded > 0.0) != (truth == Ordering::Greater) {
                    rounded_wrong += 1;
                }
            }
        }
        assert!(rounded_wrong > 100, "{rounded_wrong}");
    }
}
