//! Tests of the radio as a whole: determinism, timing, loss, corruption, range, ordering, sharing
//! of bytes, accounting and validation. A file of its own because it outweighs the code it tests.

use std::collections::BTreeMap;

use super::*;

/// A radio whose latency is one microsecond and whose airtime is nil: the tests count time in
/// microseconds as if they were the old ticks.
fn ticked() -> RadioConfig {
    RadioConfig {
        latency: 1e-6,
        bandwidth: MAX_BANDWIDTH,
        ..RadioConfig::default()
    }
}

fn radio(config: RadioConfig) -> Radio {
    Radio::new(config, 99).unwrap()
}

/// Robots 0..n on a line, 10 units apart.
fn line(n: u32) -> Vec<(u32, f64, f64)> {
    (0..n).map(|i| (i, 10.0 * f64::from(i), 0.0)).collect()
}

fn noisy() -> RadioConfig {
    RadioConfig {
        latency: 3e-6,
        bandwidth: MAX_BANDWIDTH,
        loss: 0.3,
        corruption: 0.2,
        corrupt_bytes: 2,
        range: Some(25.0),
    }
}

/// A fixed little traffic pattern; returns everything every robot received.
fn traffic(r: &mut Radio) -> Vec<Delivery> {
    let pos = line(5);
    let mut got = Vec::new();
    for tick in 0..50u64 {
        for from in 0..5u32 {
            let to = if (tick + u64::from(from)) % 3 == 0 {
                Destination::Robot((from + 1) % 5)
            } else {
                Destination::Broadcast
            };
            r.send(tick, from, to, vec![from as u8, tick as u8, 7, 7, 7], &pos);
        }
        for robot in 0..5 {
            got.extend(r.receive(tick, robot));
        }
    }
    got
}

#[test]
fn same_calls_give_identical_deliveries() {
    let (mut a, mut b) = (radio(noisy()), radio(noisy()));
    let (da, db) = (traffic(&mut a), traffic(&mut b));
    assert!(!da.is_empty());
    assert_eq!(da, db);
    assert_eq!(a.counters(), b.counters());
    // A different seed gives different outcomes.
    let mut c = Radio::new(noisy(), 100).unwrap();
    assert_ne!(traffic(&mut c), da);
}

#[test]
fn receive_timing_does_not_change_outcomes() {
    // One radio is polled every tick, the other only at the end and in reverse robot order.
    let pos = line(4);
    let (mut a, mut b) = (radio(noisy()), radio(noisy()));
    let mut got_a: BTreeMap<u32, Vec<Delivery>> = BTreeMap::new();
    for tick in 0..30u64 {
        for from in 0..4 {
            a.send(
                tick,
                from,
                Destination::Broadcast,
                vec![1, 2, 3, tick as u8],
                &pos,
            );
            b.send(
                tick,
                from,
                Destination::Broadcast,
                vec![1, 2, 3, tick as u8],
                &pos,
            );
        }
        for robot in 0..4 {
            got_a
                .entry(robot)
                .or_default()
                .extend(a.receive(tick, robot));
        }
    }
    for robot in 0..4 {
        got_a
            .entry(robot)
            .or_default()
            .extend(a.receive(1000, robot));
    }
    for robot in (0..4).rev() {
        assert_eq!(b.receive(1000, robot), got_a[&robot]);
    }
    assert_eq!(a.counters(), b.counters());
}

#[test]
fn lossless_delivers_everything_after_exactly_latency() {
    let config = RadioConfig {
        latency: 4e-6,
        bandwidth: MAX_BANDWIDTH,
        ..ticked()
    };
    let mut r = radio(config);
    let pos = line(3);
    r.send(10, 0, Destination::Broadcast, b"map".to_vec(), &pos);
    for tick in 10..14 {
        for robot in 0..3 {
            assert!(r.receive(tick, robot).is_empty(), "early at {tick}");
        }
    }
    assert!(
        r.receive(14, 0).is_empty(),
        "sender hears its own broadcast"
    );
    for robot in [1, 2] {
        let got = r.receive(14, robot);
        assert_eq!(got.len(), 1);
        let d = &got[0];
        assert_eq!((d.from, d.to, d.sent_at_us), (0, robot, 10));
        assert_eq!(d.payload.as_slice(), b"map");
        assert!(!d.corrupted);
        assert!(r.receive(100, robot).is_empty(), "delivered twice");
    }
    let c = r.counters();
    assert_eq!(
        c,
        RadioCounters {
            sent: 1,
            delivered: 2,
            ..RadioCounters::default()
        }
    );
    assert_eq!(r.in_flight(), 0);
}

