//! The tunnel queue of the modified Singh–Fujimura loop (§3.3.1).
//!
//! A *tunnel* is free space leading to unexplored space through a passage too narrow for the robot
//! that found it. The finder broadcasts it; every robot keeps the team's tunnels in one queue, and
//! a robot small enough to fit explores them first. A tunnel message is small and self-checking,
//! so a damaged copy is dropped like a damaged map:
//!
//! | field | bytes | |
//! |---|---|---|
//! | magic | 4 | `b"MDLT"` |
//! | finder | 4 | robot id, little-endian |
//! | x, y | 8 + 8 | the narrow place, world units, f64 little-endian |
//! | width | 8 | the passage's estimated free width in the finder's map, world units |
//! | finder radius | 8 | the body that could not pass, world units |
//! | crc32 | 4 | of everything before it |

use mdl_core::math;
use serde::{Deserialize, Serialize};

/// First bytes of every tunnel message.
pub const TUNNEL_MAGIC: [u8; 4] = *b"MDLT";
const MESSAGE_LEN: usize = 4 + 4 + 8 + 8 + 8 + 8 + 4;

/// A passage to unexplored space that its finder could not take.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tunnel {
    /// The robot that found it.
    pub finder: u32,
    /// x of the narrowest place on the way through, world units.
    pub x: f64,
    /// y of the narrowest place on the way through, world units.
    pub y: f64,
    /// Estimated free width there in the finder's map (world units). Sonar smear narrows
    /// passages on a map, so the true passage is usually wider.
    pub width: f64,
    /// Radius of the finder's body, which could not pass: a smaller robot should look.
    pub finder_radius: f64,
}

impl Tunnel {
    /// Whether `other` is this tunnel reported again (by anyone): its narrow place lies within
    /// the wider of the two widths (at least one unit), so one passage seen from a little
    /// further along is not queued twice.
    pub fn same_place(&self, other: &Tunnel) -> bool {
        let reach = self.width.max(other.width).max(1.0);
        math::hypot(self.x - other.x, self.y - other.y) <= reach
    }

    /// Whether a robot of `radius` is worth sending: it is smaller than the finder.
    pub fn for_body(&self, radius: f64) -> bool {
        radius < self.finder_radius
    }

    /// The tunnel as a radio message (the layout in the module docs), which [`Tunnel::decode`]
    /// reads back.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(MESSAGE_LEN);
        out.extend_from_slice(&TUNNEL_MAGIC);
        out.extend_from_slice(&self.finder.to_le_bytes());
        for v in [self.x, self.y, self.width, self.finder_radius] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// The tunnel in a message, or `None` when the bytes are not an intact tunnel message.
    pub fn decode(bytes: &[u8]) -> Option<Tunnel> {
        if bytes.len() != MESSAGE_LEN || bytes[..4] != TUNNEL_MAGIC {
            return None;
        }
        let (body, crc) = bytes.split_at(MESSAGE_LEN - 4);
        if crc32fast::hash(body).to_le_bytes() != crc {
            return None;
        }
        let f64_at = |i: usize| f64::from_le_bytes(body[i..i + 8].try_into().expect("8 bytes"));
        let t = Tunnel {
            finder: u32::from_le_bytes(body[4..8].try_into().expect("4 bytes")),
            x: f64_at(8),
            y: f64_at(16),
            width: f64_at(24),
            finder_radius: f64_at(32),
        };
        [t.x, t.y, t.width, t.finder_radius]
            .iter()
            .all(|v| v.is_finite())
            .then_some(t)
    }
}

/// Whether `bytes` claim to be a tunnel message (intact or not).
pub fn is_tunnel_message(bytes: &[u8]) -> bool {
    bytes.starts_with(&TUNNEL_MAGIC)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gap() -> Tunnel {
        Tunnel {
            finder: 3,
            x: 60.25,
            y: -50.5,
            width: 13.75,
            finder_radius: 8.0,
        }
    }

    #[test]
    fn a_tunnel_message_round_trips() {
        let bytes = gap().encode();
        assert_eq!(bytes.len(), 44);
        assert!(is_tunnel_message(&bytes));
        assert_eq!(Tunnel::decode(&bytes), Some(gap()));
    }

    #[test]
    fn any_flipped_bit_is_caught() {
        let bytes = gap().encode();
        for i in 0..bytes.len() * 8 {
            let mut damaged = bytes.clone();
            damaged[i / 8] ^= 1 << (i % 8);
            assert_eq!(Tunnel::decode(&damaged), None, "bit {i}");
        }
        assert_eq!(Tunnel::decode(&bytes[..43]), None);
    }

    #[test]
    fn nearby_reports_are_one_tunnel_and_only_smaller_robots_are_sent() {
        let a = gap();
        let b = Tunnel {
            finder: 0,
            x: a.x + 5.0,
            y: a.y - 5.0,
            width: 12.0,
            finder_radius: 5.0,
        };
        let far = Tunnel { x: a.x + 30.0, ..a };
        assert!(a.same_place(&b) && b.same_place(&a));
        assert!(!a.same_place(&far));
        assert!(a.for_body(2.5) && !a.for_body(8.0) && !a.for_body(9.0));
    }
}
