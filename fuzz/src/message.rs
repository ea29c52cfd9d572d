//! Map messages: `mdl_core::message::decode` on any bytes, and on real encoded maps with damage.

use arbitrary::{Arbitrary, Result, Unstructured};
use mdl_core::message::{decode, encode, DecodedMap, MapHeader};
use mdl_core::{GridSpec, LocalMap, Tag};

/// Longest message tried: a 64 × 64 map with every tile sent is about 12 KiB.
pub const MAX_BYTES: usize = 64 * 1024;

/// What must hold of any map `decode` returns: it is a valid local map on the header's grid, and
/// encoding it again and decoding that gives it back with no tile dropped.
fn check_decoded(d: &DecodedMap) {
    let spec = *d.map.spec();
    assert_eq!(
        spec, d.header.spec,
        "decoded map is not on its header's grid"
    );
    let known = d.map.known();
    let occupancy = d.map.occupancy();
    assert_eq!(known.len(), spec.cells());
    for (i, (&k, &o)) in known.iter().zip(occupancy).enumerate() {
        assert!(
            k == 1 || (k == 0 && o == 0),
            "decoded cell {i}: known {k}, occupancy {o}"
        );
    }
    assert!(
        d.dropped_tiles.windows(2).all(|w| w[0] < w[1]),
        "dropped tiles not in increasing order: {:?}",
        d.dropped_tiles
    );
    let again = encode(&d.map, &d.header).expect("a decoded map encodes again");
    let back = decode(&again, &d.header.spec).expect("a re-encoded map decodes");
    assert!(back.dropped_tiles.is_empty(), "re-encoded map lost tiles");
    assert_same(&back.map, &d.map, "re-encoded");
}

/// `a` and `b` hold the same cells and labels. Compared field by field, the label table by its
/// text: a NaN traction in a terrain tag is never equal to itself.
fn assert_same(a: &LocalMap, b: &LocalMap, what: &str) {
    assert_eq!(a.spec(), b.spec(), "{what}: grid changed");
    assert_eq!(a.known(), b.known(), "{what}: band b2 changed");
    assert_eq!(a.occupancy(), b.occupancy(), "{what}: band b1 changed");
    assert_eq!(a.labels(), b.labels(), "{what}: band b3 changed");
    assert_eq!(
        format!("{:?}", a.label_table),
        format!("{:?}", b.label_table),
        "{what}: label table changed"
    );
}

/// The grid of the robot receiving `data`: the grid its header names when that grid is small
/// (a receiver on the same grid, so the tiles are decoded), else a 100 × 100 mission grid (a
/// receiver on another grid, which must refuse the message before allocating for it).
fn receiver_grid(data: &[u8]) -> GridSpec {
    // The header's grid follows the magic (4), format (1), robot (4), version (4) and time (8).
    let field = |at: usize, n: usize| data.get(at..at + n);
    let u32_at = |at| field(at, 4).map(|b| u32::from_le_bytes(b.try_into().unwrap()));
    let f64_at = |at| field(at, 8).map(|b| f64::from_le_bytes(b.try_into().unwrap()));
    let named = (|| {
        Some(GridSpec {
            width: u32_at(21)?,
            height: u32_at(25)?,
            resolution: f64_at(29)?,
            origin_x: f64_at(37)?,
            origin_y: f64_at(45)?,
        })
    })();
    match named {
        Some(g) if u64::from(g.width) * u64::from(g.height) <= 1 << 16 => g,
        _ => GridSpec {
            width: 100,
            height: 100,
            resolution: 1.0,
            origin_x: 0.0,
            origin_y: 0.0,
        },
    }
}

