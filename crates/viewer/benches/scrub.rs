//! Frame time of the viewer on the stress scenario (8 robots, 1000 × 1000 cells,
//! scenarios/stress-8robots-1000.toml): what one frame costs while playing forward, after a jump
//! back in time (one frame's slice of the repaint), and a whole UI frame (layout, the map
//! pictures, no GPU) while playing. The mission itself is run once before measuring.
//!
//! `cargo bench -p mdl-viewer --bench scrub`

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

/// Every robot's map settled at `tick`.
fn maps_at(m: &Mission, tick: u64) -> Vec<TimedMap> {
    let blank = LocalMap::new(m.grid).unwrap();
    m.robots
        .iter()
        .map(|r| {
            let mut t = TimedMap::new(blank.clone(), m.tdt.clone(), PaintMode::Corrected);
            t.set_target(r, r.statements_until(tick), PaintMode::Corrected, &m.tdt);
            t.finish(&r.painter);
            t
        })
        .collect()
}

/// One frame of map work: every robot moved to `tick` and painted within its share of the budget.
fn frame(m: &Mission, maps: &mut [TimedMap], tick: u64) {
    let share = DEFAULT_PAINT_BUDGET / m.robots.len() as u64;
    for (r, t) in m.robots.iter().zip(maps) {
        t.set_target(r, r.statements_until(tick), PaintMode::Corrected, &m.tdt);
        t.step(&r.painter, share);
    }
}

fn bench(c: &mut Criterion) {
    let m = mission();
    let statements: usize = m.robots.iter().map(|r| r.log.len()).sum();
    eprintln!(
        "stress mission: {} robots, {} x {} cells, {} ticks, {statements} statements",
        m.robots.len(),
        m.grid.width,
        m.grid.height,
        m.end_tick
    );
    let mid = m.end_tick / 2;
    let at_mid = maps_at(&m, mid);
    let mut g = c.benchmark_group("scrub 8 robots 1000x1000");
    g.sample_size(20);
    g.bench_function("frame: play forward 10 ticks", |b| {
        b.iter_batched(
            || at_mid.clone(),
            |mut maps| frame(&m, &mut maps, mid + 10),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("frame: first slice after a jump back", |b| {
        b.iter_batched(
            || at_mid.clone(),
            |mut maps| frame(&m, &mut maps, mid / 2),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("whole repaint at the end (unbudgeted, for scale)", |b| {
        b.iter(|| maps_at(&m, m.end_tick))
    });
    let mut app = ViewerApp::default();
    app.open(m.clone());
    app.set_tick(0);
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(|ui, app: &mut ViewerApp| app.ui(ui), app);
    h.step();
    let mut tick = 0;
    g.bench_function("ui frame while playing (10 ticks a frame)", |b| {
        b.iter(|| {
            tick = (tick + 10) % (m.end_tick + 1);
            h.state_mut().set_tick(tick);
            h.step();
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
