//! One truth: every figure the viewer shows at the end of a mission is the one `mdlsim run --json`
//! prints for the same scenario and seed, whether the viewer opens the mission's recording
//! (`mdlsim run --record`) or runs the scenario file itself; and the two missions it opens hold the
//! same logs, paths, truth and maps.
//!
//! Four scenarios (tests/data/): a terrain patch with traction sensors and the `traction` TDT, a
//! moving obstacle, three robots, and a robot killed mid-mission. The figures: per robot, on the
//! side panel, Cov, known cells, agreeing cells and the position error of the corrected map (the
//! mission's TDT) and of the raw one, as numbers and as the text shown; its statements (the
//! statement list's count) and fixes (the plots' last point), the plots' last Cov, known cells and
//! position error; its global map's metrics; where it believed it ended, and whether it was alive;
//! and the mission's duration, TDT, name and seed.
//!
//! The CLI is another front end, which the viewer never depends on, so cargo does not build it for
//! this package's tests: [`mdlsim`] asks cargo for it (a no-op when it is up to date).

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use mdl_agents::Pose;
use mdl_core::metrics::MapMetrics;
use mdl_sim::radio::RadioEventKind;
use mdl_sim::TruePose;
use mdl_viewer::app::{figure_differences, Collected, CoverageRow, FigureCollector};
use mdl_viewer::{Mission, ViewerApp};
use serde_json::Value;
use support::{mdlsim, shown};

/// The scenarios, as `tests/data/<name>.toml`.
const SCENARIOS: [&str; 5] = ["terrain", "moving", "three", "kill", "smoothing"];

fn scenario_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(format!("{name}.toml"))
}

/// The seed `file` sets, which the viewer runs it with (and the CLI is given with `--seed`).
fn seed_of(file: &Path) -> u64 {
    mdl_agents::Scenario::load(file.to_str().expect("a UTF-8 path"))
        .expect("the scenario loads")
        .seed
}

/// Runs `mdlsim run <file> --seed <seed>` with `args`; returns its standard output.
fn run_cli(file: &Path, seed: u64, args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(mdlsim())
        .arg("run")
        .arg(file)
        .args(["--seed", &seed.to_string()])
        .args(args)
        .output()
        .expect("mdlsim runs");
    assert!(
        out.status.success(),
        "mdlsim run {} failed:\n{}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// What the CLI gives for `name`: its `run --json` summary and the path of its recording (two
/// separate runs of the same scenario and seed), in a folder of the test `test`'s own.
fn cli(test: &str, name: &str, seed: u64) -> (Value, PathBuf) {
    let file = scenario_file(name);
    let json: Value = serde_json::from_str(&run_cli(&file, seed, &["--json".as_ref()]))
        .expect("run --json prints one JSON object");
    let dir = std::env::temp_dir().join(format!(
        "mdl-viewer-one-truth-{}-{test}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let recording = dir.join(format!("{name}.mcap"));
    run_cli(&file, seed, &["--record".as_ref(), recording.as_os_str()]);
    (json, recording)
}

fn harness() -> Harness<'static, ViewerApp> {
    Harness::builder()
        .with_size([1600.0, 1000.0])
        .with_max_steps(64)
        .build_ui_state(
            |ui, app: &mut ViewerApp| app.ui(ui),
            ViewerApp::default().with_foreground_loads(),
        )
}

/// Runs frames until the viewer has loaded, painted and scored everything (and computed the plots,
/// when they are shown).
fn settle(h: &mut Harness<'static, ViewerApp>) {
    for _ in 0..10_000 {
        h.step();
        let s = h.state();
        if !s.is_loading()
            && s.is_settled()
            && (s.plot_series().is_none() || s.plots_are_complete())
        {
            h.run();
            return;
        }
    }
    panic!("the viewer did not settle");
}

/// The viewer with `path` (a recording or a scenario file) opened as the File field opens it, at
/// the mission's end, with the plots shown.
fn open(path: &Path) -> Harness<'static, ViewerApp> {
    let mut h = harness();
    h.state_mut()
        .open_path(path.to_str().expect("a UTF-8 path"));
    settle(&mut h);
    assert!(
        h.state().error().is_none(),
        "{}: {:?}",
        path.display(),
        h.state().error()
    );
    h.get_by_label("Plots over time").click();
    settle(&mut h);
    h
}

/// A number of the JSON (`null` is `None`).
fn number(v: &Value) -> Option<f64> {
    assert!(v.is_number() || v.is_null(), "not a number: {v}");
    v.as_f64()
}

/// Collects the differences between the viewer and the CLI.
struct Differences<'a> {
    what: &'a str,
    found: Vec<String>,
}

impl Differences<'_> {
    fn check<T: PartialEq + std::fmt::Debug>(&mut self, figure: &str, viewer: T, cli: T) {
        if viewer != cli {
            self.found.push(format!(
                "{}: {figure}: the viewer has {viewer:?}, `run --json` {cli:?}",
                self.what
            ));
        }
    }
}

