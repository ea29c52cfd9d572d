//! Tests of the geometry as a whole: the basic operations, and the exact predicates and the
//! simplicity sweep checked against brute force, integer arithmetic and awkward floats (property
//! tests), plus timings. A file of its own because it outweighs the code it tests.

use super::predicates::{exact_orient, on_segment};
use super::simplicity::{edges_offend, first_offending_pair_brute_force};
use super::*;
use mdl_core::math;
use proptest::prelude::*;
use std::cmp::Ordering;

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
