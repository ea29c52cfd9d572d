//! Map pictures for the screen, in the CLI's colours ([`mdl_core::palette`], through
//! [`crate::colours`]): grey unknown, white free, black occupied; the coverage map of Fig. 46 black where the map agrees with the truth,
//! light green where it disagrees, dark grey where it does not know. Rows are flipped so north is
//! up.

use egui::{Color32, ColorImage};
use mdl_core::palette;
use mdl_core::{MapView, TruthGrid};

use crate::colours::from_palette as colour;
pub use crate::colours::{
    AGREE, COVERAGE_UNKNOWN, DISAGREE, FREE, HIGHLIGHT, OCCUPIED_COLOUR, TERRAIN, UNKNOWN,
};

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
        colour(palette::map_cell(map, i))
    })
}

/// The truth: black occupied, white free.
pub fn truth_image(truth: &TruthGrid) -> ColorImage {
    from_cells(truth.spec.width as usize, truth.spec.height as usize, |i| {
        colour(palette::truth_cell(truth, i))
    })
}

/// The coverage map of Fig. 46.
pub fn coverage_image(map: MapView<'_>, truth: &TruthGrid) -> ColorImage {
    from_cells(map.spec.width as usize, map.spec.height as usize, |i| {
        colour(palette::coverage_cell(map, truth, i))
    })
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