/// Target `message_decode`: the bytes as a map message, decoded by a receiver on the grid the
/// header names if it is small, else on a mission grid.
pub fn message_decode(data: &[u8]) {
    if data.len() > MAX_BYTES {
        return;
    }
    match decode(data, &receiver_grid(data)) {
        Ok(d) => {
            check_decoded(&d);
            let previous = LocalMap::new(d.header.spec).expect("the header's grid is valid");
            let _ = d.patched_with(&previous);
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

/// One way to damage a message in transit.
#[derive(Debug, Arbitrary)]
enum Damage {
    /// XOR a byte (a bit error when the mask has one bit).
    Flip { at: u16, mask: u8 },
    /// Overwrite a byte.
    Set { at: u16, value: u8 },
    /// Overwrite four bytes with a little-endian number (a length, a count, a checksum).
    SetU32 { at: u16, value: u32 },
    /// Cut the message short.
    Truncate { len: u16 },
    /// Insert a byte (everything after it shifts).
    Insert { at: u16, value: u8 },
    /// Remove a byte.
    Remove { at: u16 },
}

impl Damage {
    fn apply(&self, bytes: &mut Vec<u8>) {
        let n = bytes.len();
        let at = |i: u16| (n > 0).then(|| usize::from(i) % n);
        match *self {
            Damage::Flip { at: i, mask } => {
                if let Some(i) = at(i) {
                    bytes[i] ^= mask;
                }
            }
            Damage::Set { at: i, value } => {
                if let Some(i) = at(i) {
                    bytes[i] = value;
                }
            }
            Damage::SetU32 { at: i, value } => {
                if let Some(i) = at(i) {
                    for (k, b) in value.to_le_bytes().into_iter().enumerate() {
                        if let Some(slot) = bytes.get_mut(i + k) {
                            *slot = b;
                        }
                    }
                }
            }
            Damage::Truncate { len } => bytes.truncate(usize::from(len) % (n + 1)),
            Damage::Insert { at: i, value } => bytes.insert(usize::from(i) % (n + 1), value),
            Damage::Remove { at: i } => {
                if let Some(i) = at(i) {
                    bytes.remove(i);
                }
            }
        }
    }
}

/// A real map: a small grid with arbitrary cells and labels.
struct SmallMap {
    map: LocalMap,
    header: MapHeader,
}

impl<'a> Arbitrary<'a> for SmallMap {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let width = u.int_in_range(1..=48u32)?;
        let height = u.int_in_range(1..=48u32)?;
        let resolution = *u.choose(&[1.0, 0.5, 0.25, 2.0, 0.1])?;
        let origin_x = f64::from(u.int_in_range(-64i8..=64)?);
        let origin_y = f64::from(u.int_in_range(-64i8..=64)?);
        let spec = GridSpec::new(width, height, resolution, origin_x, origin_y)
            .map_err(|_| arbitrary::Error::IncorrectFormat)?;
        let n = spec.cells();
        let labels_used = u.int_in_range(0..=4u8)?;
        let (mut occupancy, mut known, mut labels) = (vec![0; n], vec![0; n], vec![0; n]);
        // Cells come in runs, as a painted map's do, so a short input fills a whole map.
        let mut i = 0;
        while i < n {
            let run = usize::from(u.int_in_range(1..=64u8)?).min(n - i);
            let (k, o): (u8, u8) = match u.int_in_range(0..=3u8)? {
                0 => (0, 0),
                1 => (1, 0),
                2 => (1, 255),
                _ => (1, u.arbitrary()?),
            };
            let l = if labels_used > 0 && u.ratio(1, 8)? {
                u.int_in_range(1..=labels_used)?
            } else {
                0
            };
            for c in i..i + run {
                known[c] = k;
                occupancy[c] = o;
                labels[c] = l;
            }
            i += run;
        }
        let mut map = LocalMap::from_bands(spec, occupancy, known, labels)
            .map_err(|_| arbitrary::Error::IncorrectFormat)?;
        for _ in 0..labels_used {
            let tag = match u.int_in_range(0..=4u8)? {
                0 => Tag::Hazard,
                1 => Tag::Terrain {
                    traction: u.arbitrary()?,
                },
                2 => Tag::DynamicObject,
                3 => Tag::Waypoint { id: u.arbitrary()? },
                _ => Tag::Note {
                    text: String::from(u.arbitrary::<&str>()?),
                },
            };
            map.label_table.add(tag);
        }
        let header = MapHeader {
            robot: u.arbitrary()?,
            version: u.arbitrary()?,
            time: u.arbitrary()?,
            spec,
            tile_size: u.int_in_range(1..=40u16)?,
        };
        Ok(SmallMap { map, header })
    }
}

/// Target `message_mutate`: a real small map (from the first bytes) is encoded; the message must
/// decode to exactly that map; then it is damaged (the rest of the bytes say how) and decoded
/// again, which must end in an error or a valid map, never a panic.
pub fn message_mutate(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(SmallMap { map, header }) = u.arbitrary::<SmallMap>() else {
        return;
    };
    let bytes = encode(&map, &header).expect("a valid map encodes");
    let clean = decode(&bytes, map.spec()).expect("an undamaged message decodes");
    assert!(
        clean.dropped_tiles.is_empty(),
        "undamaged message lost tiles"
    );
    assert_eq!(clean.header, header, "header changed in transit");
    assert_same(&clean.map, &map, "undamaged message");

    let mut damaged = bytes;
    let Ok(steps) = u.int_in_range(1..=8u8) else {
        return;
    };
    for _ in 0..steps {
        let Ok(d) = u.arbitrary::<Damage>() else {
            break;
        };
        d.apply(&mut damaged);
    }
    if let Ok(d) = decode(&damaged, map.spec()) {
        check_decoded(&d);
        // The receiver fills the dropped tiles from the last map of the same sender.
        let patched = d.patched_with(&map);
        assert_eq!(patched.known().len(), patched.spec().cells());
    }
}
