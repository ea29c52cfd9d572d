//! How a grid is cut into tiles: their count, rectangles, rows and record lengths. Encoder,
//! decoder and the patching of dropped tiles all compute offsets from it alone (no length field is
//! sent), so it is one part of its own that they share.

use super::error::MessageError;
use crate::grid::GridSpec;

/// How a grid is cut into tiles. Built only from a validated spec and a nonzero tile size, so that
/// every count and offset below is in range: tiles ≤ cells ≤ `MAX_CELLS`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tiling {
    width: u32,
    height: u32,
    size: u32,
    across: u32,
    pub(super) count: u32,
}

impl Tiling {
    pub(super) fn new(spec: &GridSpec, tile_size: u16) -> Result<Self, MessageError> {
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
    pub(super) fn rect(&self, t: u32) -> (u32, u32, u32, u32) {
        let x0 = (t % self.across) * self.size;
        let y0 = (t / self.across) * self.size;
        (
            x0,
            y0,
            self.size.min(self.width - x0),
            self.size.min(self.height - y0),
        )
    }

    pub(super) fn cells(&self, t: u32) -> usize {
        let (_, _, w, h) = self.rect(t);
        w as usize * h as usize
    }

    /// Index, three bands, checksum.
    pub(super) fn record_len(&self, t: u32) -> usize {
        4 + 3 * self.cells(t) + 4
    }

    pub(super) fn bitmap_len(&self) -> usize {
        self.count.div_ceil(8) as usize
    }

    /// The grid index ranges of the tile's rows, bottom row first.
    pub(super) fn rows(&self, t: u32) -> impl Iterator<Item = std::ops::Range<usize>> {
        let (x0, y0, w, h) = self.rect(t);
        let width = self.width as usize;
        (y0..y0 + h).map(move |y| {
            let start = y as usize * width + x0 as usize;
            start..start + w as usize
        })
    }
}
