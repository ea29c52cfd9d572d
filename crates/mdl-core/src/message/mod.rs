//! Map messages: what a robot broadcasts so that the others can fuse its map — its painted
//! [`LocalMap`](crate::grid::LocalMap) with the reference information a receiver needs to place it (robot, map version,
//! time, grid origin, resolution and size), as bytes.
//!
//! This module owns the wire format and nothing else: [`encode`] turns a map and a [`MapHeader`] into
//! bytes, [`decode`] turns bytes back into a [`DecodedMap`].
//!
//! A receiver says which grid it expects ([`decode`]'s `grid`): a map is only of use on the
//! receiver's own grid, and this is what bounds decoding. The tile presence bitmap lets a
//! message of a few dozen bytes describe a grid of any size (every tile absent), so the bytes
//! alone cannot bound the map a header asks for; the expected grid does, and a header asking for
//! any other grid is refused before anything is allocated for it.
//!
//! Why a bitmap in tiles (§4.8): a corrupted stretch of an MDL statement stream makes every later
//! statement meaningless, because their coordinates are relative to positions that may have been
//! lost. A bitmap has no such dependency, so the map is cut into square tiles, each with its own
//! checksum and at an offset the receiver computes from the header alone: a corrupted or missing
//! tile is dropped — its cells stay unknown — and every other tile is still used. The header is
//! what gives all tiles their meaning, so it has one checksum of its own and a corrupted header
//! rejects the whole message.
//!
//! Wire format, version 1, all integers little-endian, `f64` as its IEEE-754 bits:
//!
//! | field | size (bytes) | notes |
//! |---|---|---|
//! | magic | 4 | `b"MDLM"` |
//! | format version | 1 | [`FORMAT_VERSION`] |
//! | robot | 4 | `u32` |
//! | version | 4 | `u32`, the sender's map version counter |
//! | time | 8 | `u64`, the sender's mission clock, microseconds |
//! | width, height | 4 + 4 | `u32` cells |
//! | resolution, origin_x, origin_y | 8 + 8 + 8 | `f64` |
//! | tile_size | 2 | `u16`, ≥ 1 |
//! | label count | 1 | `n` ≤ 255 |
//! | n tags | varies | kind `u8`: 0 hazard; 1 terrain + traction `f64`; 2 dynamic object; 3 waypoint + id `u32`; 4 note + length `u16` + UTF-8 |
//! | tile presence | ⌈T / 8⌉ | bit `t % 8` (LSB first) of byte `t / 8` is set when tile `t` is sent |
//! | header CRC32 | 4 | over every byte above |
//! | tile records | varies | one per set presence bit, increasing tile index |
//!
//! Tiles are numbered row-major from the bottom-left, like cells; `T` is the number of tiles. A tile
//! record is the tile index (`u32`), the tile's b1 cells, its b2 cells and its b3 cells (each band
//! row-major within the tile, bottom row first), then the CRC32 of index and bands. Edge tiles are
//! narrower or lower when the map size is not a multiple of the tile size, so every record's length
//! follows from the header; there is no length field a corruption could make lie. Bytes after the
//! last record are ignored.

// Each part is a private module and everything public is re-exported here, so the public paths
// stay `message::*`. The fixed fields and the header (`header`), the errors (`error`), how a grid
// is cut into tiles (`tiling`), the label table's wire form (`labels`) and the bounds-checked
// reader (`reader`) stand below the two directions, `encode` and `decode`.
mod decode;
mod encode;
mod error;
mod header;
mod labels;
mod reader;
mod tiling;

#[cfg(test)]
mod tests;

pub use decode::{decode, DecodedMap};
pub use encode::encode;
pub use error::MessageError;
pub use header::{MapHeader, DEFAULT_TILE_SIZE, FORMAT_VERSION, MAGIC};
