//! The heterogeneous team (§3.3.1): a wall with a gap 14 wide splits the world; only the small
//! robot (radius 2.5) fits, the large one (radius 8) reports the gap as a tunnel. Over a fixed
//! seed range, the region behind the gap is mapped, by the small robot.

use mdl_agents::{run, MissionResult, Scenario};

/// Seeds 0..SEEDS, a fixed range.
const SEEDS: u64 = 16;
/// The wall's east face: east of it lies the region behind the gap.
const EAST: f64 = 62.0;

/// Fraction of the truly free cells east of the wall that a map knows.
fn east_known_fraction(r: &MissionResult, known: &[u8]) -> f64 {
    let spec = r.truth.spec;
    let (mut free, mut seen) = (0usize, 0usize);
    for iy in 0..spec.height {
        for ix in 0..spec.width {
            let (x, _) = spec.cell_center(ix, iy);
            let i = spec.index(ix, iy);
            if x > EAST + 1.0 && r.truth.occupied[i] == 0 {
                free += 1;
                seen += known[i] as usize;
            }
        }
    }
    seen as f64 / free as f64
}

#[test]
fn the_region_behind_the_gap_is_mapped_by_the_small_robot() {
    let mut mapped_by_small = 0;
    let mut tunnels_reported = 0;
    let mut report = String::new();
    for seed in 0..SEEDS {
        let r = run(&Scenario::heterogeneous_gap(seed)).unwrap();
        let (large, small) = (&r.robots[0], &r.robots[1]);
        assert_eq!(large.spec.configs[0].radius, 8.0);
        assert_eq!(small.spec.configs[0].radius, 2.5);
        // The large body never gets through: its centre stays west of the wall's west face (it
        // can push into the gap's mouth only up to x = 58 − √(8² − 7²) ≈ 54.1).
        let furthest = large
            .path
            .iter()
            .map(|p| p.true_pose.x)
            .fold(f64::MIN, f64::max);
        assert!(
            furthest < 58.0,
            "seed {seed}: the large robot's centre reached x = {furthest}"
        );
        let small_east = east_known_fraction(&r, small.corrected.known());
        let large_east = east_known_fraction(&r, large.corrected.known());
        report += &format!("seed {seed}: small {small_east:.2}, large {large_east:.2}\n");
        // The large robot sees a little of the east side through the gap, never most of it.
        assert!(
            large_east < 0.4,
            "seed {seed}: large robot knows {large_east}"
        );
        if small_east >= 0.5 {
            mapped_by_small += 1;
        }
        if large.counters.tunnels_found > 0 && small.counters.tunnels_heard > 0 {
            tunnels_reported += 1;
        }
    }
    // Measured: 13 of 16 seeds; the bound leaves a margin of two.
    assert!(
        mapped_by_small >= 11,
        "the small robot mapped half the east side in only {mapped_by_small} of {SEEDS} seeds:\n{report}"
    );
    assert!(
        tunnels_reported >= 12,
        "the large robot reported a tunnel the small one heard in only {tunnels_reported} seeds"
    );
}
