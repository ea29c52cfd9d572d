//! Plane geometry on plain `[f64; 2]` points and polygons (vertex lists, closed implicitly): signed
//! area, orientation, point-in-polygon, segment crossing, simplicity and rigid transforms. The world
//! description uses it to validate and rasterise outlines; it holds no physics and no Rapier types.

use crate::rng::mix64;
use mdl_core::math;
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
/// edge loop runs, which makes single-point queries (starts, waypoints) cheap.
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

/// The first offending pair in (i, j) order, comparing every pair: O(n²). The reference that the
/// sweep in [`first_self_intersection`] is tested against, and what it uses below four vertices.
fn first_offending_pair_brute_force(poly: &[Point]) -> Option<(usize, usize)> {
    let n = poly.len();
    (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .find(|&(i, j)| edges_offend(poly, i, j))
}

/// A pair of edges (i, j), i < j, that makes the polygon non-simple, or `None` if it is simple.
/// Edge i runs from vertex i to vertex i + 1 (cyclically). Non-adjacent edges must not touch at
/// all; adjacent edges may share only their common vertex, so an outline that doubles back on
/// itself along a line is caught as well. The predicates are exact (see [`orient`]), so the answer
/// is the true geometric one for every finite input.
///
/// O(n log n): a Shamos–Hoey sweep (`Sweep` below explains it, and why it misses nothing). Whether
/// `Some` is returned is exactly what comparing every pair gives; *which* pair is returned when
/// several offend is not necessarily the lowest (i, j) but whichever the checks meet first:
/// adjacent pairs, then two vertices at one point, then the sweep from left to right. It is
/// always a pair that really offends. Fewer than three points are no polygon (world validation
/// refuses them first); for them the pair rules apply as written (two points: the edges fold).
pub fn first_self_intersection(poly: &[Point]) -> Option<(usize, usize)> {
    let n = poly.len();
    if n < 4 {
        return first_offending_pair_brute_force(poly); // at most three pairs
    }
    // Adjacent pairs first, in O(n): afterwards every edge has length > 0 and adjacent edges share
    // exactly their common vertex, which the sweep relies on.
    if let Some(i) = (0..n - 1).find(|&i| edges_offend(poly, i, i + 1)) {
        return Some((i, i + 1));
    }
    if edges_offend(poly, 0, n - 1) {
        return Some((0, n - 1));
    }
    Sweep::new(poly).run()
}

/// Lexicographic order of points by (x, y), the sweep's event order. −0.0 counts as 0.0 (adding
/// +0.0 turns −0.0 into +0.0), as in the predicates; `total_cmp` keeps this a total order even on
/// NaN, so sorting with it cannot panic.
fn lex(p: Point, q: Point) -> Ordering {
    let key = |v: f64| v + 0.0;
    key(p[0])
        .total_cmp(&key(q[0]))
        .then(key(p[1]).total_cmp(&key(q[1])))
}

/// The Shamos–Hoey sweep behind [`first_self_intersection`], run once the adjacent pairs are known
/// to be fine (every edge has positive length; adjacent edges share only their common vertex).
///
/// Events are the vertices in [`lex`] order. Edge e is *active* from its lexicographically
/// smaller end L(e) to its larger end R(e); the active edges are kept bottom to top. At vertex X,
/// of its two edges (the one ending there and the one starting there, by index):
///  1. those with R = X leave; the two edges that become neighbours are checked;
///  2. those with L = X enter, placed by the side of X each active edge t lies on
///     (`orient(L(t), R(t), X)`); an active edge with X on it offends unless it is the other edge
///     starting at X, and then the two are ordered by their directions out of X. Each entering
///     edge is checked against its new neighbours.
///
/// Before all that, two vertices at the same point mean two non-adjacent edges starting there;
/// they are reported at once, so the sweep sees every point as a vertex at most once. Every pair
/// reported is confirmed by [`edges_offend`], so a report is never false.
///
/// Why nothing is missed. Think of the event order as the x order after an infinitesimal rotation
/// (x′ = x + εy): orientations are unchanged, no edge is vertical and no two vertices share x′
/// (a vertical edge's rotated copy is steep, and an event on it is "on" it, as `orient` says), so
/// between consecutive events the active edges cross the sweep line in a well-defined bottom-to-top
/// order. Let X* be a leftmost (smallest x′) point shared by an offending pair s, t. Up to X* no
/// two active edges cross, so the kept order is the true one at every event up to X*, and, with
/// respect to an event point, the active edges run: those below it, those through it (one
/// contiguous run), those above it — a search down the tree that meets an edge through it stops
/// there. Also, any two edges neighbouring in the kept order were checked when they became
/// neighbours (on an insertion, or on the removal of what lay between). The two edges at a vertex
/// are adjacent, and an edge t through vertex X in its interior offends with both (were t the
/// next edge by index after one of them, it would contain both ends of that one: a fold).
///  - X* an endpoint of both s and t: two vertices at X* — reported before the sweep.
///  - X* a vertex (of s) inside t, and an edge at X* starts there: inserting the first such edge,
///    after the removals at X*, the search meets an edge through X*, which offends with it.
///  - X* a vertex inside t, and both edges at X* end there: just left of X* the edges running
///    into X* (both edges at X*, t, and whatever lies between — it is squeezed through X*) form a
///    contiguous run in which some edge ending at X* neighbours one through X*: an offending pair,
///    neighbours since the event before X*, so already checked.
///  - X* inside both: they are not collinear (the leftmost point of a collinear overlap is an
///    endpoint), so they cross at X*, which is no vertex (else the cases above apply to it). The
///    edges running into X* form a contiguous run of ≥ 2 just left of it, all with X* in their
///    interior, so any two offend (adjacent edges share only an endpoint); two consecutive ones
///    have been neighbours since the event before X*, so they were checked.
///
/// Hence the sweep stops at or before the event where an undetected crossing would first make the
/// kept order wrong, and every comparison it makes is with a correctly ordered set. It does not
/// lean on that for safety, though: the active set is a [`Treap`] whose every operation follows
/// parent/child links of a finite tree that comparisons cannot corrupt, and removal goes by handle
/// without comparing, so even an inconsistent comparator could only give a wrong order, never a
/// panic or a loop (std's BTreeSet promises neither under an inconsistent `Ord`).
struct Sweep<'a> {
    poly: &'a [Point],
    active: Treap,
    /// The treap node of each active edge.
    node_of: Vec<usize>,
    /// Seeds the treap priorities (see [`Sweep::new`]).
    seed: u64,
}

