//! The engines that fit poses (`heading`, `smoothing`): journeys whose true poses are known, where
//! they are exact and the dissertation's TDTs are not; `reapply` rebuilds them bit for bit; a
//! heading correction turns the path after the fix.

use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::math;
use mdl_core::pose_fit::OdometryModel;
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, Mds, Position, Time, WaypointAnswer};

/// A journey told twice: as it happened and as the robot believes it, with the statements the
/// robot records (at its believed pose).
struct Journey {
    truth: (f64, f64, f64),
    belief: (f64, f64, f64),
    t: f64,
    log: MdlLog,
    true_poses: Vec<(f64, f64, f64)>,
}

impl Journey {
    fn new() -> Self {
        Journey {
            truth: (0.0, 0.0, 0.0),
            belief: (0.0, 0.0, 0.0),
            t: 0.0,
            log: MdlLog::new(),
            true_poses: Vec::new(),
        }
    }

    fn record(&mut self, ar: ActionReaction) -> usize {
        let (x, y, h) = self.belief;
        let i = self
            .log
            .append(Mds::new(Time(self.t), Position::pose(x, y, h), ar))
            .unwrap();
        self.true_poses.push(self.truth);
        self.t += 1.0;
        i
    }

    /// Moves `d` (the encoders say `d`), really covering `d − short`.
    fn mv(&mut self, d: f64, short: f64) {
        self.record(ActionReaction::Move {
            commanded: d,
            reported: Some(d),
        });
        let (x, y, h) = self.truth;
        self.truth = (
            x + (d - short) * math::cos(h),
            y + (d - short) * math::sin(h),
            h,
        );
        let (x, y, h) = self.belief;
        self.belief = (x + d * math::cos(h), y + d * math::sin(h), h);
    }

    /// Turns by `a` (the encoders say `a`), really turning `a + err`.
    fn rot(&mut self, a: f64, err: f64) {
        self.record(ActionReaction::Rotate {
            commanded: a,
            reported: Some(a),
        });
        self.truth.2 += a + err;
        self.belief.2 += a;
    }

    /// Queries a waypoint locked exactly at `w`: exact range, bearing against the true heading.
    /// Returns the statement and the fix the robot computes with its believed heading.
    fn query(&mut self, w: (f64, f64)) -> (usize, FixedPose) {
        let (x, y, h) = self.truth;
        let answer = WaypointAnswer {
            waypoint: 1,
            locked_x: w.0,
            locked_y: w.1,
            range: math::hypot(w.0 - x, w.1 - y),
            bearing: math::atan2(w.1 - y, w.0 - x) - h,
        };
        let i = self.record(ActionReaction::WaypointFix {
            answer: Some(answer),
        });
        let a = self.belief.2 + answer.bearing;
        let fixed = FixedPose {
            x: w.0 - answer.range * math::cos(a),
            y: w.1 - answer.range * math::sin(a),
            rotation: None,
        };
        (i, fixed)
    }

    /// The largest distance between a corrected and a true location over statements `range`.
    fn worst_error(&self, range: std::ops::Range<usize>) -> f64 {
        self.log
            .corrected(range.clone())
            .zip(&self.true_poses[range])
            .map(|((m, c), t)| {
                let l = m.position.location.unwrap();
                math::hypot(l.x + c.dx - t.0, l.y + c.dy - t.1)
            })
            .fold(0.0, f64::max)
    }
}

/// A model that knows the moves are exact (the journeys below only err in heading) and that a
/// turn may be several degrees off.
fn exact_moves() -> OdometryModel {
    OdometryModel {
        rotation_sd: 5f64.to_radians(),
        move_loss_fixed: 0.0,
        move_loss_per_distance: 0.0,
        ..OdometryModel::default()
    }
}

/// An L-shaped journey whose one turn is 6° too far, with one waypoint answer at its end.
fn bent_journey() -> (Journey, usize, FixedPose) {
    let mut j = Journey::new();
    j.mv(10.0, 0.0);
    j.rot(std::f64::consts::FRAC_PI_2, 6f64.to_radians());
    for _ in 0..4 {
        j.mv(5.0, 0.0);
    }
    let (at, fixed) = j.query((0.0, 25.0));
    (j, at, fixed)
}

#[test]
fn heading_is_exact_on_a_bent_journey_where_linear_is_not() {
    let (mut linear, at, fixed) = bent_journey();
    linear.log.apply_fix(at, fixed, &TdtKind::LINEAR).unwrap();
    let (mut heading, at, fixed) = bent_journey();
    let engine = TdtKind::Heading(exact_moves());
    heading.log.apply_fix(at, fixed, &engine).unwrap();
    let n = heading.log.len();
    // The true path after the bad turn is a straight line at 96°; linear keeps the believed
    // straight line at 90° and shifts it, the heading engine turns it.
    assert!(
        linear.worst_error(0..n) > 0.5,
        "{}",
        linear.worst_error(0..n)
    );
    assert!(
        heading.worst_error(0..n) < 1e-3,
        "{}",
        heading.worst_error(0..n)
    );
    // The heading correction at the fix is the turn's error.
    let total = heading.log.applied_fixes()[0].total;
    assert!(
        (total.dtheta - 6f64.to_radians()).abs() < 1e-4,
        "{}",
        total.dtheta.to_degrees()
    );
}

