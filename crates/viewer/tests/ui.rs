//! Drives the viewer's UI as a person would (no display needed): run a preset, scrub time, switch
//! corrections off and on, switch the TDT, and check that the coverage numbers and position errors
//! shown are the ones the core library gives for the same maps and logs, computed here
//! independently of the viewer's code; press the keyboard shortcuts; show the plots and check
//! their series against the mission's logs and against what the viewer shows at each instant.

mod support;

use egui::accesskit::Role;
use egui::Key;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use mdl_agents::{MissionResult, Scenario};
use mdl_core::metrics::{paper_coverage, position_error};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::LocalMap;
use mdl_viewer::app::{CoverageRow, RobotSeries};
use mdl_viewer::ViewerApp;
use support::shown;

const PRESET: &str = "exp2-2robots-full";

fn scenario() -> Scenario {
    mdl_agents::preset(PRESET)
        .expect("the preset exists")
        .expect("the preset parses")
}

/// What the side panel should show for one robot.
#[derive(Debug, Clone, Copy)]
struct Score {
    cov: f64,
    position_error: f64,
}

/// Cov of every robot's log in `r` painted in `mode`, and the position error of the log in `mode`
/// against the robot's true locations.
fn scores(r: &MissionResult, mode: PaintMode) -> Vec<Score> {
    r.robots
        .iter()
        .map(|x| {
            let painter = Painter::new(&x.spec).unwrap();
            let mut map = LocalMap::new(*x.raw.spec()).unwrap();
            painter.paint_log(&x.log, mode, &mut map);
            Score {
                cov: paper_coverage(map.view(), &r.truth).unwrap(),
                position_error: position_error(&x.log, &x.true_locations, mode)
                    .unwrap()
                    .expect("the robot recorded located statements"),
            }
        })
        .collect()
}

fn harness() -> Harness<'static, ViewerApp> {
    harness_with_budget(u64::MAX)
}

/// The viewer painting at most `budget` cell writes a frame.
fn harness_with_budget(budget: u64) -> Harness<'static, ViewerApp> {
    Harness::builder()
        .with_size([1600.0, 1000.0])
        .with_max_steps(64)
        .build_ui_state(
            |ui, app: &mut ViewerApp| app.ui(ui),
            ViewerApp::default()
                .with_foreground_loads()
                .with_paint_budget(budget),
        )
}

/// Runs frames until the viewer has loaded, painted and scored everything.
fn settle(h: &mut Harness<'static, ViewerApp>) {
    for _ in 0..200 {
        h.run();
        if !h.state().is_loading() && h.state().is_settled() {
            h.run();
            return;
        }
    }
    panic!("the viewer did not settle");
}

/// Like [`settle`], one frame at a time; returns how many frames it took.
fn settle_counting(h: &mut Harness<'static, ViewerApp>) -> usize {
    for frames in 1..=10_000 {
        h.step();
        if !h.state().is_loading() && h.state().is_settled() {
            h.run();
            return frames;
        }
    }
    panic!("the viewer did not settle in 10,000 frames");
}

/// Cov as the side panel prints it.
fn cov_text(s: &Score) -> String {
    format!("{:.1}", s.cov)
}

/// The position error as the side panel prints it.
fn error_text(s: &Score) -> String {
    format!("{:.3}", s.position_error)
}

