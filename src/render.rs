//! Map pictures: the colours people expect (white free, black occupied, grey unknown), rows flipped
//! so north is up, written as PNG through the `png` crate.

use std::path::Path;

use anyhow::{Context, Result};
use mdl_core::{MapView, TruthGrid, OCCUPIED};

pub use mdl_core::palette::Rgb;
use mdl_core::palette::{self, FREE, UNKNOWN};

/// An RGB picture, row 0 at the top.
pub struct Picture {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<Rgb>,
}

impl Picture {
    /// One pixel per cell; `colour(cell index)` picks each pixel.
    pub fn from_cells(width: usize, height: usize, colour: impl Fn(usize) -> Rgb) -> Self {
        let mut pixels = Vec::with_capacity(width * height);
        for row in (0..height).rev() {
            pixels.extend((0..width).map(|x| colour(row * width + x)));
        }
        Picture {
            width,
            height,
            pixels,
        }
    }

    /// Pictures side by side with a `gap`-pixel white border.
    pub fn side_by_side(parts: &[Picture], gap: usize) -> Self {
        let height = parts.iter().map(|p| p.height).max().unwrap_or(0) + 2 * gap;
        let width = parts.iter().map(|p| p.width + gap).sum::<usize>() + gap;
        let mut pixels = vec![[255; 3]; width * height];
        let mut x0 = gap;
        for p in parts {
            for y in 0..p.height {
                let dst = (y + gap) * width + x0;
                pixels[dst..dst + p.width]
                    .copy_from_slice(&p.pixels[y * p.width..(y + 1) * p.width]);
            }
            x0 += p.width + gap;
        }
        Picture {
            width,
            height,
            pixels,
        }
    }

    /// Each pixel becomes a `k × k` block, so small grids stay legible.
    pub fn scaled(&self, k: usize) -> Self {
        let k = k.max(1);
        let width = self.width * k;
        let mut pixels = Vec::with_capacity(width * self.height * k);
        for y in 0..self.height {
            let row: Vec<Rgb> = self.pixels[y * self.width..(y + 1) * self.width]
                .iter()
                .flat_map(|&p| std::iter::repeat_n(p, k))
                .collect();
            for _ in 0..k {
                pixels.extend_from_slice(&row);
            }
        }
        Picture {
            width,
            height: self.height * k,
            pixels,
        }
    }

    /// Encodes in memory and writes the file in one call: the encoder's own writer drops its
    /// last write errors (the PNG trailer is written on drop, through a buffer flushed on drop),
    /// so a full disk would leave a truncated picture behind a success.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let mut encoded = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut encoded, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .with_context(|| format!("cannot encode {}", path.display()))?;
            let bytes: Vec<u8> = self.pixels.iter().flatten().copied().collect();
            w.write_image_data(&bytes)
                .with_context(|| format!("cannot encode {}", path.display()))?;
            w.finish()
                .with_context(|| format!("cannot encode {}", path.display()))?;
        }
        std::fs::write(path, encoded).with_context(|| format!("cannot write {}", path.display()))
    }
}

/// Truth obstacles under an overlay.
pub const TRUTH: Rgb = [170, 200, 235];
/// Mapped obstacles over the truth.
pub const MAPPED: Rgb = [200, 30, 30];
/// Mapped obstacles that are truly occupied.
pub const MAPPED_ON_TRUTH: Rgb = [40, 40, 140];

/// A map the usual way: grey unknown, white free, black occupied (grey levels for fused beliefs).
pub fn map_picture(map: MapView<'_>) -> Picture {
    Picture::from_cells(map.spec.width as usize, map.spec.height as usize, |i| {
        palette::map_cell(map, i)
    })
}

/// A map's obstacles over the truth: light blue truth, red mapped obstacles, dark blue where they
/// agree; known free cells white, unknown grey.
pub fn overlay_picture(map: MapView<'_>, truth: &TruthGrid) -> Picture {
    Picture::from_cells(map.spec.width as usize, map.spec.height as usize, |i| {
        let mapped = map.known[i] == 1 && map.occupancy[i] >= mdl_core::grid::OCCUPIED_THRESHOLD;
        let true_occ = truth.occupied[i] == OCCUPIED;
        match (mapped, true_occ) {
            (true, true) => MAPPED_ON_TRUTH,
            (true, false) => MAPPED,
            (false, true) => TRUTH,
            (false, false) if map.known[i] == 1 => FREE,
            _ => UNKNOWN,
        }
    })
}

/// The coverage map of the dissertation's Fig. 46: agreement with the truth dark (black),
/// disagreement bright (light green), unknown cells dark grey.
pub fn coverage_picture(map: MapView<'_>, truth: &TruthGrid) -> Picture {
    Picture::from_cells(map.spec.width as usize, map.spec.height as usize, |i| {
        palette::coverage_cell(map, truth, i)
    })
}

/// The truth: black occupied, white free.
pub fn truth_picture(truth: &TruthGrid) -> Picture {
    Picture::from_cells(truth.spec.width as usize, truth.spec.height as usize, |i| {
        palette::truth_cell(truth, i)
    })
}
