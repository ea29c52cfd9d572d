//! The sending direction: a local map and its header into bytes, sending only the tiles that hold
//! something. Separate from `decode` because the two share only the parts below them.

use super::error::MessageError;
use super::header::{MapHeader, FORMAT_VERSION, MAGIC};
use super::labels::put_tag;
use super::tiling::Tiling;
use crate::grid::LocalMap;

/// A tile is worth sending when it holds anything a receiver could use. Labels count too, so that
/// decoding gives back exactly the map that was encoded even if a label sits on an unknown cell.
fn tile_has_content(map: &LocalMap, tiling: &Tiling, t: u32) -> bool {
    // An OR over each row rather than `any`: it vectorises, and most tiles scanned are empty,
    // so every byte is read anyway.
    let any = |bytes: &[u8]| bytes.iter().fold(0u8, |acc, &b| acc | b) != 0;
    tiling
        .rows(t)
        .any(|row| any(&map.known()[row.clone()]) || any(&map.labels()[row]))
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
