//! A long mission run on the worker thread, as the desktop viewer runs it: the window shows its
//! progress without redrawing every frame, and Cancel gives the viewer back at once with the
//! mission shown before still shown, ready to run another.

use std::time::{Duration, Instant};

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT as _, Queryable};
use egui_kittest::Harness;
use mdl_agents::programs::ProgramName;
use mdl_agents::Scenario;
use mdl_viewer::{LoadRequest, ViewerApp};

/// A long mission: the stress scenario (8 robots on a 1000 × 1000 grid) with its robots wandering,
/// which never ends a program, so the mission runs to its 20,000 s time limit (some 30 times as
/// long as the space fill's 670 s), and cannot end before the test cancels it.
fn long_scenario() -> LoadRequest {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/stress-8robots-1000.toml"
    );
    let mut scenario = Scenario::load(path).unwrap();
    scenario.program.name = ProgramName::Wander;
    LoadRequest::Scenario {
        source: "long".to_string(),
        scenario: Box::new(scenario),
    }
}

/// The viewer as the desktop runs it: loads on a worker thread.
fn harness() -> Harness<'static, ViewerApp> {
    Harness::builder()
        .with_size([1440.0, 900.0])
        .with_max_steps(64)
        .build_ui_state(|ui, app: &mut ViewerApp| app.ui(ui), ViewerApp::default())
}

/// Draws frames, a little apart in real time, until `done` says so or `limit` has passed; whether
/// it did.
fn frames_until(
    h: &mut Harness<'static, ViewerApp>,
    limit: Duration,
    done: impl Fn(&Harness<'static, ViewerApp>) -> bool,
) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        h.step();
        if done(h) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// The mission clock the progress bar shows, seconds, after checking that its fill (in whole
/// percent, as AccessKit carries it) is that clock's share of the 20,000 s time limit.
fn shown_clock(h: &Harness<'static, ViewerApp>) -> f64 {
    let bar = h.get_by_role(Role::ProgressIndicator);
    let node = bar.accesskit_node();
    let text = node.label().unwrap_or_default();
    let clock: f64 = text
        .split(" s of at most 20000.000 s of mission clock")
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("the bar says `{text}`"));
    let percent = node.numeric_value();
    assert_eq!(
        percent,
        Some((clock / 20_000.0 * 100.0).floor()),
        "the bar's fill for `{text}`"
    );
    clock
}

/// How long egui was asked to wait before the next frame after the last one.
fn repaint_delay(h: &Harness<'static, ViewerApp>) -> Duration {
    h.output()
        .viewport_output
        .get(&egui::ViewportId::ROOT)
        .map_or(Duration::ZERO, |v| v.repaint_delay)
}

#[test]
fn a_long_run_shows_its_progress_and_cancel_gives_the_viewer_back_at_once() {
    let mut h = harness();
    // A short mission first, to be still shown after the cancel.
    h.state_mut().open_path("exp1-potato");
    let loaded = frames_until(&mut h, Duration::from_secs(120), |h| {
        !h.state().is_loading()
    });
    assert!(loaded, "the short preset did not load in 2 minutes");
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(
        h.state().mission().map(|m| m.source.as_str()),
        Some("exp1-potato")
    );

    // The long one: its clock moves, shown as a bar with a Cancel button beside it.
    h.state_mut().request(long_scenario());
    assert!(h.state().is_loading());
    let running = frames_until(&mut h, Duration::from_secs(120), |h| {
        h.state()
            .load_progress()
            .is_some_and(|(clock, _)| clock > 1.0)
    });
    assert!(
        running,
        "the long mission's clock did not move in 2 minutes"
    );
    h.step();
    let (_, limit) = h.state().load_progress().unwrap();
    assert_eq!(limit, Some(20_000.0), "the stress scenario's time limit");
    let first = shown_clock(&h);
    // Waiting, the window asks for its next frame a while ahead, not at once.
    let delay = repaint_delay(&h);
    assert!(
        delay >= Duration::from_millis(50),
        "the window repaints every {delay:?} while waiting"
    );
    let moved = frames_until(&mut h, Duration::from_secs(30), |h| shown_clock(h) > first);
    assert!(moved, "the bar stayed at {first} s");

    // Cancel: the viewer is back at once, the short mission still shown.
    h.get_by_label("Cancel").click();
    let cancelled_at = Instant::now();
    h.step();
    h.step();
    assert!(!h.state().is_loading(), "still loading after Cancel");
    assert!(
        cancelled_at.elapsed() < Duration::from_secs(2),
        "the cancel took {:?}",
        cancelled_at.elapsed()
    );
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert!(
        h.query_by_label_contains("Cancelled").is_some(),
        "the status line does not say the run was cancelled"
    );
    assert!(h.query_by_role(Role::ProgressIndicator).is_none());
    assert_eq!(
        h.state().mission().map(|m| m.source.as_str()),
        Some("exp1-potato")
    );
    let run = h.get_by_label("Run preset");
    assert!(
        !run.accesskit_node().is_disabled(),
        "Run preset is still disabled"
    );

    // And it runs the next mission.
    h.state_mut().open_path("exp1-rectangle");
    let again = frames_until(&mut h, Duration::from_secs(120), |h| {
        !h.state().is_loading()
    });
    assert!(again, "the next mission did not load");
    let source = h.state().mission().map(|m| m.source.clone());
    assert!(
        h.state().error().is_none(),
        "{:?} after the cancel",
        h.state().error()
    );
    assert_eq!(source.as_deref(), Some("exp1-rectangle"));
}