/// Asserts the side panel shows every robot's coverage and position error as `want`, and, when
/// `before` (the library's numbers for the previous screen) is given, that both differ from it for
/// some robot as shown, so the step really changed what is on screen.
fn assert_shown(
    h: &Harness<'static, ViewerApp>,
    want: &[Score],
    before: Option<&[Score]>,
    what: &str,
) {
    for (i, s) in want.iter().enumerate() {
        let line = shown(h, i);
        let text = format!("robot {i}: Cov {},", cov_text(s));
        assert!(
            line.starts_with(&text),
            "{what}: expected `{text}…` on screen, it shows `{line}`"
        );
        let text = format!(", position error {}", error_text(s));
        assert!(
            line.ends_with(&text),
            "{what}: expected `…{text}` on screen, it shows `{line}`"
        );
    }
    if let Some(before) = before {
        for (name, text) in [
            ("Cov", cov_text as fn(&Score) -> String),
            ("position error", error_text),
        ] {
            assert!(
                want.iter().zip(before).any(|(a, b)| text(a) != text(b)),
                "{what}: the library's {name} ({want:?}) shows as before ({before:?}), so this step tests nothing"
            );
        }
    }
}

/// The same mission as `full` stopped in its second half, and an instant `t` at which the scrubber
/// shows exactly its logs.
///
/// A statement is stamped with the instant its command started and joins the log when the command
/// completes, so the mission stopped at a time limit lacks the statements of the commands in
/// progress then, which the scrubber at that time counts (it shows every statement with time ≤ t).
/// So this tries whole-second time limits from the middle on until, for `t` the latest statement
/// of the stopped mission, every robot's statements with time ≤ `t` in `full` are exactly those of
/// the stopped mission (whole seconds lie on the motion's sub-step grid, so stopping there changes
/// nothing the robots did before).
fn stopped_mid_mission(full: &MissionResult) -> (f64, MissionResult) {
    let from = (full.duration / 2.0).floor();
    assert!(from > 0.0, "the mission ran {} s", full.duration);
    for limit in (0..200).map(|k| from + k as f64) {
        let mut short = scenario();
        short.time_limit = limit;
        let then = mdl_agents::run(&short).unwrap();
        let t = then
            .robots
            .iter()
            .filter_map(|r| r.log.statements().last())
            .map(|m| m.time.0)
            .fold(0.0, f64::max);
        let same = full.robots.iter().zip(&then.robots).all(|(a, b)| {
            a.log.statements().iter().filter(|m| m.time.0 <= t).count() == b.log.len()
        });
        if same && t < full.duration {
            return (t, then);
        }
    }
    panic!("no time limit from {from} s on stops the mission between commands");
}