/// The side panel's line for robot `i` as it reads for the numbers of map `m` (a MapMetrics of
/// the JSON) and the position error `error`.
fn line_for(i: usize, m: &Value, error: Option<f64>) -> String {
    let known = m["known_cells"].as_u64().expect("known cells") as usize;
    let agree = number(&m["known_accuracy"]).map_or(0, |a| (a * known as f64).round() as usize);
    let mut text = format!(
        "robot {i}: Cov {:.1}, known {known} cells, {agree} agree",
        number(&m["paper_coverage"]).expect("Cov")
    );
    if let Some(e) = error {
        text.push_str(&format!(", position error {e:.3}"));
    }
    text
}

/// Compares robot `i`'s coverage row and side panel line in `mode` (`corrected` or `raw`) with
/// its JSON entry `r`.
fn check_row(
    d: &mut Differences<'_>,
    i: usize,
    row: &CoverageRow,
    line: &str,
    r: &Value,
    mode: &str,
) {
    let m = &r[mode];
    d.check(
        &format!("robot {i} {mode} Cov"),
        Some(row.paper_coverage),
        number(&m["paper_coverage"]),
    );
    d.check(
        &format!("robot {i} {mode} known cells"),
        Some(row.known_cells as u64),
        m["known_cells"].as_u64(),
    );
    d.check(
        &format!("robot {i} {mode} agreeing share of known cells"),
        (row.known_cells > 0).then(|| row.agreeing_cells as f64 / row.known_cells as f64),
        number(&m["known_accuracy"]),
    );
    let error = number(&r[format!("position_error_{mode}")]);
    d.check(
        &format!("robot {i} {mode} position error"),
        row.position_error,
        error,
    );
    d.check(
        &format!("robot {i} {mode} side panel line"),
        line.to_string(),
        line_for(i, m, error),
    );
}

/// Every figure `h` shows, corrected and then raw, against `json`; leaves corrections off.
fn check_figures(h: &mut Harness<'static, ViewerApp>, json: &Value, what: &str) -> Vec<String> {
    let mut d = Differences {
        what,
        found: Vec::new(),
    };
    let mission = h.state().mission().expect("a mission is open").clone();
    let robots = json["robots"].as_array().expect("robots");
    d.check("robots", mission.robots.len(), robots.len());
    d.check(
        "scenario",
        mission.scenario.name.as_str(),
        json["scenario"].as_str().unwrap(),
    );
    d.check("seed", Some(mission.scenario.seed), json["seed"].as_u64());
    d.check("TDT", h.state().tdt_name(), json["tdt"].as_str().unwrap());
    let duration = number(&json["duration"]);
    d.check("duration", Some(mission.duration), duration);
    d.check("time shown", Some(h.state().time()), duration);

    // The statement list (robot 0's, as it opens) counts its statements, all of them at the end.
    let n = robots[0]["statements"].as_u64().unwrap();
    let caption = format!("{n} of {n} statements; {n} up to this time");
    d.check(
        "robot 0 statement list",
        h.query_by_label_contains(&caption).is_some(),
        true,
    );
    let series = h
        .state()
        .plot_series()
        .expect("the plots are computed")
        .to_vec();
    for (i, (track, r)) in mission.robots.iter().zip(robots).enumerate() {
        d.check(
            &format!("robot {i} statements"),
            Some(track.log.len() as u64),
            r["statements"].as_u64(),
        );
        let s = &series[i];
        d.check(
            &format!("robot {i} statements at the plots' end"),
            s.statements.last().map(|&k| k as u64),
            r["statements"].as_u64(),
        );
        d.check(
            &format!("robot {i} fixes at the plots' end"),
            s.fixes.last().map(|&k| k as u64),
            r["counters"]["fixes"].as_u64(),
        );
        let global = track
            .global_at_end
            .as_ref()
            .expect("a global map at the end");
        d.check(
            &format!("robot {i} global map"),
            Some(MapMetrics::compute(global.view(), &mission.truth).unwrap()),
            serde_json::from_value(r["global"].clone()).ok(),
        );
        let end = track.pose_at(mission.duration).expect("a pose at the end");
        let believed: Pose = serde_json::from_value(r["believed_pose"].clone()).unwrap();
        d.check(
            &format!("robot {i} believed pose at the end"),
            end.believed,
            believed,
        );
        let truth: TruePose = serde_json::from_value(r["true_pose"].clone()).unwrap();
        d.check(
            &format!("robot {i} alive at the end"),
            end.true_pose.alive,
            truth.alive,
        );
    }
    for (mode, on) in [("corrected", true), ("raw", false)] {
        h.state_mut().set_corrections(on);
        settle(h);
        for (i, r) in robots.iter().enumerate() {
            let row = h.state().coverage(i).expect("a coverage row");
            check_row(&mut d, i, &row, &shown(h, i), r, mode);
            let last = match mode {
                "corrected" => series[i].corrected.last(),
                _ => series[i].raw.last(),
            };
            let last = last.expect("the plots have points");
            let plotted = CoverageRow {
                version: row.version,
                ..*last
            };
            d.check(&format!("robot {i} {mode} plots' end"), plotted, row);
        }
        // The figures the web page reports (`ViewerApp::figures`, one source for both) agree
        // too.
        let figures = h.state().figures().expect("the figures are final");
        d.found.extend(
            figure_differences(&figures, json)
                .into_iter()
                .map(|f| format!("{what}: ViewerApp::figures, {mode}: {f}")),
        );
    }
    d.found
}

