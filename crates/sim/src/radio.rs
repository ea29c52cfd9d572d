//! The robots' radio: broadcast and unicast with latency, loss, corruption and an optional range
//! limit, deterministic to the bit.
//!
//! This module owns message transport between robots and nothing else: what the payload means
//! (map tiles with their own checksums, §4.8) is the agents' business, and where the robots are is
//! the world's — the caller passes every live robot's *true* position with each send.
//!
//! Determinism rests on three choices:
//!
//! * Every decision about a message (out of range, lost, corrupted, which bytes) is taken when it is
//!   sent, from the *sender's* radio stream (`StreamRng::new(seed, sender, Stream::Radio)`), and the
//!   outcome is queued. Nothing depends on when, or in which order, recipients call
//!   [`Radio::receive`].
//! * Each (message, candidate recipient) consumes exactly [`DRAWS_PER_RECIPIENT`] draws, in
//!   ascending recipient id, whatever the outcome and whatever the loss and corruption rates. So
//!   changing the loss rate changes which messages are lost, not the corruption of the others, and
//!   the order in which the caller lists positions does not matter.
//! * A message is heard at least one microsecond after it is sent (whatever its latency and
//!   airtime), so what a robot hears at an instant never depends on the order in which robots act
//!   at that instant. The one exception is [`Radio::receive_pending`], for a closing exchange once
//!   no robot acts any more.
//!
//! Instants are microseconds of the mission clock ([`crate::clock`]).
//!
//! Memory follows the messages, not the messages times their recipients: a message's bytes are
//! stored once ([`Payload`]) and every copy queued for a recipient shares them; only a copy the
//! radio corrupts gets bytes of its own. What is queued for a robot that dies is dropped (counted
//! lost), so nothing waits for a recipient that can no longer listen.
//!
//! Only ordered containers (`BTreeMap`, sorted `Vec`) are used, so no hash order can leak in.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Deref;
use std::sync::Arc;

use mdl_core::bounds::Bound;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rng::{splitmix64, Stream, StreamRng};

/// How many draws of the sender's radio stream each (message, candidate recipient) consumes: one
/// for loss, one for corruption, one seeding the byte flips.
pub const DRAWS_PER_RECIPIENT: usize = 3;

/// The radio channel's properties. Times are seconds, sizes bytes.
///
/// Each robot's transmitter sends one message at a time: a message of `b` bytes occupies it for
/// `b / bandwidth` seconds (its airtime), starting when the sender's previous message is off the
/// air, and arrives `latency` seconds after its last byte left. A broadcast is sent once, whatever
/// the number of recipients. So a robot that broadcasts more bytes per second than the bandwidth
/// falls behind, and what its team hears of it lags more and more. Robots do not share the medium:
/// one robot's airtime does not delay another's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadioConfig {
    /// Seconds from a message's last byte leaving the sender to its delivery, in
    /// [0, 10⁶]. A message is never heard at the instant it is sent (see the module docs).
    pub latency: f64,
    /// Bytes per second a transmitter sends, in (0, 10¹²]; 125 000 (1 Mbit/s) by default.
    pub bandwidth: f64,
    /// Probability that a delivery to one recipient is lost, in `[0, 1]`. Each recipient of a
    /// broadcast is decided independently.
    pub loss: f64,
    /// Probability that a delivery that is not lost arrives corrupted, in `[0, 1]`.
    pub corruption: f64,
    /// How many bytes of a corrupted message are altered, ≥ 1 (all of them if the message is
    /// shorter). Each altered byte is XORed with a non-zero mask, so a corrupted non-empty message
    /// always differs from what was sent.
    pub corrupt_bytes: u32,
    /// The largest sender–recipient distance, world units, inclusive; `None` for no limit.
    pub range: Option<f64>,
}

/// The highest bandwidth a radio may have, bytes per second (10¹², a terabyte a second).
pub const MAX_BANDWIDTH: f64 = 1e12;

