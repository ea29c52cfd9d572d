//! Frame time of the viewer on the stress scenario (8 robots, 1000 × 1000 cells,
//! scenarios/stress-8robots-1000.toml). The map work of one frame (playing forward; the first
//! slice of the repaint after a jump back), and whole UI frames (layout, map pictures, coverage
//! numbers; no GPU) while playing, right after a jump back and right after a TDT switch. The
//! mission itself is run once before measuring. Before the measurements it prints how many frames
//! a jump back and a TDT switch take to settle, and the longest of those frames.
//!
//! `cargo bench -p mdl-viewer --bench scrub`

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use egui_kittest::Harness;
use mdl_core::paint::PaintMode;
use mdl_core::LocalMap;
use mdl_viewer::app::DEFAULT_PAINT_BUDGET;
use mdl_viewer::{Mission, TimedMap, ViewerApp};

const STRESS: &str = include_str!("../../../scenarios/stress-8robots-1000.toml");

fn mission() -> Mission {
    let scenario = mdl_agents::Scenario::from_toml_str(STRESS).expect("the stress scenario parses");
    Mission::run("stress-8robots-1000", scenario).expect("the stress scenario runs")
}

/// Every robot's map settled at `time` (seconds).
fn maps_at(m: &Mission, time: f64) -> Vec<TimedMap> {
    let blank = LocalMap::new(m.grid).unwrap();
    m.robots
        .iter()
        .map(|r| {
            let mut t = TimedMap::new(blank.clone(), m.tdt.clone(), PaintMode::Corrected);
            t.set_target(r, r.statements_until(time), PaintMode::Corrected, &m.tdt);
            t.finish(&r.painter);
            t
        })
        .collect()
}

/// One frame of map work: every robot moved to `time` (seconds) and painted within its share of
/// the budget.
fn frame(m: &Mission, maps: &mut [TimedMap], time: f64) {
    let share = DEFAULT_PAINT_BUDGET / m.robots.len() as u64;
    for (r, t) in m.robots.iter().zip(maps) {
        t.set_target(r, r.statements_until(time), PaintMode::Corrected, &m.tdt);
        t.step(&r.painter, share);
    }
}

type App = Harness<'static, ViewerApp>;

/// The viewer on the mission at `time` (seconds), settled, at the size of the README's screenshots.
fn app_at(m: &Mission, time: f64) -> App {
    let mut app = ViewerApp::default();
    app.open(m.clone());
    app.set_time(time);
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .build_ui_state(|ui, app: &mut ViewerApp| app.ui(ui), app);
    settle(&mut h);
    h
}

/// Runs frames until the viewer has settled: how many, and the longest.
fn settle(h: &mut App) -> (usize, Duration) {
    let mut longest = Duration::ZERO;
    for frames in 1..=10_000 {
        let t = Instant::now();
        h.step();
        longest = longest.max(t.elapsed());
        if h.state().is_settled() {
            return (frames, longest);
        }
    }
    panic!("the viewer did not settle in 10,000 frames");
}

fn bench(c: &mut Criterion) {
    let m = mission();
    let statements: usize = m.robots.iter().map(|r| r.log.len()).sum();
    let fixes: usize = m.robots.iter().map(|r| r.log.registry_points().len()).sum();
    eprintln!(
        "stress mission: {} robots, {} x {} cells, {:.1} s, {statements} statements, {fixes} fixes",
        m.robots.len(),
        m.grid.width,
        m.grid.height,
        m.duration
    );
    let end = m.duration;
    let mid = end / 2.0;

    // Frames to settle, and the longest of them, as a person would meet them.
    let mut h = app_at(&m, end);
    h.state_mut().set_time(mid);
    let (frames, longest) = settle(&mut h);
    eprintln!(
        "jump back from the end to {mid:.1} s: settled after {frames} frames, longest {longest:.1?}"
    );
    h.state_mut().set_tdt("stepped").unwrap();
    let (frames, longest) = settle(&mut h);
    eprintln!(
        "TDT linear -> stepped at {mid:.1} s: settled after {frames} frames, longest {longest:.1?}"
    );
    h.state_mut().set_corrections(false);
    let (frames, longest) = settle(&mut h);
    eprintln!(
        "corrections off at {mid:.1} s: settled after {frames} frames, longest {longest:.1?}"
    );

    let at_mid = maps_at(&m, mid);
    let mut g = c.benchmark_group("scrub 8 robots 1000x1000");
    g.sample_size(20);
    g.bench_function("map work: play forward 10 s", |b| {
        b.iter_batched(
            || at_mid.clone(),
            |mut maps| frame(&m, &mut maps, mid + 10.0),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("map work: first slice after a jump back", |b| {
        b.iter_batched(
            || at_mid.clone(),
            |mut maps| frame(&m, &mut maps, mid / 2.0),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("whole repaint at the end (unbudgeted, for scale)", |b| {
        b.iter(|| maps_at(&m, end))
    });

    let mut h = app_at(&m, 0.0);
    let mut time = 0.0;
    g.bench_function("ui frame while playing (10 s a frame)", |b| {
        b.iter(|| {
            time = if time + 10.0 > end { 0.0 } else { time + 10.0 };
            h.state_mut().set_time(time);
            h.step();
        })
    });
    let mut h = app_at(&m, end);
    let mut back = false;
    g.bench_function(
        "ui frame: first after a jump between the end and the middle",
        |b| {
            b.iter(|| {
                back = !back;
                h.state_mut().set_time(if back { mid } else { end });
                h.step();
            })
        },
    );
    let mut h = app_at(&m, end);
    let mut stepped = false;
    g.bench_function("ui frame: first after a TDT switch", |b| {
        b.iter(|| {
            stepped = !stepped;
            let tdt = if stepped { "stepped" } else { "linear" };
            h.state_mut().set_tdt(tdt).unwrap();
            h.step();
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
