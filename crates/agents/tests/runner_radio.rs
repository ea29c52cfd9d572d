//! The runner's side of the radio and of faults: a finished robot keeps hearing the team, so
//! nothing piles up in its inbox however long the others go on; the closing exchange round takes
//! no time whatever the latency, and `ticks` is the mission's own; every fault that took effect is
//! reported with its tick, and a killed robot's result says when it died.

mod support;

use mdl_agents::runner::{FaultKind, FaultReport};
use mdl_agents::scenario::{Fault, RobotEntry};
use mdl_agents::{run, EndReason, MissionResult, Scenario};
use mdl_sim::radio::RadioEventKind;
use mdl_sim::world::PaperShape;
use support::fault_matrix::check_radio_counters;

/// Two tracing robots around the potato: robot 0 has no sonars, so its program is done at once;
/// robot 1 starts away from the object, meets the outer wall and follows it round without ever
/// closing its loop, so it runs to the time limit.
fn one_finished(time_limit: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(PaperShape::Potato, 2.0, 0.25, "linear", 0);
    let mut idle = RobotEntry::paper(20.0, 20.0, 0.0);
    idle.body.sonars = 0;
    s.robots = vec![idle, RobotEntry::paper(80.0, 50.0, 90.0)];
    s.time_limit = time_limit;
    s
}

/// Every cell `from`'s final local map knows is known in `to`'s global map.
fn holds_final_map(r: &MissionResult, from: usize, to: usize) -> bool {
    r.robots[from]
        .corrected
        .known()
        .iter()
        .zip(&r.robots[to].global.known)
        .all(|(&k, &g)| k == 0 || g != 0)
}

/// The send and delivery ticks of every copy delivered to robot `to`.
fn delivery_delays(r: &MissionResult, to: u32) -> Vec<(u64, u64)> {
    let sent: std::collections::BTreeMap<u64, u64> = r
        .radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Sent { .. }))
        .map(|e| (e.seq, e.tick))
        .collect();
    r.radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { to: t, .. } if t == to))
        .map(|e| (sent[&e.seq], e.tick))
        .collect()
}

#[test]
fn a_finished_robot_keeps_hearing_so_its_inbox_never_fills() {
    let r = run(&one_finished(2000)).unwrap();
    assert_eq!(r.end, EndReason::TimeLimit);
    assert_eq!(r.ticks, 2000);
    assert!(r.robots[0].finished && !r.robots[1].finished);
    assert_eq!(r.robots[0].counters.commands, 0, "robot 0 never acted");
    // Everything robot 1 sent reached robot 0, one map per tick...
    let maps = r.robots[1].counters.maps_sent;
    assert!(maps > 1900, "{maps}");
    assert_eq!(r.robots[0].counters.maps_received, maps);
    // ...and was taken off the radio the tick it arrived (the exchange period is 1, the latency
    // 1), not left queued until the mission's end: what the radio holds for a finished robot is
    // one exchange's worth, not the whole mission's.
    let delays = delivery_delays(&r, 0);
    let late = delays.iter().filter(|(s, d)| d - s > 1).count();
    assert_eq!(late, 0, "{late} of {} copies waited", delays.len());
    // The closing round still fuses robot 1's last map into robot 0's global map.
    assert!(holds_final_map(&r, 1, 0) && holds_final_map(&r, 0, 1));
    check_radio_counters(&r).unwrap();
}

#[test]
fn the_closing_round_takes_no_time_whatever_the_latency() {
    let mut s = Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", 3);
    s.time_limit = 300;
    let quick = run(&s).unwrap();
    s.radio.latency_ticks = 1_000_000;
    let slow = run(&s).unwrap();
    for r in [&quick, &slow] {
        assert!(r.ticks <= s.time_limit, "ticks {} past the limit", r.ticks);
        // Nothing happens after the mission's last tick: the closing round is at it.
        let last = r.radio_events.iter().map(|e| e.tick).max().unwrap();
        assert!(
            last <= r.ticks,
            "a radio event at {last}, after {}",
            r.ticks
        );
        // And it still did its work: each robot's global map holds the other's final map.
        assert!(holds_final_map(r, 0, 1) && holds_final_map(r, 1, 0));
        check_radio_counters(r).unwrap();
    }
    // With a latency longer than the mission nothing arrives before the closing round, so the
    // robots map alone for longer; every copy still arrives then.
    assert!(slow.ticks >= quick.ticks);
    assert_eq!(
        delivery_delays(&slow, 0)
            .iter()
            .filter(|(s, d)| d < s)
            .count(),
        0
    );
    assert!(slow
        .radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { .. }))
        .all(|e| e.tick == slow.ticks));
    assert_eq!(slow.radio.lost + slow.radio.out_of_range, 0);
}

#[test]
fn the_time_limit_is_the_reported_length() {
    // A mission that runs out of time reports the limit, not the limit plus the closing round.
    let r = run(&one_finished(150)).unwrap();
    assert_eq!((r.end, r.ticks), (EndReason::TimeLimit, 150));
}

#[test]
fn faults_that_took_effect_are_reported_with_their_ticks() {
    let mut s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", 11);
    s.faults = vec![
        Fault::Kill {
            robot: 0,
            at: 99_999,
        }, // after the end: never happens
        Fault::Exclude { robot: 2, at: 7 },
        Fault::Kill { robot: 1, at: 5 },
        Fault::Kill { robot: 1, at: 8 },    // already dead
        Fault::Exclude { robot: 2, at: 9 }, // already excluded
    ];
    let r = run(&s).unwrap();
    assert!(r.ticks > 9 && r.ticks < 99_999, "{}", r.ticks);
    assert_eq!(
        r.faults,
        vec![
            FaultReport {
                kind: FaultKind::Killed,
                robot: 1,
                tick: 5
            },
            FaultReport {
                kind: FaultKind::Excluded,
                robot: 2,
                tick: 7
            },
        ]
    );
    let died: Vec<Option<u64>> = r.robots.iter().map(|x| x.died_at).collect();
    assert_eq!(died, vec![None, Some(5), None]);
    let excluded: Vec<Option<u64>> = r.robots.iter().map(|x| x.excluded_at).collect();
    assert_eq!(excluded, vec![None, None, Some(7)]);
    assert!(!r.robots[1].true_pose.alive && r.robots[0].true_pose.alive);
    // A dead robot did nothing from its death on.
    assert!(r.robots[1].log.statements().iter().all(|m| m.time.0 < 5));
    // It reached nobody after it died, and what was on its way to it was dropped as lost.
    for e in &r.radio_events {
        if e.from == 1 && matches!(e.kind, RadioEventKind::Sent { .. }) {
            assert!(e.tick < 5, "robot 1 sent at {}", e.tick);
        }
        if let RadioEventKind::Delivered { to: 1, .. } = e.kind {
            assert!(e.tick < 5, "robot 1 heard at {}", e.tick);
        }
    }
    check_radio_counters(&r).unwrap();
    // The report serialises, and a result saved before faults were reported still reads.
    let mut json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["faults"][0]["kind"], "killed");
    assert_eq!(json["faults"][1]["kind"], "excluded");
    assert_eq!(json["robots"][1]["died_at"], 5);
    json.as_object_mut().unwrap().remove("faults");
    for x in json["robots"].as_array_mut().unwrap() {
        let x = x.as_object_mut().unwrap();
        x.remove("died_at");
        x.remove("excluded_at");
    }
    let old: MissionResult = serde_json::from_value(json).unwrap();
    assert!(old.faults.is_empty() && old.robots.iter().all(|x| x.died_at.is_none()));
}
