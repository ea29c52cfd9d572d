//! The object trace on generated polygons: random stars, notched rectangles, thin bars and sharp
//! wedges, each randomly rotated, traced from experiment one's start under the full error set
//! (position/rotation 2/2, movement 0.25).
//!
//! Every polygon is drawn from a splitmix64 sequence seeded by the test seed (no OS entropy), so a
//! seed always gives the same polygon and the same mission. The generator keeps to the shapes the
//! trace promises to complete on: simple polygons whose convex corners are at least 30° and whose
//! concave notches are at least one robot diameter (10) wide at the mouth. It keeps experiment one's
//! layout free: the robot's start and origin waypoint at (50, 15), the second waypoint at (50, 80),
//! the robot's approach north along x = 50 meeting the object, and room all round it (at least 22
//! from the wall) for the radius-5 robot to pass at its stand-off.
//!
//! A mission *completes* when
//! - it ends because the program finished ([`EndReason::Completed`]), not at the time limit;
//! - the robot's true path went once round the object: its winding number about the object's
//!   centroid is between 0.8 and 1.5 turns counter-clockwise (approach and return add almost none);
//! - the robot truly ended within 15 of its start (the origin waypoint);
//! - it never bumped twice in place: no two bumps in a row at true locations within 0.25 of each
//!   other;
//! - it bumped at most [`MAX_BUMPS`] times in all (a jammed trace bumps thousands of times).

use mdl_agents::{run, EndReason, MissionResult, Scenario};
use mdl_core::math;
use mdl_core::splitmix::SplitMix64;
use mdl_core::ActionReaction;
use mdl_sim::geometry::{
    first_self_intersection, make_ccw, point_in_polygon, point_segment_distance, signed_area, Point,
};
use mdl_sim::world::{ObstacleSpec, PaperShape, Shape};
use std::f64::consts::{PI, TAU};

/// The robot's radius in experiment one.
const RADIUS: f64 = 5.0;
/// Smallest convex corner, degrees.
const MIN_CONVEX_DEG: f64 = 30.0;
/// Narrowest concave notch, at its mouth: one robot diameter.
const MIN_NOTCH: f64 = 2.0 * RADIUS;
/// Most bumps a completed trace may make in one mission.
const MAX_BUMPS: u64 = 20;
/// Experiment one's start (and origin waypoint) and its second waypoint.
const START: Point = [50.0, 15.0];
const SECOND_WAYPOINT: Point = [50.0, 80.0];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Star,
    Notched,
    Bar,
    Wedge,
}

impl Kind {
    const ALL: [Kind; 4] = [Kind::Star, Kind::Notched, Kind::Bar, Kind::Wedge];
}

/// A generated obstacle: its outline in local coordinates (counter-clockwise, centroid near the
/// origin), where it stands and how it is turned.
#[derive(Debug, Clone)]
struct Generated {
    kind: Kind,
    local: Vec<Point>,
    x: f64,
    y: f64,
    rotation_deg: f64,
}

impl Generated {
    fn world_outline(&self) -> Vec<Point> {
        mdl_sim::geometry::transform_all(
            &self.local,
            self.rotation_deg.to_radians(),
            self.x,
            self.y,
        )
    }
}

/// The kind of seed `seed`: the four kinds take turns.
fn kind_of(seed: u64) -> Kind {
    Kind::ALL[(seed % 4) as usize]
}

/// A star-shaped polygon of 5 to 12 vertices at jittered angles round the centre: half the seeds
/// draw every radius between a random inner and outer bound, the other half alternate tips (near the
/// outer bound) and notches (near the inner one), which gives sharp tips and V-shaped notches.
fn star(rng: &mut SplitMix64) -> Vec<Point> {
    let spiky = rng.below(2) == 0;
    let n = if spiky {
        2 * (3 + rng.below(4) as usize)
    } else {
        5 + rng.below(6) as usize
    };
    let outer = rng.range(14.0, 21.0);
    let inner = outer * rng.range(0.35, 0.85);
    let step = TAU / n as f64;
    (0..n)
        .map(|k| {
            let a = k as f64 * step + rng.range(-0.25, 0.25) * step;
            let r = match (spiky, k % 2) {
                (false, _) => rng.range(inner, outer),
                (true, 0) => outer * rng.range(0.9, 1.0),
                (true, _) => inner * rng.range(0.9, 1.1),
            };
            [r * math::cos(a), r * math::sin(a)]
        })
        .collect()
}

