//! A sweep run a range of jobs at a time — as the Python module's Ray backend runs it — gives the
//! rows of the whole sweep, and the rows survive JSON bit for bit.

use mdl_agents::sweep::{no_progress, JobRunner};
use mdl_agents::{
    run_grid, run_grid_jobs, run_sweep, run_sweep_jobs, sweep_job_count, EndReason, GridFile,
    GridRow, RunRow, Scenario, Score, SweepError,
};

const GRID: &str = r#"
base = "exp1-potato"
tdts = ["linear", "stepped"]
[[axis]]
key = "errors.movement_error"
values = [0.15, 0.25]
"#;

#[test]
fn paper_sweep_ranges_concatenate_to_the_whole_sweep() {
    let whole = run_sweep(1, 2, &no_progress, &[]).unwrap();
    // Experiment one: 4 shapes × 2 error sets × 5 movement errors; two: 2 teams × 2 × 5.
    assert_eq!(sweep_job_count(1), 60);
    // Each mission is scored under five engines and the true-poses reference.
    assert_eq!(whole.len(), 60 * 6);
    // 38..43 crosses from experiment one's cells (40) into experiment two's.
    let mut parts = Vec::new();
    for range in [0..38, 38..43, 43..60] {
        parts.extend(run_sweep_jobs(1, range, &JobRunner::on(1), &[]).unwrap());
    }
    assert_eq!(parts, whole);
}

#[test]
fn grid_ranges_concatenate_to_the_whole_grid_and_cut_cells_by_seed() {
    let grid = GridFile::parse(GRID, "grid.toml").unwrap();
    let base = Scenario::load("exp1-potato").unwrap();
    assert_eq!(grid.job_count(3), 2 * 3);
    let whole = run_grid(&grid, &base, 3, 2, &no_progress, &[]).unwrap();
    let mut parts = Vec::new();
    for range in [0..1, 1..4, 4..6] {
        parts.extend(run_grid_jobs(&grid, &base, 3, range, &JobRunner::on(2), &[]).unwrap());
    }
    assert_eq!(parts, whole);
    // Job k is point k / seeds at seed k % seeds, each under both TDTs in the grid's order.
    let order: Vec<(usize, u64, &str)> = parts
        .iter()
        .map(|r| (r.point, r.seed, r.tdt.as_str()))
        .collect();
    assert_eq!(
        order[6..10],
        [
            (1, 0, "linear"),
            (1, 0, "stepped"),
            (1, 1, "linear"),
            (1, 1, "stepped")
        ]
    );
}

#[test]
fn ranges_outside_the_sweep_are_refused_with_the_sweep_s_size() {
    let grid = GridFile::parse(GRID, "grid.toml").unwrap();
    let base = Scenario::load("exp1-potato").unwrap();
    // 3..2 is built from its ends: the reversed range is the input under test.
    let reversed = std::ops::Range { start: 3, end: 2 };
    for range in [0..0, reversed, 0..7, 6..7] {
        let e = run_grid_jobs(&grid, &base, 3, range.clone(), &JobRunner::on(1), &[]).unwrap_err();
        assert!(
            matches!(e, SweepError::JobRange { total: 6, .. }),
            "{range:?}: {e}"
        );
        assert_eq!(
            e.to_string(),
            format!(
                "jobs {}..{}: the sweep has jobs 0..6; a range must lie inside it and hold at least one",
                range.start, range.end
            )
        );
    }
    let e = run_sweep_jobs(1, 59..61, &JobRunner::on(1), &[]).unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::JobRange {
                start: 59,
                end: 61,
                total: 60
            }
        ),
        "{e}"
    );
}

/// A deterministic stream of finite doubles spread over every exponent (splitmix64 bits).
fn doubles(n: usize) -> Vec<f64> {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut out = Vec::new();
    while out.len() < n {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        let v = f64::from_bits(z ^ (z >> 31));
        if v.is_finite() {
            out.push(v);
        }
    }
    out
}

