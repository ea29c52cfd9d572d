//! Behaviour of the simulated world: motion stops at surfaces, sensors read what is there within
//! the error model, dead reckoning is exact without error and drifts as the model says with it,
//! waypoints answer only in range and sight, and bad input is refused with the field named.

use mdl_core::math;
use mdl_core::{ConfigSpec, RobotSpec, SonarMount};
use mdl_sim::clock::micros;
use mdl_sim::io::{Command, Reading, RobotId};
use mdl_sim::noise::ErrorModel;
use mdl_sim::sim::{RobotDef, Sim, SimConfig, StartPose};
use mdl_sim::world::{ObstacleSpec, Shape, TerrainPatch, WorldSpec};

fn world(obstacles: Vec<ObstacleSpec>) -> WorldSpec {
    WorldSpec {
        width: 100.0,
        height: 100.0,
        wall_thickness: 1.0,
        obstacles,
        terrain: vec![],
        moving: vec![],
    }
}

fn robot(x: f64, y: f64, heading_deg: f64) -> RobotDef {
    RobotDef {
        waypoints: 2,
        ..RobotDef::new(RobotSpec::paper_robot(), StartPose { x, y, heading_deg })
    }
}

fn config(world: WorldSpec, robots: Vec<RobotDef>, errors: ErrorModel) -> SimConfig {
    SimConfig {
        errors,
        seed: 7,
        ..SimConfig::new(world, robots)
    }
}

/// Gives `robot` one command now and runs the clock until it completes (the other robots wait);
/// returns what it perceived.
fn execute(sim: &mut Sim, robot: RobotId, command: &Command) -> Reading {
    sim.begin(robot, command).unwrap();
    loop {
        assert!(sim.is_busy(robot), "the command vanished");
        sim.advance(u64::MAX);
        if let Some((_, reading)) = sim
            .take_completed()
            .into_iter()
            .find(|(id, _)| *id == robot)
        {
            return reading;
        }
    }
}

fn rect(x: f64, y: f64, width: f64, height: f64) -> ObstacleSpec {
    ObstacleSpec {
        shape: Shape::Rectangle { width, height },
        x,
        y,
        rotation_deg: 0.0,
    }
}

#[test]
fn a_robot_driven_into_a_wall_stops_at_its_surface_and_feels_it() {
    let (mut sim, truth) = Sim::new(config(
        world(vec![]),
        vec![robot(50.0, 50.0, 0.0)],
        ErrorModel::none(),
    ))
    .unwrap();
    let r = RobotId(0);
    let reading = execute(&mut sim, r, &Command::Move { distance: 100.0 });
    let Reading::Moved {
        reported, bumped, ..
    } = reading
    else {
        panic!("{reading:?}")
    };
    assert!(bumped);
    let pose = sim.true_pose(r, &truth);
    // The wall band is 1 thick, so its surface is at x = 99; the body's radius is 5.
    assert!((pose.x - 94.0).abs() < 1e-4, "stopped at {}", pose.x);
    assert!(
        (reported - 44.0).abs() < 1e-4,
        "encoders counted {reported}"
    );
    assert_eq!(
        execute(&mut sim, r, &Command::Contact),
        Reading::Contact { hit: true }
    );
    // Backing away works and the contact sensor then clears.
    execute(&mut sim, r, &Command::Move { distance: -10.0 });
    assert_eq!(
        execute(&mut sim, r, &Command::Contact),
        Reading::Contact { hit: false }
    );
}

#[test]
fn robots_stop_at_each_other() {
    let (mut sim, truth) = Sim::new(config(
        world(vec![]),
        vec![robot(30.0, 50.0, 0.0), robot(60.0, 50.0, 0.0)],
        ErrorModel::none(),
    ))
    .unwrap();
    execute(&mut sim, RobotId(0), &Command::Move { distance: 50.0 });
    let pose = sim.true_pose(RobotId(0), &truth);
    assert!((pose.x - 50.0).abs() < 1e-4, "{}", pose.x);
}