impl<'a> Sweep<'a> {
    fn new(poly: &'a [Point]) -> Self {
        // Priorities from a hash of the outline itself: deterministic, yet a depth-degenerate
        // treap would need an outline whose own hash lines its edges' priorities up with their
        // vertical order — the chance of that for any outline shrinks exponentially with depth.
        let seed = poly.iter().fold(0x6d64_6c73_696d_u64, |h, p| {
            mix64(mix64(h ^ p[0].to_bits()) ^ p[1].to_bits())
        });
        Sweep {
            poly,
            active: Treap::with_capacity(poly.len()),
            node_of: vec![NIL; poly.len()],
            seed,
        }
    }

    /// Edge e's ends as (L, R) in sweep order.
    fn ends(&self, e: usize) -> (Point, Point) {
        let n = self.poly.len();
        let (p, q) = (self.poly[e], self.poly[(e + 1) % n]);
        if lex(p, q) == Ordering::Greater {
            (q, p)
        } else {
            (p, q)
        }
    }

    /// The pair (low, high) if edges e and f offend.
    fn offending(&self, e: usize, f: usize) -> Option<(usize, usize)> {
        let pair = (e.min(f), e.max(f));
        (e != f && edges_offend(self.poly, pair.0, pair.1)).then_some(pair)
    }

    fn run(mut self) -> Option<(usize, usize)> {
        let poly = self.poly;
        let n = poly.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_unstable_by(|&a, &b| lex(poly[a], poly[b]).then(a.cmp(&b)));
        for w in order.windows(2) {
            if lex(poly[w[0]], poly[w[1]]) == Ordering::Equal {
                // Edges w[0] and w[1] both start at this point; they are not adjacent, as that
                // would need a zero-length edge.
                if let Some(pair) = self.offending(w[0], w[1]) {
                    return Some(pair);
                }
            }
        }
        for &k in &order {
            let x = poly[k];
            let at_x = [(k + n - 1) % n, k];
            let starts = |e: usize| {
                let other = if e == k { poly[(k + 1) % n] } else { poly[e] };
                lex(other, x) == Ordering::Greater
            };
            for &e in at_x.iter().filter(|&&e| !starts(e)) {
                if let Some(pair) = self.remove(e) {
                    return Some(pair);
                }
            }
            for &e in at_x.iter().filter(|&&e| starts(e)) {
                if let Some(pair) = self.insert(e) {
                    return Some(pair);
                }
            }
        }
        None
    }

