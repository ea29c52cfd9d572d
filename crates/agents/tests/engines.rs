//! The correction engines side by side (docs/results.md, "Correction engines beyond the TDTs"):
//! the paired claims of the sweep, checked on seeds the sweep does not use (it runs 0–29).

use mdl_agents::stats::mean_ci;
use mdl_agents::{run, MissionResult, Scenario};
use mdl_sim::world::PaperShape;

/// Mean corrected position error and mean coverage gain over the robots.
fn scores(r: &MissionResult) -> (f64, f64) {
    let n = r.robots.len() as f64;
    let err = r
        .robots
        .iter()
        .map(|x| x.position_error_corrected.unwrap())
        .sum::<f64>()
        / n;
    let gain = r.robots.iter().map(|x| x.coverage_gain()).sum::<f64>() / n;
    (err, gain)
}

/// Each engine's (position error, coverage gain) per seed, the same raw record re-corrected.
fn paired(scenario: impl Fn(u64) -> Scenario, seeds: std::ops::Range<u64>) -> Vec<[(f64, f64); 4]> {
    seeds
        .map(|seed| {
            let s = scenario(seed);
            let mut r = run(&s).unwrap();
            let mut out = [(0.0, 0.0); 4];
            for (k, name) in ["scaled-stepped", "heading", "smoothing"]
                .iter()
                .enumerate()
            {
                r.recorrect_as(&s, name).unwrap();
                out[k] = scores(&r);
            }
            r.correct_to_truth().unwrap();
            out[3] = scores(&r);
            out
        })
        .collect()
}

/// Mean ± CI of `f` over the seeds.
fn stat(rows: &[[(f64, f64); 4]], f: impl Fn(&[(f64, f64); 4]) -> f64) -> (f64, f64) {
    mean_ci(&rows.iter().map(f).collect::<Vec<_>>())
}

#[test]
fn experiment_one_smoothing_is_far_nearer_and_scores_cov_like_the_true_poses() {
    let rows = paired(
        |seed| Scenario::paper_experiment_one(PaperShape::Potato, 2.0, 0.25, "linear", seed),
        300..330,
    );
    let base = stat(&rows, |r| r[0].0).0;
    // The sweep: −91.6 ± 2.5 % (smoothing), −71.0 ± 2.3 % (heading); the goal is −30 %.
    let (smooth, ci) = stat(&rows, |r| r[2].0 - r[0].0);
    assert!(smooth + ci < -0.8 * base, "{smooth} ± {ci} of {base}");
    let (heading, ci) = stat(&rows, |r| r[1].0 - r[0].0);
    assert!(heading + ci < -0.5 * base, "{heading} ± {ci} of {base}");
    assert!(
        heading > smooth,
        "heading sits between: {heading} vs {smooth}"
    );
    // Where the robot truly was scores a smaller Cov gain than scaled-stepped (the sweep: −436 ±
    // 19 cells on the potato), and smoothing is within 100 cells of it.
    let (truth, ci) = stat(&rows, |r| r[3].1 - r[0].1);
    assert!(
        truth + ci < 0.0,
        "true poses − scaled-stepped gain {truth} ± {ci}"
    );
    let (near, ci) = stat(&rows, |r| r[2].1 - r[3].1);
    assert!(
        near.abs() - ci < 100.0,
        "smoothing − true poses gain {near} ± {ci}"
    );
}

#[test]
fn experiment_two_smoothing_is_nearer_than_heading_nearer_than_scaled_stepped() {
    let rows = paired(
        |seed| Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", seed),
        300..320,
    );
    let base = stat(&rows, |r| r[0].0).0;
    // The sweep: −21.1 ± 2.9 % and −11.8 ± 2.0 % (statements after a robot's last fix, 45 % of
    // them, no engine reaches); the coverage gain level with scaled-stepped's.
    let (smooth, ci) = stat(&rows, |r| r[2].0 - r[0].0);
    assert!(smooth + ci < -0.08 * base, "{smooth} ± {ci} of {base}");
    let (heading, ci) = stat(&rows, |r| r[1].0 - r[0].0);
    assert!(heading + ci < 0.0, "{heading} ± {ci}");
    assert!(
        heading > smooth,
        "heading sits between: {heading} vs {smooth}"
    );
    let (gain, ci) = stat(&rows, |r| r[2].1 - r[0].1);
    assert!(
        gain + ci > 0.0,
        "smoothing − scaled-stepped gain {gain} ± {ci}"
    );
}

#[test]
fn smoothing_stays_sane_on_long_missions_in_a_larger_world() {
    // Long chains with poses a waypoint's range pins in one direction only: an undamped
    // Gauss–Newton step once sent a pose 10⁶ units away on one of these seeds (keeping the
    // waypoints aboard makes fixes rarer and chains longer).
    let mut s = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/large-world.toml"
    ))
    .unwrap();
    s.program.space_fill.deploy_while_filling = false;
    for seed in 0..30 {
        s.seed = seed;
        let mut r = run(&s).unwrap();
        r.recorrect_as(&s, "scaled-stepped").unwrap();
        let scaled = scores(&r).0;
        r.recorrect_as(&s, "smoothing").unwrap();
        let smooth = scores(&r).0;
        assert!(
            smooth < scaled,
            "seed {seed}: smoothing {smooth}, scaled-stepped {scaled}"
        );
    }
}