fn long_range_robot(x: f64, y: f64) -> RobotDef {
    let mut r = robot(x, y, 0.0);
    r.spec = RobotSpec {
        configs: vec![ConfigSpec {
            radius: 5.0,
            sonars: vec![SonarMount {
                offset_x: 5.0,
                offset_y: 0.0,
                heading: 0.0,
                beam_width: 30f64.to_radians(),
                max_range: 60.0,
            }],
            lasers: vec![mdl_core::LaserMount {
                offset_x: 5.0,
                offset_y: 0.0,
                heading: 0.0,
                max_range: 60.0,
            }],
            contact: None,
            echo_half_thickness: 0.5,
            traction: None,
        }],
    };
    r
}

#[test]
fn sonar_and_laser_read_a_known_wall_within_the_error_range() {
    // Sensor at x = 55, wall surface at x = 99: 44 away. Position error range 2 → sonar ±1, laser ±0.5.
    let (mut sim, _) = Sim::new(config(
        world(vec![]),
        vec![long_range_robot(50.0, 50.0)],
        ErrorModel::paper(2.0, 0.0),
    ))
    .unwrap();
    let (mut sonar, mut laser) = (Vec::new(), Vec::new());
    for _ in 0..400 {
        match execute(&mut sim, RobotId(0), &Command::Sonar) {
            Reading::Sonar { ranges } => sonar.push(ranges[0].unwrap()),
            other => panic!("{other:?}"),
        }
        match execute(&mut sim, RobotId(0), &Command::Laser { mount: 0 }) {
            Reading::Laser { range, .. } => laser.push(range.unwrap()),
            other => panic!("{other:?}"),
        }
    }
    assert!(
        sonar.iter().all(|&r| (43.0..=45.0).contains(&r)),
        "{sonar:?}"
    );
    assert!(laser.iter().all(|&r| (43.5..=44.5).contains(&r)));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!((mean(&sonar) - 44.0).abs() < 0.05, "{}", mean(&sonar));
    assert!((mean(&laser) - 44.0).abs() < 0.03);
    // The error is real: readings are not all the same.
    assert!(sonar.iter().any(|&r| (r - 44.0).abs() > 0.2));
}

#[test]
fn with_all_errors_zero_dead_reckoning_equals_truth_over_1000_moves() {
    let (mut sim, truth) = Sim::new(config(
        world(vec![]),
        vec![robot(30.0, 30.0, 0.0)],
        ErrorModel::none(),
    ))
    .unwrap();
    let r = RobotId(0);
    let (mut x, mut y, mut th) = (30.0f64, 30.0f64, 0.0f64);
    for k in 0..1000 {
        match execute(&mut sim, r, &Command::Move { distance: 10.0 }) {
            Reading::Moved {
                reported, bumped, ..
            } => {
                assert!(!bumped);
                x += reported * math::cos(th);
                y += reported * math::sin(th);
            }
            other => panic!("{other:?}"),
        }
        if k % 4 == 3 {
            match execute(
                &mut sim,
                r,
                &Command::Rotate {
                    angle: std::f64::consts::FRAC_PI_2,
                },
            ) {
                Reading::Rotated { reported, .. } => th += reported,
                other => panic!("{other:?}"),
            }
        }
        let p = sim.true_pose(r, &truth);
        assert_eq!((p.x, p.y, p.heading), (x, y, th), "move {k}");
    }
}

#[test]
fn traction_loss_makes_the_robot_fall_short_along_its_heading() {
    let errors = ErrorModel::paper(0.0, 0.25);
    let (mut sim, truth) =
        Sim::new(config(world(vec![]), vec![robot(20.0, 50.0, 0.0)], errors)).unwrap();
    let r = RobotId(0);
    let mut perceived = 20.0;
    for _ in 0..6 {
        if let Reading::Moved { reported, .. } =
            execute(&mut sim, r, &Command::Move { distance: 10.0 })
        {
            perceived += reported;
        }
    }
    let p = sim.true_pose(r, &truth);
    // Always short, never sideways (heading 0, no rotation error), never more than M·d per move.
    assert!(p.x < perceived, "{} vs {perceived}", p.x);
    assert!(p.x >= perceived - 6.0 * 0.25 * 10.0);
    assert_eq!(p.y, 50.0);
}

