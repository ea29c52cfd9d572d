//! What decoding a map message allocates, counted by a global allocator: a header cannot make a
//! receiver allocate a map it did not ask for, however large a grid the header names.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mdl_core::message::{decode, MessageError, FORMAT_VERSION, MAGIC};
use mdl_core::GridSpec;

/// Counts the bytes each thread asks for (the test harness's own threads do not count).
struct Counting;

thread_local! {
    static ASKED: Cell<u64> = const { Cell::new(0) };
}

fn note(bytes: usize) {
    // `try_with`: a thread being torn down has no counter left, and needs none.
    let _ = ASKED.try_with(|a| a.set(a.get() + bytes as u64));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size.saturating_sub(layout.size()));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Bytes this thread asked for while `f` ran.
fn asked<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = ASKED.with(Cell::get);
    let out = f();
    (out, ASKED.with(Cell::get) - before)
}

/// A valid header with no labels for `spec` in tiles of `tile_size`, every tile absent.
fn header(spec: &GridSpec, tile_size: u16) -> Vec<u8> {
    let tiles = u64::from(spec.width.div_ceil(u32::from(tile_size)))
        * u64::from(spec.height.div_ceil(u32::from(tile_size)));
    let mut out = Vec::new();
    out.extend_from_slice(&MAGIC);
    out.push(FORMAT_VERSION);
    out.extend_from_slice(&[0; 4 + 4 + 8]); // robot, version, time
    out.extend_from_slice(&spec.width.to_le_bytes());
    out.extend_from_slice(&spec.height.to_le_bytes());
    for v in [spec.resolution, spec.origin_x, spec.origin_y] {
        out.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    out.extend_from_slice(&tile_size.to_le_bytes());
    out.push(0); // labels
    out.resize(out.len() + tiles.div_ceil(8) as usize, 0);
    let crc = crc32fast_hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// CRC-32 (IEEE), bit by bit: the header checksum without a dependency.
fn crc32fast_hash(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn a_header_naming_a_huge_grid_allocates_nothing_for_it() {
    let own = GridSpec::new(40, 30, 0.5, 0.0, 0.0).unwrap();
    // 2²⁸ cells, one absent tile: 61 bytes asking for 805 MB of bands.
    let huge = GridSpec::new(16384, 16384, 0.5, 0.0, 0.0).unwrap();
    let bytes = header(&huge, u16::MAX);
    assert_eq!(bytes.len(), 61);
    let (result, bytes_asked) = asked(|| decode(&bytes, &own));
    // Only the error is shown: a decoded map of this grid would print 805 MB.
    assert!(
        matches!(result, Err(MessageError::OtherGrid { .. })),
        "{:?}",
        result.as_ref().err()
    );
    assert!(bytes_asked < 1024, "decoding asked for {bytes_asked} bytes");

    // On the receiver's own grid it allocates that grid's three bands and little else.
    let bytes = header(&own, 8);
    let (result, bytes_asked) = asked(|| decode(&bytes, &own));
    assert_eq!(result.unwrap().map.known_cells(), 0);
    let bands = 3 * own.cells() as u64;
    assert!(
        (bands..bands + 1024).contains(&bytes_asked),
        "decoding asked for {bytes_asked} bytes"
    );
}
