//! Experiment two (§5.2.2, Tables 12–13): teams space-filling the three-object world. Statistics
//! over a fixed range of 30 seeds; faults.

use mdl_agents::scenario::Fault;
use mdl_agents::stats::mean_se;
use mdl_agents::{run, EndReason, MissionResult, Scenario};
use mdl_core::paint::PaintMode;
use mdl_core::tdt::TdtKind;

const SEEDS: std::ops::Range<u64> = 200..230;

/// Mean coverage gain over the robots' local maps.
fn gain(r: &MissionResult) -> f64 {
    r.robots.iter().map(|x| x.coverage_gain()).sum::<f64>() / r.robots.len() as f64
}

#[test]
fn correction_helps_more_with_more_error_and_scaled_stepped_keeps_up() {
    let mut by_set = Vec::new();
    for pos_rot in [0.0, 2.0] {
        let (mut linear, mut scaled) = (Vec::new(), Vec::new());
        for seed in SEEDS {
            let mut r = run(&Scenario::paper_experiment_two(
                2, pos_rot, 0.25, "linear", seed,
            ))
            .unwrap();
            assert_ne!(r.end, EndReason::TimeLimit, "seed {seed}");
            linear.push(gain(&r));
            r.recorrect(&TdtKind::ScaledStepped).unwrap();
            scaled.push(gain(&r));
        }
        let (m, se, _) = mean_se(&linear);
        assert!(
            m - 3.0 * se > 0.0,
            "pos/rot {pos_rot}: gain {m:.1} ± {se:.1}"
        );
        let (ms, _, _) = mean_se(&scaled);
        // As in experiment one, on Cov the two agree to within 3 % (Table 13 has scaled-stepped
        // clearly ahead); the ordering shows on the position error (the next test, docs/results.md).
        assert!(
            ms >= 0.97 * m,
            "pos/rot {pos_rot}: scaled {ms:.1} vs linear {m:.1}"
        );
        by_set.push((m, se));
    }
    // Table 12: the gain grows from the traction-only to the full error set.
    let ((t, tse), (f, fse)) = (by_set[0], by_set[1]);
    assert!(
        f - 3.0 * fse > t + 3.0 * tse,
        "traction {t:.1} ± {tse:.1}, full {f:.1} ± {fse:.1}"
    );
}

/// Mean over the robots of the corrected position error of their statements.
fn position_error(r: &MissionResult) -> f64 {
    r.mean_position_error(PaintMode::Corrected)
        .expect("the robots recorded statements")
}

#[test]
fn scaled_stepped_puts_statements_nearer_the_true_path_than_stepped_and_stepped_than_linear() {
    // Table 13's ordering, linear < stepped < scaled-stepped, on the error the TDTs correct (each
    // statement's location against the true path), paired by seed over 30 seeds under the full
    // error set; each step must exceed three standard errors. Moves here are of several lengths
    // (20-unit sweeps, 15-unit shifts, paths cut into legs of up to 20), which is what lets
    // scaled-stepped pull ahead of stepped.
    let (mut stepped, mut scaled) = (Vec::new(), Vec::new());
    for seed in SEEDS {
        let mut r = run(&Scenario::paper_experiment_two(
            2, 2.0, 0.25, "linear", seed,
        ))
        .unwrap();
        let linear = position_error(&r);
        r.recorrect(&TdtKind::Stepped).unwrap();
        let s = position_error(&r);
        r.recorrect(&TdtKind::ScaledStepped).unwrap();
        stepped.push(linear - s);
        scaled.push(s - position_error(&r));
    }
    for (what, v) in [
        ("linear − stepped", &stepped),
        ("stepped − scaled", &scaled),
    ] {
        let (m, se, _) = mean_se(v);
        assert!(m - 3.0 * se > 0.0, "{what}: {m:.4} ± {se:.4}");
    }
}

#[test]
fn three_robots_complete_and_share_one_global_map() {
    let r = run(&Scenario::paper_experiment_two(
        3,
        2.0,
        0.25,
        "scaled-stepped",
        7,
    ))
    .unwrap();
    assert_ne!(r.end, EndReason::TimeLimit);
    let g = &r.robots[0].global;
    assert!(r.robots.iter().all(|x| &x.global == g));
}

#[test]
fn survivors_complete_when_a_robot_dies_half_way() {
    for seed in SEEDS.take(10) {
        let healthy = run(&Scenario::paper_experiment_two(
            3, 2.0, 0.25, "linear", seed,
        ))
        .unwrap();
        let mut s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", seed);
        s.faults = vec![Fault::Kill {
            robot: 1,
            at: healthy.duration / 2.0,
        }];
        let r = run(&s).unwrap();
        assert!(
            matches!(r.end, EndReason::Completed | EndReason::CoverageReached),
            "seed {seed}: {:?}",
            r.end
        );
        assert!(!r.robots[1].true_pose.alive);
    }
}