#[test]
fn slippery_terrain_loses_more() {
    let loss = |traction: f64| {
        let mut w = world(vec![]);
        w.terrain = vec![TerrainPatch {
            x0: 1.0,
            y0: 1.0,
            x1: 99.0,
            y1: 99.0,
            traction,
        }];
        let mut total = 0.0;
        for seed in 0..40 {
            let mut c = config(
                w.clone(),
                vec![robot(10.0, 50.0, 0.0)],
                ErrorModel::paper(0.0, 0.2),
            );
            c.seed = seed;
            let (mut sim, truth) = Sim::new(c).unwrap();
            for _ in 0..5 {
                execute(&mut sim, RobotId(0), &Command::Move { distance: 10.0 });
            }
            total += 60.0 - sim.true_pose(RobotId(0), &truth).x;
        }
        total / 40.0
    };
    let (normal, slippery) = (loss(1.0), loss(2.0));
    // Same seeds, same draws: the traction factor scales the loss exactly.
    assert!(
        (slippery - 2.0 * normal).abs() < 1e-9,
        "{normal} vs {slippery}"
    );
    assert!(normal > 0.5);
}

#[test]
fn waypoints_answer_in_range_and_sight_only() {
    let mut c = config(
        world(vec![rect(50.0, 50.0, 10.0, 40.0)]),
        vec![robot(30.0, 50.0, 0.0), robot(80.0, 50.0, 0.0)],
        ErrorModel::none(),
    );
    c.waypoints.origin = Some([30.0, 80.0]);
    c.waypoints.ranging_error = 0.0;
    let (mut sim, truth) = Sim::new(c).unwrap();
    let Reading::Waypoint { answer: Some(a) } =
        execute(&mut sim, RobotId(0), &Command::QueryWaypoint)
    else {
        panic!("robot 0 sees the origin")
    };
    assert_eq!((a.locked_x, a.locked_y), (30.0, 80.0));
    assert!((a.range - 30.0).abs() < 1e-9);
    assert!((a.bearing - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    // Robot 1 is 58 away (beyond the 30 range).
    assert_eq!(
        execute(&mut sim, RobotId(1), &Command::QueryWaypoint),
        Reading::Waypoint { answer: None }
    );
    // A waypoint dropped behind the obstacle, out of sight of the origin, stays unlocked.
    execute(&mut sim, RobotId(1), &Command::DeployWaypoint);
    assert_eq!(sim.waypoints(&truth)[1].locked, None);
    // One dropped in sight of the origin locks onto it, at its true position (no ranging error).
    execute(
        &mut sim,
        RobotId(0),
        &Command::Rotate {
            angle: std::f64::consts::FRAC_PI_2,
        },
    );
    execute(&mut sim, RobotId(0), &Command::Move { distance: 10.0 });
    execute(&mut sim, RobotId(0), &Command::DeployWaypoint);
    let w = sim.waypoints(&truth)[2];
    assert_eq!(w.locked, Some([w.x, w.y]));
}

#[test]
fn radio_messages_reach_the_others_after_the_latency() {
    let (mut sim, _) = Sim::new(config(
        world(vec![]),
        vec![
            robot(20.0, 20.0, 0.0),
            robot(50.0, 50.0, 0.0),
            robot(80.0, 80.0, 0.0),
        ],
        ErrorModel::none(),
    ))
    .unwrap();
    sim.io(RobotId(0))
        .send(mdl_sim::radio::Destination::Broadcast, b"map".to_vec());
    assert!(sim.io(RobotId(1)).receive().is_empty());
    // The default radio: 10 ms of latency after the 3 bytes' airtime at 125 000 bytes a second.
    let due = micros(0.01 + 3.0 / 125_000.0);
    sim.advance(due - 1);
    assert!(sim.io(RobotId(1)).receive().is_empty(), "heard early");
    sim.advance(due);
    assert_eq!(sim.now(), due);
    for r in [1, 2] {
        let got = sim.io(RobotId(r)).receive();
        assert_eq!(got.len(), 1);
        assert_eq!((got[0].from, got[0].payload.as_slice()), (0, &b"map"[..]));
    }
    assert!(sim.io(RobotId(0)).receive().is_empty());
}

fn error_of(c: SimConfig) -> String {
    match Sim::new(c) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_input_is_refused_naming_the_field() {
    let ok = || {
        config(
            world(vec![]),
            vec![robot(20.0, 20.0, 0.0), robot(60.0, 60.0, 0.0)],
            ErrorModel::none(),
        )
    };
    let mut c = ok();
    c.robots[1].start.x = 24.0;
    c.robots[1].start.y = 20.0;
    assert!(error_of(c).contains("robots[0] and robots[1] overlap"));

    let mut c = ok();
    c.world.obstacles.push(rect(60.0, 60.0, 20.0, 20.0));
    let e = error_of(c);
    assert!(e.contains("robots[1]") && e.contains("obstacle"), "{e}");

    let mut c = ok();
    c.world.obstacles.push(rect(62.0, 60.0, 4.0, 4.0)); // touches the body, not its centre
    assert!(error_of(c).contains("robots[1]"));

    let mut c = ok();
    c.robots[0].spec.configs[0].radius = -1.0;
    let e = error_of(c);
    assert!(e.contains("robots[0]") && e.contains("radius"), "{e}");

    let mut c = ok();
    c.robots[1].start.heading_deg = f64::NAN;
    assert!(error_of(c).contains("robots[1].start.heading_deg"));

    let mut c = ok();
    c.world.obstacles.push(ObstacleSpec {
        shape: Shape::Polygon {
            points: vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]],
        },
        x: 40.0,
        y: 80.0,
        rotation_deg: 0.0,
    });
    let e = error_of(c);
    assert!(
        e.contains("obstacles[0]") && e.contains("self-intersecting"),
        "{e}"
    );

    let mut c = ok();
    c.errors.movement_error = f64::NAN;
    assert!(error_of(c).contains("movement_error"));

    let mut c = ok();
    c.waypoints.origin = Some([150.0, 10.0]);
    assert!(error_of(c).contains("waypoints.origin"));
}

#[test]
fn reconfiguring_changes_the_body() {
    let mut r = robot(50.0, 50.0, 0.0);
    let mut small = r.spec.configs[0].clone();
    small.radius = 2.0;
    r.spec.configs.push(small);
    let (mut sim, truth) = Sim::new(config(world(vec![]), vec![r], ErrorModel::none())).unwrap();
    let c = mdl_core::ConfigId(1);
    assert_eq!(
        execute(&mut sim, RobotId(0), &Command::SetConfig { config: c }),
        Reading::Configured { config: c }
    );
    execute(&mut sim, RobotId(0), &Command::Move { distance: 100.0 });
    assert!((sim.true_pose(RobotId(0), &truth).x - 97.0).abs() < 1e-4);
    assert_eq!(
        execute(
            &mut sim,
            RobotId(0),
            &Command::SetConfig {
                config: mdl_core::ConfigId(9)
            }
        ),
        Reading::Refused {
            why: mdl_sim::io::Refusal::NoSuchConfig
        }
    );
    // Back to radius 5 against the wall: no room.
    assert_eq!(
        execute(
            &mut sim,
            RobotId(0),
            &Command::SetConfig {
                config: mdl_core::ConfigId(0)
            }
        ),
        Reading::Refused {
            why: mdl_sim::io::Refusal::NoRoomToReconfigure
        }
    );
}

#[test]
fn moving_obstacles_follow_their_path_in_the_physics_scene() {
    let mut w = world(vec![]);
    w.moving = vec![mdl_sim::world::MovingObstacle {
        shape: Shape::Ellipse { rx: 4.0, ry: 4.0 },
        path: vec![
            mdl_sim::world::PathPoint {
                t: 0.0,
                x: 50.0,
                y: 85.0,
                rotation_deg: 0.0,
            },
            mdl_sim::world::PathPoint {
                t: 10.0,
                x: 50.0,
                y: 50.0,
                rotation_deg: 0.0,
            },
        ],
        looped: false,
    }];
    let (mut sim, truth) = Sim::new(config(
        w,
        vec![long_range_robot(20.0, 50.0)],
        ErrorModel::none(),
    ))
    .unwrap();
    let laser = |sim: &mut Sim| match execute(sim, RobotId(0), &Command::Laser { mount: 0 }) {
        Reading::Laser { range, .. } => range,
        other => panic!("{other:?}"),
    };
    // At first the beam (from x = 25) reaches past its 60-unit range: the wall is 74 away.
    assert_eq!(laser(&mut sim), None);
    // The obstacle reaches the end of its path at 10 s; the clock runs there with nothing to do.
    sim.advance(micros(10.0));
    assert_eq!(sim.time(), 10.0);
    // Now the disc of radius 4 sits at (50, 50): its near side is at x = 46 (a 64-gon, so within
    // a fraction of a unit).
    let r = laser(&mut sim).expect("the obstacle is in the way");
    assert!((r - 21.0).abs() < 0.05, "{r}");
    // The truth grid sees it there too.
    let g = mdl_core::GridSpec::square(100.0, 100).unwrap();
    let t = sim.truth_grid(g, &truth).unwrap();
    assert_eq!(t.occupied[g.index(50, 50)], mdl_core::OCCUPIED);
    assert_eq!(t.occupied[g.index(50, 85)], 0);
}

#[test]
fn a_traction_sensor_reads_the_ground_within_its_noise_and_changes_no_other_draw() {
    let mut w = world(vec![]);
    w.terrain = vec![TerrainPatch {
        x0: 0.0,
        y0: 0.0,
        x1: 50.0,
        y1: 100.0,
        traction: 3.0,
    }];
    let mut sensing = robot(20.0, 50.0, 0.0);
    sensing.spec.configs[0].traction = Some(mdl_core::TractionMount { noise: 0.1 });
    let run = |r: RobotDef| {
        let (mut sim, truth) =
            Sim::new(config(w.clone(), vec![r], ErrorModel::paper(2.0, 0.25))).unwrap();
        let readings: Vec<Option<f64>> = (0..8)
            .map(
                |_| match execute(&mut sim, RobotId(0), &Command::Move { distance: 8.0 }) {
                    Reading::Moved { traction, .. } => traction,
                    other => panic!("{other:?}"),
                },
            )
            .collect();
        (readings, sim.true_pose(RobotId(0), &truth))
    };
    let (sensed, pose_sensing) = run(sensing);
    let (none, pose_plain) = run(robot(20.0, 50.0, 0.0));
    assert!(none.iter().all(Option::is_none), "{none:?}");
    // From x = 20 in steps of up to 8 (less the traction loss): on the patch (x < 50) at first,
    // off it later; each reading within 10 % of the factor where the move started.
    let sensed: Vec<f64> = sensed.into_iter().map(Option::unwrap).collect();
    assert!(sensed[0] >= 2.7 && sensed[0] <= 3.3, "{sensed:?}");
    assert!(sensed
        .iter()
        .all(|&t| (2.7..=3.3).contains(&t) || (0.9..=1.1).contains(&t)));
    assert!(
        sensed.iter().any(|&t| t < 1.5),
        "it left the patch: {sensed:?}"
    );
    // Noisy, not the exact factor.
    assert!(sensed.iter().any(|&t| t != 3.0 && t != 1.0));
    // The sensor draws from a stream of its own: the robot goes exactly where it went without.
    assert_eq!(pose_sensing, pose_plain);
}