impl Default for RadioConfig {
    /// A perfect 1 Mbit/s radio with 10 ms of latency.
    fn default() -> Self {
        Self {
            latency: 0.01,
            bandwidth: 125_000.0,
            loss: 0.0,
            corruption: 0.0,
            corrupt_bytes: 4,
            range: None,
        }
    }
}

/// A [`RadioConfig`] field that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RadioError {
    #[error("radio.{field} is {value}: {why}")]
    Invalid {
        field: &'static str,
        value: String,
        why: &'static str,
    },
}

fn invalid(field: &'static str, value: impl ToString, why: &'static str) -> RadioError {
    RadioError::Invalid {
        field,
        value: value.to_string(),
        why,
    }
}

impl RadioConfig {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), RadioError> {
        if !Bound::SECONDS_OR_ZERO.contains(self.latency) {
            return Err(invalid(
                "latency",
                mdl_core::bounds::show(self.latency),
                "must be a finite number of seconds in [0, 1e6]",
            ));
        }
        if !Bound::above(0.0, MAX_BANDWIDTH).contains(self.bandwidth) {
            return Err(invalid(
                "bandwidth",
                mdl_core::bounds::show(self.bandwidth),
                "must be a finite number of bytes per second in (0, 1e12]",
            ));
        }
        for (field, p) in [("loss", self.loss), ("corruption", self.corruption)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(invalid(field, p, "must be a probability in [0, 1]"));
            }
        }
        if self.corrupt_bytes == 0 {
            return Err(invalid("corrupt_bytes", self.corrupt_bytes, "must be >= 1"));
        }
        if let Some(r) = self.range {
            if !Bound::LENGTH.contains(r) {
                return Err(invalid(
                    "range",
                    mdl_core::bounds::show(r),
                    "must be a finite number in (0, 1e6] (omit it for no limit)",
                ));
            }
        }
        Ok(())
    }

    /// Microseconds `bytes` bytes occupy a transmitter.
    pub fn airtime_micros(&self, bytes: usize) -> u64 {
        crate::clock::micros(bytes as f64 / self.bandwidth)
    }
}

/// A message's bytes, shared by reference: cloning a payload copies a pointer, not the bytes, so
/// a broadcast map is held once however many robots it is queued for. Compares, prints and
/// serialises as its bytes.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Payload(Arc<Vec<u8>>);

impl Payload {
    pub fn as_slice(&self) -> &[u8] {
        &self.0
    }

    /// Whether `self` and `other` are the same bytes in memory (not merely equal bytes).
    pub fn shares_bytes_with(&self, other: &Payload) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }

    /// The bytes as an owned vector: moved out when this is the only holder, copied otherwise.
    pub fn into_vec(self) -> Vec<u8> {
        Arc::try_unwrap(self.0).unwrap_or_else(|shared| shared.as_ref().clone())
    }
}

impl From<Vec<u8>> for Payload {
    /// Takes the vector over without copying its bytes.
    fn from(bytes: Vec<u8>) -> Self {
        Payload(Arc::new(bytes))
    }
}

impl From<&[u8]> for Payload {
    fn from(bytes: &[u8]) -> Self {
        Payload(Arc::new(bytes.to_vec()))
    }
}

impl Deref for Payload {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        &self.0
    }
}

impl AsRef<[u8]> for Payload {
    fn as_ref(&self) -> &[u8] {
        &self.0
    }
}

impl fmt::Debug for Payload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.as_slice().fmt(f)
    }
}

impl Serialize for Payload {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // As a `Vec<u8>` would be, so the serialised form does not change with the sharing.
        self.0.as_ref().serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Payload {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Vec::<u8>::deserialize(deserializer).map(Payload::from)
    }
}

/// Where a message goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Destination {
    /// Every other live robot (within range).
    Broadcast,
    /// One robot.
    Robot(u32),
}