#[test]
fn total_loss_delivers_nothing() {
    let mut r = radio(RadioConfig {
        loss: 1.0,
        ..ticked()
    });
    let pos = line(4);
    for tick in 0..100 {
        r.send(
            tick,
            (tick % 4) as u32,
            Destination::Broadcast,
            vec![1],
            &pos,
        );
        r.send(tick, 0, Destination::Robot(2), vec![2], &pos);
    }
    for robot in 0..4 {
        assert!(r.receive(1000, robot).is_empty());
    }
    let c = r.counters();
    assert_eq!((c.sent, c.delivered, c.lost), (200, 0, 300 + 100));
}

#[test]
fn partial_loss_matches_its_rate() {
    let mut r = radio(RadioConfig {
        loss: 0.3,
        ..ticked()
    });
    let pos = line(2);
    for tick in 0..10_000 {
        r.send(tick, 0, Destination::Robot(1), vec![0], &pos);
    }
    let got = r.receive(u64::MAX, 1);
    let c = r.counters();
    assert_eq!(c.delivered + c.lost, 10_000);
    assert_eq!(got.len() as u64, c.delivered);
    let lost = c.lost as f64 / 10_000.0;
    // Standard error √(0.21/10⁴) ≈ 0.0046.
    assert!((lost - 0.3).abs() < 0.02, "lost fraction {lost}");
}

#[test]
fn corruption_alters_bytes_and_is_counted() {
    let mut r = radio(RadioConfig {
        corruption: 1.0,
        corrupt_bytes: 3,
        ..ticked()
    });
    let pos = line(2);
    let original: Vec<u8> = (0..32).collect();
    for tick in 0..200 {
        r.send(tick, 0, Destination::Robot(1), original.clone(), &pos);
    }
    r.send(200, 0, Destination::Robot(1), vec![0xAB], &pos);
    r.send(200, 0, Destination::Robot(1), Vec::new(), &pos);
    let got = r.receive(u64::MAX, 1);
    assert_eq!(got.len(), 202);
    for d in &got[..200] {
        assert!(d.corrupted);
        let changed = d
            .payload
            .iter()
            .zip(&original)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(changed, 3, "{:?}", d.payload);
    }
    // Shorter than corrupt_bytes: every byte altered.
    assert!(got[200].corrupted);
    assert_ne!(got[200].payload.as_slice(), [0xAB]);
    // Nothing to alter in an empty message.
    assert!(!got[201].corrupted);
    assert!(got[201].payload.is_empty());
    let c = r.counters();
    assert_eq!((c.delivered, c.corrupted), (202, 201));

    // Partial corruption: the rate shows, and intact copies are untouched.
    let mut r = radio(RadioConfig {
        corruption: 0.25,
        ..ticked()
    });
    for tick in 0..4000 {
        r.send(tick, 0, Destination::Robot(1), original.clone(), &pos);
    }
    let got = r.receive(u64::MAX, 1);
    for d in &got {
        assert_eq!(d.corrupted, d.payload.as_slice() != original);
    }
    let rate = r.counters().corrupted as f64 / 4000.0;
    assert!((rate - 0.25).abs() < 0.03, "corrupted fraction {rate}");
}

