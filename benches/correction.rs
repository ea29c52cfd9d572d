//! The cost of one fix under each correction engine, at the end of logs of 100, 1,000 and 10,000
//! statements: a robot driving a square-ish random walk (moves, turns, sonar rings, a waypoint
//! answer every tenth statement, a fix every fiftieth). The smoothing engine re-solves the whole
//! log at each fix, so its cost grows with the log; the TDTs only touch the block since the last
//! fix.
//!
//! `cargo bench --bench correction`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::math;
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, Mds, Position, Time, WaypointAnswer};

/// A log of `n` statements with its fixes, the last fix not yet applied: (log, at, fixed).
fn journey(n: usize, engine: &TdtKind) -> (MdlLog, usize, FixedPose) {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut log = MdlLog::new();
    let (mut x, mut y, mut h) = (50.0, 50.0, 0.0f64);
    let (mut tx, mut ty, mut th) = (50.0, 50.0, 0.0f64);
    let mut pending = None;
    for i in 0..n {
        // Every statement records the pose the robot believed it had when the command began.
        let at = (x, y, h);
        let ar = match i % 10 {
            0 | 4 | 7 => {
                let d = 2.0 + 3.0 * next();
                let short = 0.3 * d * next();
                (tx, ty) = (
                    tx + (d - short) * math::cos(th),
                    ty + (d - short) * math::sin(th),
                );
                (x, y) = (x + d * math::cos(h), y + d * math::sin(h));
                ActionReaction::Move {
                    commanded: d,
                    reported: Some(d),
                }
            }
            2 | 8 => {
                let a = (next() - 0.5) * 2.0;
                h += a;
                th += a + (next() - 0.5) * 0.02;
                ActionReaction::Rotate {
                    commanded: a,
                    reported: Some(a),
                }
            }
            9 => {
                let w = (tx + 10.0, ty + 5.0);
                let answer = WaypointAnswer {
                    waypoint: (i / 50) as u32,
                    locked_x: w.0,
                    locked_y: w.1,
                    range: math::hypot(w.0 - tx, w.1 - ty),
                    bearing: math::atan2(w.1 - ty, w.0 - tx) - th,
                };
                let a = h + answer.bearing;
                if i % 50 == 49 {
                    pending = Some((
                        i,
                        FixedPose {
                            x: w.0 - answer.range * math::cos(a),
                            y: w.1 - answer.range * math::sin(a),
                            rotation: None,
                        },
                    ));
                }
                ActionReaction::WaypointFix {
                    answer: Some(answer),
                }
            }
            _ => ActionReaction::SonarRing {
                ranges: vec![Some(10.0); 8],
            },
        };
        log.append(Mds::new(
            Time(i as f64),
            Position::pose(at.0, at.1, at.2),
            ar,
        ))
        .unwrap();
        if let Some((at, fixed)) = pending.take() {
            if at + 50 < n {
                log.apply_fix(at, fixed, engine).unwrap();
            } else {
                pending = Some((at, fixed));
            }
        }
    }
    let (at, fixed) = pending.expect("a fix near the end");
    (log, at, fixed)
}

fn bench_fix(c: &mut Criterion) {
    let mut group = c.benchmark_group("fix");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(3));
    for n in [100usize, 1_000, 10_000] {
        for name in ["scaled-stepped", "heading", "smoothing"] {
            let engine = TdtKind::from_name(name).unwrap();
            let (log, at, fixed) = journey(n, &engine);
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter_batched(
                    || log.clone(),
                    // The log is handed back so that dropping it is not timed.
                    |mut log| {
                        black_box(log.apply_fix(at, fixed, &engine).unwrap());
                        log
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_fix);
criterion_main!(benches);
