//! Painter Ψ throughput: a log of sonar-ring statements painted into 100², 1000² and 4000² maps of
//! the same 100 × 100 world, beside a memset of the same map's bands (the memory-speed ceiling).
//! Throughput is in cells written (b1 and b2 both, like the memset), so the two compare directly.
//!
//! `cargo bench --bench painter`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mdl_core::log::MdlLog;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::{ActionReaction, GridSpec, LocalMap, Mds, Position, RobotSpec, Time};

/// A deterministic log of `n` sonar-ring statements wandering over the world; about two beams in
/// three return an echo.
fn sonar_log(n: usize) -> MdlLog {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut log = MdlLog::new();
    for t in 0..n {
        let (x, y, th) = (
            10.0 + 80.0 * next(),
            10.0 + 80.0 * next(),
            std::f64::consts::TAU * next(),
        );
        let ranges = (0..8)
            .map(|_| (next() < 0.67).then(|| 3.0 + 26.0 * next()))
            .collect();
        log.append(Mds::new(
            Time(t as f64),
            Position::pose(x, y, th),
            ActionReaction::SonarRing { ranges },
        ))
        .unwrap();
    }
    log
}

fn bench_painter(c: &mut Criterion) {
    let painter = Painter::new(&RobotSpec::paper_robot()).unwrap();
    let mut group = c.benchmark_group("paint_sonar");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(3));
    // Fewer statements on finer grids keeps each iteration in the milliseconds.
    for (cells, statements) in [(100u32, 2000usize), (1000, 200), (4000, 20)] {
        let spec = GridSpec::square(100.0, cells).unwrap();
        let log = sonar_log(statements);
        let mut map = LocalMap::new(spec).unwrap();
        let written = painter
            .paint_range(&log, 0..log.len(), PaintMode::Raw, &mut map)
            .cells_written;
        group.throughput(Throughput::Elements(written));
        group.bench_with_input(
            BenchmarkId::new("painter", format!("{cells}x{cells}")),
            &log,
            |b, log| {
                b.iter(|| {
                    painter.paint_range(black_box(log), 0..log.len(), PaintMode::Raw, &mut map)
                })
            },
        );
        // The ceiling: writing the same two bands of the whole map at memset speed.
        let mut occupancy = vec![0u8; spec.cells()];
        let mut known = vec![0u8; spec.cells()];
        group.throughput(Throughput::Elements(spec.cells() as u64));
        group.bench_function(
            BenchmarkId::new("memset", format!("{cells}x{cells}")),
            |b| {
                b.iter(|| {
                    occupancy.fill(black_box(255));
                    known.fill(black_box(1));
                    black_box((&occupancy, &known));
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_painter);
criterion_main!(benches);
