//! Tests of the map message format as a whole: round trips, tiling, header errors, and damaged,
//! truncated and garbage bytes (property tests among them). A file of its own because it outweighs
//! the code it tests.

use super::tiling::Tiling;
use super::*;
use crate::grid::{GridError, GridSpec, LabelTable, LocalMap, Tag, FREE, OCCUPIED};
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
