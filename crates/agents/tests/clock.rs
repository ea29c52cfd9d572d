//! What the mission clock makes testable: speed buys distance in time, more robots map sooner
//! (Proposition 2, §6.1), and map broadcasts cost airtime. Each claim is checked over fixed seeds
//! with a margin derived from the model, not from a run.

use std::collections::BTreeMap;

use mdl_agents::programs::{ProgramName, ProgramSpec};
use mdl_agents::runner::{EndReason, RobotResult};
use mdl_agents::scenario::{Completion, RobotEntry, Scenario, TeamConfig};
use mdl_core::math;
use mdl_sim::noise::ErrorModel;
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::world::WorldSpec;

/// The length of the robot's true path (its samples are joined by straight drives).
fn path_length(r: &RobotResult) -> f64 {
    r.path
        .windows(2)
        .map(|w| {
            math::hypot(
                w[1].true_pose.x - w[0].true_pose.x,
                w[1].true_pose.y - w[0].true_pose.y,
            )
        })
        .sum()
}

fn wanderer(speed: f64, seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(
        mdl_sim::world::PaperShape::Rectangle,
        0.0,
        0.0,
        "linear",
        seed,
    );
    s.world = WorldSpec::paper_three_objects();
    s.robots = vec![RobotEntry {
        speed,
        ..RobotEntry::paper(25.0, 12.0, 90.0)
    }];
    s.program = ProgramSpec::new(ProgramName::Wander);
    s.errors = ErrorModel::none();
    s.team = TeamConfig {
        exchange_period: 0.0,
    };
    s.time_limit = 300.0;
    s
}

#[test]
fn twice_the_speed_covers_about_twice_the_path_in_the_same_time() {
    // A wander cycle is a 0.5 s sonar ring and a 4-unit move (4 s at speed 1, 2 s at speed 2),
    // plus a turn of 1 s on average (90°/s) when blocked. So the path per second grows by
    // (4.5 + p) / (2.5 + p) for a turn in a fraction p of the cycles: 1.8 with none, 1.6 with one
    // in every cycle. Doubling the speed cannot quite double the path: scans and turns take as
    // long as before.
    let (mut slow, mut fast) = (0.0, 0.0);
    for seed in 0..10 {
        let a = mdl_agents::run(&wanderer(1.0, seed)).unwrap();
        let b = mdl_agents::run(&wanderer(2.0, seed)).unwrap();
        assert_eq!((a.end, b.end), (EndReason::TimeLimit, EndReason::TimeLimit));
        assert_eq!((a.duration, b.duration), (300.0, 300.0));
        slow += path_length(&a.robots[0]);
        fast += path_length(&b.robots[0]);
    }
    let ratio = fast / slow;
    assert!(
        (1.6..=2.0).contains(&ratio),
        "speed 2 drove {fast:.0} units against {slow:.0} at speed 1: ratio {ratio:.3}"
    );
}

/// Seconds experiment two's team of `robots` takes until a global map knows `free_known` of the
/// free space, or `None` if it never does.
fn time_to_coverage(robots: usize, free_known: f64, seed: u64) -> Option<f64> {
    let mut s = Scenario::paper_experiment_two(robots, 1.0, 0.1, "linear", seed);
    s.completion = Completion::FreeKnown { free_known };
    let r = mdl_agents::run(&s).unwrap();
    (r.end == EndReason::FreeKnownReached).then_some(r.duration)
}

#[test]
fn more_robots_reach_the_same_coverage_sooner() {
    // Proposition 2 (§6.1): the team's mapping time falls as robots are added. Over 8 seeds the
    // mean time to 70 % of the free space known falls from 1 to 2 to 3 robots; a mission that
    // never gets there counts as its time limit (20 000 s), which only penalises the smaller team
    // more.
    let seeds = 0..8;
    let mean = |robots: usize| {
        let times: Vec<f64> = seeds
            .clone()
            .map(|seed| time_to_coverage(robots, 0.7, seed).unwrap_or(20_000.0))
            .collect();
        times.iter().sum::<f64>() / times.len() as f64
    };
    let (one, two, three) = (mean(1), mean(2), mean(3));
    assert!(
        three < two && two < one,
        "mean seconds to 70 % known: 1 robot {one:.0}, 2 robots {two:.0}, 3 robots {three:.0}"
    );
}