/// A message as a recipient gets it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Delivery {
    pub from: u32,
    pub to: u32,
    /// When the message was sent, microseconds.
    pub sent_at_us: u64,
    /// The radio's send sequence number; with the delivery instant it fixes the delivery order.
    pub seq: u64,
    /// Shared with every other intact copy of the message.
    pub payload: Payload,
    /// Ground truth: whether the radio altered the payload. It is here for the counters, the
    /// metrics and tests; agent code must not read it — a real receiver learns of corruption only
    /// from the checksums inside the payload.
    pub corrupted: bool,
}

/// What the radio did, summed over the mission. `sent` counts messages (send calls); the others
/// count (message, recipient) copies. Every copy is out of range, lost, delivered or still in flight
/// ([`Radio::in_flight`]); `corrupted` counts the delivered copies that were corrupted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RadioCounters {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    pub corrupted: u64,
    pub out_of_range: u64,
}

/// What happened to one message or one copy of it, for recordings and the viewer. Events carry
/// no payload. `corrupted` is ground truth, like [`Delivery::corrupted`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RadioEventKind {
    /// A send call: one message of `bytes` bytes to `to`.
    Sent { to: Destination, bytes: usize },
    /// A copy for `to` that the radio dropped: the loss draw, no such live robot when it was sent
    /// (at the send's instant), or `to` died before it was received (at the instant of the death).
    Lost { to: u32 },
    /// A copy for `to` beyond the radio's range.
    OutOfRange { to: u32 },
    /// A copy handed to `to` (at the event's instant).
    Delivered { to: u32, corrupted: bool },
}

/// One radio event on the mission clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RadioEvent {
    /// When it happened, microseconds.
    pub at_us: u64,
    /// The sender.
    pub from: u32,
    /// The message's send sequence number.
    pub seq: u64,
    pub kind: RadioEventKind,
}

/// The radio of one mission.
#[derive(Debug, Clone)]
pub struct Radio {
    config: RadioConfig,
    mission_seed: u64,
    /// One stream per sender, created when it first sends.
    streams: BTreeMap<u32, StreamRng>,
    next_seq: u64,
    /// Per sender, the instant its transmitter is free again.
    free_at: BTreeMap<u32, u64>,
    /// Per recipient, copies waiting, keyed by (delivery instant, send sequence number).
    queues: BTreeMap<u32, BTreeMap<(u64, u64), Delivery>>,
    counters: RadioCounters,
    /// Every event of the mission, in the order it happened.
    events: Vec<RadioEvent>,
}

impl Radio {
    /// A radio with the given properties; the configuration is validated.
    pub fn new(config: RadioConfig, mission_seed: u64) -> Result<Self, RadioError> {
        config.validate()?;
        Ok(Self {
            config,
            mission_seed,
            streams: BTreeMap::new(),
            next_seq: 0,
            free_at: BTreeMap::new(),
            queues: BTreeMap::new(),
            counters: RadioCounters::default(),
            events: Vec::new(),
        })
    }

    pub fn config(&self) -> &RadioConfig {
        &self.config
    }