#[test]
fn range_limit_blocks_far_robots() {
    let mut r = radio(RadioConfig {
        range: Some(20.0),
        ..ticked()
    });
    let pos = line(4); // x = 0, 10, 20, 30
    r.send(0, 0, Destination::Broadcast, vec![1], &pos);
    r.send(0, 3, Destination::Robot(0), vec![2], &pos);
    assert!(r.receive(1, 0).is_empty());
    assert_eq!(r.receive(1, 1).len(), 1);
    assert_eq!(r.receive(1, 2).len(), 1, "exactly at the range is in range");
    assert!(r.receive(1, 3).is_empty());
    let c = r.counters();
    assert_eq!((c.delivered, c.out_of_range), (2, 2));

    // A sender that is not listed has no position and reaches nobody under a range limit.
    r.send(2, 9, Destination::Broadcast, vec![3], &pos);
    for robot in 0..4 {
        assert!(r.receive(10, robot).is_empty());
    }
    assert_eq!(r.counters().out_of_range, 6);
}

#[test]
fn unicast_reaches_only_its_target() {
    let mut r = radio(ticked());
    let pos = line(4);
    r.send(0, 1, Destination::Robot(3), vec![5], &pos);
    r.send(0, 1, Destination::Robot(7), vec![6], &pos);
    for robot in [0, 1, 2] {
        assert!(r.receive(5, robot).is_empty());
    }
    let got = r.receive(5, 3);
    assert_eq!(got.len(), 1);
    assert_eq!(
        (got[0].from, got[0].to, got[0].payload.to_vec()),
        (1, 3, vec![5])
    );
    // The unlisted target counts as lost.
    assert_eq!(r.counters().lost, 1);
    assert_eq!(r.counters().delivered, 1);
}

#[test]
fn delivery_order_is_instant_then_sequence() {
    let mut r = radio(RadioConfig {
        latency: 2e-6,
        bandwidth: MAX_BANDWIDTH,
        ..ticked()
    });
    let pos = line(4);
    // Sent at instants 5, 3, 3, 4 (in that call order) by robots 1, 2, 3, 2: each sender's
    // own sends go forward in time, as they do in a mission (a transmitter busy until 5 would
    // hold a message sent at 4 back until then).
    let s0 = r.send(5, 1, Destination::Robot(0), vec![0], &pos);
    let s1 = r.send(3, 2, Destination::Robot(0), vec![1], &pos);
    let s2 = r.send(3, 3, Destination::Broadcast, vec![2], &pos);
    let s3 = r.send(4, 2, Destination::Robot(0), vec![3], &pos);
    assert_eq!((s0, s1, s2, s3), (0, 1, 2, 3));
    let got = r.receive(7, 0);
    let order: Vec<(u64, u64)> = got.iter().map(|d| (d.sent_at_us + 2, d.seq)).collect();
    assert_eq!(order, vec![(5, 1), (5, 2), (6, 3), (7, 0)]);
}

#[test]
fn listing_order_of_positions_does_not_matter() {
    let mut pos = line(6);
    let (mut a, mut b) = (radio(noisy()), radio(noisy()));
    for tick in 0..40 {
        a.send(tick, 2, Destination::Broadcast, vec![9; 8], &pos);
        pos.reverse();
        b.send(tick, 2, Destination::Broadcast, vec![9; 8], &pos);
    }
    for robot in 0..6 {
        assert_eq!(a.receive(1000, robot), b.receive(1000, robot));
    }
}

#[test]
fn a_broadcast_is_stored_once_and_only_corrupted_copies_own_bytes() {
    let mut r = radio(RadioConfig {
        corruption: 0.5,
        ..ticked()
    });
    let pos = line(40);
    let map: Vec<u8> = (0..=255).collect();
    let sent = Payload::from(map.clone());
    r.send(0, 0, Destination::Broadcast, sent.clone(), &pos);
    let got: Vec<Delivery> = (1..40).flat_map(|robot| r.receive(1, robot)).collect();
    assert_eq!(got.len(), 39);
    let (bad, good): (Vec<&Delivery>, Vec<&Delivery>) = got.iter().partition(|d| d.corrupted);
    assert!(bad.len() > 5 && good.len() > 5, "{} corrupted", bad.len());
    for d in &good {
        assert!(
            d.payload.shares_bytes_with(&sent),
            "an intact copy was copied"
        );
        assert_eq!(d.payload.as_slice(), map);
    }
    for (k, d) in bad.iter().enumerate() {
        assert!(!d.payload.shares_bytes_with(&sent));
        assert!(bad[..k]
            .iter()
            .all(|e| !e.payload.shares_bytes_with(&d.payload)));
        assert_ne!(d.payload.as_slice(), map);
    }
    // Corrupting a copy never reaches into the sender's bytes.
    assert_eq!(sent.as_slice(), map);
}

