//! What the web page and its mission worker (the `mdlworker` bin, a Web Worker) say to each
//! other: the scenario to run, as JSON; the mission clock as it goes; and the finished run's
//! [`RunParts`], as JSON without their grids, which travel as bytes beside it
//! ([`PostedRun`]).
//!
//! It is separate from the browser glue (`web`) because none of it needs a browser: it is the
//! worker's whole job ([`run_posted`]) and the page's decoding of it, and native tests check that a
//! run that went through it is the run itself, bit for bit.

use std::cell::Cell;

use mdl_agents::{MissionHooks, Scenario};

use crate::mission::RunParts;

/// The script the page starts the worker with: trunk's loader shim for the `mdlworker` bin
/// (`data-loader-shim` in index.html), next to the page.
pub const WORKER_SCRIPT: &str = "mdlworker_loader.js";

/// How many progress messages a run posts at most, besides the first: one each time the mission
/// clock has moved on by this share of the time limit. The clock is what moves it, not wall time,
/// and the messages cannot change the mission.
const PROGRESS_STEPS: f64 = 200.0;

/// The message asking the worker to run `scenario`.
pub fn encode_request(scenario: &Scenario) -> Result<String, String> {
    serde_json::to_string(scenario).map_err(|e| format!("cannot send the scenario: {e}"))
}

/// The scenario of a request ([`encode_request`]).
pub fn decode_request(text: &str) -> Result<Scenario, String> {
    serde_json::from_str(text).map_err(|e| format!("the worker was sent no scenario: {e}"))
}

/// A finished run as the worker posts it: [`RunParts`] as JSON with every grid band taken out,
/// and the bands, as bytes, in the order [`PostedRun::new`] takes them (the truth, then each
/// robot's global map's occupancy and known bands). A browser hands the bands over without
/// copying them; parsing millions of numbers out of JSON would hold up the page.
#[derive(Debug, Clone, PartialEq)]
pub struct PostedRun {
    /// The run's parts, as JSON, each band empty.
    pub parts: String,
    /// The bands.
    pub bands: Vec<Vec<u8>>,
}

impl PostedRun {
    /// Splits `run` for posting.
    pub fn new(mut run: RunParts) -> Result<PostedRun, String> {
        let mut bands = vec![std::mem::take(&mut run.truth.occupied)];
        for r in &mut run.robots {
            bands.push(std::mem::take(&mut r.global.occupancy));
            bands.push(std::mem::take(&mut r.global.known));
        }
        let parts = serde_json::to_string(&run).map_err(|e| format!("cannot send the run: {e}"))?;
        Ok(PostedRun { parts, bands })
    }

    /// The run again: its parts with their bands put back.
    pub fn into_parts(self) -> Result<RunParts, String> {
        let mut run: RunParts = serde_json::from_str(&self.parts)
            .map_err(|e| format!("the mission worker sent an unreadable run: {e}"))?;
        let want = 1 + 2 * run.robots.len();
        if self.bands.len() != want {
            return Err(format!(
                "the mission worker sent {} grid bands for {} robot(s), not {want}",
                self.bands.len(),
                run.robots.len()
            ));
        }
        let mut bands = self.bands.into_iter();
        let mut next = || bands.next().unwrap_or_default();
        run.truth.occupied = next();
        for r in &mut run.robots {
            r.global.occupancy = next();
            r.global.known = next();
        }
        // Bands of the wrong length are refused with the rest of the grid checks, by
        // `Mission::from_parts`.
        Ok(run)
    }
}

/// Runs `scenario` as the worker does: to its end, telling `progress` the mission clock and the
/// time limit (seconds) at its first instant and then each time the clock has moved on by a
/// 200th of the limit; its parts ready to post. The run is [`mdl_agents::run`]'s, bit for bit.
pub fn run_posted(scenario: &Scenario, progress: &dyn Fn(f64, f64)) -> Result<PostedRun, String> {
    let limit = scenario.time_limit;
    let step = limit / PROGRESS_STEPS;
    let next = Cell::new(f64::NEG_INFINITY);
    let report = |clock: f64| {
        if clock >= next.get() {
            next.set(clock + step);
            progress(clock, limit);
        }
    };
    let hooks = MissionHooks {
        progress: Some(&report),
        ..MissionHooks::default()
    };
    let result = mdl_agents::run_with(scenario, hooks).map_err(|e| e.to_string())?;
    PostedRun::new(RunParts::from(result))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::Mission;
    use std::cell::RefCell;

    #[test]
    fn a_run_through_the_worker_protocol_is_the_run_itself() {
        let scenario = mdl_agents::preset("exp2-2robots-full").unwrap().unwrap();
        let request = encode_request(&scenario).unwrap();
        let sent = decode_request(&request).unwrap();
        assert_eq!(
            sent, scenario,
            "the scenario changed on its way to the worker"
        );
        let clocks = RefCell::new(Vec::new());
        let posted = run_posted(&sent, &|clock, limit| {
            clocks.borrow_mut().push((clock, limit));
        })
        .unwrap();
        let plain = mdl_agents::run(&scenario).unwrap();
        let direct = RunParts::from(plain.clone());
        assert!(posted.parts.len() < 10_000_000);
        assert_eq!(posted.bands.len(), 1 + 2 * direct.robots.len());
        let back = posted.into_parts().unwrap();
        assert!(back == direct, "the run changed on its way back");
        // And the mission the page builds of it is the one built of the result.
        let a = Mission::from_parts("a", scenario.clone(), back).unwrap();
        let b = Mission::from_result("b", scenario.clone(), plain).unwrap();
        assert_eq!(a.duration, b.duration);
        assert!(a.truth == b.truth);
        for (x, y) in a.robots.iter().zip(&b.robots) {
            assert!(x.log == y.log && x.path == y.path && x.global_at_end == y.global_at_end);
        }
        // Progress: the first instant, then at most one message per 200th of the time limit.
        let clocks = clocks.into_inner();
        assert!(clocks.len() >= 2, "{clocks:?}");
        assert!(
            clocks.len() <= PROGRESS_STEPS as usize + 1,
            "{}",
            clocks.len()
        );
        assert!(clocks.iter().all(|&(_, l)| l == scenario.time_limit));
        let step = scenario.time_limit / PROGRESS_STEPS;
        assert!(clocks.windows(2).all(|w| w[1].0 - w[0].0 >= step));
        assert!(clocks.last().unwrap().0 <= a.duration);
    }

    #[test]
    fn a_damaged_posted_run_is_refused_with_an_error() {
        let scenario = mdl_agents::preset("exp1-potato").unwrap().unwrap();
        let posted = run_posted(&scenario, &|_, _| {}).unwrap();
        let mut short = posted.clone();
        short.bands.pop();
        let err = short.into_parts().unwrap_err();
        assert!(err.contains("grid bands"), "{err}");
        let mut garbled = posted.clone();
        garbled.parts.truncate(garbled.parts.len() / 2);
        assert!(garbled.into_parts().unwrap_err().contains("unreadable"));
        // A band of the wrong length gets as far as the mission's grid checks, which refuse it.
        let mut cut = posted;
        cut.bands[0].truncate(3);
        let parts = cut.into_parts().unwrap();
        let err = Mission::from_parts("cut", scenario, parts).unwrap_err();
        assert!(err.contains("the truth has 3 cells"), "{err}");
        assert!(decode_request("{").is_err());
    }
}