/// A rectangle with one to three rectangular notches cut into different sides, each at least a
/// robot diameter wide and clear of the corners.
fn notched(rng: &mut SplitMix64) -> Vec<Point> {
    let (w, h) = (rng.range(28.0, 42.0), rng.range(18.0, 28.0));
    let (hw, hh) = (w / 2.0, h / 2.0);
    // Which sides carry a notch (bottom, right, top, left): one to three of them.
    let count = 1 + rng.below(3) as usize;
    let mut sides = [false; 4];
    while sides.iter().filter(|&&s| s).count() < count {
        sides[rng.below(4) as usize] = true;
    }
    // Corners counter-clockwise from the lower left; side k runs from corner k to corner k + 1.
    let corners = [[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]];
    let mut out = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        out.push(a);
        if !sides[k] {
            continue;
        }
        let len = math::hypot(b[0] - a[0], b[1] - a[1]);
        // The other extent: notches on opposite sides must not meet.
        let across = if k % 2 == 0 { h } else { w };
        let width = rng.range(MIN_NOTCH, (MIN_NOTCH + 8.0).min(len - 8.0));
        let start = rng.range(4.0, len - 4.0 - width);
        let depth = rng.range(3.0, across / 2.0 - 2.0);
        let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        // Inwards is to the left of a counter-clockwise side.
        let inward = [-u[1], u[0]];
        let at = |s: f64, d: f64| {
            [
                a[0] + s * u[0] + d * inward[0],
                a[1] + s * u[1] + d * inward[1],
            ]
        };
        out.extend([
            at(start, 0.0),
            at(start, depth),
            at(start + width, depth),
            at(start + width, 0.0),
        ]);
    }
    out
}

/// A thin bar: 25 to 50 long, 1.5 to 6 thick.
fn bar(rng: &mut SplitMix64) -> Vec<Point> {
    let (l, t) = (rng.range(25.0, 50.0), rng.range(1.5, 6.0));
    let (hl, ht) = (l / 2.0, t / 2.0);
    vec![[-hl, -ht], [hl, -ht], [hl, ht], [-hl, ht]]
}

/// A triangle with one sharp tip, of 30° to 50°, 25 to 40 long.
fn wedge(rng: &mut SplitMix64) -> Vec<Point> {
    let apex = rng.range(MIN_CONVEX_DEG + 0.5, 50.0).to_radians();
    let l = rng.range(25.0, 40.0);
    let half_base = l * math::tan(apex / 2.0);
    // Centroid at the origin: it lies a third of the way from the base to the tip.
    vec![
        [-l / 3.0, -half_base],
        [2.0 * l / 3.0, 0.0],
        [-l / 3.0, half_base],
    ]
}

/// Interior angle at vertex `i` of a counter-clockwise polygon, radians (above π at a reflex
/// vertex).
fn interior_angle(p: &[Point], i: usize) -> f64 {
    let n = p.len();
    let (a, b, c) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
    let e1 = [b[0] - a[0], b[1] - a[1]];
    let e2 = [c[0] - b[0], c[1] - b[1]];
    let turn = math::atan2(e1[0] * e2[1] - e1[1] * e2[0], e1[0] * e2[0] + e1[1] * e2[1]);
    PI - turn
}

/// Why a local outline breaks the generator's rules, if it does: not simple, a convex corner under
/// 30°, or a notch narrower than a robot diameter at its mouth (the distance between the convex
/// vertices on either side of a run of reflex vertices).
fn shape_fault(p: &[Point]) -> Option<String> {
    let n = p.len();
    if n < 3 || signed_area(p) <= 0.0 {
        return Some("not counter-clockwise".into());
    }
    if let Some(e) = first_self_intersection(p) {
        return Some(format!("edges {e:?} cross"));
    }
    let convex: Vec<bool> = (0..n).map(|i| interior_angle(p, i) < PI).collect();
    for i in 0..n {
        let a = interior_angle(p, i).to_degrees();
        if convex[i] && a < MIN_CONVEX_DEG {
            return Some(format!("convex corner {i} is {a:.1}°"));
        }
        if !convex[i] {
            let back = (1..n).map(|k| (i + n - k) % n).find(|&j| convex[j])?;
            let ahead = (1..n).map(|k| (i + k) % n).find(|&j| convex[j])?;
            let mouth = math::hypot(p[ahead][0] - p[back][0], p[ahead][1] - p[back][1]);
            if mouth < MIN_NOTCH {
                return Some(format!("notch at {i} is {mouth:.1} wide"));
            }
        }
    }
    None
}

