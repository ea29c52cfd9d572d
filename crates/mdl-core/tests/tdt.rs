//! The TDT engines against the dissertation's worked numbers (Table 8 / Eq. 33, Fig. 22, Fig. 23)
//! and against their contract.

use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::tdt::{check_fractions, RampUnit, Tdt, TdtKind, Weighting};
use mdl_core::{ActionReaction, EnvRegister, LabelId, Mds, PoseCorrection, Position, Time};
use proptest::prelude::*;

fn scan(t: u64, x: f64, y: f64) -> Mds {
    Mds::new(
        Time(t as f64),
        Position::pose(x, y, 0.0),
        ActionReaction::SonarRing {
            ranges: vec![Some(3.0); 8],
        },
    )
}

fn mv(t: u64, x: f64, y: f64, d: f64) -> Mds {
    Mds::new(
        Time(t as f64),
        Position::pose(x, y, 0.0),
        ActionReaction::Move {
            commanded: d,
            reported: Some(d),
        },
    )
}

fn rot(t: u64, x: f64, y: f64) -> Mds {
    Mds::new(
        Time(t as f64),
        Position::pose(x, y, 0.0),
        ActionReaction::Rotate {
            commanded: 1.5,
            reported: Some(1.5),
        },
    )
}

/// The journey of Table 8: six positions P1..P6, statements as the table lists them, and for each
/// statement the position number i it was recorded at.
fn table8() -> (Vec<Mds>, Vec<u32>) {
    let p = [
        (0.0, 0.0),
        (0.0, -10.0),
        (10.0, -10.0),
        (10.0, 0.0),
        (5.0, 5.0),
        (0.0, 1.0),
    ];
    let mut t = 0;
    let mut next = || {
        t += 1;
        t
    };
    let mut s = Vec::new();
    let mut at = Vec::new();
    let mut push = |m: Mds, i: u32| {
        s.push(m);
        at.push(i);
    };
    push(scan(next(), p[0].0, p[0].1), 1);
    push(mv(next(), p[0].0, p[0].1, 10.0), 1);
    push(scan(next(), p[1].0, p[1].1), 2);
    push(mv(next(), p[1].0, p[1].1, 10.0), 2);
    for (k, &(x, y)) in p.iter().enumerate().take(5).skip(2) {
        let i = k as u32 + 1;
        push(rot(next(), x, y), i);
        push(scan(next(), x, y), i);
        push(mv(next(), x, y, 7.0), i);
    }
    push(rot(next(), p[5].0, p[5].1), 6);
    push(scan(next(), p[5].0, p[5].1), 6);
    (s, at)
}

#[test]
fn table8_eq33_linear_over_positions_and_stepped() {
    let (statements, position_number) = table8();
    let (dx, dy) = (-2.5, 1.25);
    for engine in [
        TdtKind::Linear {
            unit: RampUnit::Positions,
        },
        TdtKind::Stepped,
    ] {
        let mut log = MdlLog::from_statements(statements.clone()).unwrap();
        let last = log.len() - 1;
        // The fix says the robot was Δ away from where it believed at the last statement.
        let fixed = FixedPose {
            x: 0.0 + dx,
            y: 1.0 + dy,
            rotation: None,
        };
        log.apply_fix(last, fixed, &engine).unwrap();
        for (k, &i) in position_number.iter().enumerate() {
            let c = log.statements()[k].corfac.pose.unwrap();
            let f = (i - 1) as f64 / 5.0; // Eq. 33: (i − 1)Δ/5
            assert!(
                (c.dx - f * dx).abs() < 1e-12 && (c.dy - f * dy).abs() < 1e-12,
                "{}: statement {k} at P{i} got {c:?}, expected {f}·Δ",
                engine.name()
            );
        }
    }
}

fn fractions(engine: &TdtKind, block: &[Mds]) -> Vec<f64> {
    let mut out = Vec::new();
    engine.fractions(block, &mut out).unwrap();
    check_fractions(block.len(), &out).unwrap();
    out
}

#[test]
fn fig22_staircase_steps_only_after_moves() {
    // start, scan, move, scan, scan, move, move, scan, move, fix: NM = 4.
    let block = vec![
        scan(0, 0.0, 0.0),
        scan(1, 0.0, 0.0),
        mv(2, 0.0, 0.0, 3.0),
        scan(3, 3.0, 0.0),
        scan(4, 3.0, 0.0),
        mv(5, 3.0, 0.0, 3.0),
        mv(6, 6.0, 0.0, 3.0),
        scan(7, 9.0, 0.0),
        mv(8, 9.0, 0.0, 3.0),
        scan(9, 12.0, 0.0),
    ];
    // S counts the moves before each statement (Eq. 28): Δ·S/NM.
    let s = [0, 0, 0, 1, 1, 1, 2, 3, 3, 4];
    let f = fractions(&TdtKind::Stepped, &block);
    for (k, &sk) in s.iter().enumerate() {
        assert_eq!(f[k], sk as f64 / 4.0, "statement {k}");
    }
}

