//! Programs decided outside the crate: an external controller is a program like the built-in
//! ones, and a stepped mission pauses on its slice boundaries, ignores actions for busy robots,
//! repeats itself, and stops cleanly.

use mdl_agents::programs::external::{Action, Controller, External, Outcome};
use mdl_agents::programs::{Program, ProgramName, ProgramSpec};
use mdl_agents::robot::Robot;
use mdl_agents::runner::RobotStatus;
use mdl_agents::stepping::{Observation, Stepped, Stepper, StepperConfig};
use mdl_agents::{run, run_with, EndReason, MissionHooks, Scenario, ScenarioError};
use mdl_sim::rng::{Stream, StreamRng};
use mdl_sim::world::PaperShape;

fn wander_scenario(seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(PaperShape::Ellipse, 2.0, 0.1, "linear", seed);
    s.program = ProgramSpec::new(ProgramName::Wander);
    s.time_limit = 600.0;
    s
}

/// The built-in wander (UROSYS algorithm 1, default parameters) as a controller: one command
/// per decision instead of one iteration per step.
struct WanderController {
    rng: StreamRng,
}

impl WanderController {
    fn turn(&mut self) -> Action {
        Action::Rotate {
            angle: std::f64::consts::PI * (2.0 * self.rng.next_f64() - 1.0),
        }
    }
}

impl Controller for WanderController {
    fn decide(&mut self, _: &Robot, last: &Outcome) -> Action {
        match last {
            Outcome::Sonar { ranges }
                if ranges.first().copied().flatten().is_some_and(|r| r < 3.0) =>
            {
                self.turn()
            }
            Outcome::Sonar { .. } => Action::Move { distance: 4.0 },
            Outcome::Moved { bumped: true, .. } => self.turn(),
            _ => Action::Sonar,
        }
    }
}

#[test]
fn an_external_controller_making_wanders_choices_is_wander_bit_for_bit() {
    for seed in [1, 2, 3] {
        let scenario = wander_scenario(seed);
        let built_in = run(&scenario).unwrap();
        let controller = WanderController {
            rng: StreamRng::new(seed, 0, Stream::Program),
        };
        let own: Box<dyn Program> = Box::new(External::new(controller));
        let external = run_with(
            &scenario,
            MissionHooks {
                programs: vec![Some(own)],
                ..MissionHooks::default()
            },
        )
        .unwrap();
        assert!(external.robots[0].counters.moves > 50, "seed {seed}");
        assert_eq!(
            serde_json::to_string(&built_in).unwrap(),
            serde_json::to_string(&external).unwrap(),
            "seed {seed}"
        );
    }
}

#[test]
fn a_program_for_a_robot_the_scenario_lacks_is_refused_by_name() {
    let scenario = wander_scenario(1);
    let own: Box<dyn Program> = Box::new(External::new(WanderController {
        rng: StreamRng::new(1, 0, Stream::Program),
    }));
    let err = run_with(
        &scenario,
        MissionHooks {
            programs: vec![None, None, Some(own)],
            ..MissionHooks::default()
        },
    )
    .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("programs") && text.contains("robot 2"),
        "{text}"
    );
}

fn two_robots(seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_two(2, 2.0, 0.1, "linear", seed);
    s.time_limit = 120.0;
    s
}

fn paused(s: Stepped) -> Vec<Observation> {
    match s {
        Stepped::Paused(o) => o,
        Stepped::Ended(r) => panic!("ended: {:?}", r.map(|r| r.end)),
    }
}

fn start(scenario: Scenario, driven: Vec<u32>, slice: f64) -> (Stepper, Vec<Observation>) {
    let (stepper, first) = Stepper::start(
        scenario,
        StepperConfig {
            driven,
            slice,
            maps: false,
        },
    )
    .unwrap();
    (stepper, paused(first))
}

