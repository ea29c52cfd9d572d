//! The cooperative team's map exchange: identical global maps without loss (Proposition 2), no
//! global data in any local map (Fig. 24), tolerance of loss and corruption, exclusion and death.

use mdl_agents::programs::{ProgramName, ProgramSpec};
use mdl_agents::scenario::{Fault, RobotEntry};
use mdl_agents::{run, EndReason, Scenario};
use mdl_core::fusion::Fusion;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::robot_id::RobotId;
use mdl_core::LocalMap;
use mdl_sim::world::{PaperShape, WorldSpec};

fn team(seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(PaperShape::Rectangle, 2.0, 0.1, "linear", seed);
    s.world = WorldSpec::paper_three_objects();
    s.robots = vec![
        RobotEntry::paper(15.0, 15.0, 0.0),
        RobotEntry::paper(85.0, 15.0, 90.0),
        RobotEntry::paper(50.0, 88.0, 180.0),
    ];
    s.waypoints.origin = Some([15.0, 30.0]);
    s.waypoints.placed.clear();
    s.program = ProgramSpec::new(ProgramName::AttractedWander);
    s.time_limit = 1500.0;
    s
}

#[test]
fn without_loss_every_robot_ends_with_the_same_global_map() {
    let r = run(&team(1)).unwrap();
    assert_eq!(r.end, EndReason::TimeLimit);
    let g0 = &r.robots[0].global;
    for (i, robot) in r.robots.iter().enumerate() {
        assert_eq!(robot.global.occupancy, g0.occupancy, "robot {i}");
        assert_eq!(robot.global.known, g0.known, "robot {i}");
        // The team knows more than any one robot.
        assert!(
            robot.global.known_cells() > robot.corrected.known_cells() + 500,
            "robot {i}"
        );
    }
    // The global map is exactly Γ of the three final local maps.
    let maps: Vec<(RobotId, &LocalMap)> = r
        .robots
        .iter()
        .enumerate()
        .map(|(i, x)| (RobotId(i as u32), &x.corrected))
        .collect();
    let fused = Fusion::new()
        .fuse(*r.robots[0].corrected.spec(), &maps)
        .unwrap();
    assert_eq!(&fused, g0);
}

#[test]
fn no_global_data_ever_reaches_a_local_map() {
    let r = run(&team(2)).unwrap();
    for (i, robot) in r.robots.iter().enumerate() {
        // Each local map is exactly what the robot's own log paints.
        let painter = Painter::new(&robot.spec).unwrap();
        let mut raw = LocalMap::new(*robot.raw.spec()).unwrap();
        let mut corrected = raw.clone();
        painter.paint_log(&robot.log, PaintMode::Raw, &mut raw);
        painter.paint_log(&robot.log, PaintMode::Corrected, &mut corrected);
        assert_eq!(raw, robot.raw, "robot {i}");
        assert_eq!(corrected, robot.corrected, "robot {i}");
    }
}

#[test]
fn loss_and_corruption_leave_stale_maps_but_never_stall() {
    let mut s = team(3);
    s.radio.loss = 0.3;
    s.radio.corruption = 0.2;
    let r = run(&s).unwrap();
    assert_eq!(r.end, EndReason::TimeLimit);
    assert!(r.radio.lost > 0 && r.radio.corrupted > 0, "{:?}", r.radio);
    for robot in &r.robots {
        let c = robot.counters;
        assert!(c.maps_received > 50, "{c:?}");
        assert!(c.tiles_dropped + c.messages_unreadable > 0, "{c:?}");
        assert!(robot.global.known_cells() > robot.corrected.known_cells());
    }
    // Deterministic with loss on, too.
    let again = run(&s).unwrap();
    assert_eq!(
        serde_json::to_string(&r).unwrap(),
        serde_json::to_string(&again).unwrap()
    );
}

#[test]
fn an_excluded_robot_leaves_every_global_map() {
    let mut s = team(4);
    s.faults = vec![Fault::Exclude {
        robot: 1,
        at: 1000.0,
    }];
    let r = run(&s).unwrap();
    let spec = *r.robots[0].corrected.spec();
    let others: Vec<(RobotId, &LocalMap)> = [0usize, 2]
        .iter()
        .map(|&i| (RobotId(i as u32), &r.robots[i].corrected))
        .collect();
    let without = Fusion::new().fuse(spec, &others).unwrap();
    for i in [0, 2] {
        assert_eq!(r.robots[i].global, without, "robot {i}");
    }
}

#[test]
fn the_others_carry_on_when_a_robot_dies() {
    let mut s = team(5);
    s.faults = vec![Fault::Kill {
        robot: 1,
        at: 401.0,
    }];
    let r = run(&s).unwrap();
    assert_eq!(r.end, EndReason::TimeLimit);
    let dead = &r.robots[1];
    assert!(dead.counters.commands < r.robots[0].counters.commands / 2);
    // The survivors still use what the dead robot mapped before it died.
    let survivors_global = &r.robots[0].global;
    let spec = *dead.corrected.spec();
    let only_dead = (0..spec.cells())
        .filter(|&c| {
            dead.corrected.known()[c] == 1
                && r.robots[0].corrected.known()[c] == 0
                && r.robots[2].corrected.known()[c] == 0
        })
        .collect::<Vec<_>>();
    assert!(!only_dead.is_empty());
    // It broadcast its map at 400 s, one second before it died; what it mapped in that second is
    // lost, the rest is in the survivors' global maps.
    let kept = only_dead
        .iter()
        .filter(|&&c| survivors_global.known[c] == 1)
        .count();
    assert!(
        kept as f64 >= 0.9 * only_dead.len() as f64,
        "{kept} of the {} cells only the dead robot knew",
        only_dead.len()
    );
}

#[test]
fn the_known_free_cut_off_ends_the_mission_once_the_team_has_mapped_enough() {
    let mut s = team(6);
    s.time_limit = 20_000.0;
    s.completion = mdl_agents::scenario::Completion::FreeKnown { free_known: 0.5 };
    let r = run(&s).unwrap();
    assert_eq!(r.end, EndReason::FreeKnownReached);
    assert!(r.duration < 20_000.0);
    let best = r
        .robots
        .iter()
        .map(|x| mdl_agents::runner::free_known_fraction(&x.global, &r.truth))
        .fold(0.0, f64::max);
    assert!(best >= 0.5, "{best}");
    // A bad cut-off is refused, naming the key.
    s.completion = mdl_agents::scenario::Completion::FreeKnown { free_known: 1.5 };
    assert!(run(&s)
        .unwrap_err()
        .to_string()
        .contains("completion.free_known"));
}