#[test]
fn fig23_distance_scaled_staircase_is_cumulative() {
    // Moves of 1, 1, 4 and 2 with a scan after each: 1/8, 2/8, 6/8, 8/8.
    let mut block = vec![scan(0, 0.0, 0.0)];
    let mut x = 0.0;
    for (t, d) in [1.0, 1.0, 4.0, 2.0].into_iter().enumerate() {
        block.push(mv(2 * t as u64 + 1, x, 0.0, d));
        x += d;
        block.push(scan(2 * t as u64 + 2, x, 0.0));
    }
    let f = fractions(&TdtKind::ScaledStepped, &block);
    let after_moves: Vec<f64> = (0..4).map(|k| f[2 * k + 2]).collect();
    assert_eq!(
        after_moves,
        vec![1.0 / 8.0, 2.0 / 8.0, 6.0 / 8.0, 8.0 / 8.0]
    );
    // Before any move nothing is corrected; a move statement still has its start's share.
    assert_eq!((f[0], f[1]), (0.0, 0.0));
    assert_eq!(f[5], 2.0 / 8.0);
}

#[test]
fn linear_ramp_over_statements() {
    let block: Vec<Mds> = (0..5).map(|t| scan(t, t as f64, 0.0)).collect();
    assert_eq!(
        fractions(&TdtKind::LINEAR, &block),
        vec![0.0, 0.25, 0.5, 0.75, 1.0]
    );
}

#[test]
fn terrain_weights_put_the_blame_on_slippery_ground() {
    // Two equal moves, the second on ground weighted 3: it takes 3/4 of the correction.
    let mut block = vec![scan(0, 0.0, 0.0), mv(1, 0.0, 0.0, 5.0)];
    let mut slippery = mv(2, 5.0, 0.0, 5.0);
    slippery.brush.label = Some(LabelId(2));
    block.push(slippery);
    block.push(scan(3, 10.0, 0.0));
    let engine = TdtKind::Weighted(Weighting::TerrainLabel {
        weights: vec![(LabelId(2), 3.0)],
        default: 1.0,
    });
    assert_eq!(fractions(&engine, &block), vec![0.0, 0.0, 0.25, 1.0]);
}

#[test]
fn the_traction_engine_weighs_each_move_by_the_traction_its_robot_sensed() {
    // Moves of 2, 2 and 4; the second sensed traction 3 (slippery), the others none (1): weights
    // 2, 6 and 4 of 12. Scaled-stepped would give 2, 2 and 4 of 8.
    let sensed = |mut m: Mds, t: f64| {
        m.brush.environment.push(EnvRegister {
            name: TdtKind::TRACTION_REGISTER.into(),
            value: t,
        });
        m
    };
    let block = vec![
        scan(0, 0.0, 0.0),
        mv(1, 0.0, 0.0, 2.0),
        scan(2, 2.0, 0.0),
        sensed(mv(3, 2.0, 0.0, 2.0), 3.0),
        scan(4, 4.0, 0.0),
        sensed(mv(5, 4.0, 0.0, 4.0), 1.0),
        scan(6, 8.0, 0.0),
    ];
    let engine = TdtKind::from_name("traction").unwrap();
    assert_eq!(engine.name(), "traction");
    assert_eq!(
        fractions(&engine, &block),
        vec![
            0.0,
            0.0,
            2.0 / 12.0,
            2.0 / 12.0,
            8.0 / 12.0,
            8.0 / 12.0,
            1.0
        ]
    );
    // Without a traction reading anywhere it is scaled-stepped.
    let plain: Vec<Mds> = block
        .iter()
        .cloned()
        .map(|mut m| {
            m.brush.environment.clear();
            m
        })
        .collect();
    assert_eq!(
        fractions(&engine, &plain),
        fractions(&TdtKind::ScaledStepped, &plain)
    );
}

#[test]
fn no_motion_in_block_gives_full_correction_after_start() {
    let block: Vec<Mds> = (0..4).map(|t| scan(t, 1.0, 1.0)).collect();
    for e in [TdtKind::Stepped, TdtKind::ScaledStepped] {
        assert_eq!(
            fractions(&e, &block),
            vec![0.0, 1.0, 1.0, 1.0],
            "{}",
            e.name()
        );
    }
}