#[test]
fn preset_scrub_correction_and_tdt_change_the_coverage_as_the_library_says() {
    let full = mdl_agents::run(&scenario()).unwrap();
    assert!(full.robots.len() >= 2);
    let mut h = harness();

    // Load the preset through the UI.
    h.get_by_label("Run preset").click();
    settle(&mut h);
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(
        h.state().time(),
        full.duration,
        "a new mission opens at its end"
    );
    assert_eq!(
        scenario().tdt_kind().unwrap(),
        TdtKind::LINEAR,
        "the steps below assume the preset corrects with the linear TDT"
    );

    // At the end, corrected with the mission's own engine: the robots' final corrected logs.
    let corrected = scores(&full, PaintMode::Corrected);
    assert_shown(&h, &corrected, None, "end, corrected");

    // Corrections off: the raw logs.
    h.get_by_label("Corrections").click();
    settle(&mut h);
    let raw = scores(&full, PaintMode::Raw);
    assert_shown(&h, &raw, Some(&corrected), "end, raw");

    // Corrections on again, with the stepped engine: the same record re-corrected.
    h.get_by_label("Corrections").click();
    h.get_by_label("stepped").click();
    settle(&mut h);
    let mut stepped = full.clone();
    stepped.recorrect(&TdtKind::Stepped).unwrap();
    let stepped_scores = scores(&stepped, PaintMode::Corrected);
    assert_shown(&h, &stepped_scores, Some(&raw), "end, stepped");
    assert_shown(
        &h,
        &stepped_scores,
        Some(&corrected),
        "end, stepped vs linear",
    );

    // Back to linear, then scrub to the middle of the mission: the maps are what the robots had
    // then, i.e. the logs of the same mission stopped then.
    h.get_by_label("linear").click();
    settle(&mut h);
    assert_shown(&h, &corrected, Some(&stepped_scores), "end, linear again");
    let (mid, then) = stopped_mid_mission(&full);
    h.get_by_role_and_label(Role::Slider, "Time")
        .set_value_accesskit(mid);
    settle(&mut h);
    assert_eq!(h.state().time(), mid);
    let then_scores = scores(&then, PaintMode::Corrected);
    assert_shown(&h, &then_scores, Some(&corrected), "middle, corrected");

    // At the middle, corrections off, then the stepped engine.
    h.get_by_label("Corrections").click();
    settle(&mut h);
    let then_raw = scores(&then, PaintMode::Raw);
    assert_shown(&h, &then_raw, Some(&then_scores), "middle, raw");
    h.get_by_label("Corrections").click();
    h.get_by_label("stepped").click();
    settle(&mut h);
    let mut then_stepped = then.clone();
    then_stepped.recorrect(&TdtKind::Stepped).unwrap();
    let then_stepped_scores = scores(&then_stepped, PaintMode::Corrected);
    assert_shown(&h, &then_stepped_scores, Some(&then_raw), "middle, stepped");
    assert_shown(
        &h,
        &then_stepped_scores,
        Some(&then_scores),
        "middle, stepped vs linear",
    );

    // Scrub back to the end: the final stepped maps.
    h.get_by_role_and_label(Role::Slider, "Time")
        .set_value_accesskit(full.duration);
    settle(&mut h);
    assert_shown(
        &h,
        &stepped_scores,
        Some(&then_stepped_scores),
        "end again, stepped",
    );

    // The scaled-stepped engine: on this preset both numbers move for some robot, Cov by a few
    // cells; the position error is what the engine is for.
    h.get_by_label("scaled-stepped").click();
    settle(&mut h);
    let mut scaled = full.clone();
    scaled.recorrect(&TdtKind::ScaledStepped).unwrap();
    let scaled_scores = scores(&scaled, PaintMode::Corrected);
    assert_shown(
        &h,
        &scaled_scores,
        Some(&stepped_scores),
        "end, scaled-stepped",
    );
    assert_shown(
        &h,
        &scaled_scores,
        Some(&corrected),
        "end, scaled-stepped vs linear",
    );
}

#[test]
fn a_small_budget_spreads_the_repaint_over_frames_and_ends_on_the_same_numbers() {
    let full = mdl_agents::run(&scenario()).unwrap();
    // 2,000 cell writes a frame over both robots: less than one sonar cone on this 100 x 100 map.
    let mut h = harness_with_budget(2_000);
    h.get_by_label("Run preset").click();
    let frames = settle_counting(&mut h);
    assert!(frames > 10, "the repaint took only {frames} frames");
    let corrected = scores(&full, PaintMode::Corrected);
    assert_shown(&h, &corrected, None, "small budget, end, corrected");

    // Mid-repaint the viewer knows its maps and numbers are not final yet.
    h.get_by_label("stepped").click();
    // One frame takes the click, the next starts the repaint.
    h.step();
    h.step();
    assert!(!h.state().is_settled(), "one frame repainted every map");
    let frames = settle_counting(&mut h);
    assert!(frames > 10, "the re-correction took only {frames} frames");
    let mut stepped = full.clone();
    stepped.recorrect(&TdtKind::Stepped).unwrap();
    let stepped_scores = scores(&stepped, PaintMode::Corrected);
    assert_shown(
        &h,
        &stepped_scores,
        Some(&corrected),
        "small budget, end, stepped",
    );
}

#[test]
fn without_ground_truth_no_position_error_is_shown() {
    // As from a recording written before statements carried their true location.
    let mut mission = mdl_viewer::Mission::run(PRESET, scenario()).unwrap();
    for r in &mut mission.robots {
        r.true_locations = None;
    }
    let n = mission.robots.len();
    let mut h = harness();
    h.state_mut().open(mission);
    settle(&mut h);
    for i in 0..n {
        let line = shown(&h, i);
        assert!(line.ends_with(" agree"), "{line}");
        assert_eq!(h.state().coverage(i).unwrap().position_error, None);
    }
}