#[test]
fn a_stepped_mission_pauses_at_its_slice_boundaries_with_every_driven_robot_held_or_busy() {
    let (mut stepper, first) = start(two_robots(4), vec![0, 1], 0.5);
    assert_eq!(first.len(), 2);
    assert!(first
        .iter()
        .all(|o| o.time == 0.0 && o.status == RobotStatus::Held));
    assert!(first.iter().all(|o| o.last == Outcome::Start));
    // Robot 0 drives a long way; robot 1 scans, which ends well inside the first slice.
    let mut obs = paused(
        stepper
            .step(vec![
                Some(Action::Move { distance: 6.0 }),
                Some(Action::Sonar),
            ])
            .unwrap(),
    );
    assert_eq!(obs[0].time, 0.5);
    assert_eq!(obs[0].status, RobotStatus::Busy);
    assert_eq!(obs[1].status, RobotStatus::Held);
    assert!(
        matches!(obs[1].last, Outcome::Sonar { .. }),
        "{:?}",
        obs[1].last
    );
    let statements_0 = obs[0].statements;
    // Robot 0's action is ignored while it drives; robot 1 turns each slice until robot 0 is in.
    let mut pauses = 1;
    while obs[0].status == RobotStatus::Busy {
        obs = paused(
            stepper
                .step(vec![
                    Some(Action::Sonar),
                    Some(Action::Rotate { angle: 0.1 }),
                ])
                .unwrap(),
        );
        pauses += 1;
        // The wait to the boundary is not an outcome: robot 1 last turned.
        assert!(
            matches!(obs[1].last, Outcome::Rotated { .. }),
            "{:?}",
            obs[1].last
        );
        let t = obs[0].time * 2.0;
        assert_eq!(
            t,
            t.round(),
            "pauses fall on the 0.5 s grid: {}",
            obs[0].time
        );
        assert!(pauses < 100, "a 6-unit move ends");
    }
    assert!(pauses > 2, "the move spans several slices");
    let Outcome::Moved { reported, .. } = obs[0].last else {
        panic!("{:?}", obs[0].last)
    };
    assert!(reported > 0.0);
    // The move is one more statement; the sonar given while it was busy never happened.
    assert_eq!(obs[0].statements, statements_0 + 1);
    let moved = mdl_core::math::hypot(
        obs[0].pose.x - first[0].pose.x,
        obs[0].pose.y - first[0].pose.y,
    );
    assert!((moved - reported).abs() < 1e-9, "{moved} vs {reported}");
}

fn script(step: usize) -> Vec<Option<Action>> {
    let a = match step % 4 {
        0 => Action::Sonar,
        1 => Action::Move { distance: 1.5 },
        2 => Action::Fix,
        _ => Action::Rotate { angle: 0.7 },
    };
    vec![Some(a), (!step.is_multiple_of(3)).then_some(Action::Sonar)]
}

fn run_script(seed: u64, steps: usize) -> Vec<Vec<Observation>> {
    let (mut stepper, first) = start(two_robots(seed), vec![1, 0], 0.25);
    let mut all = vec![first];
    for k in 0..steps {
        all.push(paused(stepper.step(script(k)).unwrap()));
    }
    all
}

#[test]
fn the_same_actions_give_the_same_observations() {
    let a = run_script(7, 60);
    let b = run_script(7, 60);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    // Driven in the order asked: robot 1 first.
    assert_eq!(a[0][0].robot, 1);
    let last = a.last().unwrap();
    assert!(
        last[0].statements > 10 && last[0].known_free_local > 0,
        "{:?}",
        last[0]
    );
    assert_ne!(
        serde_json::to_string(&run_script(8, 60)).unwrap(),
        serde_json::to_string(&a).unwrap(),
        "another seed, another world's noise"
    );
}

#[test]
fn a_stepped_mission_runs_to_its_time_limit_and_then_only_reports_the_end() {
    let mut scenario = two_robots(2);
    scenario.time_limit = 5.0;
    let (mut stepper, _) = start(scenario, vec![0], 1.0);
    let mut steps = 0;
    let result = loop {
        match stepper.step(vec![Some(Action::Sonar)]).unwrap() {
            Stepped::Paused(o) => assert!(o[0].time <= 5.0),
            Stepped::Ended(r) => break r.unwrap(),
        }
        steps += 1;
        assert!(steps < 20);
    };
    assert_eq!(result.end, EndReason::TimeLimit);
    assert_eq!(result.duration, 5.0);
    // Robot 0 scanned once a slice; robot 1 ran its own program (space-fill) alongside.
    let (c0, c1) = (result.robots[0].counters, result.robots[1].counters);
    assert_eq!((c0.scans, c0.moves), (5, 0), "{c0:?}");
    assert!(c1.commands > 0 && c1.commands != c1.scans, "{c1:?}");
    assert!(matches!(
        stepper.step(vec![None]).unwrap(),
        Stepped::Ended(r) if matches!(*r, Err(ScenarioError::Stopped { .. }))
    ));
}