#[test]
fn bad_engine_parameters_are_typed_errors() {
    let e = TdtKind::Weighted(Weighting::TerrainLabel {
        weights: vec![(LabelId(1), f64::NAN)],
        default: 1.0,
    });
    let msg = e.validate().unwrap_err().to_string();
    assert!(msg.contains("label 1") && msg.contains("NaN"), "{msg}");
    let e = TdtKind::Weighted(Weighting::Curve {
        points: vec![(0.0, 0.0), (0.5, 0.7), (0.6, 0.6), (1.0, 1.0)],
    });
    assert!(e.validate().is_err());
    let msg = TdtKind::from_name("cubic").unwrap_err().to_string();
    assert!(
        msg.contains("cubic") && msg.contains("scaled-stepped"),
        "{msg}"
    );
}

fn arb_statement() -> impl Strategy<Value = (u8, f64, f64, f64)> {
    (0u8..4, -50.0..50.0f64, -50.0..50.0f64, 0.0..10.0f64)
}

fn build(items: &[(u8, f64, f64, f64)]) -> Vec<Mds> {
    items
        .iter()
        .enumerate()
        .map(|(t, &(k, x, y, d))| {
            let t = t as u64;
            let mut m = match k {
                0 => scan(t, x, y),
                1 => mv(t, x, y, d),
                2 => rot(t, x, y),
                _ => mv(t, x, y, 0.0),
            };
            m.brush.label = Some(LabelId(k));
            m
        })
        .collect()
}

fn all_engines() -> Vec<TdtKind> {
    let mut v: Vec<TdtKind> = TdtKind::NAMES
        .iter()
        .map(|n| TdtKind::from_name(n).unwrap())
        // The engines that fit poses have no fractions (tests/pose_fit.rs).
        .filter(|e| e.pose_engine().is_none())
        .collect();
    v.push(TdtKind::Weighted(Weighting::TerrainLabel {
        weights: vec![(LabelId(1), 2.5)],
        default: 0.5,
    }));
    v.push(TdtKind::Weighted(Weighting::Curve {
        points: vec![(0.0, 0.0), (0.3, 0.6), (1.0, 1.0)],
    }));
    v
}

proptest! {
    /// Every engine: 0 at the block start, exactly 1 at the fix, non-decreasing in between.
    #[test]
    fn every_engine_keeps_its_contract(items in prop::collection::vec(arb_statement(), 1..40)) {
        let block = build(&items);
        for e in all_engines() {
            let mut out = Vec::new();
            e.fractions(&block, &mut out).unwrap();
            prop_assert!(check_fractions(block.len(), &out).is_ok(), "{}: {:?}", e.name(), out);
            if block.len() > 1 {
                prop_assert_eq!(out[0], 0.0);
            }
            prop_assert_eq!(*out.last().unwrap(), 1.0);
            prop_assert!(out.windows(2).all(|w| w[0] <= w[1]));
        }
    }

    /// Applied to a log, the block start keeps its correction, the fix statement lands exactly on
    /// the fix, and the correction grows monotonically towards Δ along a monotone path.
    #[test]
    fn applied_fix_lands_on_the_fix(
        items in prop::collection::vec(arb_statement(), 2..30),
        fx in -20.0..20.0f64, fy in -20.0..20.0f64,
    ) {
        for e in all_engines() {
            let mut log = MdlLog::from_statements(build(&items)).unwrap();
            let at = log.len() - 1;
            let loc = log.statements()[at].position.location.unwrap();
            let fixed = FixedPose { x: loc.x + fx, y: loc.y + fy, rotation: None };
            let applied = log.apply_fix(at, fixed, &e).unwrap();
            prop_assert_eq!(applied.delta, PoseCorrection { dx: fixed.x - loc.x, dy: fixed.y - loc.y, dtheta: 0.0 });
            let c0 = log.statements()[0].corfac.pose.unwrap();
            prop_assert_eq!(c0, PoseCorrection::ZERO);
            let cl = log.statements()[at].corfac.pose.unwrap();
            prop_assert!((loc.x + cl.dx - fixed.x).abs() < 1e-9 && (loc.y + cl.dy - fixed.y).abs() < 1e-9);
            let mags: Vec<f64> = log.statements().iter().map(|m| {
                let c = m.corfac.pose.unwrap();
                c.dx * fx + c.dy * fy
            }).collect();
            prop_assert!(mags.windows(2).all(|w| w[0] <= w[1] + 1e-9), "{}", e.name());
            prop_assert_eq!(log.block_start(), at);
        }
    }
}
