//! A corrupted tile of a newer map falls back to the older map's content, not to a hole.

use mdl_core::message::{decode, encode, MapHeader};
use mdl_core::{GridSpec, LocalMap};

fn map(spec: GridSpec, value: u8) -> LocalMap {
    let n = spec.cells();
    LocalMap::from_bands(spec, vec![value; n], vec![1; n], vec![0; n]).unwrap()
}

#[test]
fn dropped_tiles_keep_the_previous_content() {
    let spec = GridSpec::new(64, 64, 1.0, 0.0, 0.0).unwrap();
    let (old, new) = (map(spec, 255), map(spec, 0));
    let header = MapHeader {
        robot: 1,
        version: 2,
        time: 9,
        spec,
        tile_size: 32,
    };
    let mut bytes = encode(&new, &header).unwrap();
    // Flip a byte near the end: inside the last tile's record.
    let k = bytes.len() - 10;
    bytes[k] ^= 0x5a;
    let decoded = decode(&bytes, &spec).unwrap();
    assert_eq!(decoded.dropped_tiles, vec![3]);
    let patched = decoded.patched_with(&old);
    // Tile 3 is the upper-right 32 × 32: old content there, new content elsewhere.
    for (y, x) in [(40u32, 40u32), (63, 63), (32, 32)] {
        assert_eq!(patched.occupancy()[spec.index(x, y)], 255, "({x},{y})");
    }
    for (y, x) in [(0u32, 0u32), (40, 10), (10, 40), (31, 63)] {
        assert_eq!(patched.occupancy()[spec.index(x, y)], 0, "({x},{y})");
    }
    assert_eq!(patched.known_cells(), spec.cells());
}