    /// Takes edge e out of the active set and checks the two edges that become neighbours.
    fn remove(&mut self, e: usize) -> Option<(usize, usize)> {
        let node = std::mem::replace(&mut self.node_of[e], NIL);
        if node == NIL {
            return None; // never inserted; cannot happen, as L(e) comes before R(e)
        }
        let (below, above) = (self.active.prev(node), self.active.next(node));
        self.active.remove(node);
        if below != NIL && above != NIL {
            return self.offending(self.active.edge(below), self.active.edge(above));
        }
        None
    }

    /// Puts edge s (starting at the current event) into the active set and checks it against its
    /// new neighbours.
    fn insert(&mut self, s: usize) -> Option<(usize, usize)> {
        let (x, s_far) = self.ends(s);
        let prio = mix64(self.seed ^ (s as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let placed = self.active.find_slot(|t| {
            let (l, r) = self.ends(t);
            match orient(l, r, x) {
                Ordering::Greater => Ok(true), // x above t
                Ordering::Less => Ok(false),
                Ordering::Equal => {
                    // x is on t. Unless t is the other edge starting at x, they offend (see
                    // [`Sweep`]); otherwise order by direction out of x.
                    if let Some(pair) = self.offending(s, t) {
                        return Err(pair);
                    }
                    Ok(match orient(l, r, s_far) {
                        Ordering::Greater => true,
                        Ordering::Less => false,
                        Ordering::Equal => s > t, // would be a fold, reported above
                    })
                }
            }
        });
        let (parent, above) = match placed {
            Ok(slot) => slot,
            Err(pair) => return Some(pair),
        };
        let node = self.active.attach(s, prio, parent, above);
        self.node_of[s] = node;
        for neighbour in [self.active.prev(node), self.active.next(node)] {
            if neighbour != NIL {
                if let Some(pair) = self.offending(s, self.active.edge(neighbour)) {
                    return Some(pair);
                }
            }
        }
        None
    }
}

/// No node.
const NIL: usize = usize::MAX;

#[derive(Debug, Clone, Copy)]
struct TreapNode {
    edge: usize,
    prio: u64,
    left: usize,
    right: usize,
    parent: usize,
}

/// A treap (binary search tree by position, max-heap by priority) over an arena of nodes, with
/// parent links so that a node can be removed, and its neighbours found, from its handle alone.
/// Only placing a new node compares anything, and it only picks a left/right path down a finite
/// tree; rotations keep the in-order sequence and the tree shape whatever the comparisons said.
/// So no operation can loop or index out of bounds; the depth is that of a random treap whose
/// expected value is O(log n) for priorities unrelated to the order.
#[derive(Debug, Default)]
struct Treap {
    nodes: Vec<TreapNode>,
    root: usize,
}

impl Treap {
    fn with_capacity(n: usize) -> Self {
        Treap {
            nodes: Vec::with_capacity(n),
            root: NIL,
        }
    }

    fn edge(&self, node: usize) -> usize {
        self.nodes[node].edge
    }

    /// Walks down from the root, going right where `go_right(edge at node)` says so, to the free
    /// slot (parent, as its right child?) where a new node would hang. An `Err` from the callback
    /// stops the walk.
    fn find_slot<E>(
        &self,
        mut go_right: impl FnMut(usize) -> Result<bool, E>,
    ) -> Result<(usize, bool), E> {
        let (mut parent, mut right, mut node) = (NIL, false, self.root);
        while node != NIL {
            parent = node;
            right = go_right(self.nodes[node].edge)?;
            node = if right {
                self.nodes[node].right
            } else {
                self.nodes[node].left
            };
        }
        Ok((parent, right))
    }

    /// Hangs a new node at a slot from [`Treap::find_slot`] and rotates it up to its heap place.
    fn attach(&mut self, edge: usize, prio: u64, parent: usize, right: bool) -> usize {
        let node = self.nodes.len();
        self.nodes.push(TreapNode {
            edge,
            prio,
            left: NIL,
            right: NIL,
            parent,
        });
        if parent == NIL {
            self.root = node;
        } else if right {
            self.nodes[parent].right = node;
        } else {
            self.nodes[parent].left = node;
        }
        while self.nodes[node].parent != NIL && self.nodes[self.nodes[node].parent].prio < prio {
            self.rotate_up(node);
        }
        node
    }

    /// Rotates `node` above its parent, keeping the in-order sequence.
    fn rotate_up(&mut self, node: usize) {
        let parent = self.nodes[node].parent;
        let grand = self.nodes[parent].parent;
        if self.nodes[parent].left == node {
            let moved = self.nodes[node].right;
            self.nodes[parent].left = moved;
            if moved != NIL {
                self.nodes[moved].parent = parent;
            }
            self.nodes[node].right = parent;
        } else {
            let moved = self.nodes[node].left;
            self.nodes[parent].right = moved;
            if moved != NIL {
                self.nodes[moved].parent = parent;
            }
            self.nodes[node].left = parent;
        }
        self.nodes[parent].parent = node;
        self.nodes[node].parent = grand;
        if grand == NIL {
            self.root = node;
        } else if self.nodes[grand].left == parent {
            self.nodes[grand].left = node;
        } else {
            self.nodes[grand].right = node;
        }
    }

    /// Unlinks `node`: rotates it down below its higher-priority child until it is a leaf, then
    /// cuts it off. Each rotation moves it one level down, so this ends.
    fn remove(&mut self, node: usize) {
        loop {
            let TreapNode { left, right, .. } = self.nodes[node];
            let child = match (left != NIL, right != NIL) {
                (false, false) => break,
                (true, false) => left,
                (false, true) => right,
                (true, true) if self.nodes[left].prio > self.nodes[right].prio => left,
                (true, true) => right,
            };
            self.rotate_up(child);
        }
        let parent = self.nodes[node].parent;
        if parent == NIL {
            self.root = NIL;
        } else if self.nodes[parent].left == node {
            self.nodes[parent].left = NIL;
        } else {
            self.nodes[parent].right = NIL;
        }
        self.nodes[node].parent = NIL;
    }

    /// The in-order predecessor of `node`, or NIL.
    fn prev(&self, node: usize) -> usize {
        self.step(node, |n| n.left, |n| n.right)
    }

    /// The in-order successor of `node`, or NIL.
    fn next(&self, node: usize) -> usize {
        self.step(node, |n| n.right, |n| n.left)
    }

    /// The in-order neighbour on the `toward` side: the nearest node of `node`'s `toward` subtree
    /// if it has one, else the lowest ancestor that has `node` in its `back` subtree.
    fn step(
        &self,
        node: usize,
        toward: impl Fn(&TreapNode) -> usize,
        back: impl Fn(&TreapNode) -> usize,
    ) -> usize {
        let sub = toward(&self.nodes[node]);
        if sub != NIL {
            let mut m = sub;
            while back(&self.nodes[m]) != NIL {
                m = back(&self.nodes[m]);
            }
            return m;
        }
        let (mut child, mut up) = (node, self.nodes[node].parent);
        while up != NIL && toward(&self.nodes[up]) == child {
            child = up;
            up = self.nodes[up].parent;
        }
        up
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

    /// The pair rules once more, written independently in integer arithmetic (exact on a lattice).
    fn lattice_offends(p: &[[i64; 2]], i: usize, j: usize) -> bool {
        let n = p.len();
        let turn = |a: [i64; 2], b: [i64; 2], c: [i64; 2]| {
            ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).signum()
        };
        let touches = |a: [i64; 2], b: [i64; 2], q: [i64; 2]| {
            turn(a, b, q) == 0
                && (a[0].min(b[0])..=a[0].max(b[0])).contains(&q[0])
                && (a[1].min(b[1])..=a[1].max(b[1])).contains(&q[1])
        };
        let (a, b, c, d) = (p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]);
        if j == i + 1 {
            touches(c, d, a) || touches(a, b, d)
        } else if i == 0 && j == n - 1 {
            touches(c, d, b) || touches(a, b, c)
        } else {
            (turn(c, d, a) * turn(c, d, b) < 0 && turn(a, b, c) * turn(a, b, d) < 0)
                || touches(c, d, a)
                || touches(c, d, b)
                || touches(a, b, c)
                || touches(a, b, d)
        }
    }

    fn lattice_simple(p: &[[i64; 2]]) -> bool {
        let n = p.len();
        !(0..n).any(|i| ((i + 1)..n).any(|j| lattice_offends(p, i, j)))
    }

    /// 2^k exactly, for −1074 ≤ k ≤ 1023 (`powi` goes through 1 / 2^−k, which overflows).
    fn pow2(k: i32) -> f64 {
        if k >= -1022 {
            f64::from_bits(((k + 1023) as u64) << 52)
        } else {
            f64::from_bits(1u64 << (k + 1074))
        }
    }

    /// A lattice polygon as floats scaled by 2^scale (exact, so the geometry is unchanged); zeros
    /// become −0.0 where `negative_zero` says so.
    fn lattice_to_points(p: &[[i64; 2]], negative_zero: &[[bool; 2]], scale: i32) -> Vec<Point> {
        let factor = pow2(scale);
        p.iter()
            .zip(negative_zero)
            .map(|(q, z)| {
                let f = |v: i64, neg: bool| {
                    if v == 0 && neg {
                        -0.0
                    } else {
                        v as f64 * factor
                    }
                };
                [f(q[0], z[0]), f(q[1], z[1])]
            })
            .collect()
    }

    /// Checks the sweep against the brute force and that its pair really offends.
    fn check_against_brute_force(poly: &[Point]) -> Result<(), TestCaseError> {
        let fast = first_self_intersection(poly);
        let slow = first_offending_pair_brute_force(poly);
        prop_assert_eq!(
            fast.is_some(),
            slow.is_some(),
            "{:?}: {:?} vs {:?}",
            poly,
            fast,
            slow
        );
        if let Some((i, j)) = fast {
            prop_assert!(i < j && j < poly.len(), "{:?}", (i, j));
            prop_assert!(edges_offend(poly, i, j), "{:?} on {:?}", (i, j), poly);
        }
        Ok(())
    }

    fn lattice_polygon(side: i64) -> impl Strategy<Value = (Vec<[i64; 2]>, Vec<[bool; 2]>)> {
        (3usize..=40).prop_flat_map(move |n| {
            (
                proptest::collection::vec([0..side, 0..side], n),
                proptest::collection::vec([any::<bool>(), any::<bool>()], n),
            )
        })
    }

    /// Lattice points in angular order about a lattice centre: mostly simple or nearly so, with
    /// collinear runs, points on the centre's rays and repeated points.
    fn star_lattice_polygon() -> impl Strategy<Value = Vec<[i64; 2]>> {
        (
            proptest::collection::vec([0i64..9, 0i64..9], 3..=40),
            [0i64..9, 0i64..9],
        )
            .prop_map(|(mut p, c)| {
                let angle = |q: &[i64; 2]| math::atan2((q[1] - c[1]) as f64, (q[0] - c[0]) as f64);
                p.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
                p
            })
    }

    /// x-monotone lattice polygons: a lower chain left to right, then an upper one back, their
    /// y ranges overlapping by a row so that they sometimes touch or cross; repeated x values
    /// give vertical edges and collinear runs.
    fn monotone_lattice_polygon() -> impl Strategy<Value = Vec<[i64; 2]>> {
        (
            proptest::collection::vec([0i64..12, 0i64..4], 2..=20),
            proptest::collection::vec([0i64..12, 3i64..7], 2..=20),
        )
            .prop_map(|(mut lower, mut upper)| {
                lower.sort_unstable();
                upper.sort_unstable_by(|a, b| b.cmp(a));
                lower.extend(upper);
                lower.dedup();
                lower
            })
    }

    /// Float star-shaped polygons (simple), with one vertex perhaps moved anywhere.
    fn float_polygon() -> impl Strategy<Value = Vec<Point>> {
        (
            proptest::collection::vec((0.0f64..1.0, 0.1f64..10.0), 3..=40),
            proptest::option::of((
                any::<proptest::sample::Index>(),
                [-10.0f64..10.0, -10.0..10.0],
            )),
            prop_oneof![
                Just(1.0),
                Just(1e-300),
                Just(1e300),
                Just(3e-160),
                Just(7e153)
            ],
        )
            .prop_map(|(mut polar, moved, scale)| {
                polar.sort_by(|a, b| a.0.total_cmp(&b.0));
                let mut p: Vec<Point> = polar
                    .iter()
                    .map(|&(t, r)| {
                        let t = t * std::f64::consts::TAU;
                        [r * math::cos(t), r * math::sin(t)]
                    })
                    .collect();
                if let Some((k, q)) = moved {
                    let n = p.len();
                    p[k.index(n)] = q;
                }
                p.iter().map(|q| [q[0] * scale, q[1] * scale]).collect()
            })
    }

    /// A pool of awkward coordinates: zeros of both signs, extremes, subnormals, near-ties.
    fn nasty_polygon() -> impl Strategy<Value = Vec<Point>> {
        let v = prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(1.0),
            Just(-1.0),
            Just(0.1),
            Just(0.3),
            Just(1.0 / 3.0),
            Just(1e-300),
            Just(-1e-300),
            Just(5e-324),
            Just(1e300),
            Just(-1e300),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(1.0 + f64::EPSILON),
        ];
        proptest::collection::vec([v.clone(), v], 3..=20)
    }