/// Distance from a point to a polygon's outline.
fn distance_to(p: &[Point], q: Point) -> f64 {
    (0..p.len())
        .map(|i| point_segment_distance(q, p[i], p[(i + 1) % p.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Lowest y at which the vertical line x = `x` meets the outline, if it does.
fn lowest_crossing(p: &[Point], x: f64) -> Option<f64> {
    let n = p.len();
    (0..n)
        .filter_map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            if (a[0] - x) * (b[0] - x) > 0.0 || a[0] == b[0] {
                return None;
            }
            let t = (x - a[0]) / (b[0] - a[0]);
            Some(a[1] + t * (b[1] - a[1]))
        })
        .reduce(f64::min)
}

/// Why a placed outline does not fit experiment one's layout, if it does not.
fn placement_fault(w: &[Point]) -> Option<String> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in w {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    // Room to the wall (inner face at 1 and 99): at least 22, so the robot passes at its stand-off
    // with more than a diameter to spare (experiment one's objects leave 27 or more beside them),
    // and the start's body (radius 5 round (50, 15)) well clear below.
    if lo[0] < 23.0 || hi[0] > 77.0 || lo[1] < 27.0 || hi[1] > 77.0 {
        return Some(format!("bounding box {lo:?}..{hi:?}"));
    }
    // The approach north along x = 50 meets it, low enough that the origin waypoint (range 30)
    // still answers where following begins.
    match lowest_crossing(w, START[0]) {
        Some(y) if y <= 45.0 => {}
        other => return Some(format!("the approach meets it at {other:?}")),
    }
    for (name, q) in [("start", START), ("second waypoint", SECOND_WAYPOINT)] {
        if point_in_polygon(w, q[0], q[1]) || distance_to(w, q) < 2.0 * RADIUS {
            return Some(format!("covers the {name}"));
        }
    }
    None
}

/// The polygon of seed `seed`: drawn, checked and placed, redrawn until it keeps every rule.
fn generate(seed: u64) -> Generated {
    let kind = kind_of(seed);
    let mut rng = SplitMix64(seed ^ 0x7472_6163_655f_706f);
    for _ in 0..10_000 {
        let mut local = match kind {
            Kind::Star => star(&mut rng),
            Kind::Notched => notched(&mut rng),
            Kind::Bar => bar(&mut rng),
            Kind::Wedge => wedge(&mut rng),
        };
        make_ccw(&mut local);
        if shape_fault(&local).is_some() {
            continue;
        }
        let g = Generated {
            kind,
            local,
            x: 50.0 + rng.range(-6.0, 6.0),
            y: 52.0 + rng.range(-5.0, 5.0),
            rotation_deg: rng.range(0.0, 360.0),
        };
        if placement_fault(&g.world_outline()).is_none() {
            return g;
        }
    }
    panic!("seed {seed}: no {kind:?} fits");
}

/// The dissertation's full error set: position/rotation error 2, movement error 0.25.
const FULL_ERRORS: (f64, f64) = (2.0, 0.25);

/// Experiment one with the generated polygon of `seed` as its object, under `errors`
/// (position/rotation, movement).
fn scenario(seed: u64, (pos_rot, movement): (f64, f64)) -> (Scenario, Generated) {
    let g = generate(seed);
    let mut s =
        Scenario::paper_experiment_one(PaperShape::Rectangle, pos_rot, movement, "linear", seed);
    s.name = format!("trace round a generated {:?}, seed {seed}", g.kind);
    s.world.obstacles = vec![ObstacleSpec {
        shape: Shape::Polygon {
            points: g.local.clone(),
        },
        x: g.x,
        y: g.y,
        rotation_deg: g.rotation_deg,
    }];
    (s, g)
}

/// Centroid of a polygon (area-weighted).
fn centroid(p: &[Point]) -> Point {
    let (mut cx, mut cy, mut a2) = (0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        let c = a[0] * b[1] - b[0] * a[1];
        a2 += c;
        cx += (a[0] + b[0]) * c;
        cy += (a[1] + b[1]) * c;
    }
    [cx / (3.0 * a2), cy / (3.0 * a2)]
}

/// What a mission did, judged against the completion criterion of the module docs.
#[derive(Debug, Clone)]
struct Outcome {
    end: EndReason,
    /// Winding of the true path about the object's centroid, turns (counter-clockwise positive).
    turns: f64,
    /// Distance from where the robot truly ended to its start.
    end_gap: f64,
    bumps: u64,
    /// Longest run of bumps in a row at true locations within 0.25 of each other.
    bumps_in_place: usize,
    duration: f64,
}

impl Outcome {
    fn of(r: &MissionResult, object: &[Point]) -> Outcome {
        let robot = &r.robots[0];
        let c = centroid(object);
        let mut turns = 0.0;
        let bearing = |p: &mdl_sim::TruePose| math::atan2(p.y - c[1], p.x - c[0]);
        for w in robot.path.windows(2) {
            let d = bearing(&w[1].true_pose) - bearing(&w[0].true_pose);
            turns += (d + PI).rem_euclid(TAU) - PI;
        }
        turns /= TAU;
        let p = robot.true_pose;
        let contacts: Vec<[f64; 2]> = robot
            .log
            .statements()
            .iter()
            .zip(&robot.true_locations)
            .filter(|(m, _)| {
                matches!(
                    m.action_reaction,
                    Some(ActionReaction::Contact { hit: true })
                )
            })
            .map(|(_, &t)| t)
            .collect();
        let (mut run, mut longest) = (usize::from(!contacts.is_empty()), 0);
        longest = longest.max(run);
        for w in contacts.windows(2) {
            if math::hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]) < 0.25 {
                run += 1;
            } else {
                run = 1;
            }
            longest = longest.max(run);
        }
        Outcome {
            end: r.end,
            turns,
            end_gap: math::hypot(p.x - START[0], p.y - START[1]),
            bumps: robot.counters.bumps,
            bumps_in_place: longest,
            duration: r.duration,
        }
    }

    fn completed(&self) -> bool {
        self.end == EndReason::Completed
            && (0.8..=1.5).contains(&self.turns)
            && self.end_gap < 15.0
            && self.bumps_in_place <= 1
            && self.bumps <= MAX_BUMPS
    }
}

