//! Simulator speed: one sonar-ring scan, one move, and one simulated second of 1, 8, 64 and 512
//! robots acting concurrently (the cost per robot-second).
//!
//! `cargo bench --bench sim`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mdl_core::RobotSpec;
use mdl_sim::noise::ErrorModel;
use mdl_sim::world::WorldSpec;
use mdl_sim::{clock, Command, RobotDef, RobotId, Sim, SimConfig, StartPose};

/// A simulation of paper robots (full error set) starting at `starts` in `world`.
fn sim_in(world: WorldSpec, starts: impl IntoIterator<Item = (f64, f64, f64)>) -> Sim {
    let robots = starts
        .into_iter()
        .map(|(x, y, heading_deg)| {
            RobotDef::new(RobotSpec::paper_robot(), StartPose { x, y, heading_deg })
        })
        .collect();
    let (sim, _) = Sim::new(SimConfig {
        errors: ErrorModel::paper(2.0, 0.2),
        seed: 1,
        ..SimConfig::new(world, robots)
    })
    .unwrap();
    sim
}

/// `n` paper robots on a grid 40 apart in an open square world sized to hold them.
fn open_world_with(n: usize) -> Sim {
    let side = (n as f64).sqrt().ceil() as usize;
    let width = 40.0 * side as f64 + 20.0;
    let world = WorldSpec::new(width, width);
    sim_in(
        world,
        (0..n).map(|i| {
            (
                30.0 + 40.0 * (i % side) as f64,
                30.0 + 40.0 * (i / side) as f64,
                10.0 * i as f64,
            )
        }),
    )
}

fn bench_sim(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim");
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(3));

    // The experiment-two world: three objects to echo off.
    let mut one = sim_in(WorldSpec::paper_three_objects(), [(15.0, 15.0, 30.0)]);
    group.bench_function("sonar_ring", |b| {
        b.iter(|| black_box(one.run_together(&[Command::Sonar]).unwrap()))
    });
    let mut forward = true;
    group.bench_function("move", |b| {
        b.iter(|| {
            let d = if forward { 5.0 } else { -5.0 };
            forward = !forward;
            black_box(one.run_together(&[Command::Move { distance: d }]).unwrap())
        })
    });

    // One simulated second of N robots, each cycling sonar, move 3, turn 1.7°, move back, and
    // given its next command the instant the last completes: the cost per robot-second of the
    // simulator alone (clock, physics, sensors, error models; no mapping).
    for n in [1usize, 8, 64, 512] {
        let mut sim = open_world_with(n);
        let cycle = [
            Command::Sonar,
            Command::Move { distance: 3.0 },
            Command::Rotate { angle: 1.7 },
            Command::Move { distance: -3.0 },
        ];
        let mut next: Vec<usize> = (0..n).map(|i| i % cycle.len()).collect();
        for (i, k) in next.iter_mut().enumerate() {
            sim.begin(RobotId(i as u32), &cycle[*k]).unwrap();
            *k = (*k + 1) % cycle.len();
        }
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("robot_second", n), &n, |b, _| {
            b.iter(|| {
                let until = sim.now() + clock::micros(1.0);
                loop {
                    for (robot, reading) in sim.take_completed() {
                        black_box(reading);
                        let k = &mut next[robot.0 as usize];
                        sim.begin(robot, &cycle[*k]).unwrap();
                        *k = (*k + 1) % cycle.len();
                    }
                    if sim.now() >= until {
                        break;
                    }
                    sim.advance(until);
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_sim);
criterion_main!(benches);
