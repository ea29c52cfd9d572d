//! The multi-agent space-fill (Table 6, §5.2.2): it completes by finding no reachable frontier,
//! knows most of the free space, deploys its waypoints and corrects at them, and is deterministic.

use mdl_agents::programs::{ProgramName, ProgramSpec};
use mdl_agents::scenario::RobotEntry;
use mdl_agents::{run, EndReason, MissionResult, Scenario, ScenarioError};
use mdl_core::ActionReaction;
use mdl_sim::world::{PaperShape, WorldSpec};

/// A space-fill mission in the three-object world with the given error set (`pos_rot`, `movement`
/// as in `ErrorModel::paper`), the origin waypoint at the first robot's start.
fn fill(robots: Vec<RobotEntry>, pos_rot: f64, movement: f64, seed: u64) -> Scenario {
    let mut s =
        Scenario::paper_experiment_one(PaperShape::Rectangle, pos_rot, movement, "linear", seed);
    s.name = "space fill".into();
    s.world = WorldSpec::paper_three_objects();
    s.waypoints.origin = Some([robots[0].start.x, robots[0].start.y]);
    s.waypoints.placed.clear();
    s.robots = robots;
    s.program = ProgramSpec::new(ProgramName::SpaceFill);
    s.time_limit = 20_000.0;
    s
}

/// Two robots in opposite corners, two waypoints each, the full error set.
fn pair(seed: u64) -> Scenario {
    let mut a = RobotEntry::paper(15.0, 15.0, 0.0);
    let mut b = RobotEntry::paper(85.0, 15.0, 90.0);
    a.waypoints = 2;
    b.waypoints = 2;
    fill(vec![a, b], 2.0, 0.25, seed)
}

/// Fraction of the truly free cells that the global map of any of `robots` knows.
fn free_known(r: &MissionResult, robots: &[usize]) -> f64 {
    let free: Vec<usize> = (0..r.truth.occupied.len())
        .filter(|&i| r.truth.occupied[i] < 128)
        .collect();
    let known = free
        .iter()
        .filter(|&&i| robots.iter().any(|&k| r.robots[k].global.known[i] == 1))
        .count();
    known as f64 / free.len() as f64
}

#[test]
fn one_robot_without_error_fills_the_three_object_world_and_completes() {
    for seed in 1..=3 {
        let r = run(&fill(
            vec![RobotEntry::paper(15.0, 15.0, 0.0)],
            0.0,
            0.0,
            seed,
        ))
        .unwrap();
        // Completed: the program found no reachable frontier left (or gave up), not the clock.
        assert_eq!(r.end, EndReason::Completed, "seed {seed}");
        assert!(r.robots[0].finished);
        let c = r.robots[0].counters;
        // It carries no waypoint: the one refused drop ended its deployment.
        assert_eq!(c.deployed, 0);
        let known = free_known(&r, &[0]);
        assert!(
            known >= 0.8,
            "seed {seed}: {known:.3} of free cells known, {c:?}"
        );
        // Without error the map is mostly right where it is known (echo arcs painted across the
        // whole beam width are the rest).
        let accuracy = r.robots[0].metrics_global.known_accuracy.unwrap();
        assert!(accuracy > 0.85, "seed {seed}: accuracy {accuracy:.3}");
    }
}

#[test]
fn without_error_every_statement_lies_on_the_true_path_bumps_included() {
    // Dead reckoning is exact, so each statement's recorded location is where the robot was: the
    // runner's pairing of statements with true poses must find a distance of 0 everywhere. The
    // space-fill bumps into things (the trace does not), and a bump's contact statement is taken
    // after its move, not before; the test needs some. (Not exactly 0: a bumped move's encoder
    // reading d·(moved/d) can round in the last bit.)
    let mut bumps = 0;
    for seed in 1..=3 {
        let r = run(&Scenario::paper_experiment_two(2, 0.0, 0.0, "linear", seed)).unwrap();
        for (i, robot) in r.robots.iter().enumerate() {
            bumps += robot.counters.bumps;
            let e = robot.position_error_raw.unwrap();
            assert!(e < 1e-9, "seed {seed} robot {i}: raw position error {e}");
        }
    }
    assert!(bumps > 0, "no bumps: the contact statements went untested");
}

#[test]
fn two_robots_with_the_full_error_set_complete_and_know_most_free_space() {
    for seed in 1..=3 {
        let r = run(&pair(seed)).unwrap();
        assert_eq!(r.end, EndReason::Completed, "seed {seed}");
        assert!(r.duration < 20_000.0);
        let known = free_known(&r, &[0, 1]);
        assert!(known >= 0.7, "seed {seed}: {known:.3} of free cells known");
        // The team shared its maps.
        for robot in &r.robots {
            assert!(robot.counters.maps_received > 10, "{:?}", robot.counters);
        }
    }
}

