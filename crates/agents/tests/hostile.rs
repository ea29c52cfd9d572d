//! Hostile and huge scenarios: each reproducer of a panic, a hang or an unbounded allocation now
//! gets a clear error naming the key and its range, or a bounded, correct run.

use mdl_agents::limits::{check_scenario_bytes, DEFAULT_SCENARIO_BYTES, MAX_TIME_LIMIT};
use mdl_agents::overrides::{apply, parse_all};
use mdl_agents::{preset, run, Scenario, ScenarioError};
use mdl_core::math;
use mdl_sim::world::{ObstacleSpec, Shape};

fn exp2() -> Scenario {
    preset("exp2-2robots-full").unwrap().unwrap()
}

/// The scenario with `--set`-style overrides applied (validated like a file).
fn with(base: &Scenario, sets: &[&str]) -> Result<Scenario, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    apply(base, &parse_all(&sets).unwrap()).map_err(|e| e.to_string())
}

/// The error message for the overrides, which must be refused.
fn refused(base: &Scenario, sets: &[&str]) -> String {
    match with(base, sets) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn space_fill_steps_that_overflowed_a_move_are_refused_with_their_range() {
    for key in ["fill_step_radii", "fill_shift_radii"] {
        let e = refused(&exp2(), &[&format!("program.space_fill.{key}=1e308")]);
        assert!(
            e.contains(&format!("program.space_fill.{key} is 1e308")) && e.contains("(0, 1000]"),
            "{e}"
        );
    }
}

#[test]
fn the_largest_space_fill_steps_run_without_panicking() {
    let s = with(
        &exp2(),
        &[
            "program.space_fill.fill_step_radii=1000",
            "program.space_fill.fill_shift_radii=1000",
            "program.space_fill.deploy_moves=0",
            "time_limit=40",
        ],
    )
    .unwrap();
    let r = run(&s).unwrap();
    // The closing round takes no time, so the mission ends by its time limit at the latest.
    assert!(r.duration <= 40.0, "{} s", r.duration);
    assert!(r.robots.iter().all(|robot| !robot.log.is_empty()));
}

#[test]
fn sonar_counts_are_refused_before_anything_is_allocated() {
    // Beyond i64: TOML itself cannot hold it, and says so.
    let text = exp2().to_toml_string().replacen(
        "[[robots]]",
        "[[robots]]\nbody = { sonars = 9223372036854775808 }",
        1,
    );
    assert!(Scenario::from_toml_str(&text).is_err());
    // A billion sonars used to abort trying to allocate 40 GB.
    let e = refused(&exp2(), &["robots.0.body.sonars=1000000000"]);
    assert!(
        e.contains("robots[0].body.sonars is 1000000000: must be from 0 to 1024"),
        "{e}"
    );
    assert!(with(&exp2(), &["robots.0.body.sonars=1024"]).is_ok());
}

#[test]
fn a_smear_reach_beyond_the_grid_plans_exactly_as_one_the_size_of_the_grid() {
    // The smear test looks along the grid's axes; past its edge no cell is free, so any reach
    // longer than the grid gives the same plans. A reach of 1e6 units used to loop 1e6 times per
    // occupied cell and axis at every FindRegion.
    let base = with(&exp2(), &["time_limit=150"]).unwrap();
    let huge = run(&with(&base, &["program.space_fill.smear_reach=1e6"]).unwrap()).unwrap();
    let grid = run(&with(&base, &["program.space_fill.smear_reach=100"]).unwrap()).unwrap();
    assert_eq!(huge.duration, grid.duration);
    for (a, b) in huge.robots.iter().zip(&grid.robots) {
        assert_eq!(a.log, b.log);
        assert_eq!(a.corrected, b.corrected);
    }
    let e = refused(&exp2(), &["program.space_fill.smear_reach=1e300"]);
    assert!(e.contains("smear_reach is 1e300"), "{e}");
}

#[test]
fn every_length_angle_and_factor_has_an_upper_bound() {
    for (set, key) in [
        ("world.width=1e300", "world.width"),
        ("world.width=-1", "world.width"),
        ("robots.0.body.radius=1e300", "robots[0].body.radius"),
        ("robots.0.body.max_range=1e300", "robots[0].body.max_range"),
        ("robots.0.speed=1e300", "robots[0].speed"),
        (
            "robots.0.start.heading_deg=1e300",
            "robots[0].start.heading_deg",
        ),
        ("errors.position_error=1e300", "position_error"),
        ("errors.rotation_error_deg=361", "rotation_error_deg"),
        ("errors.movement_error=1e300", "movement_error"),
        ("waypoints.range=1e300", "waypoints.range"),
        ("waypoints.ranging_error=1e300", "waypoints.ranging_error"),
        ("radio.range=1e300", "radio.range"),
        ("radio.latency=1e300", "radio.latency"),
        ("radio.latency=1000001", "radio.latency"),
        ("radio.bandwidth=1e300", "radio.bandwidth"),
        ("team.exchange_period=1e300", "team.exchange_period"),
        (
            "faults.0={ kind = \"kill\", robot = 0, at = 1e300 }",
            "faults[0].at",
        ),
        ("program.space_fill.segment_max=1e300", "segment_max"),
        ("program.space_fill.tunnel_reach=1e300", "tunnel_reach"),
        ("program.space_fill.max_attempts=0", "max_attempts"),
        (
            "world.obstacles.0.rotation_deg=1e300",
            "obstacles[0].rotation_deg",
        ),
        ("time_limit=10000000", "time_limit"),
        ("time_limit=1000000.5", "time_limit"),
    ] {
        let e = refused(&exp2(), &[set]);
        assert!(e.contains(key), "{set}: {e}");
    }
    let trace = preset("exp1-rectangle").unwrap().unwrap();
    for (set, key) in [
        ("program.trace.step=1e300", "program.trace.step"),
        (
            "program.trace.max_turn_deg=720",
            "program.trace.max_turn_deg",
        ),
        (
            "program.trace.approach_heading_deg=1e300",
            "program.trace.approach_heading_deg",
        ),
    ] {
        let e = refused(&trace, &[set]);
        assert!(e.contains(key), "{set}: {e}");
    }
    assert!(with(&exp2(), &[&format!("time_limit={MAX_TIME_LIMIT}")]).is_ok());
    assert!(with(&exp2(), &["radio.latency=1000000"]).is_ok());
}

#[test]
fn a_latency_in_ticks_is_refused_pointing_at_the_latency_in_seconds() {
    // The tick clock's key is gone; an old command line gets told what replaced it.
    let e = refused(&exp2(), &["radio.latency_ticks=5"]);
    assert!(
        e.contains("unknown field `latency_ticks`")
            && e.contains("times are in seconds now: use `latency (seconds)`"),
        "{e}"
    );
}

#[test]
fn a_scenario_text_over_the_limit_is_refused_before_parsing() {
    let e = check_scenario_bytes(DEFAULT_SCENARIO_BYTES as u64 + 1).unwrap_err();
    assert!(matches!(e, ScenarioError::TooLarge { .. }));
    let message = e.to_string();
    assert!(message.contains("MDLSIM_MAX_SCENARIO_MIB"), "{message}");
    // Not TOML at all: were it parsed, the error would be a parse error.
    let huge = "#".repeat(DEFAULT_SCENARIO_BYTES + 1);
    assert!(matches!(
        Scenario::from_toml_str(&huge),
        Err(ScenarioError::TooLarge { .. })
    ));
    assert!(check_scenario_bytes(DEFAULT_SCENARIO_BYTES as u64).is_ok());
}

#[test]
fn too_many_obstacles_are_refused_naming_the_limit_and_how_to_raise_it() {
    let mut s = exp2();
    s.world.obstacles = (0..10_001)
        .map(|i| ObstacleSpec {
            shape: Shape::Rectangle {
                width: 0.1,
                height: 0.1,
            },
            x: 40.0 + (i % 100) as f64 * 0.2,
            y: 40.0 + (i / 100) as f64 * 0.2,
            rotation_deg: 0.0,
        })
        .collect();
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("obstacles is 10001") && e.contains("limits.obstacles = 10000"),
        "{e}"
    );
    assert!(e.contains("--set limits.obstacles"), "{e}");
    s.limits.obstacles = 10_001;
    // Raised, the count passes; the outline points (4 each) are within their own limit.
    assert!(!s
        .validate()
        .is_err_and(|e| e.to_string().contains("limits.")));
}

