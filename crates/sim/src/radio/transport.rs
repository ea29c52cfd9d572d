//! The radio of one mission: sending (every fate of every copy decided at send time from the
//! sender's stream), the per-recipient queues and handing over, and the byte corruption. This is
//! the stateful core the module docs describe; its settings, messages and records stand below it.

use std::collections::BTreeMap;

use super::config::{RadioConfig, RadioError};
use super::events::{RadioCounters, RadioEvent, RadioEventKind};
use super::message::{Delivery, Destination, Payload};

use crate::rng::{splitmix64, Stream, StreamRng};

/// How many draws of the sender's radio stream each (message, candidate recipient) consumes: one
/// for loss, one for corruption, one seeding the byte flips.
pub const DRAWS_PER_RECIPIENT: usize = 3;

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

    /// The channel's properties, as validated by [`Radio::new`].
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

        let candidates = recipients(from, to, positions);

        let position_of = |id: u32| {
            positions
                .iter()
                .find(|&&(rid, _, _)| rid == id)
                .map(|&(_, x, y)| (x, y))
        };
        let sender_at = position_of(from);
        let deliver_at = self.transmit(now, from, payload.len());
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

    /// Until when `from`'s transmitter is busy with what it was given, microseconds (0 when it
    /// never sent): what a robot knows of its own radio.
    pub fn transmitting_until(&self, from: u32) -> u64 {
        self.free_at.get(&from).copied().unwrap_or(0)
    }

    /// Puts `bytes` on `from`'s transmitter at `now` (after whatever it is still sending) and
    /// returns when the copies arrive: the airtime, then the latency, and never at `now` itself.
    fn transmit(&mut self, now: u64, from: u32, bytes: usize) -> u64 {
        let on_air = self.free_at.get(&from).copied().unwrap_or(0).max(now);
        let off_air = on_air.saturating_add(self.config.airtime_micros(bytes));
        self.free_at.insert(from, off_air);
        off_air
            .saturating_add(crate::clock::micros(self.config.latency))
            .max(now.saturating_add(1))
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

    /// What the radio has done so far, summed over the mission.
    pub fn counters(&self) -> RadioCounters {
        self.counters
    }

    /// Every event so far, in the order it happened.
    pub fn events(&self) -> &[RadioEvent] {
        &self.events
    }
}

/// Who a message to `to` from `from` may reach, in ascending id, so the draws do not depend on the
/// order `positions` lists the robots in.
fn recipients(from: u32, to: Destination, positions: &[(u32, f64, f64)]) -> Vec<u32> {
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
    candidates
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