/// Every copy is out of range, lost, delivered or in flight, and the events itemise the
/// counters — under loss, corruption, a range limit, unicasts to nobody and a death.
#[test]
fn every_copy_is_accounted_for() {
    let pos = line(5);
    let mut r = radio(noisy());
    let mut copies = 0u64;
    for tick in 0..60u64 {
        for from in 0..5u32 {
            let to = match (tick + u64::from(from)) % 4 {
                0 => Destination::Robot((from + 2) % 5),
                1 => Destination::Robot(17),
                _ => Destination::Broadcast,
            };
            copies += match to {
                Destination::Broadcast => 4,
                Destination::Robot(_) => 1,
            };
            r.send(tick, from, to, vec![from as u8; 6], &pos);
        }
        // Robot 4 never listens; robot 3 only every fifth tick.
        for robot in 0..3 {
            r.receive(tick, robot);
        }
        if tick % 5 == 0 {
            r.receive(tick, 3);
        }
        let c = r.counters();
        assert_eq!(
            copies,
            c.delivered + c.lost + c.out_of_range + r.in_flight(),
            "tick {tick}"
        );
    }
    assert!(r.in_flight() > 0);
    r.drop_queue(60, 4);
    let c = r.counters();
    assert_eq!(
        copies,
        c.delivered + c.lost + c.out_of_range + r.in_flight()
    );
    let count = |f: &dyn Fn(&RadioEventKind) -> bool| {
        r.events().iter().filter(|e| f(&e.kind)).count() as u64
    };
    assert_eq!(count(&|k| matches!(k, RadioEventKind::Sent { .. })), c.sent);
    assert_eq!(count(&|k| matches!(k, RadioEventKind::Lost { .. })), c.lost);
    assert_eq!(
        count(&|k| matches!(k, RadioEventKind::OutOfRange { .. })),
        c.out_of_range
    );
    assert_eq!(
        count(&|k| matches!(k, RadioEventKind::Delivered { .. })),
        c.delivered
    );
    assert_eq!(
        count(&|k| matches!(
            k,
            RadioEventKind::Delivered {
                corrupted: true,
                ..
            }
        )),
        c.corrupted
    );
    assert!(c.lost > 0 && c.out_of_range > 0 && c.corrupted > 0);
}

#[test]
fn a_dead_robots_queue_is_dropped_as_lost() {
    let mut r = radio(RadioConfig {
        latency: 10e-6,
        bandwidth: MAX_BANDWIDTH,
        ..ticked()
    });
    let pos = line(3);
    for tick in 0..4 {
        r.send(
            tick,
            0,
            Destination::Broadcast,
            vec![tick as u8; 1000],
            &pos,
        );
    }
    assert_eq!(r.in_flight(), 8);
    assert_eq!(r.drop_queue(5, 2), 4);
    assert_eq!(r.drop_queue(6, 2), 0, "dropped twice");
    assert_eq!(r.in_flight(), 4);
    assert!(r.receive(u64::MAX, 2).is_empty());
    let c = r.counters();
    assert_eq!((c.lost, c.delivered), (4, 0));
    let lost: Vec<(u64, u64)> = r
        .events()
        .iter()
        .filter(|e| e.kind == RadioEventKind::Lost { to: 2 })
        .map(|e| (e.at_us, e.seq))
        .collect();
    assert_eq!(lost, vec![(5, 0), (5, 1), (5, 2), (5, 3)]);
    // Robot 1 is untouched.
    assert_eq!(r.receive(13, 1).len(), 4);
}

