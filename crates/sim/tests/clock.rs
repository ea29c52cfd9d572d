//! The simulated clock: commands take the time their length, angle and the robot's speed say, robots
//! that drive at once meet where and when continuous motion would put them (within a sub-step), and
//! a teammate crossing a robot's path stops it short without the two bodies ever overlapping.

use std::f64::consts::FRAC_PI_2;

use mdl_core::math;
use mdl_core::RobotSpec;
use mdl_sim::clock::micros;
use mdl_sim::io::{Command, Reading, RobotId};
use mdl_sim::noise::ErrorModel;
use mdl_sim::sim::{RobotDef, Sim, SimConfig, StartPose, TruthAccess};
use mdl_sim::world::WorldSpec;

/// The sub-step the scenarios default to, seconds.
const SUBSTEP: f64 = 0.1;
/// Two paper robots touch when their centres are this far apart (radius 5 each).
const TOUCH: f64 = 10.0;

/// A paper robot (radius 5) at `(x, y)` facing `heading_deg`, driving at `speed`.
fn paper(x: f64, y: f64, heading_deg: f64, speed: f64) -> RobotDef {
    RobotDef {
        speed,
        ..RobotDef::new(RobotSpec::paper_robot(), StartPose { x, y, heading_deg })
    }
}

/// `robots` in the empty world with no errors and a 0.1 s sub-step.
fn build(robots: Vec<RobotDef>) -> (Sim, TruthAccess) {
    let config = SimConfig {
        errors: ErrorModel::none(),
        substep: SUBSTEP,
        ..SimConfig::new(WorldSpec::new(100.0, 100.0), robots)
    };
    assert_eq!(config.robots[0].spec.configs[0].radius, TOUCH / 2.0);
    Sim::new(config).unwrap()
}

fn xy(sim: &Sim, truth: &TruthAccess, robot: u32) -> (f64, f64) {
    let p = sim.true_pose(RobotId(robot), truth);
    (p.x, p.y)
}

fn gap(sim: &Sim, truth: &TruthAccess) -> f64 {
    let (a, b) = (xy(sim, truth, 0), xy(sim, truth, 1));
    math::hypot(a.0 - b.0, a.1 - b.1)
}

fn moved(reading: &Reading) -> (f64, f64, bool) {
    match *reading {
        Reading::Moved {
            commanded,
            reported,
            bumped,
            ..
        } => (commanded, reported, bumped),
        ref other => panic!("not a move: {other:?}"),
    }
}

/// Gives robots 0 and 1 their commands at once and runs the clock one sub-step at a time (the
/// boundaries the sim sub-steps on, so watching changes nothing) until both complete, checking at
/// every sub-step that the bodies do not overlap. Returns each reading with the time it completed.
fn watch_two(sim: &mut Sim, truth: &TruthAccess, commands: [Command; 2]) -> [(Reading, f64); 2] {
    for (i, c) in commands.iter().enumerate() {
        sim.begin(RobotId(i as u32), c).unwrap();
    }
    let mut done: [Option<(Reading, f64)>; 2] = [None, None];
    let step = micros(SUBSTEP);
    while done.iter().any(Option::is_none) {
        assert!(sim.time() < 1000.0, "the commands never complete");
        let next = (sim.now() / step + 1) * step;
        sim.advance(next);
        let d = gap(sim, truth);
        assert!(
            d >= TOUCH - 1e-6,
            "overlap at {} s: centres {d} apart",
            sim.time()
        );
        for (robot, reading) in sim.take_completed() {
            done[robot.0 as usize] = Some((reading, sim.time()));
        }
    }
    done.map(Option::unwrap)
}

#[test]
fn robots_driving_head_on_meet_in_the_middle_when_the_gap_closes() {
    let robots = || vec![paper(20.0, 50.0, 0.0, 1.0), paper(80.0, 50.0, 180.0, 1.0)];
    let forward = Command::Move { distance: 100.0 };

    let (mut sim, truth) = build(robots());
    let readings = sim
        .run_together(&[forward.clone(), forward.clone()])
        .unwrap();
    for r in &readings {
        let (commanded, reported, bumped) = moved(r);
        assert!(bumped, "{r:?}");
        assert_eq!(commanded, 100.0);
        // The wheels stopped when the body did, about 25 units along.
        assert!((reported - 25.0).abs() < 0.2, "{r:?}");
    }
    let (a, b) = (xy(&sim, &truth, 0), xy(&sim, &truth, 1));
    // Centres 60 apart touch at 10: a gap of 50 closing at 2 units a second, 25 s each way.
    assert!((a.0 - 45.0).abs() < 0.2, "robot 0 stopped at {a:?}");
    assert!((b.0 - 55.0).abs() < 0.2, "robot 1 stopped at {b:?}");
    assert!(
        (a.1 - 50.0).abs() < 1e-9 && (b.1 - 50.0).abs() < 1e-9,
        "head-on stays on the line: {a:?} {b:?}"
    );
    assert!(gap(&sim, &truth) >= TOUCH - 1e-6, "{a:?} {b:?}");
    assert!(
        (sim.time() - 25.0).abs() <= SUBSTEP + 1e-9,
        "stopped at {} s",
        sim.time()
    );

    // The same run watched sub-step by sub-step: never an overlap, and the same outcome.
    let (mut watched, truth2) = build(robots());
    let done = watch_two(&mut watched, &truth2, [forward.clone(), forward]);
    for (k, (reading, at)) in done.iter().enumerate() {
        assert_eq!(reading, &readings[k]);
        assert!((at - 25.0).abs() <= SUBSTEP + 1e-9, "robot {k} at {at} s");
    }
    assert_eq!(watched.now(), sim.now());
    for robot in 0..2 {
        assert_eq!(xy(&watched, &truth2, robot), xy(&sim, &truth, robot));
    }
}