#[test]
fn rows_round_trip_through_json_to_the_same_bits() {
    let values = doubles(20_000);
    let rows: Vec<RunRow> = values
        .chunks(4)
        .enumerate()
        .map(|(k, v)| RunRow {
            experiment: 2,
            shape: "three-objects".into(),
            robots: 2,
            pos_rot_error: 2.0,
            movement_error: v[0],
            seed: k as u64,
            tdt: "linear".into(),
            score: Score {
                end: EndReason::TimeLimit,
                duration: v[1],
                cov_raw: v[2],
                cov_corrected: v[3],
                gain_abs: v[2] - v[3],
                gain_pct: 0.0,
                pos_err_raw: None,
                pos_err_corrected: Some(v[3].abs()),
            },
        })
        .collect();
    let back: Vec<RunRow> = serde_json::from_str(&serde_json::to_string(&rows).unwrap()).unwrap();
    for (a, b) in rows.iter().zip(&back) {
        let bits = |r: &RunRow| {
            [
                r.movement_error,
                r.score.duration,
                r.score.cov_raw,
                r.score.cov_corrected,
            ]
            .map(f64::to_bits)
        };
        assert_eq!(bits(a), bits(b), "{a:?}");
    }
    assert_eq!(back, rows);

    let grid = GridFile::parse(GRID, "grid.toml").unwrap();
    let base = Scenario::load("exp1-potato").unwrap();
    let rows = run_grid(&grid, &base, 2, 2, &no_progress, &[]).unwrap();
    let back: Vec<GridRow> = serde_json::from_str(&serde_json::to_string(&rows).unwrap()).unwrap();
    assert_eq!(back, rows);
}

#[test]
fn the_mission_hook_sees_every_job_once_and_its_error_fails_the_job() {
    use std::sync::Mutex;
    let grid = GridFile::parse(GRID, "grid.toml").unwrap();
    let base = Scenario::load("exp1-potato").unwrap();
    let seen = Mutex::new(Vec::new());
    let keep = |job: mdl_agents::Job, r: &mdl_agents::MissionResult| {
        seen.lock()
            .unwrap()
            .push((job.index, job.cell, job.seed, r.seed));
        Ok(())
    };
    run_grid_jobs(&grid, &base, 3, 1..5, &JobRunner::on(2).keeping(&keep), &[]).unwrap();
    let mut seen = seen.into_inner().unwrap();
    seen.sort();
    // (job, point, seed, the mission's own seed)
    assert_eq!(
        seen,
        [(1, 0, 1, 1), (2, 0, 2, 2), (3, 1, 0, 0), (4, 1, 1, 1)]
    );

    let refuse = |job: mdl_agents::Job, _: &mdl_agents::MissionResult| {
        if job.index == 4 {
            Err("disk full".to_string())
        } else {
            Ok(())
        }
    };
    let e = run_grid_jobs(
        &grid,
        &base,
        3,
        3..6,
        &JobRunner::on(1).keeping(&refuse),
        &[],
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "job 4 (cell 1, seed 1): disk full");
    let e = run_sweep_jobs(1, 3..5, &JobRunner::on(1).keeping(&refuse), &[]).unwrap_err();
    assert_eq!(e.to_string(), "job 4 (cell 4, seed 0): disk full");
}

#[test]
fn a_stopped_sweep_starts_no_job_and_ends_its_missions() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let grid = GridFile::parse(GRID, "grid.toml").unwrap();
    let base = Scenario::load("exp1-potato").unwrap();
    // Stopped from the start: nothing runs.
    let stopped = JobRunner::on(2).stopping(&|| true);
    let e = run_grid_jobs(&grid, &base, 3, 0..6, &stopped, &[]).unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::Scenario(mdl_agents::ScenarioError::Stopped { .. })
        ),
        "{e}"
    );
    // Stopped after a number of questions: the mission asked is cut short, later jobs never start.
    let asked = AtomicUsize::new(0);
    let later = || asked.fetch_add(1, Ordering::Relaxed) > 50;
    let seen = AtomicUsize::new(0);
    let keep = |_: mdl_agents::Job, _: &mdl_agents::MissionResult| {
        seen.fetch_add(1, Ordering::Relaxed);
        Ok(())
    };
    let runner = JobRunner::on(1).stopping(&later).keeping(&keep);
    let e = run_sweep_jobs(1, 0..60, &runner, &[]).unwrap_err();
    assert!(e.to_string().contains("stopped at"), "{e}");
    assert!(seen.load(Ordering::Relaxed) < 60);
}
