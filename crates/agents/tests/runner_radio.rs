//! The runner's side of the radio and of faults: a finished robot keeps hearing the team, so
//! nothing piles up in its inbox however long the others go on; the closing exchange round takes
//! no time whatever the latency, and `duration` is the mission's own; every fault that took effect
//! is reported with its instant, and a killed robot's result says when it died.

mod support;

use std::collections::BTreeSet;

use mdl_agents::runner::{FaultKind, FaultReport};
use mdl_agents::scenario::{Fault, RobotEntry};
use mdl_agents::{run, EndReason, MissionResult, Scenario};
use mdl_sim::clock::micros;
use mdl_sim::radio::RadioEventKind;
use mdl_sim::world::PaperShape;
use support::fault_matrix::check_radio_counters;

/// Two tracing robots around the potato: robot 0 has no sonars, so its program is done at once;
/// robot 1 starts away from the object and follows what it meets, but its loop is never long
/// enough to close, so it runs to the time limit (seconds).
fn one_finished(time_limit: f64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(PaperShape::Potato, 2.0, 0.25, "linear", 0);
    let mut idle = RobotEntry::paper(20.0, 20.0, 0.0);
    idle.body.sonars = 0;
    s.robots = vec![idle, RobotEntry::paper(80.0, 50.0, 90.0)];
    s.program.trace.min_loop = 1e6;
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

/// The send and delivery instants (µs) of every copy delivered to robot `to`.
fn delivery_delays(r: &MissionResult, to: u32) -> Vec<(u64, u64)> {
    let sent: std::collections::BTreeMap<u64, u64> = r
        .radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Sent { .. }))
        .map(|e| (e.seq, e.at_us))
        .collect();
    r.radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { to: t, .. } if t == to))
        .map(|e| (sent[&e.seq], e.at_us))
        .collect()
}

#[test]
fn a_finished_robot_keeps_hearing_so_its_inbox_never_fills() {
    let s = one_finished(2000.0);
    let period = s.team.exchange_period;
    assert_eq!(period, 10.0, "the default exchange period");
    let r = run(&s).unwrap();
    assert_eq!(r.end, EndReason::TimeLimit);
    assert_eq!(r.duration, 2000.0);
    assert!(r.robots[0].finished && !r.robots[1].finished);
    assert_eq!(r.robots[0].counters.commands, 0, "robot 0 never acted");
    // Robot 1 broadcast its map at every exchange, t = 10, 20, …, 2000 s (the one at the time
    // limit included), and once more in the closing round; everything it sent reached robot 0.
    let maps = r.robots[1].counters.maps_sent;
    assert_eq!(maps, (2000.0 / period) as u64 + 1);
    assert_eq!(r.robots[0].counters.maps_received, maps);
    // And each copy was taken off the radio at the first exchange after it arrived (sent at an
    // exchange, it arrives 10 ms of latency and a fraction of a second of airtime later, well
    // before the next exchange, one period on), not left queued until the mission's end: what the
    // radio holds for a finished robot is one exchange's worth, not the whole mission's. Only what
    // was sent at the end itself (the exchange at the time limit and the closing round) is handed
    // over by the closing round, at once.
    let end = micros(r.duration);
    let delays = delivery_delays(&r, 0);
    assert!(delays.len() as u64 >= maps, "{} copies", delays.len());
    let late: Vec<&(u64, u64)> = delays
        .iter()
        .filter(|&&(s, d)| !(d - s == micros(period) || s == end && d == end))
        .collect();
    assert!(
        late.is_empty(),
        "{} of {} copies: {late:?}",
        late.len(),
        delays.len()
    );
    // The closing round still fuses robot 1's last map into robot 0's global map.
    assert!(holds_final_map(&r, 1, 0) && holds_final_map(&r, 0, 1));
    check_radio_counters(&r).unwrap();
}

