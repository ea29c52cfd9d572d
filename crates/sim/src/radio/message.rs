//! What a message is: its shared bytes ([`Payload`]), where it goes ([`Destination`]) and a copy
//! as a recipient gets it ([`Delivery`]). Separate from the transport because these are the values
//! robot I/O passes in and out; the sharing of bytes is a property of the payload alone.

use std::fmt;
use std::ops::Deref;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

/// A message's bytes, shared by reference: cloning a payload copies a pointer, not the bytes, so
/// a broadcast map is held once however many robots it is queued for. Compares, prints and
/// serialises as its bytes.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Payload(Arc<Vec<u8>>);

impl Payload {
    /// The bytes.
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
    /// The sender's robot id.
    pub from: u32,
    /// The recipient's robot id.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payload_serialises_as_its_bytes() {
        let p = Payload::from(vec![1u8, 2, 250]);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(json, serde_json::to_string(&vec![1u8, 2, 250]).unwrap());
        assert_eq!(serde_json::from_str::<Payload>(&json).unwrap(), p);
        assert_eq!(format!("{p:?}"), "[1, 2, 250]");
        assert_eq!(p.clone().into_vec(), vec![1, 2, 250]);
    }
}
