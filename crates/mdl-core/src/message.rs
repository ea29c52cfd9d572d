//! Map messages: what a robot broadcasts so that the others can fuse its map — its painted
//! [`LocalMap`] with the reference information a receiver needs to place it (robot, map version,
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

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::grid::{GridError, GridSpec, LabelTable, LocalMap, Tag};

/// First four bytes of every map message.
pub const MAGIC: [u8; 4] = *b"MDLM";
/// The wire format [`encode`] writes and [`decode`] reads.
pub const FORMAT_VERSION: u8 = 1;
/// A tile side that keeps the per-tile overhead (8 bytes) small against its 3 KiB of cells while a
/// lost tile costs only 32 × 32 cells.
pub const DEFAULT_TILE_SIZE: u16 = 32;

const TAG_HAZARD: u8 = 0;
const TAG_TERRAIN: u8 = 1;
const TAG_DYNAMIC_OBJECT: u8 = 2;
const TAG_WAYPOINT: u8 = 3;
const TAG_NOTE: u8 = 4;

/// The reference information sent with a map: who sent it, which version of the sender's map it
/// is and when, the grid it is painted on, and the tile side the bitmap is cut into.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapHeader {
    pub robot: u32,
    /// The sender's map version counter, so a receiver can keep only the newest map of each robot.
    pub version: u32,
    /// The sender's mission clock when the map was painted, microseconds.
    pub time: u64,
    pub spec: GridSpec,
    pub tile_size: u16,
}

/// A received map. Cells of dropped tiles and of tiles the sender did not send are unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedMap {
    pub header: MapHeader,
    pub map: LocalMap,
    /// Tiles the sender sent that could not be used — checksum or index mismatch, band values a
    /// local map cannot hold, or cut off by truncation — in increasing order.
    pub dropped_tiles: Vec<u32>,
}

impl DecodedMap {
    /// The received map with every dropped tile filled from `previous` (the last map received from
    /// the same robot), so a corrupted tile leaves stale data instead of a hole (§4.8). `previous`
    /// must be on the same grid; otherwise the received map is returned as it is.
    pub fn patched_with(mut self, previous: &LocalMap) -> LocalMap {
        if previous.spec() != self.map.spec() {
            return self.map;
        }
        let Ok(tiling) = Tiling::new(&self.header.spec, self.header.tile_size) else {
            return self.map;
        };
        let width = self.header.spec.width as usize;
        let (_, occupancy, known, labels) = self.map.bands_mut();
        for &t in &self.dropped_tiles {
            if t >= tiling.count {
                continue;
            }
            let (x0, y0, w, h) = tiling.rect(t);
            for y in y0..y0 + h {
                let row = y as usize * width;
                let cells = row + x0 as usize..row + (x0 + w) as usize;
                occupancy[cells.clone()].copy_from_slice(&previous.occupancy()[cells.clone()]);
                known[cells.clone()].copy_from_slice(&previous.known()[cells.clone()]);
                labels[cells.clone()].copy_from_slice(&previous.labels()[cells]);
            }
        }
        self.map
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum MessageError {
    #[error("not a map message: bad magic bytes \"{}\" (expected \"MDLM\")", .found.escape_ascii())]
    BadMagic { found: [u8; 4] },
    #[error("unsupported map message format version {found} (this build reads version {FORMAT_VERSION})")]
    UnsupportedVersion { found: u8 },
    #[error(
        "truncated map message header: it needs at least {needed} bytes, the message has {len}"
    )]
    TruncatedHeader { needed: usize, len: usize },
    #[error(
        "map message header checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): \
         the header is corrupted"
    )]
    HeaderChecksum { stored: u32, computed: u32 },
    #[error("invalid grid spec in map message header: {0}")]
    /// The grid error is part of the message, so it is not also the source (an error chain would
    /// print it twice).
    InvalidSpec(GridError),
    #[error("map message tile_size is 0: tiles must be at least 1 cell wide")]
    ZeroTileSize,
    #[error("label {label} in the map message header has unknown tag kind {kind}")]
    BadTagKind { label: u8, kind: u8 },
    #[error("label {label} in the map message header is a note whose text is not valid UTF-8")]
    BadNoteText { label: u8 },
    #[error("the label table has {count} tags; a map message carries at most 255")]
    TooManyLabels { count: usize },
    #[error("label {label} is a note of {len} bytes; a map message carries at most 65535")]
    NoteTooLong { label: u8, len: usize },
    #[error("the header's grid spec {header:?} is not the map's grid spec {map:?}")]
    SpecMismatch { header: GridSpec, map: GridSpec },
    #[error("the map message is on grid {found:?}, not on the receiver's grid {expected:?}")]
    OtherGrid { found: GridSpec, expected: GridSpec },
}

impl From<GridError> for MessageError {
    fn from(e: GridError) -> Self {
        MessageError::InvalidSpec(e)
    }
}

/// How a grid is cut into tiles. Built only from a validated spec and a nonzero tile size, so that
/// every count and offset below is in range: tiles ≤ cells ≤ `MAX_CELLS`.
#[derive(Debug, Clone, Copy)]
struct Tiling {
    width: u32,
    height: u32,
    size: u32,
    across: u32,
    count: u32,
}

