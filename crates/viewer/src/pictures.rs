//! Map pictures for the screen, in the CLI's colours (src/render.rs): grey unknown, white free,
//! black occupied; the coverage map of Fig. 46 black where the map agrees with the truth, light
//! green where it disagrees, dark grey where it does not know. Rows are flipped so north is up.

use egui::{Color32, ColorImage};
use mdl_core::{MapView, TruthGrid, OCCUPIED};

pub const UNKNOWN: Color32 = Color32::from_rgb(150, 150, 150);
pub const FREE: Color32 = Color32::from_rgb(255, 255, 255);
pub const OCCUPIED_COLOUR: Color32 = Color32::from_rgb(0, 0, 0);
/// Coverage map: the map agrees with the truth.
pub const AGREE: Color32 = Color32::from_rgb(0, 0, 0);
/// Coverage map: the map disagrees with the truth.
pub const DISAGREE: Color32 = Color32::from_rgb(144, 238, 144);
/// Coverage map: the map does not know the cell.
pub const COVERAGE_UNKNOWN: Color32 = Color32::from_rgb(64, 64, 64);
/// Cells the selected statement painted.
pub const HIGHLIGHT: Color32 = Color32::from_rgba_premultiplied(200, 40, 200, 200);
/// Terrain patches over the environment.
pub const TERRAIN: Color32 = Color32::from_rgba_premultiplied(120, 80, 10, 70);

/// One pixel per cell, row 0 of the picture at the top of the grid.
fn from_cells(width: usize, height: usize, colour: impl Fn(usize) -> Color32) -> ColorImage {
    let mut pixels = Vec::with_capacity(width * height);
    for row in (0..height).rev() {
        pixels.extend((row * width..(row + 1) * width).map(&colour));
    }
    ColorImage::new([width, height], pixels)
}

/// A map the usual way; fused beliefs show as grey levels.
pub fn map_image(map: MapView<'_>) -> ColorImage {
    from_cells(map.spec.width as usize, map.spec.height as usize, |i| {
        if map.known[i] == 0 {
            UNKNOWN
        } else {
            let v = 255 - map.occupancy[i];
            Color32::from_gray(v)
        }
    })
}

/// The truth: black occupied, white free.
pub fn truth_image(truth: &TruthGrid) -> ColorImage {
    from_cells(truth.spec.width as usize, truth.spec.height as usize, |i| {
        if truth.occupied[i] == OCCUPIED {
            OCCUPIED_COLOUR
        } else {
            FREE
        }
    })
}

/// The coverage map of Fig. 46.
pub fn coverage_image(map: MapView<'_>, truth: &TruthGrid) -> ColorImage {
    from_cells(
        map.spec.width as usize,
        map.spec.height as usize,
        |i| match truth.agreement(map, i) {
            Some(true) => AGREE,
            Some(false) => DISAGREE,
            None => COVERAGE_UNKNOWN,
        },
    )
}

/// The cells a statement painted (known in `footprint`), highlighted, the rest transparent.
pub fn footprint_image(footprint: MapView<'_>) -> ColorImage {
    from_cells(
        footprint.spec.width as usize,
        footprint.spec.height as usize,
        |i| {
            if footprint.known[i] != 0 {
                HIGHLIGHT
            } else {
                Color32::TRANSPARENT
            }
        },
    )
}