#[test]
fn a_bad_scenario_file_shows_an_error_instead_of_panicking() {
    let mut h = harness();
    h.state_mut().request(
        mdl_viewer::LoadRequest::for_file("broken.toml", b"name = 3\n[world\n".to_vec()).unwrap(),
    );
    settle(&mut h);
    let error = h.state().error().expect("an error is shown").to_string();
    assert!(error.contains("broken.toml"), "{error}");
    assert!(h.query_by_label_contains("Error: broken.toml").is_some());
    assert!(h.state().mission().is_none());
}

#[test]
fn a_file_that_is_neither_scenario_nor_recording_is_refused_with_a_reason() {
    let err = mdl_viewer::LoadRequest::for_file("notes.txt", b"hello".to_vec())
        .err()
        .expect("refused");
    assert!(err.contains(".toml") && err.contains(".mcap"), "{err}");
    let err = mdl_viewer::recording::read("x.mcap", b"not mcap").unwrap_err();
    assert!(err.contains("x.mcap"), "{err}");
}

#[test]
fn a_misspelt_preset_is_named_and_a_preset_typed_as_a_path_opens() {
    let ui = |ui: &mut egui::Ui, app: &mut ViewerApp| app.ui(ui);
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(ui, ViewerApp::from_arg(Some("exp2-2robts-full")));
    h.run();
    assert!(h
        .query_by_label_contains("did you mean `exp2-2robots-full`?")
        .is_some());
    // The path field takes a preset's name too.
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .with_max_steps(64)
        .build_ui_state(ui, ViewerApp::from_arg(None).with_foreground_loads());
    h.state_mut().open_path("exp1-potato");
    settle(&mut h);
    assert!(h.state().mission().is_some());
}

/// Every distinct time of any robot's statements after the mission's start, increasing.
fn statement_instants(r: &MissionResult) -> Vec<f64> {
    let mut instants: Vec<f64> = r
        .robots
        .iter()
        .flat_map(|x| x.log.statements().iter().map(|m| m.time.0))
        .filter(|&t| t > 0.0)
        .collect();
    instants.sort_by(f64::total_cmp);
    instants.dedup();
    instants
}

/// The keys of the TDTs, in the order of the TDT buttons: the first `TdtKind::NAMES.len()` of
/// these (the viewer has keys for up to nine).
const DIGITS: [Key; 9] = [
    Key::Num1,
    Key::Num2,
    Key::Num3,
    Key::Num4,
    Key::Num5,
    Key::Num6,
    Key::Num7,
    Key::Num8,
    Key::Num9,
];

/// Presses `key` and runs one frame.
fn press(h: &mut Harness<'static, ViewerApp>, key: Key) {
    h.key_press(key);
    h.step();
}

