//! Whole missions per iteration: experiment one (the paper robot tracing the rectangle or the potato)
//! and experiment two (2 or 3 robots space-filling the three-object world, exchanging maps), all
//! under the full error set: simulation, recording, painting, fusion, scoring.
//!
//! `cargo bench --bench mission`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mdl_agents::{run, Scenario};
use mdl_sim::world::PaperShape;

fn bench_mission(c: &mut Criterion) {
    let mut group = c.benchmark_group("mission");
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(5));
    group.throughput(Throughput::Elements(1));
    let mut seed = 0;
    for shape in [PaperShape::Rectangle, PaperShape::Potato] {
        group.bench_function(format!("experiment_one/{shape:?}"), |b| {
            b.iter(|| {
                seed += 1;
                let s = Scenario::paper_experiment_one(shape, 2.0, 0.25, "linear", seed);
                black_box(run(&s).unwrap())
            })
        });
    }
    for robots in [2usize, 3] {
        group.bench_function(format!("experiment_two/{robots}_robots"), |b| {
            b.iter(|| {
                seed += 1;
                let s = Scenario::paper_experiment_two(robots, 2.0, 0.25, "linear", seed);
                black_box(run(&s).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_mission);
criterion_main!(benches);