#[test]
fn the_closing_round_takes_no_time_whatever_the_latency() {
    let mut s = Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", 3);
    s.time_limit = 300.0;
    let quick = run(&s).unwrap();
    // The longest latency there is: 10⁶ s, far beyond the mission.
    s.radio.latency = 1e6;
    let slow = run(&s).unwrap();
    for r in [&quick, &slow] {
        assert!(
            r.duration <= s.time_limit,
            "{} s, past the limit",
            r.duration
        );
        // Nothing happens after the mission's last instant: the closing round is at it.
        let last = r.radio_events.iter().map(|e| e.at_us).max().unwrap();
        assert!(
            last <= micros(r.duration),
            "a radio event at {last} µs, after {} s",
            r.duration
        );
        // And it still did its work: each robot's global map holds the other's final map.
        assert!(holds_final_map(r, 0, 1) && holds_final_map(r, 1, 0));
        check_radio_counters(r).unwrap();
    }
    // With a latency longer than the mission nothing arrives before the closing round, so the
    // robots map alone for longer; every copy still arrives then.
    assert!(slow.duration >= quick.duration);
    assert_eq!(
        delivery_delays(&slow, 0)
            .iter()
            .filter(|(s, d)| d < s)
            .count(),
        0
    );
    let delivered: Vec<u64> = slow
        .radio_events
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { .. }))
        .map(|e| e.at_us)
        .collect();
    assert!(!delivered.is_empty());
    assert!(delivered.iter().all(|&at| at == micros(slow.duration)));
    // With the default 10 ms latency, by contrast, maps are heard during the mission.
    assert!(quick
        .radio_events
        .iter()
        .any(|e| matches!(e.kind, RadioEventKind::Delivered { .. })
            && e.at_us < micros(quick.duration)));
    assert_eq!(slow.radio.lost + slow.radio.out_of_range, 0);
}

#[test]
fn the_time_limit_is_the_reported_length() {
    // A mission that runs out of time reports the limit, not the limit plus the closing round.
    let r = run(&one_finished(150.0)).unwrap();
    assert_eq!((r.end, r.duration), (EndReason::TimeLimit, 150.0));
}