#[test]
fn keyboard_shortcuts_play_step_pick_the_tdt_toggle_corrections_and_plots_and_show_their_help() {
    let full = mdl_agents::run(&scenario()).unwrap();
    let mut h = harness();
    h.get_by_label("Run preset").click();
    settle(&mut h);
    let end = full.duration;

    // Space plays (from the start, as the mission opens at its end), and pauses again.
    assert!(!h.state().is_playing());
    press(&mut h, Key::Space);
    assert!(h.state().is_playing(), "space did not start playing");
    assert!(h.state().time() < end, "playing did not start over");
    press(&mut h, Key::Space);
    assert!(!h.state().is_playing(), "space did not pause");

    // → and ← step between the instants some robot took a statement at.
    let instants = statement_instants(&full);
    assert!(instants.len() >= 2);
    h.state_mut().set_time(0.0);
    h.step();
    press(&mut h, Key::ArrowRight);
    assert_eq!(h.state().time(), instants[0]);
    press(&mut h, Key::ArrowRight);
    assert_eq!(h.state().time(), instants[1]);
    press(&mut h, Key::ArrowLeft);
    assert_eq!(h.state().time(), instants[0]);
    press(&mut h, Key::ArrowLeft);
    assert_eq!(h.state().time(), 0.0);

    // The digits pick the TDT in the order of the buttons (from the last, as the first is on).
    assert_eq!(h.state().tdt_name(), TdtKind::NAMES[0]);
    assert!(
        TdtKind::NAMES.len() <= DIGITS.len(),
        "more TDTs than digit keys"
    );
    for (key, name) in DIGITS.into_iter().zip(TdtKind::NAMES).rev() {
        press(&mut h, key);
        assert_eq!(h.state().tdt_name(), name, "{key:?}");
    }

    // C toggles corrections, P the plots panel.
    assert!(h.state().corrections());
    press(&mut h, Key::C);
    assert!(!h.state().corrections(), "C did not switch corrections off");
    press(&mut h, Key::C);
    assert!(h.state().corrections(), "C did not switch corrections on");
    assert!(!h.state().panels.plots);
    assert!(h.query_by_label("Known cells over time").is_none());
    press(&mut h, Key::P);
    settle(&mut h);
    assert!(h.state().panels.plots, "P did not show the plots");
    assert!(h.query_by_label("Known cells over time").is_some());
    press(&mut h, Key::P);
    assert!(!h.state().panels.plots, "P did not hide the plots");

    // ? opens the help window, which lists every shortcut; H closes it.
    assert!(h.query_by_label_contains("play / pause").is_none());
    press(&mut h, Key::Questionmark);
    h.run();
    assert!(h.state().is_help_open());
    let mut listed = vec![
        "Space".to_string(),
        "play / pause".into(),
        "Left / Right arrow".into(),
        "step the time back / forward".into(),
        format!("1 – {}", TdtKind::NAMES.len()),
        "corrections on / off".into(),
        "plots on / off".into(),
        "? or H".into(),
        "show / hide this help".into(),
    ];
    listed.extend(
        TdtKind::NAMES
            .iter()
            .enumerate()
            .map(|(i, name)| format!("{} {name}", i + 1)),
    );
    for text in &listed {
        assert!(
            h.query_by_label_contains(text).is_some(),
            "the help does not list `{text}`"
        );
    }
    press(&mut h, Key::H);
    h.run();
    assert!(!h.state().is_help_open());
    assert!(h.query_by_label_contains("play / pause").is_none());

    // No shortcut fires while a text field has the keyboard.
    h.get_by_role_and_label(Role::TextInput, "File").focus();
    h.run();
    press(&mut h, Key::Space);
    press(&mut h, Key::C);
    press(&mut h, Key::Num3);
    assert!(!h.state().is_playing(), "space played while typing");
    assert!(
        h.state().corrections(),
        "C toggled corrections while typing"
    );
    assert_eq!(h.state().tdt_name(), TdtKind::NAMES[0]);
}

/// Runs frames until the viewer has settled and computed every point of the plots.
fn settle_plots(h: &mut Harness<'static, ViewerApp>) -> usize {
    for frames in 1..=10_000 {
        h.step();
        if !h.state().is_loading() && h.state().is_settled() && h.state().plots_are_complete() {
            h.run();
            return frames;
        }
    }
    panic!("the plots were not computed in 10,000 frames");
}

/// A coverage row's numbers (Cov, known and agreeing cells, position error), without the version
/// of the map it was scored on.
type Numbers = (f64, usize, usize, Option<f64>);

fn numbers(row: &CoverageRow) -> Numbers {
    (
        row.paper_coverage,
        row.known_cells,
        row.agreeing_cells,
        row.position_error,
    )
}