/// A square journey with three bad turns, a waypoint at each corner queried, and moves falling
/// short; fixes only at the last two answers.
fn square_journey() -> (Journey, Vec<(usize, FixedPose)>) {
    let mut j = Journey::new();
    let corners = [(20.0, 0.0), (20.0, 20.0), (0.0, 20.0), (0.0, 0.0)];
    let mut answers = Vec::new();
    for (k, err) in [2.0f64, -3.0, 4.0].iter().enumerate() {
        for _ in 0..4 {
            j.mv(5.0, 0.1);
        }
        answers.push(j.query(corners[(k + 1) % 4]));
        j.rot(std::f64::consts::FRAC_PI_2, err.to_radians());
    }
    for _ in 0..4 {
        j.mv(5.0, 0.1);
    }
    answers.push(j.query((5.0, 5.0)));
    (j, answers)
}

fn model_for_square() -> OdometryModel {
    // Each 5-unit move falls 0.1 short: mean 0.1, a small spread; turns err by degrees.
    OdometryModel {
        rotation_sd: 5f64.to_radians(),
        move_loss_fixed: 0.1,
        move_loss_per_distance: 0.0,
        loss_mean: 1.0,
        loss_sd: 0.05,
        ..OdometryModel::default()
    }
}

#[test]
fn smoothing_uses_every_answer_and_is_near_exact_where_scaled_stepped_is_not() {
    let (mut stepped, answers) = square_journey();
    let (mut smooth, _) = square_journey();
    let engine = TdtKind::Smoothing(model_for_square());
    // Only the last two answers become fixes; smoothing also uses the first two.
    for &(at, fixed) in &answers[2..] {
        stepped
            .log
            .apply_fix(at, fixed, &TdtKind::ScaledStepped)
            .unwrap();
        smooth.log.apply_fix(at, fixed, &engine).unwrap();
    }
    let n = smooth.log.len();
    let (e_stepped, e_smooth) = (stepped.worst_error(0..n), smooth.worst_error(0..n));
    eprintln!("scaled-stepped {e_stepped}, smoothing {e_smooth}");
    assert!(e_stepped > 0.3, "scaled-stepped {e_stepped}");
    assert!(e_smooth < 0.05, "smoothing {e_smooth}");
}

#[test]
fn heading_and_smoothing_reapply_bit_for_bit() {
    for engine in [
        TdtKind::Heading(model_for_square()),
        TdtKind::Smoothing(model_for_square()),
    ] {
        let (mut live, answers) = square_journey();
        for &(at, fixed) in &answers {
            live.log.apply_fix(at, fixed, &engine).unwrap();
        }
        let mut rebuilt = live.log.clone();
        rebuilt.reapply(&TdtKind::LINEAR).unwrap();
        assert_ne!(rebuilt, live.log);
        rebuilt.reapply(&engine).unwrap();
        assert_eq!(rebuilt, live.log, "{engine:?}");
    }
}

#[test]
fn a_heading_correction_turns_the_path_after_the_fix_about_the_fix() {
    let (mut j, at, fixed) = bent_journey();
    // Carry on past the fix without another one: the believed path keeps the 90° heading.
    for _ in 0..4 {
        j.mv(5.0, 0.0);
    }
    j.log
        .apply_fix(at, fixed, &TdtKind::Heading(exact_moves()))
        .unwrap();
    let n = j.log.len();
    // The statements after the fix are corrected by the fix's rigid motion, so they follow the
    // true 96° line too; a translation alone would leave them up to 20·sin 6° ≈ 2 off.
    assert!(j.worst_error(at..n) < 1e-3, "{}", j.worst_error(at..n));
    assert_eq!(
        j.log.effective_pose_correction(n - 1),
        j.log.corrected(n - 1..n).next().unwrap().1
    );
}

#[test]
fn bad_odometry_models_are_refused_by_name() {
    let model = OdometryModel {
        range_sd: f64::NAN,
        ..OdometryModel::default()
    };
    let (mut j, at, fixed) = bent_journey();
    let err = j
        .log
        .apply_fix(at, fixed, &TdtKind::Smoothing(model))
        .unwrap_err()
        .to_string();
    assert!(err.contains("odometry.range_sd"), "{err}");
    assert!(TdtKind::Heading(model).validate().is_err());
}

#[test]
fn engines_round_trip_through_json_with_their_model_and_refuse_unknown_keys() {
    for name in ["heading", "smoothing"] {
        let e = TdtKind::from_name(name).unwrap();
        let json = serde_json::to_string(&e).unwrap();
        assert!(json.contains("rotation_sd"), "{json}");
        assert_eq!(serde_json::from_str::<TdtKind>(&json).unwrap(), e);
        assert_eq!(mdl_core::tdt::Tdt::name(&e), name);
    }
    let typo = r#"{"engine":"smoothing","rotaton_sd":0.1}"#;
    assert!(serde_json::from_str::<TdtKind>(typo).is_err());
}