impl Tiling {
    fn new(spec: &GridSpec, tile_size: u16) -> Result<Self, MessageError> {
        if tile_size == 0 {
            return Err(MessageError::ZeroTileSize);
        }
        spec.validate()?;
        let size = u32::from(tile_size);
        let across = spec.width.div_ceil(size);
        let up = spec.height.div_ceil(size);
        Ok(Tiling {
            width: spec.width,
            height: spec.height,
            size,
            across,
            count: across * up,
        })
    }

    /// `(x0, y0, w, h)` of tile `t < count`.
    fn rect(&self, t: u32) -> (u32, u32, u32, u32) {
        let x0 = (t % self.across) * self.size;
        let y0 = (t / self.across) * self.size;
        (
            x0,
            y0,
            self.size.min(self.width - x0),
            self.size.min(self.height - y0),
        )
    }

    fn cells(&self, t: u32) -> usize {
        let (_, _, w, h) = self.rect(t);
        w as usize * h as usize
    }

    /// Index, three bands, checksum.
    fn record_len(&self, t: u32) -> usize {
        4 + 3 * self.cells(t) + 4
    }

    fn bitmap_len(&self) -> usize {
        self.count.div_ceil(8) as usize
    }

    /// The grid index ranges of the tile's rows, bottom row first.
    fn rows(&self, t: u32) -> impl Iterator<Item = std::ops::Range<usize>> {
        let (x0, y0, w, h) = self.rect(t);
        let width = self.width as usize;
        (y0..y0 + h).map(move |y| {
            let start = y as usize * width + x0 as usize;
            start..start + w as usize
        })
    }
}

/// A tile is worth sending when it holds anything a receiver could use. Labels count too, so that
/// decoding gives back exactly the map that was encoded even if a label sits on an unknown cell.
fn tile_has_content(map: &LocalMap, tiling: &Tiling, t: u32) -> bool {
    tiling.rows(t).any(|row| {
        map.known()[row.clone()].iter().any(|&k| k != 0)
            || map.labels()[row].iter().any(|&l| l != 0)
    })
}

fn put_tag(out: &mut Vec<u8>, label: u8, tag: &Tag) -> Result<(), MessageError> {
    match tag {
        Tag::Hazard => out.push(TAG_HAZARD),
        Tag::Terrain { traction } => {
            out.push(TAG_TERRAIN);
            out.extend_from_slice(&traction.to_bits().to_le_bytes());
        }
        Tag::DynamicObject => out.push(TAG_DYNAMIC_OBJECT),
        Tag::Waypoint { id } => {
            out.push(TAG_WAYPOINT);
            out.extend_from_slice(&id.to_le_bytes());
        }
        Tag::Note { text } => {
            let len = u16::try_from(text.len()).map_err(|_| MessageError::NoteTooLong {
                label,
                len: text.len(),
            })?;
            out.push(TAG_NOTE);
            out.extend_from_slice(&len.to_le_bytes());
            out.extend_from_slice(text.as_bytes());
        }
    }
    Ok(())
}

/// Encodes `map` with `header`; `header.spec` must be the map's grid. Only tiles holding a known
/// or labelled cell are sent, so an all-unknown map costs just its header.
pub fn encode(map: &LocalMap, header: &MapHeader) -> Result<Vec<u8>, MessageError> {
    if header.spec != *map.spec() {
        return Err(MessageError::SpecMismatch {
            header: header.spec,
            map: *map.spec(),
        });
    }
    let tiling = Tiling::new(&header.spec, header.tile_size)?;
    let tags = &map.label_table.tags;
    let label_count =
        u8::try_from(tags.len()).map_err(|_| MessageError::TooManyLabels { count: tags.len() })?;

    let mut out = Vec::new();
    out.extend_from_slice(&MAGIC);
    out.push(FORMAT_VERSION);
    out.extend_from_slice(&header.robot.to_le_bytes());
    out.extend_from_slice(&header.version.to_le_bytes());
    out.extend_from_slice(&header.time.to_le_bytes());
    let spec = &header.spec;
    out.extend_from_slice(&spec.width.to_le_bytes());
    out.extend_from_slice(&spec.height.to_le_bytes());
    for value in [spec.resolution, spec.origin_x, spec.origin_y] {
        out.extend_from_slice(&value.to_bits().to_le_bytes());
    }
    out.extend_from_slice(&header.tile_size.to_le_bytes());
    out.push(label_count);
    for (label, tag) in (1..=label_count).zip(tags) {
        put_tag(&mut out, label, tag)?;
    }

    let present: Vec<u32> = (0..tiling.count)
        .filter(|&t| tile_has_content(map, &tiling, t))
        .collect();
    let bitmap_start = out.len();
    out.resize(bitmap_start + tiling.bitmap_len(), 0);
    for &t in &present {
        out[bitmap_start + (t / 8) as usize] |= 1 << (t % 8);
    }
    let header_crc = crc32fast::hash(&out);
    out.extend_from_slice(&header_crc.to_le_bytes());

    let records: usize = present.iter().map(|&t| tiling.record_len(t)).sum();
    out.reserve_exact(records);
    for &t in &present {
        let start = out.len();
        out.extend_from_slice(&t.to_le_bytes());
        for band in [map.occupancy(), map.known(), map.labels()] {
            for row in tiling.rows(t) {
                out.extend_from_slice(&band[row]);
            }
        }
        let crc = crc32fast::hash(&out[start..]);
        out.extend_from_slice(&crc.to_le_bytes());
    }
    Ok(out)
}