/// The numbers of every row of every robot's series: raw, then corrected.
fn series_numbers(series: &[RobotSeries]) -> Vec<Vec<[Numbers; 2]>> {
    series
        .iter()
        .map(|s| {
            s.raw
                .iter()
                .zip(&s.corrected)
                .map(|(r, c)| [numbers(r), numbers(c)])
                .collect()
        })
        .collect()
}

#[test]
fn the_plots_series_follow_the_logs_and_end_on_what_the_viewer_shows_and_a_click_scrubs() {
    let full = mdl_agents::run(&scenario()).unwrap();
    let end = full.duration;
    let mut h = harness();
    h.get_by_label("Run preset").click();
    settle(&mut h);
    assert!(
        h.state().plot_series().is_none(),
        "the series were computed before the plots were shown"
    );
    h.get_by_label("Plots over time").click();
    settle_plots(&mut h);
    assert_eq!(h.state().plots_tdt(), Some(TdtKind::NAMES[0]));
    let series = h
        .state()
        .plot_series()
        .expect("the plots are shown")
        .to_vec();
    assert_eq!(series.len(), full.robots.len());
    for (i, (s, r)) in series.iter().zip(&full.robots).enumerate() {
        // The instants: the start, then each distinct statement time.
        let mut times = vec![0.0];
        for m in r.log.statements() {
            if m.time.0 > times[times.len() - 1] {
                times.push(m.time.0);
            }
        }
        assert_eq!(s.times, times, "robot {i}");
        assert_eq!(s.raw.len(), times.len(), "robot {i}");
        assert_eq!(s.corrected.len(), times.len(), "robot {i}");
        // The fixes: the registry points after the statements up to each instant.
        let points = r.log.registry_points();
        for (k, &t) in times.iter().enumerate() {
            let n = r.log.statements().iter().filter(|m| m.time.0 <= t).count();
            assert_eq!(s.statements[k], n, "robot {i} at {t} s");
            let fixes = points.iter().filter(|p| p.at < n).count();
            assert_eq!(s.fixes[k], fixes, "robot {i} at {t} s");
        }
        assert_eq!(s.fixes[s.fixes.len() - 1], points.len(), "robot {i}");
        // Raw painting only ever marks cells known, so the raw known cells never decrease.
        let raw_known: Vec<usize> = s.raw.iter().map(|c| c.known_cells).collect();
        assert!(
            raw_known.windows(2).all(|w| w[0] <= w[1]),
            "robot {i}: {raw_known:?}"
        );
        assert!(raw_known[0] < raw_known[raw_known.len() - 1], "robot {i}");
        // The last point is what the side panel shows at the end: corrected with the linear TDT.
        let shown = h.state().coverage(i).expect("scored");
        let last = s.corrected[s.corrected.len() - 1];
        assert_eq!(numbers(&last), numbers(&shown), "robot {i}");
    }
    assert!(
        series.iter().any(|s| s.fixes[s.fixes.len() - 1] > 0),
        "no robot took a fix, so the fixes tell nothing"
    );

    // Raw: the last raw point is what the side panel shows with corrections off.
    h.get_by_label("Corrections").click();
    settle(&mut h);
    for (i, s) in series.iter().enumerate() {
        let shown = h.state().coverage(i).expect("scored");
        assert_eq!(
            numbers(&s.raw[s.raw.len() - 1]),
            numbers(&shown),
            "robot {i}"
        );
        assert_ne!(
            numbers(&s.raw[s.raw.len() - 1]),
            numbers(&s.corrected[s.corrected.len() - 1]),
            "robot {i}: raw and corrected end alike, so this tells nothing"
        );
    }
    h.get_by_label("Corrections").click();

    // At an instant in the middle, each robot's point is what the side panel shows there.
    let s0 = &series[0];
    let k = s0.times.len() / 2;
    h.state_mut().set_time(s0.times[k]);
    settle_plots(&mut h);
    assert_eq!(
        numbers(&s0.corrected[k]),
        numbers(&h.state().coverage(0).expect("scored")),
        "robot 0 at {} s",
        s0.times[k]
    );
    for (i, s) in series.iter().enumerate() {
        let at = s.times.partition_point(|&t| t <= s0.times[k]) - 1;
        let shown = h.state().coverage(i).expect("scored");
        assert_eq!(numbers(&s.corrected[at]), numbers(&shown), "robot {i}");
    }

    // Another TDT recomputes the corrected points only, ending on what is shown with it.
    h.get_by_label("stepped").click();
    h.state_mut().set_time(end);
    settle_plots(&mut h);
    assert_eq!(h.state().plots_tdt(), Some("stepped"));
    let stepped = h.state().plot_series().unwrap().to_vec();
    for (i, (s, before)) in stepped.iter().zip(&series).enumerate() {
        assert_eq!(s.raw, before.raw, "robot {i}: the raw points changed");
        let shown = h.state().coverage(i).expect("scored");
        let last = s.corrected[s.corrected.len() - 1];
        assert_eq!(numbers(&last), numbers(&shown), "robot {i}");
    }
    assert_ne!(
        series_numbers(&stepped),
        series_numbers(&series),
        "the stepped TDT gave the linear one's points"
    );

    // A click on a plot moves the scrubber to the time under the pointer: the plot spans the
    // mission with equal margins, so its centre is the middle of the mission.
    assert_eq!(h.state().time(), end);
    h.get_by_label("Known cells over time").click();
    h.run();
    let t = h.state().time();
    assert!(
        (t - end / 2.0).abs() < end * 0.01,
        "the click at the plot's centre scrubbed to {t} s of {end} s"
    );
}