fn trace(seed: u64, errors: (f64, f64)) -> (Generated, Outcome) {
    let (s, g) = scenario(seed, errors);
    let r = run(&s).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let o = Outcome::of(&r, &g.world_outline());
    (g, o)
}

/// Runs the seeds, prints a line per failure and the rate per kind; returns the completed fraction.
fn completion_rate(seeds: std::ops::Range<u64>, errors: (f64, f64)) -> f64 {
    let n = seeds.end - seeds.start;
    let mut done = [(0u32, 0u32); 4];
    let mut longest = 0.0f64;
    for seed in seeds {
        let (g, o) = trace(seed, errors);
        let k = Kind::ALL.iter().position(|&k| k == g.kind).unwrap();
        done[k].1 += 1;
        longest = longest.max(o.duration);
        if o.completed() {
            done[k].0 += 1;
        } else {
            eprintln!("seed {seed} {:?} rot {:.0}°: {o:?}", g.kind, g.rotation_deg);
        }
    }
    for (k, (ok, all)) in Kind::ALL.iter().zip(done) {
        eprintln!("{k:?}: {ok}/{all}");
    }
    let ok: u32 = done.iter().map(|d| d.0).sum();
    eprintln!("completed {ok}/{n}; longest mission {longest:.0} s");
    f64::from(ok) / n as f64
}

#[test]
fn generated_polygons_keep_the_rules() {
    for seed in 0..2000 {
        let g = generate(seed);
        assert_eq!(shape_fault(&g.local), None, "seed {seed}: {g:?}");
        let w = g.world_outline();
        assert_eq!(placement_fault(&w), None, "seed {seed}: {g:?}");
        assert_eq!(g.kind, kind_of(seed));
    }
    // Deterministic: a seed gives the same polygon every time.
    assert_eq!(generate(7).local, generate(7).local);
    // The rules bite: a 20° tip and a notch half a robot wide are refused.
    let tip = 10f64.to_radians();
    assert!(shape_fault(&[
        [0.0, 0.0],
        [10.0, -10.0 * math::tan(tip)],
        [10.0, 10.0 * math::tan(tip)]
    ])
    .is_some_and(|f| f.contains("convex corner")));
    let slot = [
        [0.0, 0.0],
        [20.0, 0.0],
        [20.0, 10.0],
        [12.5, 10.0],
        [12.5, 4.0],
        [7.5, 4.0],
        [7.5, 10.0],
        [0.0, 10.0],
    ];
    assert!(shape_fault(&slot).is_some_and(|f| f.contains("notch")));
}

/// The goal, at least 98 % completing under the full error set, on the first 1,000 seeds
/// (250 of each kind; a few seconds even unoptimised). Measured: 1,000 of 1,000 with the bump
/// recovery; the trace before it completed 935 (7 jammed against a tip until the time limit, with
/// 9,000 to 28,000 bumps each; the other 58 finished but failed the path checks, bumping in place).
#[test]
fn trace_completes_round_generated_polygons_under_the_full_error_set() {
    let rate = completion_rate(0..1000, FULL_ERRORS);
    assert!(rate >= 0.98, "completed {:.1} %", 100.0 * rate);
}

/// The longer measurement: 2,000 seeds under each of five error sets (`cargo test --release -p
/// mdl-agents --test trace_polygons -- --ignored --nocapture`, about a minute). Measured: 2,000 of
/// 2,000 under every set.
#[test]
#[ignore]
fn trace_completes_round_2000_generated_polygons_under_five_error_sets() {
    for errors in [FULL_ERRORS, (0.0, 0.0), (2.0, 0.0), (0.0, 0.25), (2.0, 0.1)] {
        eprintln!("position/rotation {}, movement {}:", errors.0, errors.1);
        let rate = completion_rate(0..2000, errors);
        assert!(rate >= 0.98, "{errors:?}: completed {:.1} %", 100.0 * rate);
    }
}