/// Reads the header section. Every read is bounds-checked, so a short or corrupted header is an
/// error, never a panic.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn truncated(&self, n: usize) -> MessageError {
        MessageError::TruncatedHeader {
            needed: self.pos.saturating_add(n),
            len: self.bytes.len(),
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], MessageError> {
        let slice = self
            .pos
            .checked_add(n)
            .and_then(|end| self.bytes.get(self.pos..end))
            .ok_or_else(|| self.truncated(n))?;
        self.pos += n;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], MessageError> {
        let chunk = self
            .bytes
            .get(self.pos..)
            .and_then(|rest| rest.first_chunk::<N>())
            .copied()
            .ok_or_else(|| self.truncated(N))?;
        self.pos += N;
        Ok(chunk)
    }

    fn u8(&mut self) -> Result<u8, MessageError> {
        Ok(self.array::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, MessageError> {
        self.array().map(u16::from_le_bytes)
    }
    fn u32(&mut self) -> Result<u32, MessageError> {
        self.array().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Result<u64, MessageError> {
        self.array().map(u64::from_le_bytes)
    }
    fn f64(&mut self) -> Result<f64, MessageError> {
        self.u64().map(f64::from_bits)
    }
}

fn read_tag(r: &mut Reader<'_>, label: u8) -> Result<Tag, MessageError> {
    Ok(match r.u8()? {
        TAG_HAZARD => Tag::Hazard,
        TAG_TERRAIN => Tag::Terrain { traction: r.f64()? },
        TAG_DYNAMIC_OBJECT => Tag::DynamicObject,
        TAG_WAYPOINT => Tag::Waypoint { id: r.u32()? },
        TAG_NOTE => {
            // The text is borrowed from the input before anything is allocated, so a corrupted
            // length can ask for at most the bytes that are really there.
            let len = r.u16()?;
            let text = r.take(usize::from(len))?;
            let text =
                std::str::from_utf8(text).map_err(|_| MessageError::BadNoteText { label })?;
            Tag::Note {
                text: text.to_owned(),
            }
        }
        kind => return Err(MessageError::BadTagKind { label, kind }),
    })
}

/// The three bands of tile `t` if its record is intact and holds what a local map may hold.
fn check_tile(record: &[u8], t: u32, cells: usize) -> Option<(&[u8], &[u8], &[u8])> {
    let (body, crc) = record.split_last_chunk::<4>()?;
    if crc32fast::hash(body) != u32::from_le_bytes(*crc) {
        return None;
    }
    // A record with a valid checksum but another index is a tile that arrived in the wrong place;
    // its cells would land on the wrong part of the map.
    let (index, bands) = body.split_first_chunk::<4>()?;
    if u32::from_le_bytes(*index) != t {
        return None;
    }
    let (b1, rest) = bands.split_at_checked(cells)?;
    let (b2, b3) = rest.split_at_checked(cells)?;
    if b3.len() != cells {
        return None;
    }
    let bands_ok = b2
        .iter()
        .zip(b1)
        .all(|(&known, &occupancy)| known == 1 || (known == 0 && occupancy == 0));
    bands_ok.then_some((b1, b2, b3))
}

/// Decodes a map message sent on `grid`, the receiver's own grid. A bad header is an error, and so
/// is an intact header on another grid ([`MessageError::OtherGrid`]); a bad tile is dropped and
/// listed in [`DecodedMap::dropped_tiles`], its cells left unknown, and the other tiles are used.
///
/// Memory: the decoded map is on `grid`, which the caller already holds a map of; anything else
/// decoding keeps is borrowed from `bytes` or bounded by them (at most 255 labels whose notes are
/// read from the message).
pub fn decode(bytes: &[u8], grid: &GridSpec) -> Result<DecodedMap, MessageError> {
    let mut r = Reader { bytes, pos: 0 };
    let magic = r.array::<4>()?;
    if magic != MAGIC {
        return Err(MessageError::BadMagic { found: magic });
    }
    let format = r.u8()?;
    if format != FORMAT_VERSION {
        return Err(MessageError::UnsupportedVersion { found: format });
    }
    let robot = r.u32()?;
    let version = r.u32()?;
    let time = r.u64()?;
    let spec = GridSpec {
        width: r.u32()?,
        height: r.u32()?,
        resolution: r.f64()?,
        origin_x: r.f64()?,
        origin_y: r.f64()?,
    };
    let tile_size = r.u16()?;
    // Before the checksum can be located the spec must be known to be sane, since it sizes the
    // presence bitmap; validating also caps what a corrupted size could make us allocate.
    let tiling = Tiling::new(&spec, tile_size)?;
    let label_count = r.u8()?;
    let mut tags = Vec::new();
    for label in 1..=label_count {
        tags.push(read_tag(&mut r, label)?);
    }
    let presence = r.take(tiling.bitmap_len())?;
    let covered = r.pos;
    let stored = r.u32()?;
    let computed = crc32fast::hash(bytes.get(..covered).unwrap_or_default());
    if stored != computed {
        return Err(MessageError::HeaderChecksum { stored, computed });
    }
    // After the checksum, so that a damaged header reads as damaged, and before the map is
    // allocated, so that a header cannot make the receiver allocate a grid it did not ask for.
    if spec != *grid {
        return Err(MessageError::OtherGrid {
            found: spec,
            expected: *grid,
        });
    }

    let mut map = LocalMap::new(spec)?;
    map.label_table = LabelTable { tags };
    let mut dropped_tiles = Vec::new();
    let (_, occupancy, known, labels) = map.bands_mut();
    // `None` once an offset no longer fits in memory; such a record cannot be in `bytes` either.
    let mut offset = Some(r.pos);
    for t in 0..tiling.count {
        let sent = presence
            .get((t / 8) as usize)
            .is_some_and(|byte| byte >> (t % 8) & 1 == 1);
        if !sent {
            continue;
        }
        let start = offset;
        offset = start.and_then(|o| o.checked_add(tiling.record_len(t)));
        let record = start
            .zip(offset)
            .and_then(|(start, end)| bytes.get(start..end));
        let Some((b1, b2, b3)) = record.and_then(|rec| check_tile(rec, t, tiling.cells(t))) else {
            dropped_tiles.push(t);
            continue;
        };
        let mut at = 0;
        for row in tiling.rows(t) {
            let next = at + row.len();
            occupancy[row.clone()].copy_from_slice(&b1[at..next]);
            known[row.clone()].copy_from_slice(&b2[at..next]);
            labels[row].copy_from_slice(&b3[at..next]);
            at = next;
        }
    }

    Ok(DecodedMap {
        header: MapHeader {
            robot,
            version,
            time,
            spec,
            tile_size,
        },
        map,
        dropped_tiles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{FREE, OCCUPIED};
    use proptest::prelude::*;

    use crate::splitmix::SplitMix64 as SplitMix;

    /// True with probability `p` percent.
    fn percent(rng: &mut SplitMix, p: u64) -> bool {
        rng.below(100) < p
    }

    fn every_tag() -> LabelTable {
        LabelTable {
            tags: vec![
                Tag::Hazard,
                Tag::Terrain { traction: 0.375 },
                Tag::DynamicObject,
                Tag::Waypoint { id: 0xDEAD_BEEF },
                Tag::Note {
                    text: "ramp — mind the gap".to_owned(),
                },
                Tag::Note {
                    text: String::new(),
                },
            ],
        }
    }

    /// A map that looks painted: a few known blobs of free and occupied cells, some labelled, and
    /// unknown elsewhere, so that some tiles are usually not sent. Cell (0, 0) is always known so
    /// that at least one tile is sent.
    fn painted(spec: GridSpec, rng: &mut SplitMix) -> LocalMap {
        let n = spec.cells();
        let (mut occupancy, mut known, mut labels) = (vec![FREE; n], vec![0; n], vec![0; n]);
        let table = every_tag();
        for _ in 0..1 + rng.below(4) {
            let (x0, y0) = (rng.below(spec.width as u64), rng.below(spec.height as u64));
            let (w, h) = (1 + rng.below(20), 1 + rng.below(20));
            for y in y0..(y0 + h).min(spec.height as u64) {
                for x in x0..(x0 + w).min(spec.width as u64) {
                    let i = spec.index(x as u32, y as u32);
                    if percent(rng, 90) {
                        known[i] = 1;
                        occupancy[i] = if percent(rng, 25) { OCCUPIED } else { FREE };
                        if percent(rng, 10) {
                            labels[i] = 1 + rng.below(table.tags.len() as u64) as u8;
                        }
                    }
                }
            }
        }
        known[0] = 1;
        occupancy[0] = OCCUPIED;
        let mut map = LocalMap::from_bands(spec, occupancy, known, labels).unwrap();
        map.label_table = table;
        map
    }

    fn header_for(map: &LocalMap, tile_size: u16) -> MapHeader {
        MapHeader {
            robot: 7,
            version: 42,
            time: 123_456_789_012,
            spec: *map.spec(),
            tile_size,
        }
    }

    /// A random grid (up to 70 × 70, often not a multiple of the tile size), a painted map on it
    /// and a header.
    fn random_case(seed: u64) -> (LocalMap, MapHeader) {
        let mut rng = SplitMix(seed);
        let width = 1 + rng.below(70) as u32;
        let height = 1 + rng.below(70) as u32;
        let tile_size = 1 + rng.below(24) as u16;
        let spec = GridSpec::new(width, height, 0.05, -1.5, 2.25).unwrap();
        let map = painted(spec, &mut rng);
        let header = header_for(&map, tile_size);
        (map, header)
    }

    /// Length of everything up to and including the header checksum: the encoding of the same map
    /// with no cells, since the header does not depend on the cells.
    fn header_len(map: &LocalMap, header: &MapHeader) -> usize {
        let mut empty = map.clone();
        empty.clear();
        encode(&empty, header).unwrap().len()
    }

    /// Index and byte range of every tile record, worked out independently of the encoder's
    /// choice of tiles.
    fn records(map: &LocalMap, header: &MapHeader) -> Vec<(u32, std::ops::Range<usize>)> {
        let tiling = Tiling::new(&header.spec, header.tile_size).unwrap();
        let mut at = header_len(map, header);
        let mut out = Vec::new();
        for t in 0..tiling.count {
            let sent = tiling
                .rows(t)
                .flatten()
                .any(|i| map.known()[i] != 0 || map.labels()[i] != 0);
            if sent {
                let len = tiling.record_len(t);
                out.push((t, at..at + len));
                at += len;
            }
        }
        out
    }

    fn tile_cells(map: &LocalMap, tiling: &Tiling, t: u32) -> Vec<(u8, u8, u8)> {
        tiling
            .rows(t)
            .flatten()
            .map(|i| (map.occupancy()[i], map.known()[i], map.labels()[i]))
            .collect()
    }

    fn tile_is_unknown(map: &LocalMap, tiling: &Tiling, t: u32) -> bool {
        tile_cells(map, tiling, t)
            .iter()
            .all(|&cell| cell == (FREE, 0, 0))
    }

    /// The grid garbage is decoded on: garbage that happened to pass the header checks would have
    /// to name this grid too.
    fn garbage_grid() -> GridSpec {
        GridSpec::new(20, 12, 0.5, 0.0, 0.0).unwrap()
    }

    /// A header with no labels for `spec` cut into tiles of `tile_size`, with `presence` as its
    /// tile bitmap, and its checksum: what a sender of that grid would write before its tiles.
    fn header_bytes(spec: &GridSpec, tile_size: u16, presence: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&MAGIC);
        out.push(FORMAT_VERSION);
        out.extend_from_slice(&7u32.to_le_bytes());
        out.extend_from_slice(&1u32.to_le_bytes());
        out.extend_from_slice(&0u64.to_le_bytes());
        out.extend_from_slice(&spec.width.to_le_bytes());
        out.extend_from_slice(&spec.height.to_le_bytes());
        for v in [spec.resolution, spec.origin_x, spec.origin_y] {
            out.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        out.extend_from_slice(&tile_size.to_le_bytes());
        out.push(0);
        out.extend_from_slice(presence);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    #[test]
    fn a_map_on_another_grid_is_refused_by_name() {
        let spec = GridSpec::new(10, 10, 0.5, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        map.bands_mut().2[0] = 1;
        let bytes = encode(&map, &header_for(&map, 4)).unwrap();
        for other in [
            GridSpec::new(10, 11, 0.5, 0.0, 0.0).unwrap(),
            GridSpec::new(10, 10, 0.25, 0.0, 0.0).unwrap(),
            GridSpec::new(10, 10, 0.5, 0.0, 1.0).unwrap(),
        ] {
            let e = decode(&bytes, &other).unwrap_err();
            assert_eq!(
                e,
                MessageError::OtherGrid {
                    found: spec,
                    expected: other
                }
            );
            assert!(e.to_string().contains("not on the receiver's grid"), "{e}");
        }
        assert_eq!(decode(&bytes, &spec).unwrap().map, map);
    }

    #[test]
    fn a_few_dozen_bytes_cannot_ask_for_a_huge_map() {
        // 16384 × 16384 cells in one tile that is absent: a valid header of 61 bytes for a map of
        // 2²⁸ cells (805 MB in three bands). It is refused before anything is allocated for it
        // (tests/message_alloc.rs counts the bytes).
        let huge = GridSpec::new(16384, 16384, 0.1, 0.0, 0.0).unwrap();
        assert_eq!(huge.cells() as u64, crate::grid::MAX_CELLS);
        for presence in [[0u8], [1u8]] {
            let bytes = header_bytes(&huge, u16::MAX, &presence);
            assert_eq!(bytes.len(), 61);
            let small = garbage_grid();
            // Only the error is compared: a decoded map of this grid would print 805 MB.
            assert_eq!(
                decode(&bytes, &small).err(),
                Some(MessageError::OtherGrid {
                    found: huge,
                    expected: small
                })
            );
        }
        // The same header on a grid the receiver holds decodes (and drops the missing tile).
        let spec = GridSpec::new(40, 30, 0.1, 0.0, 0.0).unwrap();
        let decoded = decode(&header_bytes(&spec, u16::MAX, &[1]), &spec).unwrap();
        assert_eq!(decoded.dropped_tiles, vec![0]);
        assert_eq!(decoded.map.known_cells(), 0);
    }

    /// A decoded map must keep the band invariants whatever arrived.
    fn assert_invariants(map: &LocalMap) {
        LocalMap::from_bands(
            *map.spec(),
            map.occupancy().to_vec(),
            map.known().to_vec(),
            map.labels().to_vec(),
        )
        .expect("decoded map breaks the band invariants");
    }

    #[test]
    fn round_trip_of_a_painted_map_with_every_tag() {
        let mut rng = SplitMix(1);
        let spec = GridSpec::new(96, 64, 0.1, -4.8, -3.2).unwrap();
        let map = painted(spec, &mut rng);
        let header = header_for(&map, 16);
        let bytes = encode(&map, &header).unwrap();
        let decoded = decode(&bytes, &header.spec).unwrap();
        assert_eq!(decoded.header, header);
        assert_eq!(decoded.map, map);
        assert!(decoded.dropped_tiles.is_empty());
        assert!(map.labels().iter().any(|&l| l != 0));
        // Not every tile holds a known cell, so not every tile was sent.
        assert!(records(&map, &header).len() < 24);
        assert_eq!(bytes.len(), records(&map, &header).last().unwrap().1.end);
    }

    #[test]
    fn all_unknown_map_sends_no_tile() {
        let spec = GridSpec::new(50, 30, 0.2, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        map.label_table = every_tag();
        let header = header_for(&map, 16);
        let bytes = encode(&map, &header).unwrap();
        // Fixed fields, the tags, one presence byte for 4 × 2 tiles, the header checksum.
        let tags = 1 + (1 + 8) + 1 + (1 + 4) + (1 + 2 + "ramp — mind the gap".len()) + (1 + 2);
        assert_eq!(bytes.len(), 56 + tags + 1 + 4);
        let decoded = decode(&bytes, &header.spec).unwrap();
        assert_eq!(decoded.map, map);
        assert!(decoded.dropped_tiles.is_empty());

        // One known cell sends exactly one (edge) tile.
        let (_, occupancy, known, _) = map.bands_mut();
        let last = spec.index(49, 29);
        known[last] = 1;
        occupancy[last] = OCCUPIED;
        let one = encode(&map, &header).unwrap();
        assert_eq!(one.len(), bytes.len() + 4 + 3 * (2 * 14) + 4);
        assert_eq!(decode(&one, &header.spec).unwrap().map, map);
    }

    #[test]
    fn a_label_on_unknown_cells_is_sent() {
        // Only b3 is set in this tile; sending known tiles alone would lose the label.
        let spec = GridSpec::new(8, 8, 1.0, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        map.label_table.tags.push(Tag::Hazard);
        let (_, _, _, labels) = map.bands_mut();
        labels[spec.index(6, 6)] = 1;
        let header = header_for(&map, 4);
        let bytes = encode(&map, &header).unwrap();
        assert_eq!(bytes.len(), header_len(&map, &header) + 4 + 3 * 16 + 4);
        let decoded = decode(&bytes, &header.spec).unwrap();
        assert_eq!(decoded.map, map);
        assert!(decoded.dropped_tiles.is_empty());
    }

    #[test]
    fn tiling_makes_edge_tiles_smaller() {
        let spec = GridSpec::new(5, 3, 1.0, 0.0, 0.0).unwrap();
        let tiling = Tiling::new(&spec, 2).unwrap();
        assert_eq!(tiling.count, 6);
        assert_eq!(tiling.rect(0), (0, 0, 2, 2));
        assert_eq!(tiling.rect(2), (4, 0, 1, 2));
        assert_eq!(tiling.rect(4), (2, 2, 2, 1));
        assert_eq!(tiling.rect(5), (4, 2, 1, 1));
        assert_eq!(tiling.rows(5).collect::<Vec<_>>(), vec![14..15]);
        assert_eq!(tiling.rows(1).collect::<Vec<_>>(), vec![2..4, 7..9]);
        let cells: usize = (0..tiling.count).map(|t| tiling.cells(t)).sum();
        assert_eq!(cells, 15);
    }

    #[test]
    fn edge_tiles_round_trip() {
        for (i, &(width, height, tile_size)) in [
            (1, 1, 1),
            (1, 1, 64),
            (7, 5, 3),
            (33, 17, 16),
            (17, 33, 16),
            (10, 10, 64),
            (64, 64, 16),
            (65, 1, 8),
            (100, 3, 7),
        ]
        .iter()
        .enumerate()
        {
            let mut rng = SplitMix(100 + i as u64);
            let spec = GridSpec::new(width, height, 0.5, 1.0, 2.0).unwrap();
            let mut map = painted(spec, &mut rng);
            // Paint the far corner too, so the smallest edge tile is sent.
            let (_, occupancy, known, labels) = map.bands_mut();
            let corner = spec.index(width - 1, height - 1);
            known[corner] = 1;
            occupancy[corner] = OCCUPIED;
            labels[corner] = 1;
            let header = header_for(&map, tile_size);
            let decoded = decode(&encode(&map, &header).unwrap(), &spec).unwrap();
            assert_eq!(decoded.map, map, "{width} x {height}, tiles of {tile_size}");
            assert!(decoded.dropped_tiles.is_empty());
        }
    }

    #[test]
    fn corrupting_any_header_byte_is_an_error() {
        let mut rng = SplitMix(3);
        let spec = GridSpec::new(40, 25, 0.1, 0.0, 0.0).unwrap();
        let map = painted(spec, &mut rng);
        let header = header_for(&map, 8);
        let bytes = encode(&map, &header).unwrap();
        for pos in 0..header_len(&map, &header) {
            for flip in [0x01, 0x10, 0x80, 0xFF] {
                let mut bad = bytes.clone();
                bad[pos] ^= flip;
                assert!(
                    decode(&bad, &spec).is_err(),
                    "flipping {flip:#x} at header byte {pos} went unnoticed"
                );
            }
        }
        let mut bad = bytes.clone();
        bad[20] ^= 0x04; // the time stamp: only the checksum can notice
        assert!(matches!(
            decode(&bad, &spec),
            Err(MessageError::HeaderChecksum { .. })
        ));
    }

    #[test]
    fn header_errors_are_typed_and_named() {
        let map = LocalMap::new(GridSpec::new(10, 10, 0.5, 0.0, 0.0).unwrap()).unwrap();
        let header = header_for(&map, 4);
        let bytes = encode(&map, &header).unwrap();
        let patched = |at: usize, with: &[u8]| {
            let mut b = bytes.clone();
            b[at..at + with.len()].copy_from_slice(with);
            decode(&b, &header.spec).unwrap_err()
        };

        let e = patched(0, b"MDLX");
        assert_eq!(e, MessageError::BadMagic { found: *b"MDLX" });
        assert!(e.to_string().contains("bad magic bytes \"MDLX\""), "{e}");
        let e = patched(4, &[2]);
        assert_eq!(e, MessageError::UnsupportedVersion { found: 2 });
        assert!(e.to_string().contains("unsupported"), "{e}");
        let e = patched(21, &0u32.to_le_bytes());
        assert!(matches!(
            e,
            MessageError::InvalidSpec(GridError::ZeroSize { .. })
        ));
        assert!(e.to_string().contains("invalid grid spec"), "{e}");
        let e = patched(21, &[0xFF; 8]);
        assert!(matches!(
            e,
            MessageError::InvalidSpec(GridError::TooLarge { .. })
        ));
        let e = patched(29, &f64::NAN.to_bits().to_le_bytes());
        assert!(matches!(
            e,
            MessageError::InvalidSpec(GridError::BadResolution(_))
        ));
        let e = patched(53, &[0, 0]);
        assert_eq!(e, MessageError::ZeroTileSize);
        assert!(e.to_string().contains("tile_size is 0"), "{e}");
        let e = patched(55, &[1, 9]);
        assert_eq!(e, MessageError::BadTagKind { label: 1, kind: 9 });
        let e = patched(61, &[0xFF]);
        assert!(matches!(e, MessageError::HeaderChecksum { .. }));
        assert!(e.to_string().contains("checksum mismatch"), "{e}");
        let e = decode(&bytes[..30], &header.spec).unwrap_err();
        assert_eq!(
            e,
            MessageError::TruncatedHeader {
                needed: 37,
                len: 30
            }
        );
        assert!(e.to_string().contains("truncated"), "{e}");
        assert!(matches!(
            decode(b"MD", &header.spec),
            Err(MessageError::TruncatedHeader { .. })
        ));
        assert!(matches!(
            decode(&[], &header.spec),
            Err(MessageError::TruncatedHeader { .. })
        ));
    }

    #[test]
    fn bad_note_text_is_an_error() {
        let mut map = LocalMap::new(GridSpec::new(4, 4, 1.0, 0.0, 0.0).unwrap()).unwrap();
        map.label_table.tags.push(Tag::Note {
            text: "ab".to_owned(),
        });
        let mut bytes = encode(&map, &header_for(&map, 4)).unwrap();
        // Label count at 55, kind at 56, length at 57..59, text at 59..61.
        bytes[59] = 0xFF;
        assert_eq!(
            decode(&bytes, map.spec()).unwrap_err(),
            MessageError::BadNoteText { label: 1 }
        );
    }

    #[test]
    fn encode_rejects_what_it_cannot_send() {
        let spec = GridSpec::new(8, 8, 1.0, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        let header = header_for(&map, 0);
        assert_eq!(encode(&map, &header), Err(MessageError::ZeroTileSize));

        let mut other = header_for(&map, 4);
        other.spec.resolution = 2.0;
        assert!(matches!(
            encode(&map, &other),
            Err(MessageError::SpecMismatch { .. })
        ));

        map.label_table.tags = vec![Tag::Hazard; 256];
        assert_eq!(
            encode(&map, &header_for(&map, 4)),
            Err(MessageError::TooManyLabels { count: 256 })
        );
        map.label_table.tags = vec![
            Tag::Hazard,
            Tag::Note {
                text: "x".repeat(70_000),
            },
        ];
        assert_eq!(
            encode(&map, &header_for(&map, 4)),
            Err(MessageError::NoteTooLong {
                label: 2,
                len: 70_000
            })
        );
    }

    #[test]
    fn swapped_records_are_dropped_by_their_index() {
        // Two interior tiles of equal size swapped: both checksums still hold, only the index
        // field shows that they are in the wrong place.
        let spec = GridSpec::new(16, 8, 1.0, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        let (_, occupancy, known, _) = map.bands_mut();
        known.fill(1);
        occupancy[0] = OCCUPIED;
        let header = header_for(&map, 4);
        let bytes = encode(&map, &header).unwrap();
        let recs = records(&map, &header);
        let (a, b) = (recs[0].1.clone(), recs[1].1.clone());
        let mut swapped = bytes.clone();
        swapped[a.clone()].copy_from_slice(&bytes[b.clone()]);
        swapped[b].copy_from_slice(&bytes[a]);
        let decoded = decode(&swapped, &spec).unwrap();
        assert_eq!(decoded.dropped_tiles, vec![0, 1]);
        let tiling = Tiling::new(&spec, 4).unwrap();
        assert!(tile_is_unknown(&decoded.map, &tiling, 0));
        assert!(tile_is_unknown(&decoded.map, &tiling, 1));
        for t in 2..tiling.count {
            assert_eq!(
                tile_cells(&decoded.map, &tiling, t),
                tile_cells(&map, &tiling, t)
            );
        }
    }

    #[test]
    fn records_breaking_band_invariants_are_dropped() {
        let spec = GridSpec::new(4, 4, 1.0, 0.0, 0.0).unwrap();
        let mut map = LocalMap::new(spec).unwrap();
        let (_, _, known, _) = map.bands_mut();
        known[0] = 1;
        let header = header_for(&map, 2);
        let bytes = encode(&map, &header).unwrap();
        let record = records(&map, &header)[0].1.clone();
        // Cells within the record: b1 at +4, b2 at +8, b3 at +12, checksum at +16.
        for (at, value) in [(8, 2), (5, 7)] {
            let mut bad = bytes.clone();
            bad[record.start + at] = value;
            let crc = crc32fast::hash(&bad[record.start..record.end - 4]);
            bad[record.end - 4..record.end].copy_from_slice(&crc.to_le_bytes());
            let decoded = decode(&bad, &header.spec).unwrap();
            assert_eq!(decoded.dropped_tiles, vec![0], "byte +{at} = {value}");
            assert_eq!(decoded.map.known_cells(), 0);
        }
    }

    proptest! {
        #[test]
        fn flipped_tile_bytes_only_drop_their_own_tile(
            seed in any::<u64>(),
            flips in prop::collection::vec((any::<usize>(), 1u8..=255), 1..12),
        ) {
            let (map, header) = random_case(seed);
            let bytes = encode(&map, &header).unwrap();
            let start = header_len(&map, &header);
            let recs = records(&map, &header);
            prop_assert_eq!(recs.last().unwrap().1.end, bytes.len());
            let mut bad = bytes.clone();
            let mut touched = Vec::new();
            for (pos, flip) in flips {
                let pos = start + pos % (bytes.len() - start);
                bad[pos] ^= flip;
                let (t, _) = recs.iter().find(|(_, r)| r.contains(&pos)).unwrap();
                touched.push(*t);
            }

            let decoded = decode(&bad, &header.spec).unwrap();
            assert_invariants(&decoded.map);
            prop_assert_eq!(&decoded.header, &header);
            prop_assert_eq!(&decoded.map.label_table, &map.label_table);
            let tiling = Tiling::new(&header.spec, header.tile_size).unwrap();
            for t in 0..tiling.count {
                let dropped = decoded.dropped_tiles.contains(&t);
                let sent = recs.iter().any(|(s, _)| *s == t);
                if dropped {
                    prop_assert!(sent, "tile {} was not sent but is listed as dropped", t);
                    prop_assert!(touched.contains(&t), "untouched tile {} dropped", t);
                    prop_assert!(tile_is_unknown(&decoded.map, &tiling, t));
                } else {
                    prop_assert_eq!(
                        tile_cells(&decoded.map, &tiling, t),
                        tile_cells(&map, &tiling, t),
                        "tile {} differs", t
                    );
                }
            }
        }

        #[test]
        fn truncation_keeps_a_prefix_of_tiles(seed in any::<u64>(), cut in any::<prop::sample::Index>()) {
            let (map, header) = random_case(seed);
            let bytes = encode(&map, &header).unwrap();
            let cut = cut.index(bytes.len() + 1);
            let result = decode(&bytes[..cut], &header.spec);
            if cut < header_len(&map, &header) {
                let is_truncated = matches!(result, Err(MessageError::TruncatedHeader { .. }));
                prop_assert!(is_truncated, "cut at {}: {:?}", cut, result);
            } else {
                let decoded = result.unwrap();
                assert_invariants(&decoded.map);
                let tiling = Tiling::new(&header.spec, header.tile_size).unwrap();
                let recs = records(&map, &header);
                let lost: Vec<u32> =
                    recs.iter().filter(|(_, r)| r.end > cut).map(|(t, _)| *t).collect();
                prop_assert_eq!(&decoded.dropped_tiles, &lost);
                for (t, r) in &recs {
                    if r.end <= cut {
                        prop_assert_eq!(tile_cells(&decoded.map, &tiling, *t), tile_cells(&map, &tiling, *t));
                    } else {
                        prop_assert!(tile_is_unknown(&decoded.map, &tiling, *t));
                    }
                }
            }
        }

        #[test]
        fn garbage_never_panics(garbage in prop::collection::vec(any::<u8>(), 0..2048), magic in any::<bool>()) {
            let mut bytes = garbage;
            if magic {
                // Get past the first two checks so the rest of the header parser sees garbage.
                bytes.splice(0..bytes.len().min(5), b"MDLM\x01".iter().copied());
            }
            if let Ok(decoded) = decode(&bytes, &garbage_grid()) {
                assert_invariants(&decoded.map);
            }
        }

        #[test]
        fn garbage_tiles_behind_a_valid_header_never_panic(
            seed in any::<u64>(),
            garbage in prop::collection::vec(any::<u8>(), 0..4096),
        ) {
            let (map, header) = random_case(seed);
            let mut bytes = encode(&map, &header).unwrap();
            bytes.truncate(header_len(&map, &header));
            bytes.extend_from_slice(&garbage);
            let decoded = decode(&bytes, &header.spec).unwrap();
            assert_invariants(&decoded.map);
            prop_assert_eq!(decoded.dropped_tiles.len(), records(&map, &header).len());
        }
    }

    #[test]
    fn deterministic_garbage_of_random_length_never_panics() {
        let mut rng = SplitMix(99);
        for _ in 0..3000 {
            let len = rng.below(700) as usize;
            let mut bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
            if percent(&mut rng, 50) {
                bytes.splice(0..len.min(5), b"MDLM\x01".iter().copied());
            }
            if let Ok(decoded) = decode(&bytes, &garbage_grid()) {
                assert_invariants(&decoded.map);
            }
        }
    }
}
