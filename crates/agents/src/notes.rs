//! Notes: short texts a robot's program sends its team (the `send` action of a Python program or
//! a stepping environment's agent), carried by the radio like the maps and the tunnel queue. A
//! note queued by a program goes out with the robot's next map broadcast (the team's exchange,
//! every `team.exchange_period` seconds), to every robot in range, with the radio's latency,
//! airtime, loss and corruption; a teammate reads it when it hears the exchange's messages.
//!
//! Layout: `MDLN`, the sender's id (u32, little-endian), the text's length in bytes (u32), the
//! text (UTF-8), and a CRC-32 of everything before it. A note whose CRC does not match (the radio
//! damaged it) is dropped as unreadable.

use serde::{Deserialize, Serialize};

/// The first four bytes of every note.
pub const NOTE_MAGIC: [u8; 4] = *b"MDLN";

/// The longest text a note carries, bytes.
pub const MAX_NOTE_BYTES: usize = 1024;

/// A note as its receiver sees it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Note {
    /// The sender's robot id.
    pub from: u32,
    /// When it was sent, seconds on the mission clock.
    pub sent_at: f64,
    /// What it says.
    pub text: String,
}

/// Whether a radio message is a note (by its first bytes; it may still be damaged).
pub fn is_note_message(bytes: &[u8]) -> bool {
    bytes.starts_with(&NOTE_MAGIC)
}

/// `text` from robot `from` as a radio message; `None` when the text is longer than
/// [`MAX_NOTE_BYTES`].
pub fn encode(from: u32, text: &str) -> Option<Vec<u8>> {
    if text.len() > MAX_NOTE_BYTES {
        return None;
    }
    let mut out = Vec::with_capacity(16 + text.len());
    out.extend_from_slice(&NOTE_MAGIC);
    out.extend_from_slice(&from.to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Some(out)
}

/// The sender and text of an intact note; `None` for anything else.
pub fn decode(bytes: &[u8]) -> Option<(u32, String)> {
    if bytes.len() < 16 || !is_note_message(bytes) {
        return None;
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    if crc32fast::hash(body).to_le_bytes() != crc {
        return None;
    }
    let from = u32::from_le_bytes(body[4..8].try_into().ok()?);
    let len = u32::from_le_bytes(body[8..12].try_into().ok()?) as usize;
    let text = body.get(12..)?;
    if text.len() != len || len > MAX_NOTE_BYTES {
        return None;
    }
    Some((from, String::from_utf8(text.to_vec()).ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_note_round_trips_and_a_damaged_one_is_refused() {
        let bytes = encode(3, "frontier at (40, 60)").unwrap();
        assert!(is_note_message(&bytes));
        assert_eq!(decode(&bytes), Some((3, "frontier at (40, 60)".into())));
        for i in 0..bytes.len() {
            let mut damaged = bytes.clone();
            damaged[i] ^= 0x10;
            assert_eq!(decode(&damaged), None, "byte {i}");
        }
        assert_eq!(decode(&bytes[..bytes.len() - 1]), None);
        assert!(encode(0, &"x".repeat(MAX_NOTE_BYTES)).is_some());
        assert!(encode(0, &"x".repeat(MAX_NOTE_BYTES + 1)).is_none());
        assert_eq!(decode(&encode(1, "").unwrap()), Some((1, String::new())));
    }
}
