//! Fusion Γ throughput, in cells × maps per second, beside the fastest thing that reads the same
//! bytes: a plain sum of every b1 and b2 byte of the same maps. Fusion has to read exactly those
//! bytes, so the ratio says how close it gets to memory speed.
//!
//! Run with `cargo bench --bench fusion`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mdl_core::fusion::Fusion;
use mdl_core::robot_id::RobotId;
use mdl_core::{GlobalMap, GridSpec, LocalMap};

const SIDE: u32 = 1000;

/// splitmix64: deterministic content without a dependency.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A local map with about half its cells known, each known cell free or occupied at random.
fn local_map(spec: GridSpec, seed: u64) -> LocalMap {
    let n = spec.cells();
    let mut state = seed;
    let (mut occ, mut known) = (vec![0u8; n], vec![0u8; n]);
    for (o, k) in occ.iter_mut().zip(known.iter_mut()) {
        let r = next(&mut state);
        if r & 1 == 1 {
            *k = 1;
            *o = if r & 2 == 2 { 255 } else { 0 };
        }
    }
    LocalMap::from_bands(spec, occ, known, vec![0; n]).expect("valid bands")
}

/// Wrapping sum of every byte, as fast as plain Rust gets it: 64 u16 lanes are filled from 256 rows
/// of 64 bytes (255 · 256 < 2¹⁶, so no lane overflows) and widened to u64 once per 16 KiB, so the
/// inner loop is a load, a zero-extension and an add per 8 bytes, all in vector registers.
fn byte_sum(bufs: &[&[u8]]) -> u64 {
    const LANES: usize = 64;
    const ROWS: usize = 256;
    let mut total = 0u64;
    let mut lanes = [0u16; LANES];
    for buf in bufs {
        let blocks = buf.chunks_exact(LANES * ROWS);
        let rest = blocks.remainder();
        for block in blocks {
            lanes.fill(0);
            for row in block.chunks_exact(LANES) {
                for (l, &b) in lanes.iter_mut().zip(row) {
                    *l += b as u16;
                }
            }
            let s: u64 = lanes.iter().map(|&l| l as u64).sum();
            total = total.wrapping_add(s);
        }
        let s: u64 = rest.iter().map(|&b| b as u64).sum();
        total = total.wrapping_add(s);
    }
    total
}

fn bench_fusion(c: &mut Criterion) {
    let spec = GridSpec::square(100.0, SIDE).expect("valid spec");
    let cells = spec.cells() as u64;
    let all: Vec<LocalMap> = (0..32).map(|i| local_map(spec, 1 + i)).collect();
    let mut group = c.benchmark_group("fusion");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for n in [2usize, 8, 32] {
        let maps: Vec<(RobotId, &LocalMap)> = all[..n]
            .iter()
            .enumerate()
            .map(|(i, m)| (RobotId(i as u32), m))
            .collect();
        let bufs: Vec<&[u8]> = maps
            .iter()
            .flat_map(|(_, m)| [m.occupancy(), m.known()])
            .collect();
        group.throughput(Throughput::Elements(cells * n as u64));
        let fusion = Fusion::new();
        let mut out = GlobalMap::new(spec).expect("valid spec");
        group.bench_with_input(BenchmarkId::new("fuse", n), &maps, |b, maps| {
            b.iter(|| {
                fusion
                    .fuse_into(black_box(maps), &mut out)
                    .expect("same grid");
                black_box(&out);
            })
        });
        group.bench_with_input(BenchmarkId::new("byte_sum", n), &bufs, |b, bufs| {
            b.iter(|| black_box(byte_sum(black_box(bufs))))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_fusion);
criterion_main!(benches);