#[test]
fn receive_pending_hands_over_the_same_copies_at_once() {
    // Same traffic into two radios; one is read when everything is due, the other at once.
    let pos = line(4);
    let config = RadioConfig {
        latency: 1000e-6,
        bandwidth: MAX_BANDWIDTH,
        ..noisy()
    };
    let (mut a, mut b) = (radio(config.clone()), radio(config));
    for tick in 0..30u64 {
        for from in 0..4 {
            for r in [&mut a, &mut b] {
                r.send(
                    tick,
                    from,
                    Destination::Broadcast,
                    vec![from as u8, tick as u8],
                    &pos,
                );
            }
        }
    }
    for robot in 0..4 {
        assert!(b.receive(29, robot).is_empty(), "nothing is due yet");
        let late = a.receive(u64::MAX, robot);
        let now = b.receive_pending(29, robot);
        assert!(!now.is_empty());
        assert_eq!(now, late);
        assert!(b.receive_pending(29, robot).is_empty(), "handed over twice");
    }
    assert_eq!(a.counters(), b.counters());
    assert_eq!(b.in_flight(), 0);
    // Stamped when they were handed over.
    assert!(b
        .events()
        .iter()
        .filter(|e| matches!(e.kind, RadioEventKind::Delivered { .. }))
        .all(|e| e.at_us == 29));
}

#[test]
fn validation_names_field_and_value() {
    let bad = |config: RadioConfig| Radio::new(config, 0).unwrap_err().to_string();
    let d = RadioConfig::default;
    assert_eq!(
        bad(RadioConfig { loss: 1.5, ..d() }),
        "radio.loss is 1.5: must be a probability in [0, 1]"
    );
    assert!(bad(RadioConfig {
        loss: f64::NAN,
        ..d()
    })
    .starts_with("radio.loss is NaN"));
    assert!(bad(RadioConfig {
        corruption: -0.1,
        ..d()
    })
    .starts_with("radio.corruption is -0.1"));
    assert!(bad(RadioConfig {
        corrupt_bytes: 0,
        ..d()
    })
    .starts_with("radio.corrupt_bytes is 0"));
    assert!(bad(RadioConfig {
        latency: -1e-6,
        ..d()
    })
    .starts_with("radio.latency is -1e-6"));
    assert!(bad(RadioConfig {
        bandwidth: 0.0,
        ..d()
    })
    .starts_with("radio.bandwidth is 0"));
    assert!(bad(RadioConfig {
        range: Some(-5.0),
        ..d()
    })
    .starts_with("radio.range is -5"));
    assert!(bad(RadioConfig {
        range: Some(f64::INFINITY),
        ..d()
    })
    .starts_with("radio.range is inf"));
    assert!(Radio::new(noisy(), 0).is_ok());
}

#[test]
fn airtime_queues_a_senders_messages_and_latency_follows_the_last_byte() {
    // 1000 bytes a second and 0.5 s of latency: a 250-byte message is on the air 0.25 s.
    let mut r = radio(RadioConfig {
        latency: 0.5,
        bandwidth: 1000.0,
        ..ticked()
    });
    let pos = line(3);
    r.send(0, 0, Destination::Robot(1), vec![0; 250], &pos);
    // Sent at the same instant, it waits for the first to leave the air.
    r.send(0, 0, Destination::Robot(1), vec![1; 250], &pos);
    // Another sender's transmitter is free.
    r.send(0, 2, Destination::Robot(1), vec![2; 250], &pos);
    let heard_at = |r: &mut Radio, us: u64| -> Vec<u8> {
        r.receive(us, 1).iter().map(|d| d.payload[0]).collect()
    };
    assert_eq!(heard_at(&mut r, 749_999), Vec::<u8>::new());
    assert_eq!(heard_at(&mut r, 750_000), vec![0, 2]);
    assert_eq!(heard_at(&mut r, 999_999), Vec::<u8>::new());
    assert_eq!(heard_at(&mut r, 1_000_000), vec![1]);
    // With no latency and no airtime a message still arrives a microsecond later.
    let mut quick = radio(RadioConfig {
        latency: 0.0,
        ..ticked()
    });
    quick.send(7, 0, Destination::Robot(1), vec![9], &pos);
    assert!(quick.receive(7, 1).is_empty());
    assert_eq!(quick.receive(8, 1).len(), 1);
}
