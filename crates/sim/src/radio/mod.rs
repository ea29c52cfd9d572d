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

// Each part is a private module and everything public is re-exported here, so the public paths
// stay `radio::*`. The channel's settings (`config`), what a message is (`message`) and what the
// radio reports (`events`) are plain data below the `transport` that sends and queues.
mod config;
mod events;
mod message;
mod transport;

#[cfg(test)]
mod tests;

pub use config::{RadioConfig, RadioError, MAX_BANDWIDTH};
pub use events::{RadioCounters, RadioEvent, RadioEventKind};
pub use message::{Delivery, Destination, Payload};
pub use transport::{Radio, DRAWS_PER_RECIPIENT};
