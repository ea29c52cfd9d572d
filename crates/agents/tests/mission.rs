//! Missions end to end: determinism, the trace completing on every shape, the map it makes, and
//! correction helping where the dissertation says it should (statistics over fixed seed ranges).

use mdl_agents::stats::mean_se;
use mdl_agents::{run, EndReason, Scenario};
use mdl_core::math;
use mdl_core::paint::PaintMode;
use mdl_core::tdt::TdtKind;
use mdl_sim::world::PaperShape;

/// The full error set of the dissertation: position/rotation 2/2, movement 0.25.
fn full(shape: PaperShape, seed: u64) -> Scenario {
    Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", seed)
}

#[test]
fn same_scenario_and_seed_give_bit_identical_logs_and_maps() {
    let a = run(&full(PaperShape::Potato, 11)).unwrap();
    let b = run(&full(PaperShape::Potato, 11)).unwrap();
    let json = |r: &mdl_agents::MissionResult| serde_json::to_string(r).unwrap();
    assert_eq!(json(&a), json(&b));
    // Missions on other threads, several at once, give the same bits too.
    let threaded: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = (10..14)
            .map(|seed| s.spawn(move || json(&run(&full(PaperShape::Potato, seed)).unwrap())))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(threaded[1], json(&a));
    // And the seed matters.
    assert_ne!(threaded[0], threaded[1]);
}

#[test]
fn trace_completes_on_every_shape_for_20_seeds_under_the_full_error_set() {
    for shape in PaperShape::ALL {
        for seed in 0..20 {
            let r = run(&full(shape, seed)).unwrap();
            assert_eq!(r.end, EndReason::Completed, "{shape:?} seed {seed}");
            let robot = &r.robots[0];
            // It went round: fixes at the start, on the way and back at the origin.
            assert!(
                robot.counters.fixes >= 2,
                "{shape:?} seed {seed}: {:?}",
                robot.counters
            );
            // And came back near where it started (the origin waypoint is at (50, 15)).
            let p = robot.true_pose;
            assert!(
                math::hypot(p.x - 50.0, p.y - 15.0) < 15.0,
                "{shape:?} seed {seed}: ended at {p:?}"
            );
        }
    }
}

#[test]
fn without_error_the_raw_map_matches_the_truth_within_tolerance() {
    // Tolerance: sonar arcs are 30° wide, so some arc cells always fall in free space beside the
    // surface; at least 85 % of known cells are right, and mapped obstacle cells lie on average
    // within 3 units (3 cells) of the true obstacle.
    for shape in PaperShape::ALL {
        let r = run(&Scenario::paper_experiment_one(
            shape, 0.0, 0.0, "linear", 0,
        ))
        .unwrap();
        assert_eq!(r.end, EndReason::Completed);
        let m = &r.robots[0].metrics_raw;
        // Dead reckoning is exact, so every statement lies on the true path: this also checks
        // that the runner pairs each statement with the true pose it was taken at.
        assert_eq!(r.robots[0].position_error_raw, Some(0.0), "{shape:?}");
        assert!(m.known_accuracy.unwrap() >= 0.85, "{shape:?}: {m:?}");
        assert!(m.mean_obstacle_distance.unwrap() <= 3.0, "{shape:?}: {m:?}");
        // It mapped the object's surroundings, not just a corner.
        assert!(m.known_cells > 5000, "{shape:?}: {m:?}");
    }
}

const SEEDS: std::ops::Range<u64> = 100..130; // 30 seeds, a fixed range

#[test]
fn correction_improves_maps_under_the_full_error_set_and_scaled_stepped_keeps_up() {
    for shape in PaperShape::ALL {
        let (mut linear, mut scaled) = (Vec::new(), Vec::new());
        for seed in SEEDS {
            let mut r = run(&full(shape, seed)).unwrap();
            linear.push(r.robots[0].coverage_gain());
            // The same raw record, re-corrected with the other engine.
            r.recorrect(&TdtKind::ScaledStepped).unwrap();
            scaled.push(r.robots[0].coverage_gain());
        }
        let (m, se, _) = mean_se(&linear);
        // Positive with a margin of three standard errors.
        assert!(
            m - 3.0 * se > 0.0,
            "{shape:?}: linear gain {m:.1} ± {se:.1}"
        );
        let (ms, ses, _) = mean_se(&scaled);
        assert!(
            ms - 3.0 * ses > 0.0,
            "{shape:?}: scaled gain {ms:.1} ± {ses:.1}"
        );
        // The dissertation finds scaled-stepped ahead of linear (Table 13). On Cov the two agree
        // to within 3 % of the gain on every shape (on the rectangle linear is slightly ahead);
        // the ordering shows on the position error instead (the next test; see docs/results.md).
        assert!(ms >= 0.97 * m, "{shape:?}: scaled {ms:.1} vs linear {m:.1}");
    }
}