#[test]
fn a_stepper_dropped_mid_mission_stops_its_thread() {
    let (mut stepper, _) = start(two_robots(3), vec![0, 1], 1.0);
    paused(stepper.step(vec![Some(Action::Sonar), None]).unwrap());
    drop(stepper); // joins the mission's thread: a hang here fails the test by timeout
}

#[test]
fn bad_stepper_settings_are_refused_by_name() {
    let cases = [
        (vec![2], 1.0, "driven"),
        (vec![0, 0], 1.0, "driven"),
        (vec![0], 0.0, "slice"),
        (vec![0], f64::NAN, "slice"),
        (vec![0], 1e9, "slice"),
    ];
    for (driven, slice, field) in cases {
        let err = Stepper::start(
            two_robots(1),
            StepperConfig {
                driven: driven.clone(),
                slice,
                maps: false,
            },
        )
        .err()
        .unwrap_or_else(|| panic!("{driven:?} {slice} accepted"));
        assert!(err.to_string().contains(field), "{err}");
    }
    let (mut stepper, _) = start(two_robots(1), vec![0], 1.0);
    let err = stepper.step(vec![None, None]).err().unwrap();
    assert!(err.to_string().contains("actions"), "{err}");
}

#[test]
fn an_interrupted_stepper_ends_stopped_at_the_next_instant() {
    let mut scenario = two_robots(5);
    scenario.time_limit = 1e5;
    // One slice as long as the mission: only the interrupt ends this step early.
    let (mut stepper, _) = start(scenario, vec![0], 86_400.0);
    stepper.send(vec![Some(Action::Sonar)]).unwrap();
    stepper.interrupt();
    let report = loop {
        if let Some(r) = stepper.report_within(std::time::Duration::from_millis(10)) {
            break r;
        }
    };
    let Stepped::Ended(result) = report else {
        panic!("paused")
    };
    let Err(ScenarioError::Stopped { at }) = *result else {
        panic!("not stopped")
    };
    assert!(at < 86_400.0, "{at}");
}

#[test]
fn a_note_sent_goes_out_with_the_next_exchange_and_reaches_the_teammate() {
    let (mut stepper, _) = start(two_robots(6), vec![0, 1], 1.0);
    let send = |text: &str| Some(Action::Send { text: text.into() });
    let mut obs = paused(
        stepper
            .step(vec![send("frontier at (40, 60)"), None])
            .unwrap(),
    );
    assert_eq!(obs[0].last, Outcome::Sent { queued: true });
    // Too long: nothing is queued, and the program is told.
    let long = "x".repeat(mdl_agents::notes::MAX_NOTE_BYTES + 1);
    obs = paused(stepper.step(vec![send(&long), None]).unwrap());
    assert_eq!(obs[0].last, Outcome::Sent { queued: false });
    let mut heard = Vec::new();
    for _ in 0..30 {
        obs = paused(stepper.step(vec![None, None]).unwrap());
        assert!(
            obs[0].messages.is_empty(),
            "a robot does not hear its own note"
        );
        heard.extend(obs[1].messages.clone());
    }
    // The exchange every 10 s carried it; it is delivered once.
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(
        (heard[0].from, heard[0].text.as_str()),
        (0, "frontier at (40, 60)")
    );
    assert!(
        heard[0].sent_at >= 10.0 && heard[0].sent_at < 11.0,
        "{}",
        heard[0].sent_at
    );
}

#[test]
fn the_progress_hook_sees_the_clock_run_forward_and_changes_nothing() {
    let s = Scenario::load("exp1-potato").unwrap();
    let seen = std::cell::RefCell::new(Vec::new());
    let progress = |t: f64| seen.borrow_mut().push(t);
    let hooked = run_with(
        &s,
        MissionHooks {
            progress: Some(&progress),
            ..MissionHooks::default()
        },
    )
    .unwrap();
    let plain = run(&s).unwrap();
    assert_eq!(
        serde_json::to_string(&hooked).unwrap(),
        serde_json::to_string(&plain).unwrap()
    );
    let seen = seen.into_inner();
    assert!(seen.len() > 100, "{} instants", seen.len());
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "the clock ran back");
    assert_eq!(seen[0], 0.0);
    assert!(
        *seen.last().unwrap() <= plain.duration && *seen.last().unwrap() > 0.9 * plain.duration
    );
}