#[test]
fn a_small_budget_spreads_the_plots_over_frames_and_ends_on_the_same_series() {
    let series = |budget: u64| {
        let mut h = harness_with_budget(budget);
        h.state_mut().panels.plots = true;
        h.get_by_label("Run preset").click();
        let frames = settle_plots(&mut h);
        (frames, series_numbers(h.state().plot_series().unwrap()))
    };
    let (_, whole) = series(u64::MAX);
    let (frames, budgeted) = series(2_000);
    assert!(frames > 10, "the plots took only {frames} frames");
    assert_eq!(budgeted, whole);
}

/// Every character outside ASCII in the string literals of the viewer's code (comments left out),
/// with the file it is in.
fn symbols_written() -> Vec<(char, String)> {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![src.clone()];
    let mut out = Vec::new();
    while let Some(p) = files.pop() {
        if p.is_dir() {
            files.extend(std::fs::read_dir(&p).unwrap().map(|e| e.unwrap().path()));
            continue;
        }
        if p.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        for line in std::fs::read_to_string(&p).unwrap().lines() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            // The odd pieces between quotes are the literals.
            for literal in line.split('"').skip(1).step_by(2) {
                for c in literal.chars().filter(|c| !c.is_ascii()) {
                    out.push((c, p.display().to_string()));
                }
            }
        }
    }
    out
}

#[test]
fn the_default_fonts_draw_every_symbol_the_viewer_writes() {
    let mut h = Harness::new_ui(|ui| {
        ui.label("fonts");
    });
    h.run();
    let font = egui::FontId::proportional(14.0);
    let symbols = symbols_written();
    assert!(
        symbols.iter().any(|(c, _)| *c == '×'),
        "the scan finds the speed's ×"
    );
    let missing: Vec<&(char, String)> = symbols
        .iter()
        .filter(|(c, _)| !h.ctx.fonts_mut(|f| f.has_glyph(&font, *c)))
        .collect();
    assert!(missing.is_empty(), "no glyph for {missing:?}");
    // The check can fail: the arrow the inspector once wrote has no glyph.
    assert!(!h.ctx.fonts_mut(|f| f.has_glyph(&font, '→')));
}