    /// Any finite double, zeros and subnormals included.
    fn finite() -> impl Strategy<Value = f64> {
        use proptest::num::f64 as flags;
        flags::POSITIVE | flags::NEGATIVE | flags::NORMAL | flags::SUBNORMAL | flags::ZERO
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6000))]

        #[test]
        fn sweep_matches_brute_force_on_a_small_lattice(
            (p, zeros) in lattice_polygon(7),
            scale in prop_oneof![Just(0), -1070i32..-1000, 900i32..1018],
        ) {
            let poly = lattice_to_points(&p, &zeros, scale);
            check_against_brute_force(&poly)?;
            // The independent integer rules agree, including on the pair returned; so does the old
            // rounded function wherever rounding cannot matter (unscaled small integers).
            let fast = first_self_intersection(&poly);
            prop_assert_eq!(fast.is_none(), lattice_simple(&p), "{:?}", p);
            if let Some((i, j)) = fast {
                prop_assert!(lattice_offends(&p, i, j));
            }
            if scale == 0 {
                prop_assert_eq!(fast.is_some(), rounded_brute_force(&poly).is_some());
            }
        }

        #[test]
        fn sweep_matches_brute_force_on_lattice_stars(p in star_lattice_polygon()) {
            let zeros = vec![[false; 2]; p.len()];
            let poly = lattice_to_points(&p, &zeros, 0);
            check_against_brute_force(&poly)?;
            prop_assert_eq!(first_self_intersection(&poly).is_none(), lattice_simple(&p));
        }

        #[test]
        fn sweep_matches_brute_force_on_monotone_lattice_polygons(
            p in monotone_lattice_polygon(),
        ) {
            let zeros = vec![[true; 2]; p.len()];
            let poly = lattice_to_points(&p, &zeros, 0);
            check_against_brute_force(&poly)?;
            prop_assert_eq!(first_self_intersection(&poly).is_none(), lattice_simple(&p));
        }

        #[test]
        fn sweep_matches_brute_force_on_floats(poly in float_polygon()) {
            check_against_brute_force(&poly)?;
        }

        #[test]
        fn sweep_matches_brute_force_on_awkward_values(poly in nasty_polygon()) {
            check_against_brute_force(&poly)?;
        }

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
        assert!(first_offending_pair_brute_force(&crossing).is_some());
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

    #[test]
    fn which_rule_reports() {
        // The pair returned names the rule that fired first: adjacent pairs (zero length, fold)
        // are checked before the sweep, then vertices repeated at one point.
        let zero_length = [[0.0, 0.0], [2.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert_eq!(first_self_intersection(&zero_length), Some((0, 1)));
        // Edge 7 runs back along edge 0 (a fold at the wrap), and edge 6 ends on edge 0; further
        // left, where the sweep starts, edges 3 and 5 cross.
        let wrap_fold = [
            [10.0, 0.0],
            [12.0, 0.0],
            [12.0, 4.0],
            [0.0, 4.0],
            [2.0, 1.0],
            [0.0, 1.0],
            [2.0, 3.0],
            [11.0, 0.0],
        ];
        assert_eq!(first_self_intersection(&wrap_fold), Some((0, 7)));
        assert_eq!(first_offending_pair_brute_force(&wrap_fold), Some((0, 6)));
        assert!(edges_offend(&wrap_fold, 3, 5));
        // Vertices 1 and 4 coincide: edges 1 and 4 both start there.
        let pinched = [
            [0.0, 0.0],
            [2.0, 1.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [2.0, 1.0],
            [0.0, 3.0],
        ];
        assert_eq!(first_self_intersection(&pinched), Some((1, 4)));
    }

    #[test]
    fn degenerate_outlines() {
        let sweep = |p: &[Point]| first_self_intersection(p);
        // A rectangle with vertical edges and a collinear chain of vertices along every side.
        let mut rect: Vec<Point> = (0..5).map(|k| [k as f64, 0.0]).collect();
        rect.extend((0..3).map(|k| [5.0, k as f64]));
        rect.extend((0..5).map(|k| [5.0 - k as f64, 3.0]));
        rect.extend((0..3).map(|k| [0.0, 3.0 - k as f64]));
        assert_eq!(sweep(&rect), None);
        // The same with −0.0 for some of its zeros.
        let signed: Vec<Point> = rect
            .iter()
            .enumerate()
            .map(|(k, p)| {
                if k % 2 == 0 {
                    p.map(|v| if v == 0.0 { -0.0 } else { v })
                } else {
                    *p
                }
            })
            .collect();
        assert_eq!(sweep(&signed), None);
        // A vertex of the top side pulled down onto the bottom side's vertex (2, 0), written as
        // (2, −0.0): a repeated (non-consecutive) vertex.
        let mut pinched = rect.clone();
        pinched[10] = [2.0, -0.0];
        let (i, j) = sweep(&pinched).expect("pinched");
        assert!(edges_offend(&pinched, i, j));
        // ... onto the middle of a bottom edge instead: a vertex touching an edge.
        pinched[10] = [2.5, 0.0];
        let (i, j) = sweep(&pinched).expect("touching");
        assert!(edges_offend(&pinched, i, j));
        // A collinear fold-back in the middle of the bottom side.
        let fold = [
            [0.0, 0.0],
            [3.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 1.0],
            [0.0, 1.0],
        ];
        assert_eq!(sweep(&fold), Some((0, 1)));
        // A vertex reaching to a vertical edge (the last one): near, touching, beyond.
        let mut t = [[0.0, 0.0], [2.0, 0.0], [0.001, 1.0], [2.0, 2.0], [0.0, 2.0]];
        assert_eq!(sweep(&t), None);
        for x in [0.0, -0.0, -0.001] {
            t[2][0] = x;
            let (i, j) = sweep(&t).expect("reaching the left side");
            assert!(edges_offend(&t, i, j) && j == 4, "{:?}", (i, j));
        }
        // Many edges through one point: every edge is a diameter of the unit circle.
        let spokes: Vec<Point> = (0..12)
            .map(|k| {
                let t = k as f64 * 0.5;
                let s = if k % 2 == 0 { 1.0 } else { -1.0 };
                [s * math::cos(t), s * math::sin(t)]
            })
            .collect();
        let (i, j) = sweep(&spokes).expect("spokes");
        assert!(edges_offend(&spokes, i, j));
        // Fewer than four points: the brute force's rules and answers.
        assert_eq!(sweep(&[]), None);
        assert_eq!(sweep(&[[1.0, 1.0]]), None);
        assert_eq!(sweep(&[[0.0, 0.0], [1.0, 0.0]]), Some((0, 1)));
        assert_eq!(sweep(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), None);
        assert_eq!(sweep(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), Some((0, 2)));
    }

    /// n points on a circle of radius 1000.
    fn circle(n: usize) -> Vec<Point> {
        (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                [1000.0 * math::cos(t), 1000.0 * math::sin(t)]
            })
            .collect()
    }

    /// A comb of `teeth` spikes reaching right from a spine at x = 0 (3 · teeth + 2 points): a
    /// simple outline whose sweep keeps two edges per tooth active at once.
    fn comb(teeth: usize) -> Vec<Point> {
        let mut p = Vec::with_capacity(3 * teeth + 2);
        for i in 0..teeth {
            let y = 2.0 * i as f64;
            p.extend([[0.0, y], [100.0, y + 0.5], [0.0, y + 1.0]]);
        }
        let top = 2.0 * teeth as f64 - 1.0;
        p.extend([[-1.0, top], [-1.0, 0.0]]);
        p
    }

    #[test]
    fn hundred_thousand_points() {
        let n = 100_000;
        assert_eq!(first_self_intersection(&circle(n)), None);
        // Swapping two neighbours near the end makes edges k − 1 and k + 1 cross, and only them.
        let mut swapped = circle(n);
        let k = n - 10;
        swapped.swap(k, k + 1);
        assert_eq!(first_self_intersection(&swapped), Some((k - 1, k + 1)));

        let teeth = (n - 2) / 3;
        let simple = comb(teeth);
        assert_eq!(first_self_intersection(&simple), None);
        // The last tooth's tip pushed down across the one before it.
        let mut crossed = simple.clone();
        let tip = 3 * (teeth - 1) + 1;
        crossed[tip][1] -= 2.5;
        let (i, j) = first_self_intersection(&crossed).expect("crossed comb");
        assert!(edges_offend(&crossed, i, j));
        assert!(j >= tip - 1 && i >= tip - 5, "{:?}", (i, j));

        // 10^5 vertices on the sides of a square (long collinear chains, exact zeros).
        let side = n / 4;
        let mut square: Vec<Point> = Vec::with_capacity(n);
        for k in 0..side {
            let t = k as f64;
            square.push([t, 0.0]);
        }
        for k in 0..side {
            square.push([side as f64, k as f64]);
        }
        for k in 0..side {
            square.push([(side - k) as f64, side as f64]);
        }
        for k in 0..side {
            square.push([0.0, (side - k) as f64]);
        }
        assert_eq!(first_self_intersection(&square), None);
        // One vertex of the left side moved onto the middle of the bottom side near its end.
        let mut dented = square.clone();
        dented[n - 3] = [side as f64 - 1.5, 0.0];
        let (i, j) = first_self_intersection(&dented).expect("dented square");
        assert!(edges_offend(&dented, i, j));
    }

    #[test]
    fn treap_survives_an_inconsistent_comparator() {
        // Placement by coin flips (no order at all), removals by handle: the tree stays a tree,
        // a heap on priorities, and prev/next walk the same in-order sequence minus what left.
        let mut treap = Treap::with_capacity(3000);
        let mut coin = 12345u64;
        let mut live: Vec<usize> = Vec::new();
        for e in 0..3000usize {
            let slot = treap.find_slot(|_| -> Result<bool, ()> {
                coin = mix64(coin);
                Ok(coin & 1 == 1)
            });
            let (parent, right) = slot.unwrap();
            let node = treap.attach(e, mix64(e as u64 ^ 77), parent, right);
            live.push(node);
            if e % 3 == 2 {
                coin = mix64(coin);
                let victim = live.swap_remove((coin % live.len() as u64) as usize);
                treap.remove(victim);
            }
        }
        let mut in_order = Vec::new();
        fn walk(t: &Treap, node: usize, out: &mut Vec<usize>) {
            if node != NIL {
                let n = t.nodes[node];
                for child in [n.left, n.right] {
                    if child != NIL {
                        assert_eq!(t.nodes[child].parent, node);
                        assert!(t.nodes[child].prio <= n.prio);
                    }
                }
                walk(t, n.left, out);
                out.push(node);
                walk(t, n.right, out);
            }
        }
        walk(&treap, treap.root, &mut in_order);
        let mut expected = live.clone();
        expected.sort_unstable();
        let mut seen = in_order.clone();
        seen.sort_unstable();
        assert_eq!(seen, expected);
        for w in in_order.windows(2) {
            assert_eq!(treap.next(w[0]), w[1]);
            assert_eq!(treap.prev(w[1]), w[0]);
        }
        assert_eq!(treap.prev(in_order[0]), NIL);
        assert_eq!(treap.next(*in_order.last().unwrap()), NIL);
    }

    /// Not a check: prints how long the brute force and the sweep take (run with `--release
    /// --ignored --nocapture`).
    #[test]
    #[ignore]
    fn timings() {
        use std::time::Instant;
        for n in [1_000, 10_000] {
            let p = circle(n);
            let t = Instant::now();
            assert_eq!(rounded_brute_force(&p), None);
            println!(
                "old function (every pair, rounded), circle of {n}: {:?}",
                t.elapsed()
            );
            let t = Instant::now();
            assert_eq!(first_offending_pair_brute_force(&p), None);
            println!(
                "every pair, exact predicates, circle of {n}: {:?}",
                t.elapsed()
            );
        }
        for n in [10_000, 100_000, 1_000_000] {
            for (name, p) in [("circle", circle(n)), ("comb", comb((n - 2) / 3))] {
                let t = Instant::now();
                assert_eq!(first_self_intersection(&p), None);
                println!("sweep, {name} of {}: {:?}", p.len(), t.elapsed());
            }
        }
    }
}
