//! The log's position error against the robot's true path: raw, and as each TDT corrects it.

use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::metrics::{position_error, MetricError};
use mdl_core::paint::PaintMode;
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, Mds, Position, Time};

fn at(t: u64, x: f64, ar: ActionReaction) -> Mds {
    Mds::new(Time(t as f64), Position::pose(x, 0.0, 0.0), ar)
}

fn mv(t: u64, x: f64, d: f64) -> Mds {
    at(
        t,
        x,
        ActionReaction::Move {
            commanded: d,
            reported: Some(d),
        },
    )
}

fn scan(t: u64, x: f64) -> Mds {
    at(t, x, ActionReaction::SonarRing { ranges: vec![None] })
}

/// A robot that believes it drove 10 then 30 units along x, scanning twice in between, while its
/// wheels slipped a tenth of every move: it was truly at 0, 9, 9, 9 and 36 when it recorded the
/// five statements, and the fix at the end tells it so.
fn slipping_journey() -> (MdlLog, Vec<[f64; 2]>) {
    let log = MdlLog::from_statements([
        mv(0, 0.0, 10.0),
        scan(1, 10.0),
        scan(2, 10.0),
        mv(3, 10.0, 30.0),
        at(4, 40.0, ActionReaction::WaypointFix { answer: None }),
    ])
    .unwrap();
    let truth = [0.0, 9.0, 9.0, 9.0, 36.0].map(|x| [x, 0.0]).to_vec();
    (log, truth)
}

fn corrected_error(tdt: &TdtKind) -> f64 {
    let (mut log, truth) = slipping_journey();
    let fix = FixedPose {
        x: 36.0,
        y: 0.0,
        rotation: None,
    };
    log.apply_fix(4, fix, tdt).unwrap();
    position_error(&log, &truth, PaintMode::Corrected)
        .unwrap()
        .unwrap()
}

#[test]
fn raw_error_is_the_mean_distance_to_the_true_path() {
    let (log, truth) = slipping_journey();
    // Off by 0, 1, 1, 1 and 4.
    let raw = position_error(&log, &truth, PaintMode::Raw)
        .unwrap()
        .unwrap();
    assert!((raw - 7.0 / 5.0).abs() < 1e-12, "{raw}");
    // Uncorrected, the corrected mode reads the same locations.
    let same = position_error(&log, &truth, PaintMode::Corrected)
        .unwrap()
        .unwrap();
    assert_eq!(raw, same);
}

#[test]
fn scaled_stepped_removes_slip_that_grows_with_distance_and_linear_does_not() {
    // Scaled-stepped gives the scans after the first move 10/40 of the 4-unit error: exact.
    let scaled = corrected_error(&TdtKind::ScaledStepped);
    assert!(scaled.abs() < 1e-12, "{scaled}");
    // Linear gives the five statements 0, 1/4, 2/4, 3/4, 1 of it: the scans and the second move's
    // start end up 0, 1 and 2 units short of where the robot was.
    let linear = corrected_error(&TdtKind::LINEAR);
    assert!((linear - 3.0 / 5.0).abs() < 1e-12, "{linear}");
    // Stepped counts two moves, so the statements after the first get half: 9 is corrected to 8.
    let stepped = corrected_error(&TdtKind::Stepped);
    assert!((stepped - 3.0 / 5.0).abs() < 1e-12, "{stepped}");
}

#[test]
fn a_truth_of_the_wrong_length_is_an_error_and_no_location_is_none() {
    let (log, truth) = slipping_journey();
    let err = position_error(&log, &truth[..3], PaintMode::Raw).unwrap_err();
    assert_eq!(
        err,
        MetricError::TruthLength {
            statements: 5,
            truths: 3
        }
    );
    assert!(err.to_string().contains("5 statements"), "{err}");
    let mut unlocated = scan(0, 0.0);
    unlocated.position.location = None;
    let log = MdlLog::from_statements([unlocated]).unwrap();
    assert_eq!(
        position_error(&log, &[[0.0, 0.0]], PaintMode::Raw).unwrap(),
        None
    );
}
