//! The colours of a map picture, one home for the CLI's PNGs and the viewer's screen: grey unknown,
//! white free, black occupied (fused beliefs as grey levels), and the coverage map of the
//! dissertation's Fig. 46 (black where the map agrees with the truth, light green where it
//! disagrees, dark grey where it does not know). The viewer's check that a recording shows pixel
//! for pixel what the run showed relies on both drawing with these.

use crate::grid::{MapView, TruthGrid, OCCUPIED};

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// A cell the map does not know.
pub const UNKNOWN: Rgb = [150, 150, 150];
/// A known free cell (and free truth).
pub const FREE: Rgb = [255, 255, 255];
/// A known occupied cell (and occupied truth).
pub const OCCUPIED_COLOUR: Rgb = [0, 0, 0];
/// Coverage map: the map agrees with the truth.
pub const AGREE: Rgb = [0, 0, 0];
/// Coverage map: the map disagrees with the truth.
pub const DISAGREE: Rgb = [144, 238, 144];
/// Coverage map: the map does not know the cell.
pub const COVERAGE_UNKNOWN: Rgb = [64, 64, 64];

/// Cell `i` of a map: unknown grey, else its belief as a grey level (255 − occupancy).
pub fn map_cell(map: MapView<'_>, i: usize) -> Rgb {
    if map.known[i] == 0 {
        UNKNOWN
    } else {
        let v = 255 - map.occupancy[i];
        [v, v, v]
    }
}

/// Cell `i` of the truth: black occupied, white free.
pub fn truth_cell(truth: &TruthGrid, i: usize) -> Rgb {
    if truth.occupied[i] == OCCUPIED {
        OCCUPIED_COLOUR
    } else {
        FREE
    }
}

/// Cell `i` of the coverage map (Fig. 46).
pub fn coverage_cell(map: MapView<'_>, truth: &TruthGrid, i: usize) -> Rgb {
    match truth.agreement(map, i) {
        Some(true) => AGREE,
        Some(false) => DISAGREE,
        None => COVERAGE_UNKNOWN,
    }
}