#[test]
fn a_team_whose_maps_would_not_fit_is_refused_before_the_first_tick() {
    // 500 robots of radius 1 in a 100 × 100 world on a radio that loses 1 % of the copies: each
    // robot could end up with a version of its own of the other 499 maps (7.5 × 10⁹ bytes at 10⁴
    // cells), and the radio's event log would hold 500² events per exchange. The time limit is cut
    // to 2000 s so that what is left without the exchange, mostly 500 robots' history at 512 bytes
    // a second (0.5 GB), fits.
    let mut s = exp2();
    s.radio.loss = 0.01;
    s.time_limit = 2000.0;
    let robot = s.robots[0].clone();
    s.robots = (0..500)
        .map(|i| {
            let mut r = robot.clone();
            r.body.radius = 1.0;
            r.waypoints = 0;
            r.start.x = 10.0 + (i % 25) as f64 * 3.0;
            r.start.y = 20.0 + (i / 25) as f64 * 3.0;
            r
        })
        .collect();
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("estimated memory") && e.contains("limits.memory_mib = 4096"),
        "{e}"
    );
    // On a radio that reaches everyone intact the robots share each broadcast's map (three
    // versions a sender at most: 4.5 × 10⁷ bytes), and the team fits.
    let mut reliable = s.clone();
    reliable.radio.loss = 0.0;
    assert!(!reliable
        .validate()
        .is_err_and(|e| e.to_string().contains("limits.")));
    // Without the map exchange the team fits.
    s.team.exchange_period = 0.0;
    assert!(!s
        .validate()
        .is_err_and(|e| e.to_string().contains("limits.")));
}

