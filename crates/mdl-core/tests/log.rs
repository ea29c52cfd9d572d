//! The statement log: ordering, bad input, blocks and re-correction.

use mdl_core::log::{FixedPose, LogError, MdlLog};
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, GridError, GridSpec, Mds, PoseCorrection, Position, Time};

/// A move statement at `t` seconds.
fn mv(t: f64, x: f64, d: f64) -> Mds {
    Mds::new(
        Time(t),
        Position::pose(x, 0.0, 0.0),
        ActionReaction::Move {
            commanded: d,
            reported: Some(d),
        },
    )
}

#[test]
fn earlier_time_is_a_typed_error() {
    let mut log = MdlLog::new();
    log.append(mv(5.0, 0.0, 1.0)).unwrap();
    log.append(mv(5.0, 1.0, 1.0)).unwrap(); // equal times are fine
    let err = log.append(mv(4.5, 2.0, 1.0)).unwrap_err();
    assert_eq!(
        err,
        LogError::TimeWentBack {
            index: 2,
            last: 5.0,
            got: 4.5
        }
    );
    assert!(err.to_string().contains("earlier"), "{err}");
    assert_eq!(log.len(), 2);
}

#[test]
fn times_are_seconds_finite_and_not_before_the_start() {
    let mut log = MdlLog::new();
    // Fractions of a second order as numbers do.
    log.append(mv(0.0, 0.0, 1.0)).unwrap();
    log.append(mv(0.25, 1.0, 1.0)).unwrap();
    log.append(mv(0.2500001, 2.0, 1.0)).unwrap();
    let err = log.append(mv(0.25, 3.0, 1.0)).unwrap_err();
    assert!(
        matches!(err, LogError::TimeWentBack { index: 3, .. }),
        "{err:?}"
    );
    for bad in [f64::NAN, f64::INFINITY] {
        assert_eq!(
            log.append(mv(bad, 3.0, 1.0)).unwrap_err(),
            LogError::NonFinite {
                index: 3,
                field: "time"
            }
        );
    }
    let mut fresh = MdlLog::new();
    let err = fresh.append(mv(-0.5, 0.0, 1.0)).unwrap_err();
    assert_eq!(
        err,
        LogError::NegativeTime {
            index: 0,
            got: -0.5
        }
    );
    assert!(err.to_string().contains("-0.5"), "{err}");
    assert!(fresh.is_empty());
    assert_eq!(log.len(), 3);
}

#[test]
fn nan_pose_is_a_typed_error_naming_the_field() {
    let mut log = MdlLog::new();
    let mut m = mv(1.0, 0.0, 1.0);
    m.position.rotation = Some(f64::NAN);
    let err = log.append(m).unwrap_err();
    assert_eq!(
        err,
        LogError::NonFinite {
            index: 0,
            field: "position.rotation"
        }
    );
    let mut m = mv(1.0, 0.0, 1.0);
    m.action_reaction = Some(ActionReaction::Move {
        commanded: 1.0,
        reported: Some(f64::INFINITY),
    });
    assert!(log
        .append(m)
        .unwrap_err()
        .to_string()
        .contains("move.reported"));
    // CF_T is seconds now, and a NaN of them is refused like a NaN pose.
    let mut m = mv(1.0, 0.0, 1.0);
    m.corfac.time = Some(f64::NAN);
    assert_eq!(
        log.append(m).unwrap_err(),
        LogError::NonFinite {
            index: 0,
            field: "corfac.time"
        }
    );
    assert!(log.is_empty());
}

#[test]
fn zero_size_map_is_a_typed_error() {
    let err = GridSpec::new(0, 10, 1.0, 0.0, 0.0).unwrap_err();
    assert_eq!(
        err,
        GridError::ZeroSize {
            width: 0,
            height: 10
        }
    );
    assert!(err.to_string().contains("0 x 10"), "{err}");
    assert!(GridSpec::new(10, 10, f64::NAN, 0.0, 0.0).is_err());
}

#[test]
fn fix_outside_the_block_is_refused() {
    let mut log = MdlLog::from_statements((0..6).map(|t| mv(t as f64, t as f64, 1.0))).unwrap();
    let fixed = FixedPose {
        x: 3.5,
        y: 0.0,
        rotation: None,
    };
    log.apply_fix(3, fixed, &TdtKind::LINEAR).unwrap();
    let err = log.apply_fix(2, fixed, &TdtKind::LINEAR).unwrap_err();
    assert!(matches!(err, LogError::FixOutsideBlock { at: 2, .. }));
    assert!(log.apply_fix(6, fixed, &TdtKind::LINEAR).is_err());
}

