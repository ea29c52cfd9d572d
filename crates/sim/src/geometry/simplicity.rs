//! Whether an outline is simple: the pair rules ([`edges_offend`]), their O(n²) reference and the
//! O(n log n) Shamos–Hoey sweep behind [`first_self_intersection`]. Separate because the sweep and
//! its argument of correctness are a piece of their own, resting only on the exact predicates and
//! the treap that holds its active edges.

use super::predicates::{on_segment, orient, segments_intersect, Point};
use super::treap::{Treap, NIL};
use crate::rng::mix64;
use std::cmp::Ordering;

/// Whether edges i < j (< n) of the polygon break simplicity: non-adjacent edges may not share any
/// point; adjacent ones (i, i + 1) and (0, n − 1) may share only their common vertex, so a
/// fold-back (the far end of one edge lying on the other, collinear) is caught, and so is an edge
/// of zero length. With n == 3 the edge pairs are all adjacent.
pub(super) fn edges_offend(poly: &[Point], i: usize, j: usize) -> bool {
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
pub(super) fn first_offending_pair_brute_force(poly: &[Point]) -> Option<(usize, usize)> {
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