/// Every message of an error and of its sources, outermost first.
fn chain(e: &dyn std::error::Error) -> Vec<String> {
    let mut out = vec![e.to_string()];
    let mut next = e.source();
    while let Some(s) = next {
        out.push(s.to_string());
        next = s.source();
    }
    out
}

#[test]
fn validation_errors_say_each_thing_once() {
    // A front end that prints the whole chain (`anyhow`'s `{:#}`, the Python module) used to show
    // "world.width: …: width: …" and the like: a wrapper printed its inner error and also gave it
    // as its source.
    let mut cases: Vec<Scenario> = Vec::new();
    let mut s = exp2();
    s.world.width = -1.0;
    cases.push(s);
    let mut s = exp2();
    s.errors.position_error = -1.0;
    cases.push(s);
    let mut s = exp2();
    let mut errors = s.errors.clone();
    errors.rotation_error_deg = 400.0;
    s.robots[1].errors = Some(errors);
    cases.push(s);
    let mut s = exp2();
    let mut spec = s.robots[0].robot_spec();
    spec.configs[0].radius = -1.0;
    s.robots[0].spec = Some(spec);
    cases.push(s);
    let mut s = exp2();
    s.radio.loss = 2.0;
    cases.push(s);
    for s in cases {
        let e = s.validate().unwrap_err();
        let parts = chain(&e);
        for inner in &parts[1..] {
            assert!(
                !parts[0].contains(inner.as_str()),
                "the chain repeats itself: {parts:?}"
            );
        }
    }
}

/// A circle of `n` points about (cx, cy); with `cross` its last two points swap, so two edges
/// near the end cross.
fn circle(n: usize, cx: f64, cy: f64, r: f64, cross: bool) -> ObstacleSpec {
    let mut points: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            [r * math::cos(a), r * math::sin(a)]
        })
        .collect();
    if cross {
        points.swap(n - 2, n - 3);
    }
    ObstacleSpec {
        shape: Shape::Polygon { points },
        x: cx,
        y: cy,
        rotation_deg: 0.0,
    }
}

#[test]
fn a_hundred_thousand_point_polygon_validates_in_one_sweep() {
    // The self-intersection check compared every pair of edges: 10⁵ points took minutes.
    let mut s = preset("exp1-rectangle").unwrap().unwrap();
    s.world.obstacles = vec![circle(100_000, 50.0, 50.0, 20.0, false)];
    s.validate().unwrap();
    s.world.obstacles = vec![circle(100_000, 50.0, 50.0, 20.0, true)];
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("world.obstacles[0].points: polygon is self-intersecting"),
        "{e}"
    );
}

#[test]
fn messages_on_the_air_for_a_long_latency_count_towards_the_memory_limit() {
    // Every exchange within the latency leaves a map in the air: with 10⁵ s of latency and an
    // exchange every second, 10⁵ + 1 maps per robot, 3 bytes a cell: 6.0 × 10⁹ bytes (5.6 GiB)
    // for two robots at 10⁴ cells, over the default 4 GiB. The rest of the estimate is small:
    // 2 × 10⁵ s of history at 512 bytes a second (98 MiB) and 4 × 10⁵ radio events.
    let base = with(&exp2(), &["time_limit=100000", "team.exchange_period=1"]).unwrap();
    assert_eq!(base.grid().unwrap().cells(), 10_000);
    let e = refused(&base, &["radio.latency=100000"]);
    assert!(
        e.contains("estimated memory") && e.contains("limits.memory_mib = 4096"),
        "{e}"
    );
    // The same mission with a short latency (the default 10 ms: one map in the air per robot), or
    // exchanging rarely (every 1000 s: 101 maps per robot, 6 MB), fits; so does the long latency
    // with the memory limit raised above the estimate.
    assert_eq!(base.radio.latency, 0.01);
    assert!(with(&base, &["radio.latency=1"]).is_ok());
    assert!(with(
        &base,
        &["radio.latency=100000", "team.exchange_period=1000"]
    )
    .is_ok());
    assert!(with(&base, &["radio.latency=100000", "limits.memory_mib=8192"]).is_ok());
    // Half the latency halves the maps in the air: 3.0 × 10⁹ bytes, which fits.
    assert!(with(&base, &["radio.latency=50000"]).is_ok());
}