/// Mean over the robots of the statements' position error against their true path.
fn position_error(r: &mdl_agents::MissionResult, mode: PaintMode) -> f64 {
    r.mean_position_error(mode)
        .expect("every robot recorded statements")
}

#[test]
fn scaled_stepped_and_stepped_put_statements_nearer_the_true_path_than_linear() {
    // Table 13's ordering, on the error the TDTs correct: each statement's location against where
    // the robot really was. Paired by seed (the same raw record re-corrected), over 60 seeds per
    // shape; each engine's mean improvement over linear must exceed three standard errors. (On Cov
    // the engines tie within 3 %, see above: a wall moved by a fraction of a cell changes no cell.)
    for shape in PaperShape::ALL {
        let (mut stepped, mut scaled, mut corrected) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 100..160 {
            let mut r = run(&full(shape, seed)).unwrap();
            let linear = position_error(&r, PaintMode::Corrected);
            corrected.push(position_error(&r, PaintMode::Raw) - linear);
            r.recorrect(&TdtKind::Stepped).unwrap();
            stepped.push(linear - position_error(&r, PaintMode::Corrected));
            r.recorrect(&TdtKind::ScaledStepped).unwrap();
            scaled.push(linear - position_error(&r, PaintMode::Corrected));
        }
        // Correcting at all takes more than 4 units off the mean position error (of 10–13 raw).
        let (c, cse, _) = mean_se(&corrected);
        assert!(
            c - 3.0 * cse > 4.0,
            "{shape:?}: raw − linear {c:.2} ± {cse:.2}"
        );
        for (name, v) in [("stepped", &stepped), ("scaled-stepped", &scaled)] {
            let (m, se, _) = mean_se(v);
            assert!(
                m - 3.0 * se > 0.0,
                "{shape:?}: linear − {name} {m:.4} ± {se:.4}"
            );
        }
    }
}

#[test]
fn bad_scenarios_name_the_key() {
    let mut s = full(PaperShape::Rectangle, 0);
    s.tdt = "cubic".into();
    let e = run(&s).unwrap_err().to_string();
    assert!(e.contains("tdt") && e.contains("cubic"), "{e}");
    let mut s = full(PaperShape::Rectangle, 0);
    s.waypoints.origin = Some([150.0, 10.0]);
    assert!(run(&s)
        .unwrap_err()
        .to_string()
        .contains("waypoints.origin"));
    let mut s = full(PaperShape::Rectangle, 0);
    s.robots[0].start.x = 50.0;
    s.robots[0].start.y = 50.0;
    assert!(run(&s).unwrap_err().to_string().contains("robots[0]"));
}

#[test]
fn without_waypoints_the_trace_closes_its_loop_and_uses_the_geometric_fix() {
    for shape in [PaperShape::Rectangle, PaperShape::Ellipse] {
        let mut s = Scenario::paper_experiment_one(shape, 0.0, 0.05, "linear", 4);
        s.waypoints.origin = None;
        s.waypoints.placed.clear();
        let r = run(&s).unwrap();
        assert_eq!(r.end, EndReason::Completed, "{shape:?}");
        let robot = &r.robots[0];
        // The only fix is §4.9's return-to-start reasoning; it corrects along the approach axis
        // (north), never across it.
        let fixes = robot.log.applied_fixes();
        assert_eq!(fixes.len(), 1, "{shape:?}: {fixes:?}");
        assert!(fixes[0].delta.dx.abs() < 1e-9, "{fixes:?}");
        assert!(fixes[0].delta.dy.abs() > 0.0);
    }
}