/// Where two sequences first differ, briefly (a whole log or grid would fill the screen).
fn first_difference<T: PartialEq + std::fmt::Debug>(a: &[T], b: &[T]) -> Option<String> {
    match a.iter().zip(b).position(|(x, y)| x != y) {
        Some(k) => Some(format!(
            "first differs at {k}: {:?} against {:?}",
            a[k], b[k]
        )),
        None if a.len() != b.len() => Some(format!("{} entries against {}", a.len(), b.len())),
        None => None,
    }
}

/// What the two missions the viewer opened hold, compared: they must be the same mission.
fn check_same_mission(recorded: &Mission, ran: &Mission) -> Vec<String> {
    let mut found = Vec::new();
    let mut differ = |what: String, d: Option<String>| {
        if let Some(d) = d {
            found.push(format!(
                "the recording against the app's own run: {what}: {d}"
            ));
        }
    };
    let same = |a: bool| (!a).then(|| "differ".to_string());
    differ("duration".into(), same(recorded.duration == ran.duration));
    differ("TDT".into(), same(recorded.tdt == ran.tdt));
    differ("scenario".into(), same(recorded.scenario == ran.scenario));
    differ("truth".into(), same(recorded.truth == ran.truth));
    // A recording keeps the deliveries, which is what the viewer reads of the radio.
    let delivered: Vec<_> = ran
        .radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { .. }))
        .copied()
        .collect();
    differ(
        "radio deliveries".into(),
        first_difference(&recorded.radio_events, &delivered),
    );
    for (i, (a, b)) in recorded.robots.iter().zip(&ran.robots).enumerate() {
        differ(format!("robot {i} spec"), same(a.spec == b.spec));
        differ(
            format!("robot {i} statements"),
            first_difference(a.log.statements(), b.log.statements()),
        );
        differ(
            format!("robot {i} fixes"),
            first_difference(a.log.applied_fixes(), b.log.applied_fixes()),
        );
        differ(
            format!("robot {i} path"),
            first_difference(&a.path, &b.path),
        );
        differ(
            format!("robot {i} global map"),
            same(a.global_at_end == b.global_at_end),
        );
        differ(
            format!("robot {i} true locations"),
            same(a.true_locations == b.true_locations),
        );
    }
    found
}

