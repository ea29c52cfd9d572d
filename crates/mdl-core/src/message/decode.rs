//! The receiving direction: bytes into a [`DecodedMap`], refusing a bad header or another grid,
//! dropping bad tiles one by one, and patching dropped tiles from an earlier map. Separate from
//! `encode` because the two share only the parts below them.

use super::error::MessageError;
use super::header::{MapHeader, FORMAT_VERSION, MAGIC};
use super::labels::read_tag;
use super::reader::Reader;
use super::tiling::Tiling;
use crate::grid::{GridSpec, LabelTable, LocalMap};

/// A received map. Cells of dropped tiles and of tiles the sender did not send are unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedMap {
    /// The header as received (its checksum held).
    pub header: MapHeader,
    /// The received map on the receiver's grid, with the sender's label table.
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
