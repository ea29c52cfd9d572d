//! The summary of one mission as JSON: what `mdlsim run --json` prints and what the Python
//! module's `Result.metrics` holds, field for field (docs/cli.md lists them). The CLI adds how
//! long the run took on the wall clock, which only it measures.

use mdl_agents::sweep::Score;
use mdl_agents::{MissionResult, RobotResult};
use mdl_core::metrics::coverage_gain_pct;
use serde_json::{json, Value};

/// One robot's entry of [`mission_summary`]'s `robots`: its maps' metrics, its correction's
/// effect, its counters and where it ended, truly and in its belief.
pub fn robot_summary(index: usize, r: &RobotResult) -> Value {
    json!({
        "robot": index,
        "raw": r.metrics_raw,
        "corrected": r.metrics_corrected,
        "global": r.metrics_global,
        "coverage_gain": r.coverage_gain(),
        "position_error_raw": r.position_error_raw,
        "position_error_corrected": r.position_error_corrected,
        "counters": r.counters,
        "finished": r.finished,
        "true_pose": r.true_pose,
        "believed_pose": r.believed_pose,
        "statements": r.log.len(),
    })
}

/// The mission's summary: [`team_summary`] and every robot's [`robot_summary`] as `robots`.
pub fn mission_summary(scenario: &str, r: &MissionResult) -> Value {
    let mut summary = team_summary(scenario, r);
    summary["robots"] = r
        .robots
        .iter()
        .enumerate()
        .map(|(i, x)| robot_summary(i, x))
        .collect();
    summary
}

/// The mission's summary without its robots: the scenario's name, seed, TDT, what ended it, its
/// simulated duration in seconds, the radio's counters, and the team's mean coverage and
/// position error as a sweep row has them.
pub fn team_summary(scenario: &str, r: &MissionResult) -> Value {
    let score = Score::of(r);
    json!({
        "scenario": scenario,
        "seed": r.seed,
        "tdt": r.tdt,
        "end": r.end,
        "duration": r.duration,
        "radio": r.radio,
        "cov_raw": score.cov_raw,
        "cov_corrected": score.cov_corrected,
        "gain_abs": score.gain_abs,
        // Undefined (not 0, as in a sweep row) when the raw coverage is 0.
        "gain_pct": coverage_gain_pct(score.cov_raw, score.cov_corrected).ok(),
        "pos_err_raw": score.pos_err_raw,
        "pos_err_corrected": score.pos_err_corrected,
    })
}