/// Per map broadcast (a sent message of more than `min_bytes`): its size and the seconds from
/// its sending to its first delivery during the mission. The closing round, at `end_us`, hands
/// over what is still on its way, early, so it does not count.
fn map_lags(events: &[RadioEvent], min_bytes: usize, end_us: u64) -> Vec<(usize, f64)> {
    let mut sent: BTreeMap<u64, (u64, usize)> = BTreeMap::new();
    let mut lags = Vec::new();
    for e in events {
        match e.kind {
            RadioEventKind::Sent { bytes, .. } if bytes > min_bytes => {
                sent.insert(e.seq, (e.at_us, bytes));
            }
            RadioEventKind::Delivered { .. } if e.at_us < end_us => {
                if let Some((at, bytes)) = sent.remove(&e.seq) {
                    lags.push((bytes, (e.at_us - at) as f64 / 1e6));
                }
            }
            _ => {}
        }
    }
    lags
}

#[test]
fn a_low_bandwidth_delays_each_map_by_its_own_airtime_only() {
    // A map of experiment two's 100 × 100 grid grows to tens of kilobytes as it fills. At 1000
    // bytes a second its airtime soon exceeds the 10 s exchange period. A robot whose transmitter
    // is still busy skips the exchange instead of queueing another map behind the last (which
    // made each map later than the one before, and the queue grow with the mission): so each map
    // arrives its own airtime and the latency after it was sent, and is heard at the receiver's
    // next exchange.
    for seed in 0..3 {
        let mut s = Scenario::paper_experiment_two(2, 1.0, 0.1, "linear", seed);
        s.radio.bandwidth = 1000.0;
        let slow = mdl_agents::run(&s).unwrap();
        let lags = map_lags(
            &slow.radio_events,
            200,
            mdl_sim::clock::micros(slow.duration),
        );
        assert!(
            lags.len() >= 4,
            "seed {seed}: {} maps delivered",
            lags.len()
        );
        let mut longer_than_the_period = 0;
        for &(bytes, lag) in &lags {
            let airtime = bytes as f64 / 1000.0;
            longer_than_the_period += usize::from(airtime > s.team.exchange_period);
            // Robots hear at their exchanges: the first one after the map arrived.
            let period = s.team.exchange_period;
            let heard_by = ((airtime + s.radio.latency) / period).ceil() * period;
            assert!(
                lag >= airtime && lag <= heard_by + 1e-6,
                "seed {seed}: a {bytes}-byte map ({airtime} s on the air) was heard {lag} s after \
                 it was sent"
            );
        }
        assert!(
            longer_than_the_period > 0,
            "seed {seed}: every map was short"
        );
        // The default radio (125 000 bytes/s) puts a map on the air for a fifth of a second at
        // most, so every map is there for the receiver's next exchange, one period later.
        let quick =
            mdl_agents::run(&Scenario::paper_experiment_two(2, 1.0, 0.1, "linear", seed)).unwrap();
        let quick_lags = map_lags(
            &quick.radio_events,
            200,
            mdl_sim::clock::micros(quick.duration),
        );
        assert!(!quick_lags.is_empty());
        assert!(
            quick_lags
                .iter()
                .all(|&(_, lag)| lag <= s.team.exchange_period),
            "{quick_lags:?}"
        );
    }
}

#[test]
fn statements_carry_the_time_they_were_taken() {
    // Eq. 20 in seconds: a log's times rise with the robot's commands, a move's statement and the
    // next one are at least the move's length over the speed apart, and the last is within the
    // mission.
    let r = mdl_agents::run(&wanderer(1.0, 3)).unwrap();
    let log = r.robots[0].log.statements();
    assert!(log.len() > 20);
    for w in log.windows(2) {
        assert!(w[0].time.0 <= w[1].time.0);
        if let Some(mdl_core::ActionReaction::Move {
            reported: Some(reported),
            ..
        }) = w[0].action_reaction
        {
            // The encoders count the commanded distance unless the body is stopped; at 1 unit/s
            // the move took at least that long in either case.
            assert!(
                w[1].time.0 - w[0].time.0 >= reported.abs() - 1e-6,
                "a move of {reported} took {} s",
                w[1].time.0 - w[0].time.0
            );
        }
    }
    assert!(log.last().unwrap().time.0 <= r.duration);
}