/// Waypoint answers any robot received from a waypoint of id `first` or above (waypoints are
/// numbered from 1 in the order they were dropped; the origin is 0).
fn answers_from(r: &MissionResult, first: u32) -> usize {
    r.robots
        .iter()
        .flat_map(|robot| robot.log.statements())
        .filter(|m| {
            matches!(
                &m.action_reaction,
                Some(ActionReaction::WaypointFix { answer: Some(a) }) if a.waypoint >= first
            )
        })
        .count()
}

/// Two robots carrying `waypoints` each, both starting in sight of the origin and fanning out
/// different ways; the full error set.
fn beside_the_origin(waypoints: u32, seed: u64) -> Scenario {
    let mut a = RobotEntry::paper(15.0, 15.0, 0.0);
    let mut b = RobotEntry::paper(15.0, 35.0, 90.0);
    a.waypoints = waypoints;
    b.waypoints = waypoints;
    let mut s = fill(vec![a, b], 2.0, 0.25, seed);
    s.waypoints.origin = Some([15.0, 25.0]);
    s
}

#[test]
fn robots_deploy_their_waypoints_and_fix_at_them() {
    for seed in 1..=3 {
        let r = run(&beside_the_origin(2, seed)).unwrap();
        assert_eq!(r.end, EndReason::Completed, "seed {seed}");
        for (i, robot) in r.robots.iter().enumerate() {
            let c = robot.counters;
            assert_eq!(c.deployed, 2, "seed {seed}, robot {i}: {c:?}");
            assert!(c.fixes >= 2, "seed {seed}, robot {i}: {c:?}");
        }
        // The deployed waypoints (ids from 1; the origin is 0) locked and answered.
        let deployed_answers = answers_from(&r, 1);
        assert!(deployed_answers > 0, "seed {seed}");
    }
}

#[test]
fn the_same_scenario_gives_the_same_result() {
    let a = run(&pair(7)).unwrap();
    let b = run(&pair(7)).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    // And the program's own stream matters: another seed gives another mission.
    let c = run(&pair(8)).unwrap();
    assert_ne!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&c).unwrap()
    );
}

#[test]
fn space_fill_parameters_are_named_checked_and_round_trip() {
    let s = pair(1);
    let text = s.to_toml_string();
    assert!(text.contains("name = \"space_fill\""), "{text}");
    assert!(text.contains("[program.space_fill]"), "{text}");
    assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);

    let mut bad = s.clone();
    bad.program.space_fill.deploy_spacing = 0.0;
    match bad.validate() {
        Err(ScenarioError::Invalid { field, .. }) => {
            assert_eq!(field, "program.space_fill.deploy_spacing")
        }
        other => panic!("{other:?}"),
    }
    let mut bad = s.clone();
    bad.program.space_fill.smear_reach = f64::NAN;
    assert!(matches!(
        bad.validate(),
        Err(ScenarioError::Invalid { field, .. }) if field == "program.space_fill.smear_reach"
    ));
    let typo = text.replace("deploy_spacing", "deploy_spaceing");
    let e = Scenario::from_toml_str(&typo).unwrap_err().to_string();
    assert!(e.contains("did you mean `deploy_spacing`"), "{e}");
}

#[test]
fn waypoints_left_after_a_short_deployment_are_placed_while_mapping() {
    // Two deployment iterations leave most of the six waypoints each robot carries; with
    // `deploy_while_filling` they are dropped while mapping (each where a locked one answers from
    // the deploy spacing, so it can lock), without it they stay aboard.
    let (mut placed, mut kept, mut answered_by_late) = (0, 0, 0);
    for seed in 1..=3 {
        let mut s = beside_the_origin(6, seed);
        s.program.space_fill.deploy_moves = 2;
        let mut off = s.clone();
        off.program.space_fill.deploy_while_filling = false;
        let on = run(&s).unwrap();
        let off = run(&off).unwrap();
        let deployed =
            |r: &MissionResult| r.robots.iter().map(|x| x.counters.deployed).sum::<u64>();
        placed += deployed(&on);
        kept += deployed(&off);
        // Answers from waypoints dropped after the deployment phase: ids above those the short
        // deployment placed (ids count up from 1 in dropping order).
        let first_late = deployed(&off) as u32 + 1;
        answered_by_late += answers_from(&on, first_late);
    }
    assert!(placed > kept + 6, "placed {placed} with, {kept} without");
    assert!(answered_by_late > 0, "the late waypoints never answered");
}