#[test]
fn faults_that_took_effect_are_reported_with_their_instants() {
    let mut s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", 11);
    // Robot 1 dies between the exchanges at 20 s and 30 s, after it has broadcast twice and while
    // the maps the others broadcast at 20 s are on their way to it; robot 2 is excluded between
    // the exchanges at 10 s and 20 s. Neither instant is one at which anything else happens.
    let (killed, excluded) = (25.123_457, 17.25);
    s.faults = vec![
        Fault::Kill {
            robot: 0,
            at: 99_999.0,
        }, // after the end: never happens
        Fault::Exclude {
            robot: 2,
            at: excluded,
        },
        Fault::Kill {
            robot: 1,
            at: killed,
        },
        Fault::Kill { robot: 1, at: 30.0 },    // already dead
        Fault::Exclude { robot: 2, at: 40.0 }, // already excluded
    ];
    let r = run(&s).unwrap();
    assert!(r.duration > 40.0 && r.duration < 99_999.0, "{}", r.duration);
    // The clock stopped at each fault's instant exactly, so the reports carry the scheduled times.
    assert_eq!(
        r.faults,
        vec![
            FaultReport {
                kind: FaultKind::Excluded,
                robot: 2,
                time: excluded
            },
            FaultReport {
                kind: FaultKind::Killed,
                robot: 1,
                time: killed
            },
        ]
    );
    let died: Vec<Option<f64>> = r.robots.iter().map(|x| x.died_at).collect();
    assert_eq!(died, vec![None, Some(killed), None]);
    let excluded_at: Vec<Option<f64>> = r.robots.iter().map(|x| x.excluded_at).collect();
    assert_eq!(excluded_at, vec![None, None, Some(excluded)]);
    assert!(!r.robots[1].true_pose.alive && r.robots[0].true_pose.alive);
    // A dead robot did nothing from its death on.
    assert!(!r.robots[1].log.is_empty());
    assert!(r.robots[1]
        .log
        .statements()
        .iter()
        .all(|m| m.time.0 < killed));
    assert!(r.robots[1].path.iter().all(|p| p.time <= killed));
    // It reached nobody after it died, and what was on its way to it was dropped as lost then.
    let death = micros(killed);
    let mut sent_by_1 = 0;
    let mut dropped_for_1 = BTreeSet::new();
    for e in &r.radio_events {
        if e.from == 1 && matches!(e.kind, RadioEventKind::Sent { .. }) {
            assert!(e.at_us < death, "robot 1 sent at {} µs", e.at_us);
            sent_by_1 += 1;
        }
        match e.kind {
            RadioEventKind::Delivered { to: 1, .. } => {
                assert!(e.at_us < death, "robot 1 heard at {} µs", e.at_us)
            }
            RadioEventKind::Lost { to: 1 } => {
                assert_eq!(e.at_us, death, "a copy for robot 1 lost at {} µs", e.at_us);
                dropped_for_1.insert(e.from);
            }
            _ => {}
        }
    }
    assert!(sent_by_1 >= 2, "robot 1 sent {sent_by_1} messages");
    assert_eq!(dropped_for_1, BTreeSet::from([0, 2]));
    check_radio_counters(&r).unwrap();
    // The report serialises, and a result saved before faults were reported still reads.
    let mut json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["faults"][0]["kind"], "excluded");
    assert_eq!(json["faults"][1]["kind"], "killed");
    assert_eq!(json["faults"][1]["time"], killed);
    assert_eq!(json["robots"][1]["died_at"], killed);
    json.as_object_mut().unwrap().remove("faults");
    for x in json["robots"].as_array_mut().unwrap() {
        let x = x.as_object_mut().unwrap();
        x.remove("died_at");
        x.remove("excluded_at");
    }
    let old: MissionResult = serde_json::from_value(json).unwrap();
    assert!(old.faults.is_empty() && old.robots.iter().all(|x| x.died_at.is_none()));
}

#[test]
fn a_robot_does_not_broadcast_while_its_last_map_is_still_on_the_air() {
    // At 1,000 bytes a second a robot's map (experiment two, 10⁴ cells) takes longer to send than
    // the 10 s exchange period. Broadcasting every period would queue map behind map, each staler
    // than the last, and the queue (held in memory) would grow with the mission; a robot instead
    // waits for its transmitter. So a robot's sends never overlap: each map send starts after the
    // airtime of the one before.
    let mut s = Scenario::paper_experiment_two(2, 2.0, 0.25, "linear", 0);
    s.radio.bandwidth = 1_000.0;
    s.time_limit = 600.0;
    let r = run(&s).unwrap();
    let mut overlapping = 0;
    let mut long_maps = 0;
    for robot in 0..2u32 {
        let mut busy_until = 0u64;
        let mut batch_at = None;
        for e in r.radio_events.iter().filter(|e| e.from == robot) {
            if let RadioEventKind::Sent { bytes, .. } = e.kind {
                // The closing round sends at the mission's end, when nothing is transmitted any
                // more (its copies are heard at once).
                if e.at_us >= micros(r.duration) {
                    continue;
                }
                // What one exchange sends (the map, then any tunnels and notes) goes out as one
                // batch: only a later send must wait for the transmitter.
                if batch_at != Some(e.at_us) && e.at_us < busy_until {
                    overlapping += 1;
                }
                batch_at = Some(e.at_us);
                let airtime = micros(bytes as f64 / s.radio.bandwidth);
                long_maps += usize::from(airtime > micros(s.team.exchange_period));
                busy_until = busy_until.max(e.at_us) + airtime;
            }
        }
    }
    assert!(long_maps > 0, "no map took longer than the period to send");
    assert_eq!(
        overlapping, 0,
        "a send started while an earlier one was on the air"
    );
}