#[test]
fn a_move_takes_its_length_over_the_speed_and_a_turn_its_angle_over_the_rate() {
    let (mut sim, truth) = build(vec![paper(20.0, 50.0, 0.0, 2.0)]);
    let readings = sim
        .run_together(&[Command::Move { distance: 30.0 }])
        .unwrap();
    assert!(!moved(&readings[0]).2);
    assert!((sim.time() - 15.0).abs() < 1e-9, "{} s", sim.time());
    assert!((xy(&sim, &truth, 0).0 - 50.0).abs() < 1e-9);

    let readings = sim
        .run_together(&[Command::Rotate { angle: FRAC_PI_2 }])
        .unwrap();
    assert!(matches!(readings[0], Reading::Rotated { .. }));
    assert!((sim.time() - 16.0).abs() < 1e-6, "{} s", sim.time());
    let p = sim.true_pose(RobotId(0), &truth);
    assert!((p.heading - FRAC_PI_2).abs() < 1e-12);
    assert_eq!((p.x, p.y), xy(&sim, &truth, 0), "turning in place");
}

#[test]
fn twice_the_speed_covers_twice_the_distance_in_the_same_time() {
    // Far apart, so neither can reach the other.
    let (mut sim, truth) = build(vec![
        paper(20.0, 20.0, 0.0, 1.0),
        paper(20.0, 80.0, 0.0, 2.0),
    ]);
    let (slow0, fast0) = (xy(&sim, &truth, 0).0, xy(&sim, &truth, 1).0);
    sim.begin(RobotId(0), &Command::Move { distance: 10.0 })
        .unwrap();
    sim.begin(RobotId(1), &Command::Move { distance: 20.0 })
        .unwrap();

    // Half way through, each is half way along.
    assert_eq!(sim.advance(micros(5.0)), micros(5.0));
    assert!(sim.take_completed().is_empty(), "finished early");
    let (slow, fast) = (xy(&sim, &truth, 0).0 - slow0, xy(&sim, &truth, 1).0 - fast0);
    assert!((slow - 5.0).abs() < 1e-9, "{slow}");
    assert!((fast - 2.0 * slow).abs() < 1e-9, "{fast} vs {slow}");

    // Both complete at 10 s, together.
    let at = sim.advance(u64::MAX);
    assert!((sim.time() - 10.0).abs() < 1e-9, "completed at {at} µs");
    let done = sim.take_completed();
    assert_eq!(
        done.iter().map(|(r, _)| *r).collect::<Vec<_>>(),
        vec![RobotId(0), RobotId(1)]
    );
    for (_, reading) in &done {
        assert!(!moved(reading).2, "{reading:?}");
    }
    let (slow, fast) = (xy(&sim, &truth, 0).0 - slow0, xy(&sim, &truth, 1).0 - fast0);
    assert!((slow - 10.0).abs() < 1e-9, "{slow}");
    assert!((fast - 20.0).abs() < 1e-9, "{fast}");
}

#[test]
fn a_teammate_driving_across_the_path_stops_a_robot_short() {
    // Robot 0 drives east along y = 50; robot 1 drives north along x = 50 and crosses its lane
    // ahead of it. Both at 1 unit a second.
    let (e0, n0) = ((20.0, 50.0), (50.0, 32.0));
    let (mut sim, truth) = build(vec![
        paper(e0.0, e0.1, 0.0, 1.0),
        paper(n0.0, n0.1, 90.0, 1.0),
    ]);
    let done = watch_two(
        &mut sim,
        &truth,
        [
            Command::Move { distance: 60.0 },
            Command::Move { distance: 40.0 },
        ],
    );
    // Continuous motion: centres (20 + t, 50) and (50, 32 + t) first touch when
    // (t − 30)² + (18 − t)² = 10², at t = 24 − √14 ≈ 20.26 s. By then robot 1 is past the lane's
    // middle and driving away from robot 0, which runs into its flank.
    let t = 24.0 - 14f64.sqrt();
    let (reading, stopped_at) = &done[0];
    let (commanded, reported, bumped) = moved(reading);
    assert!(bumped, "{reading:?}");
    assert!(reported < commanded, "{reading:?}");
    let e = xy(&sim, &truth, 0);
    assert!(
        (e.0 - (e0.0 + t)).abs() < 0.25,
        "robot 0 stopped at {e:?}, not near x = {}",
        e0.0 + t
    );
    assert_eq!(e.1, 50.0);
    assert!(
        (reported - (e.0 - e0.0)).abs() < 1e-9,
        "{reading:?} at {e:?}"
    );
    assert!((stopped_at - t).abs() <= SUBSTEP + 1e-9, "{stopped_at} s");

    // Robot 1 was never in its own way: it drove its whole 40 units in 40 s.
    let (reading, at) = &done[1];
    assert!(!moved(reading).2, "{reading:?}");
    assert!((at - 40.0).abs() < 1e-9, "{at} s");
    let n = xy(&sim, &truth, 1);
    assert!((n.1 - (n0.1 + 40.0)).abs() < 1e-9 && n.0 == n0.0, "{n:?}");
}