#[test]
fn next_block_starts_from_the_fix_correction() {
    // 11 moves along x; fixes at statement 4 (+1 in x) and statement 10 (+3 in x overall).
    let mut log = MdlLog::from_statements((0..11).map(|t| mv(t as f64, t as f64, 1.0))).unwrap();
    let e = TdtKind::LINEAR;
    let first = log
        .apply_fix(
            4,
            FixedPose {
                x: 5.0,
                y: 0.0,
                rotation: None,
            },
            &e,
        )
        .unwrap();
    assert_eq!(first.delta.dx, 1.0);
    // Statements after the fix inherit its correction until the next fix.
    assert_eq!(log.effective_pose_correction(7).dx, 1.0);
    assert_eq!(log.statements()[7].corfac.pose, None);
    let second = log
        .apply_fix(
            10,
            FixedPose {
                x: 13.0,
                y: 0.0,
                rotation: None,
            },
            &e,
        )
        .unwrap();
    // Δ is measured against the corrected pose (10 + 1), not the raw one.
    assert_eq!(second.delta.dx, 2.0);
    assert_eq!(second.total.dx, 3.0);
    assert_eq!(second.block_start, 4);
    // The second block ramps from 1 at statement 4 to 3 at statement 10: 1 + 2·k/6.
    for k in 0..=6 {
        let c = log.statements()[4 + k].corfac.pose.unwrap();
        assert!(
            (c.dx - (1.0 + 2.0 * k as f64 / 6.0)).abs() < 1e-12,
            "{k}: {c:?}"
        );
    }
    // And the first block is untouched by the second fix: 0.25 per statement.
    assert_eq!(log.statements()[2].corfac.pose.unwrap().dx, 0.5);
}

#[test]
fn corrected_iterator_agrees_with_effective_correction() {
    let mut log = MdlLog::from_statements((0..20).map(|t| mv(t as f64, t as f64, 1.0))).unwrap();
    log.apply_fix(
        6,
        FixedPose {
            x: 8.0,
            y: 1.0,
            rotation: None,
        },
        &TdtKind::Stepped,
    )
    .unwrap();
    log.apply_fix(
        13,
        FixedPose {
            x: 12.0,
            y: -1.0,
            rotation: None,
        },
        &TdtKind::ScaledStepped,
    )
    .unwrap();
    for start in [0, 3, 6, 7, 13, 15] {
        let got: Vec<PoseCorrection> = log.corrected(start..20).map(|(_, c)| c).collect();
        let want: Vec<PoseCorrection> = (start..20)
            .map(|i| log.effective_pose_correction(i))
            .collect();
        assert_eq!(got, want, "from {start}");
    }
}

#[test]
fn reapply_with_another_engine_equals_using_it_from_the_start() {
    let statements: Vec<Mds> = (0..30)
        .map(|t| mv(t as f64, (t * t) as f64 * 0.1, 1.0 + t as f64))
        .collect();
    let fixes = [
        (
            7,
            FixedPose {
                x: 6.0,
                y: 0.5,
                rotation: Some(0.1),
            },
        ),
        (
            19,
            FixedPose {
                x: 35.0,
                y: -0.5,
                rotation: Some(-0.05),
            },
        ),
        (
            29,
            FixedPose {
                x: 80.0,
                y: 2.0,
                rotation: None,
            },
        ),
    ];
    let run = |e: &TdtKind| {
        let mut log = MdlLog::from_statements(statements.clone()).unwrap();
        for (at, f) in fixes {
            log.apply_fix(at, f, e).unwrap();
        }
        log
    };
    let mut log = run(&TdtKind::LINEAR);
    let scaled = run(&TdtKind::ScaledStepped);
    assert_ne!(log, scaled);
    log.reapply(&TdtKind::ScaledStepped).unwrap();
    assert_eq!(log, scaled);
    // Reproducible: doing it again changes nothing.
    log.reapply(&TdtKind::ScaledStepped).unwrap();
    assert_eq!(log, scaled);
    log.clear_corrections();
    assert!(log.statements().iter().all(|m| m.corfac.is_empty()));
    assert_eq!(log.effective_pose_correction(25), PoseCorrection::ZERO);
}
