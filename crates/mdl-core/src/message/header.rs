//! The fixed fields every map message starts with and the header a map travels with: what both
//! directions of the format agree on before any byte is written or read, so it stands below them.

use serde::{Deserialize, Serialize};

use crate::grid::GridSpec;

/// First four bytes of every map message.
pub const MAGIC: [u8; 4] = *b"MDLM";
/// The wire format [`encode`](super::encode) writes and [`decode`](super::decode) reads.
pub const FORMAT_VERSION: u8 = 1;
/// A tile side that keeps the per-tile overhead (8 bytes) small against its 3 KiB of cells while a
/// lost tile costs only 32 × 32 cells.
pub const DEFAULT_TILE_SIZE: u16 = 32;

/// The reference information sent with a map: who sent it, which version of the sender's map it
/// is and when, the grid it is painted on, and the tile side the bitmap is cut into.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapHeader {
    /// The sender's robot number (the value of its [`RobotId`](crate::robot_id::RobotId)).
    pub robot: u32,
    /// The sender's map version counter, so a receiver can keep only the newest map of each robot.
    pub version: u32,
    /// The sender's mission clock when the map was painted, microseconds.
    pub time: u64,
    /// The grid the map is painted on.
    pub spec: GridSpec,
    /// Side of the square tiles the bitmap is cut into, cells, at least 1 (see
    /// [`DEFAULT_TILE_SIZE`]).
    pub tile_size: u16,
}