    /// Sends `payload` from robot `from` at instant `now` (microseconds): it goes on the air when
    /// the sender's transmitter is free, takes its airtime and arrives `latency` later.
    ///
    /// `positions` lists every live robot id with its true position at send time, in any order; a
    /// broadcast goes to every listed robot except the sender, a unicast to its target. A unicast to
    /// a robot not listed (dead, or no such robot) is counted lost. With a range limit, a recipient
    /// farther than the range from the sender is counted out of range; a sender missing from
    /// `positions` reaches nobody then. Returns the message's sequence number.
    pub fn send(
        &mut self,
        now: u64,
        from: u32,
        to: Destination,
        payload: impl Into<Payload>,
        positions: &[(u32, f64, f64)],
    ) -> u64 {
        let payload: Payload = payload.into();
        let seq = self.next_seq;
        self.next_seq += 1;
        self.counters.sent += 1;
        self.events.push(RadioEvent {
            at_us: now,
            from,
            seq,
            kind: RadioEventKind::Sent {
                to,
                bytes: payload.len(),
            },
        });

        // Candidate recipients in ascending id, so the draws do not depend on the listing order.
        let mut candidates: Vec<u32> = match to {
            Destination::Broadcast => positions
                .iter()
                .map(|&(id, _, _)| id)
                .filter(|&id| id != from)
                .collect(),
            Destination::Robot(id) => vec![id],
        };
        candidates.sort_unstable();
        candidates.dedup();

        let position_of = |id: u32| {
            positions
                .iter()
                .find(|&&(rid, _, _)| rid == id)
                .map(|&(_, x, y)| (x, y))
        };
        let sender_at = position_of(from);
        let on_air = self.free_at.get(&from).copied().unwrap_or(0).max(now);
        let off_air = on_air.saturating_add(self.config.airtime_micros(payload.len()));
        self.free_at.insert(from, off_air);
        let deliver_at = off_air
            .saturating_add(crate::clock::micros(self.config.latency))
            .max(now.saturating_add(1));
        let config = &self.config;
        let rng = self
            .streams
            .entry(from)
            .or_insert_with(|| StreamRng::new(self.mission_seed, from, Stream::Radio));

        for to in candidates {
            // Always these three draws, in this order, whatever happens to the copy.
            let loss_draw = rng.next_f64();
            let corruption_draw = rng.next_f64();
            let flip_seed = rng.next_u64();

            let event = |kind| RadioEvent {
                at_us: now,
                from,
                seq,
                kind,
            };
            let Some(target_at) = position_of(to) else {
                self.counters.lost += 1;
                self.events.push(event(RadioEventKind::Lost { to }));
                continue;
            };
            if let Some(range) = config.range {
                let in_range = sender_at.is_some_and(|(sx, sy)| {
                    let (dx, dy) = (target_at.0 - sx, target_at.1 - sy);
                    dx * dx + dy * dy <= range * range
                });
                if !in_range {
                    self.counters.out_of_range += 1;
                    self.events.push(event(RadioEventKind::OutOfRange { to }));
                    continue;
                }
            }
            // `draw < p` is never true for p = 0 and always true for p = 1, as draws lie in [0, 1).
            if loss_draw < config.loss {
                self.counters.lost += 1;
                self.events.push(event(RadioEventKind::Lost { to }));
                continue;
            }
            // An empty payload has no bytes to alter; it arrives intact and is not counted.
            let corrupted = corruption_draw < config.corruption && !payload.is_empty();
            let copy = if corrupted {
                // The only copy that owns its bytes: the others must stay as sent.
                let mut bytes = payload.to_vec();
                corrupt(&mut bytes, config.corrupt_bytes, flip_seed);
                Payload::from(bytes)
            } else {
                payload.clone()
            };
            self.queues.entry(to).or_default().insert(
                (deliver_at, seq),
                Delivery {
                    from,
                    to,
                    sent_at_us: now,
                    seq,
                    payload: copy,
                    corrupted,
                },
            );
        }
        seq
    }

    /// The messages for `robot` whose delivery instant is `now` or earlier, in order of delivery instant
    /// and then send sequence number. Each is handed over once.
    pub fn receive(&mut self, now: u64, robot: u32) -> Vec<Delivery> {
        self.hand_over(now, robot, now)
    }

    /// Everything queued for `robot`, due or not, in the order [`Radio::receive`] would hand it
    /// over, as delivered at `now`. For a closing exchange after the mission's end, when waiting out
    /// the latency and airtime would change nothing but the clock.
    pub fn receive_pending(&mut self, now: u64, robot: u32) -> Vec<Delivery> {
        self.hand_over(now, robot, u64::MAX)
    }