#[test]
fn excluding_a_robot_with_gross_odometry_restores_the_global_map() {
    // Robot 1's odometry is grossly wrong (90 % traction loss, 10° rotation error range).
    let accuracy = |faulty: bool, exclude: bool, seed: u64| -> f64 {
        let mut s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", seed);
        if faulty {
            let mut e = s.errors.clone();
            e.movement_error = 0.9;
            e.rotation_error_deg = 10.0;
            s.robots[1].errors = Some(e);
        }
        if exclude {
            s.faults = vec![Fault::Exclude { robot: 1, at: 0.0 }];
        }
        let r = run(&s).unwrap();
        r.robots[0].metrics_global.known_accuracy.unwrap()
    };
    let seeds = 300..310;
    let mean = |f: &dyn Fn(u64) -> f64| seeds.clone().map(f).sum::<f64>() / 10.0;
    let clean = mean(&|s| accuracy(false, false, s));
    let excluded = mean(&|s| accuracy(true, true, s));
    // Margin: within 3 accuracy points of the fault-free team.
    assert!(
        excluded >= clean - 0.03,
        "clean {clean:.3}, excluded {excluded:.3}"
    );
    // The fault is real: the faulty robot's own map is far worse than a healthy one's.
    let own = |faulty: bool| {
        let mut s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", 300);
        if faulty {
            let mut e = s.errors.clone();
            e.movement_error = 0.9;
            e.rotation_error_deg = 10.0;
            s.robots[1].errors = Some(e);
        }
        run(&s).unwrap().robots[1]
            .metrics_raw
            .mean_obstacle_distance
            .unwrap()
    };
    assert!(own(true) > own(false), "{} vs {}", own(true), own(false));
}

#[test]
fn thirty_percent_message_loss_still_completes() {
    for seed in SEEDS.take(10) {
        let mut s = Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", seed);
        s.radio.loss = 0.3;
        let r = run(&s).unwrap();
        assert_ne!(r.end, EndReason::TimeLimit, "seed {seed}");
        assert!(r.radio.lost > 0);
    }
}

#[test]
fn experiment_two_ends_on_the_coverage_cut_off_or_its_own_completion_with_every_waypoint_placed() {
    use mdl_agents::scenario::Completion;
    let (mut coverage_ends, mut placed_all) = (0, 0);
    for seed in SEEDS.take(10) {
        let s = Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", seed);
        assert_eq!(s.completion, Completion::Coverage { fraction: 0.2 });
        let carried: Vec<u64> = s.robots.iter().map(|r| u64::from(r.waypoints)).collect();
        let r = run(&s).unwrap();
        assert!(
            matches!(r.end, EndReason::CoverageReached | EndReason::Completed),
            "seed {seed}: {:?}",
            r.end
        );
        coverage_ends += usize::from(r.end == EndReason::CoverageReached);
        let deployed: Vec<u64> = r.robots.iter().map(|x| x.counters.deployed).collect();
        placed_all += usize::from(deployed == carried);
    }
    // Measured 4 of 10 on the cut-off here (25 of seeds 0–29), the rest on the program's own
    // completion; every waypoint placed in all 10.
    assert!(
        coverage_ends >= 2,
        "{coverage_ends} of 10 ended on the cut-off"
    );
    assert_eq!(placed_all, 10, "every waypoint placed before the end");
}

#[test]
fn on_a_slippery_band_the_traction_tdt_puts_the_statements_nearer_than_scaled_stepped() {
    use mdl_agents::stats::mean_ci;
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/slippery-band.toml");
    let base = Scenario::from_file(&path).unwrap();
    let (mut nearer, mut sensed) = (Vec::new(), 0usize);
    for seed in 300..330 {
        let mut s = base.clone();
        s.seed = seed;
        let mut r = run(&s).unwrap();
        sensed += r
            .robots
            .iter()
            .flat_map(|x| x.log.statements())
            .filter(|m| m.brush.register(TdtKind::TRACTION_REGISTER).is_some())
            .count();
        r.recorrect(&TdtKind::ScaledStepped).unwrap();
        let scaled = r.mean_position_error(PaintMode::Corrected).unwrap();
        r.recorrect(&TdtKind::traction()).unwrap();
        let traction = r.mean_position_error(PaintMode::Corrected).unwrap();
        nearer.push(scaled - traction);
    }
    assert!(sensed > 1000, "{sensed} moves sensed");
    let (m, ci) = mean_ci(&nearer);
    println!("traction nearer than scaled-stepped by {m:.4} ± {ci:.4}");
    assert!(m - ci > 0.0, "{m:.4} ± {ci:.4}");
}
