//! What the radio reports of itself: the mission's counters and its event log, for recordings, the
//! viewer and the metrics. Separate from the transport that fills them because they are read-only
//! records that carry no payload and no radio state.

use serde::{Deserialize, Serialize};

use super::message::Destination;

/// What the radio did, summed over the mission. `sent` counts messages (send calls); the others
/// count (message, recipient) copies. Every copy is out of range, lost, delivered or still in flight
/// ([`Radio::in_flight`]); `corrupted` counts the delivered copies that were corrupted.
///
/// [`Radio::in_flight`]: crate::radio::Radio::in_flight
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RadioCounters {
    /// Messages sent: one per send call, however many recipients it has.
    pub sent: u64,
    /// Copies handed to their recipient.
    pub delivered: u64,
    /// Copies dropped: by the loss draw, for want of a live recipient when sent, or because the
    /// recipient died before receiving them.
    pub lost: u64,
    /// Delivered copies whose bytes the radio altered (also counted in `delivered`).
    pub corrupted: u64,
    /// Copies not sent because the recipient was beyond the radio's range.
    pub out_of_range: u64,
}

/// What happened to one message or one copy of it, for recordings and the viewer. Events carry
/// no payload. `corrupted` is ground truth, like [`Delivery::corrupted`].
///
/// [`Delivery::corrupted`]: super::message::Delivery::corrupted
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RadioEventKind {
    /// A send call: one message of `bytes` bytes to `to`.
    Sent {
        /// Where the message was addressed.
        to: Destination,
        /// The payload's length, bytes.
        bytes: usize,
    },
    /// A copy for `to` that the radio dropped: the loss draw, no such live robot when it was sent
    /// (at the send's instant), or `to` died before it was received (at the instant of the death).
    Lost {
        /// The robot id the copy was for.
        to: u32,
    },
    /// A copy for `to` beyond the radio's range.
    OutOfRange {
        /// The robot id the copy was for.
        to: u32,
    },
    /// A copy handed to `to` (at the event's instant).
    Delivered {
        /// The robot id that received the copy.
        to: u32,
        /// Ground truth: whether the radio altered the copy's bytes.
        corrupted: bool,
    },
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
    /// What happened.
    pub kind: RadioEventKind,
}