    /// Hands over `robot`'s copies due by `due`, noting them delivered at `now`.
    fn hand_over(&mut self, now: u64, robot: u32, due: u64) -> Vec<Delivery> {
        let Some(queue) = self.queues.get_mut(&robot) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        while let Some(entry) = queue.first_entry() {
            if entry.key().0 > due {
                break;
            }
            let delivery = entry.remove();
            self.counters.delivered += 1;
            if delivery.corrupted {
                self.counters.corrupted += 1;
            }
            self.events.push(RadioEvent {
                at_us: now,
                from: delivery.from,
                seq: delivery.seq,
                kind: RadioEventKind::Delivered {
                    to: robot,
                    corrupted: delivery.corrupted,
                },
            });
            out.push(delivery);
        }
        out
    }

    /// Drops every copy queued for `robot`, which died at `now`: each is counted lost (a
    /// [`RadioEventKind::Lost`] at `now`). Without this a dead robot's queue would hold what was
    /// sent to it before it died for the rest of the mission. Returns how many were dropped.
    pub fn drop_queue(&mut self, now: u64, robot: u32) -> u64 {
        let Some(queue) = self.queues.remove(&robot) else {
            return 0;
        };
        let dropped = queue.len() as u64;
        self.counters.lost += dropped;
        self.events.extend(queue.into_values().map(|d| RadioEvent {
            at_us: now,
            from: d.from,
            seq: d.seq,
            kind: RadioEventKind::Lost { to: robot },
        }));
        dropped
    }

    /// Copies queued and not yet received.
    pub fn in_flight(&self) -> u64 {
        self.queues.values().map(|q| q.len() as u64).sum()
    }

    pub fn counters(&self) -> RadioCounters {
        self.counters
    }

    /// Every event so far, in the order it happened.
    pub fn events(&self) -> &[RadioEvent] {
        &self.events
    }
}

/// Alters `min(count, len)` distinct bytes of a non-empty `payload`, each XORed with a non-zero
/// mask. The positions and masks come from a splitmix64 sequence seeded by one draw of the sender's
/// stream, so the main stream's consumption stays fixed however many bytes are altered. Positions
/// are chosen by Floyd's algorithm (one draw per position, no rejection).
fn corrupt(payload: &mut [u8], count: u32, seed: u64) {
    let n = payload.len() as u64;
    let k = u64::from(count).min(n);
    let mut state = seed;
    // Uniform in [0, bound) by the widening multiply (Lemire), bias < bound / 2⁶⁴.
    let mut below =
        |bound: u64| ((u128::from(splitmix64(&mut state)) * u128::from(bound)) >> 64) as u64;
    let mut chosen: Vec<u64> = Vec::with_capacity(k as usize);
    for j in (n - k)..n {
        let t = below(j + 1);
        chosen.push(if chosen.contains(&t) { j } else { t });
    }
    for index in chosen {
        let mask = 1 + below(255) as u8;
        payload[index as usize] ^= mask;
    }
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn payload_serialises_as_its_bytes() {
        let p = Payload::from(vec![1u8, 2, 250]);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(json, serde_json::to_string(&vec![1u8, 2, 250]).unwrap());
        assert_eq!(serde_json::from_str::<Payload>(&json).unwrap(), p);
        assert_eq!(format!("{p:?}"), "[1, 2, 250]");
        assert_eq!(p.clone().into_vec(), vec![1, 2, 250]);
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

    #[test]
    fn serde_defaults_and_unknown_fields() {
        let c: RadioConfig = toml::from_str("").unwrap();
        assert_eq!(c, RadioConfig::default());
        let c: RadioConfig = toml::from_str("loss = 0.1\nrange = 30.0\n").unwrap();
        assert_eq!(c.loss, 0.1);
        assert_eq!(c.range, Some(30.0));
        assert_eq!((c.latency, c.bandwidth), (0.01, 125_000.0));
        let e = toml::from_str::<RadioConfig>("los = 0.1\n").unwrap_err();
        assert!(e.to_string().contains("los"), "{e}");
    }
}