/// Two space-filling robots released head-on in a corridor too narrow to pass in (16 units for two
/// bodies of diameter 10), exchanging maps every second, without error.
fn corridor(seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_two(2, 0.0, 0.0, "linear", seed);
    s.world.obstacles.clear();
    s.world.width = 120.0;
    s.world.height = 18.0;
    s.robots = vec![
        RobotEntry {
            waypoints: 0,
            ..RobotEntry::paper(20.0, 9.0, 0.0)
        },
        RobotEntry {
            waypoints: 0,
            ..RobotEntry::paper(100.0, 9.0, 180.0)
        },
    ];
    s.waypoints.origin = None;
    s.errors = ErrorModel::none();
    s.team = TeamConfig {
        exchange_period: 1.0,
    };
    s.completion = Completion::Program;
    s.time_limit = 120.0;
    s
}

/// The least and the greatest x robot `r` can have had at `t`: between two samples a robot drove
/// straight or turned, so its x then lies between the two samples' x.
fn x_bounds_at(r: &RobotResult, t: f64) -> (f64, f64) {
    let after = r.path.partition_point(|p| p.time < t);
    let before = &r.path[after.saturating_sub(1)];
    let next = r.path.get(after).unwrap_or(before);
    let (a, b) = (before.true_pose.x, next.true_pose.x);
    (a.min(b), a.max(b))
}

#[test]
fn robots_meeting_head_on_back_off_and_never_pass_through() {
    const RADIUS: f64 = 5.0;
    for seed in 0..10 {
        let result = mdl_agents::run(&corridor(seed)).unwrap();
        let [left, right] = [&result.robots[0], &result.robots[1]];
        // Never through each other: at every sample of either robot, the other's x is at least a
        // diameter away on its own side (a sliver under it for the contact skin).
        let mut closest = f64::INFINITY;
        for p in &left.path {
            let gap = x_bounds_at(right, p.time).0 - p.true_pose.x;
            assert!(
                gap >= 2.0 * RADIUS - 1e-3,
                "seed {seed}: gap {gap} at {} s",
                p.time
            );
            closest = closest.min(gap);
        }
        for p in &right.path {
            let gap = p.true_pose.x - x_bounds_at(left, p.time).1;
            assert!(
                gap >= 2.0 * RADIUS - 1e-3,
                "seed {seed}: gap {gap} at {} s",
                p.time
            );
            closest = closest.min(gap);
        }
        // They met: mid-move, as neither planned to touch (each stops `gap` short of the echo it
        // read before starting; both moved at once and closed it from both sides).
        assert!(
            closest < 2.0 * RADIUS + 0.2,
            "seed {seed}: closest {closest}"
        );
        for (i, (r, toward)) in [(left, 1.0), (right, -1.0)].into_iter().enumerate() {
            assert!(r.counters.bumps >= 1, "seed {seed}: robot {i} never bumped");
            // And backed off (§3.3.1): the first reverse drive, still facing the other robot,
            // is a back-off of 0.5–1.5 radii, not a turn away.
            let back = r
                .path
                .windows(2)
                .find_map(|w| {
                    let dx = (w[1].true_pose.x - w[0].true_pose.x) * toward;
                    let facing = math::cos(w[0].true_pose.heading) * toward > 0.99;
                    (dx < -1e-9 && facing && w[0].true_pose.heading == w[1].true_pose.heading)
                        .then_some((-dx, w[1].time))
                })
                .unwrap_or_else(|| panic!("seed {seed}: robot {i} never backed off"));
            assert!(
                (0.5 * RADIUS..1.5 * RADIUS).contains(&back.0),
                "seed {seed}: robot {i} backed {} units",
                back.0
            );
        }
    }
}