/// Asserts what each scenario is there for actually happened in `m`, so the comparison covers it.
fn check_exercised(name: &str, m: &Mission, json: &Value) {
    let fixes: u64 = json["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["counters"]["fixes"].as_u64().unwrap())
        .sum();
    assert!(fixes > 0, "{name}: no robot took a fix");
    let s = &m.scenario;
    match name {
        "terrain" => {
            assert!(!s.world.terrain.is_empty());
            assert_eq!(json["tdt"], "traction");
            let slipped = m.robots.iter().any(|r| {
                r.log
                    .statements()
                    .iter()
                    .any(|st| st.brush.register("traction").is_some_and(|t| t > 1.5))
            });
            assert!(slipped, "{name}: no move sensed the patch's traction");
        }
        "moving" => assert!(!s.world.moving.is_empty()),
        "three" => assert_eq!(m.robots.len(), 3),
        "smoothing" => {
            assert_eq!(json["tdt"], "smoothing");
            // The robots' own model, not the engine's default (which is the full set's 2°).
            assert_ne!(
                m.odometry[0],
                mdl_core::pose_fit::OdometryModel::default(),
                "{name}"
            );
        }
        "kill" => {
            let dead = &json["robots"][1];
            assert_eq!(dead["true_pose"]["alive"], false, "{name}: robot 1 lives");
            let killed_at = 150.0;
            assert!(
                m.duration > killed_at + 100.0,
                "{name}: ended at {}",
                m.duration
            );
            let last = |r: usize| m.robots[r].log.last_time().unwrap().0;
            assert!(
                last(1) <= killed_at,
                "robot 1 took a statement at {} s",
                last(1)
            );
            assert!(
                last(0) > killed_at + 100.0,
                "robot 0 stopped at {} s",
                last(0)
            );
        }
        _ => unreachable!("no scenario {name}"),
    }
}

/// Fails listing every difference, if there is any.
fn assert_none(differences: &[String]) {
    assert!(
        differences.is_empty(),
        "{} difference(s):\n{}",
        differences.len(),
        differences.join("\n")
    );
}

#[test]
fn recordings_and_the_app_show_every_figure_of_run_json() {
    let mut differences = Vec::new();
    for name in SCENARIOS {
        let file = scenario_file(name);
        let seed = seed_of(&file);
        let (json, recording) = cli("figures", name, seed);

        let mut h = open(&file);
        let ran = h.state().mission().unwrap().clone();
        check_exercised(name, &ran, &json);
        differences.extend(check_figures(
            &mut h,
            &json,
            &format!("{name}, the scenario run in the app"),
        ));

        let mut h = open(&recording);
        let recorded = h.state().mission().unwrap().clone();
        differences.extend(check_figures(
            &mut h,
            &json,
            &format!("{name}, the recording"),
        ));
        differences.extend(
            check_same_mission(&recorded, &ran)
                .into_iter()
                .map(|d| format!("{name}: {d}")),
        );
        let _ = std::fs::remove_file(&recording);
    }
    assert_none(&differences);
}

#[test]
fn every_robot_is_drawn_where_run_json_says_it_ended() {
    let mut differences = Vec::new();
    for name in SCENARIOS {
        let file = scenario_file(name);
        let seed = seed_of(&file);
        let (json, recording) = cli("poses", name, seed);
        for path in [&recording, &file] {
            let h = open(path);
            let m = h.state().mission().unwrap();
            for (i, track) in m.robots.iter().enumerate() {
                let end = track.pose_at(m.duration).unwrap();
                let truth: TruePose =
                    serde_json::from_value(json["robots"][i]["true_pose"].clone()).unwrap();
                if end.true_pose != truth {
                    differences.push(format!(
                        "{}: robot {i} is drawn at {:?}, `run --json` has it end at {truth:?}",
                        path.display(),
                        end.true_pose
                    ));
                }
            }
        }
        let _ = std::fs::remove_file(&recording);
    }
    assert_none(&differences);
}

#[test]
fn the_figures_the_web_page_reports_are_those_of_run_json() {
    // What the page run with `?figures` does (scripts/test-viewer.sh compares its report with
    // `run --json` in the browser): the collector shows the mission corrected and raw, and takes
    // every figure of both.
    let name = "three";
    let file = scenario_file(name);
    let (json, recording) = cli("collector", name, seed_of(&file));
    let _ = std::fs::remove_file(&recording);
    let mut h = harness();
    h.state_mut().open_path(file.to_str().unwrap());
    let mut collector = FigureCollector::new();
    let mut figures = None;
    for _ in 0..10_000 {
        h.step();
        match collector.poll(h.state_mut()) {
            Collected::Waiting => {}
            Collected::Done(f) => {
                figures = Some(f);
                break;
            }
            Collected::Failed(e) => panic!("{name}: {e}"),
        }
    }
    let figures = figures.expect("the collector finished");
    // Per robot 14 figures corrected, the 8 map numbers of them (side panel and plots' end)
    // again raw; and 6 of the mission.
    assert_eq!(figures.len(), 6 + 3 * (14 + 8), "{figures:#?}");
    for mode in ["corrected", "raw"] {
        assert!(figures
            .iter()
            .any(|f| f.cli == format!("/robots/2/{mode}/paper_coverage")));
    }
    assert_none(&figure_differences(&figures, &json));
    // And they can differ: another seed's mission is not this one.
    let other = run_cli(&file, seed_of(&file) + 1, &["--json".as_ref()]);
    let other: Value = serde_json::from_str(&other).unwrap();
    assert!(figure_differences(&figures, &other).len() > 20);
    assert!(
        h.state().corrections(),
        "the collector leaves corrections on"
    );
}
