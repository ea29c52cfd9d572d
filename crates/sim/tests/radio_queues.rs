//! The radio as the simulation drives it: a dead robot's queue is dropped (counted lost) so it holds
//! no memory for the rest of the mission, a broadcast is one set of bytes however many robots hear
//! it, and the closing exchange can hand over what is still in the air without moving the clock.

use mdl_core::RobotSpec;
use mdl_sim::io::RobotId;
use mdl_sim::noise::ErrorModel;
use mdl_sim::radio::{Destination, RadioConfig, RadioEventKind, MAX_BANDWIDTH};
use mdl_sim::sim::{RobotDef, Sim, SimConfig, StartPose};
use mdl_sim::world::WorldSpec;

/// `robots` robots 20 apart with a radio of `latency_us` microseconds and no airtime to speak of,
/// so instants count like the old ticks.
fn sim(robots: usize, latency_us: u32) -> (Sim, mdl_sim::TruthAccess) {
    let world = WorldSpec::new(100.0, 100.0);
    let robots = (0..robots)
        .map(|i| {
            RobotDef::new(
                RobotSpec::paper_robot(),
                StartPose {
                    x: 15.0 + 20.0 * i as f64,
                    y: 50.0,
                    heading_deg: 0.0,
                },
            )
        })
        .collect();
    Sim::new(SimConfig {
        errors: ErrorModel::none(),
        radio: RadioConfig {
            latency: f64::from(latency_us) * 1e-6,
            bandwidth: MAX_BANDWIDTH,
            ..RadioConfig::default()
        },
        seed: 3,
        ..SimConfig::new(world, robots)
    })
    .unwrap()
}

/// Moves the clock on one microsecond (no robot is busy).
fn step(sim: &mut Sim) {
    let next = sim.now() + 1;
    assert_eq!(sim.advance(next), next);
}

#[test]
fn a_killed_robots_queue_is_dropped_and_counted_lost() {
    let (mut sim, truth) = sim(3, 5);
    for _ in 0..4 {
        sim.io(RobotId(0))
            .send(Destination::Broadcast, vec![7; 10_000]);
        step(&mut sim);
    }
    sim.kill(RobotId(2), &truth);
    let c = sim.radio_counters();
    assert_eq!((c.sent, c.lost, c.delivered), (4, 4, 0));
    let lost: Vec<u64> = sim
        .radio_events(&truth)
        .iter()
        .filter(|e| e.kind == RadioEventKind::Lost { to: 2 })
        .map(|e| e.at_us)
        .collect();
    assert_eq!(lost, vec![4; 4], "lost when it died");
    for _ in 0..10 {
        step(&mut sim);
    }
    assert!(sim.io(RobotId(2)).receive().is_empty());
    assert_eq!(sim.io(RobotId(1)).receive().len(), 4);
    assert_eq!(sim.radio_counters().delivered, 4);
}

#[test]
fn every_robot_hears_the_same_bytes_of_a_broadcast() {
    let (mut sim, _) = sim(4, 1);
    sim.io(RobotId(0))
        .send(Destination::Broadcast, vec![1, 2, 3, 4]);
    step(&mut sim);
    let got: Vec<_> = (1..4)
        .map(|r| sim.io(RobotId(r)).receive().remove(0))
        .collect();
    for m in &got {
        assert_eq!(m.payload.as_slice(), [1, 2, 3, 4]);
        assert!(m.payload.shares_bytes_with(&got[0].payload));
    }
}

#[test]
fn receive_pending_hands_over_everything_queued_without_moving_the_clock() {
    let (mut sim, truth) = sim(2, 1_000);
    for k in 0..3u8 {
        sim.io(RobotId(0)).send(Destination::Robot(1), vec![k]);
        step(&mut sim);
    }
    assert!(sim.io(RobotId(1)).receive().is_empty());
    let got = sim.io(RobotId(1)).receive_pending(&truth);
    let payloads: Vec<u8> = got.iter().map(|m| m.payload[0]).collect();
    assert_eq!(payloads, vec![0, 1, 2]);
    assert_eq!(sim.now(), 3);
    assert_eq!(sim.radio_counters().delivered, 3);
    // A dead robot hears nothing, pending or not.
    sim.io(RobotId(1)).send(Destination::Robot(0), vec![9]);
    sim.kill(RobotId(0), &truth);
    assert!(sim.io(RobotId(0)).receive_pending(&truth).is_empty());
}
