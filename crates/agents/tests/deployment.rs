//! Deployment in a world larger than experiment two's (issue 15): the robots place the waypoints
//! they carry so that the area they map lies within waypoint range of a locked waypoint, even the
//! robots that start beyond the range of every waypoint.

use mdl_agents::{run, MissionResult, Scenario};
use mdl_core::grid::OCCUPIED;
use mdl_core::math;

fn large_world(seed: u64) -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/large-world.toml"
    );
    let mut s = Scenario::from_file(std::path::Path::new(path)).unwrap();
    s.seed = seed;
    s
}

/// Whether the straight line from `a` to `b` crosses no occupied cell of the truth (sampled every
/// quarter cell): the grid's version of the simulator's line of sight.
fn clear_line(r: &MissionResult, a: [f64; 2], b: [f64; 2]) -> bool {
    let spec = &r.truth.spec;
    let d = math::hypot(b[0] - a[0], b[1] - a[1]);
    let n = (d / (0.25 * spec.resolution)).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let t = k as f64 / n as f64;
        let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        spec.cell_of(x, y)
            .is_none_or(|(ix, iy)| r.truth.occupied[spec.index(ix, iy)] != OCCUPIED)
    })
}

/// Of the truly free cells some robot's global map knows (the mapped area), the share whose centre
/// lies within `range` of a locked waypoint, in line of sight: where a robot mapping there can
/// be answered.
fn mapped_area_in_range(r: &MissionResult, range: f64) -> f64 {
    let spec = &r.truth.spec;
    let locked: Vec<[f64; 2]> = r
        .waypoints
        .iter()
        .filter(|w| w.locked.is_some())
        .map(|w| [w.x, w.y])
        .collect();
    let (mut mapped, mut covered) = (0usize, 0usize);
    for iy in 0..spec.height {
        for ix in 0..spec.width {
            let i = spec.index(ix, iy);
            if r.truth.occupied[i] == OCCUPIED || r.robots.iter().all(|x| x.global.known[i] == 0) {
                continue;
            }
            mapped += 1;
            let c = spec.cell_center(ix, iy);
            let c = [c.0, c.1];
            if locked
                .iter()
                .any(|w| math::hypot(w[0] - c[0], w[1] - c[1]) <= range && clear_line(r, *w, c))
            {
                covered += 1;
            }
        }
    }
    covered as f64 / mapped.max(1) as f64
}

/// The share of the truly free cells some robot's global map knows.
fn free_known(r: &MissionResult) -> f64 {
    let free = r.truth.occupied.iter().filter(|&&t| t != OCCUPIED).count();
    let known = (0..r.truth.occupied.len())
        .filter(|&i| {
            r.truth.occupied[i] != OCCUPIED && r.robots.iter().any(|x| x.global.known[i] == 1)
        })
        .count();
    known as f64 / free.max(1) as f64
}

#[test]
fn deployed_waypoints_cover_the_area_mapped_in_the_large_world() {
    // The world is 150 x 100 (experiment two's is 100 x 100); the outer robots start 60 units
    // from the origin waypoint, beyond its range of 35. Measured on seeds 0-9: 21-27 of the 32
    // carried waypoints placed (each robot 3-8), every one locked, 100.0 % of the mapped free
    // cells in range, 99.8-100 % of the free space mapped.
    for seed in 0..3 {
        let s = large_world(seed);
        assert!(s.world.width * s.world.height > 100.0 * 100.0);
        let r = run(&s).unwrap();
        for (i, robot) in r.robots.iter().enumerate() {
            assert!(
                robot.counters.deployed >= 3,
                "seed {seed}: robot {i} placed {} of 8",
                robot.counters.deployed
            );
        }
        assert!(
            r.waypoints.iter().all(|w| w.locked.is_some()),
            "seed {seed}: an unlocked waypoint"
        );
        let known = free_known(&r);
        assert!(
            known > 0.99,
            "seed {seed}: {known:.3} of the free space mapped"
        );
        let covered = mapped_area_in_range(&r, s.waypoints.range);
        assert!(
            covered > 0.99,
            "seed {seed}: {covered:.3} of the mapped area in waypoint range"
        );
    }
}

#[test]
#[ignore = "a measurement: cargo test --release -p mdl-agents --test deployment -- --ignored --nocapture"]
fn measure_deployment_in_the_large_world() {
    let seeds: u64 = std::env::var("SEEDS").map_or(10, |s| s.parse().unwrap());
    let off = std::env::var("OFF").is_ok();
    for seed in 0..seeds {
        let mut s = large_world(seed);
        s.program.space_fill.deploy_while_filling = !off;
        let r = run(&s).unwrap();
        let placed: u64 = r.robots.iter().map(|x| x.counters.deployed).sum();
        let locked = r.waypoints.iter().filter(|w| w.locked.is_some()).count();
        let per_robot: Vec<u64> = r.robots.iter().map(|x| x.counters.deployed).collect();
        println!(
            "seed {seed}: placed {placed} {per_robot:?}, locked {locked} of {}, mapped area in range {:.3} ({:.3} of the free space), end {:?} at {:.0}",
            r.waypoints.len(),
            mapped_area_in_range(&r, s.waypoints.range),
            free_known(&r),
            r.end,
            r.duration
        );
    }
}
