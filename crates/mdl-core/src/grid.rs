//! Grids: the geometry shared by every map ([`GridSpec`]), the three-band local map of §3.2.4
//! ([`LocalMap`]), the fused global map ([`GlobalMap`]) and a ground-truth occupancy grid
//! ([`TruthGrid`]).
//!
//! Conventions: cells are stored row-major, row 0 at the bottom (`y = origin_y`), so world and grid
//! axes agree; images flip rows when they are written. Band b1 is 0 free … 255 occupied; band b2 is 0
//! unknown or 1 known, and a cell that is unknown always holds 0 in b1, so sums over b1 need no mask.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// b1 value of a cell believed free.
pub const FREE: u8 = 0;
/// b1 value of a cell believed occupied.
pub const OCCUPIED: u8 = 255;
/// b1 at or above this is read as occupied by the metrics.
pub const OCCUPIED_THRESHOLD: u8 = 128;
/// Largest number of cells a grid may have (2^28, a 16384² map): beyond that a typo is likelier
/// than intent, and per-cell sums stay far from overflow.
pub const MAX_CELLS: u64 = 1 << 28;

/// Why a grid, or a map on one, was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridError {
    /// The grid has no cells.
    #[error("map size {width} x {height} is empty: width and height must both be at least 1")]
    ZeroSize {
        /// Width asked for, cells.
        width: u32,
        /// Height asked for, cells.
        height: u32,
    },
    /// The grid has more than [`MAX_CELLS`] cells.
    #[error("map size {width} x {height} has more than {MAX_CELLS} cells")]
    TooLarge {
        /// Width asked for, cells.
        width: u32,
        /// Height asked for, cells.
        height: u32,
    },
    /// The resolution (world units per cell side, given here) is not finite and > 0.
    #[error("map resolution {0} is not a finite number > 0 (world units per cell)")]
    BadResolution(f64),
    /// The origin (x, y given here) is not finite.
    #[error("map origin ({0}, {1}) is not finite")]
    BadOrigin(f64, f64),
    /// Two grids that must be one are not, or a band does not fit its grid or holds a value it may
    /// not hold; the text says which.
    #[error("maps do not share one grid: {0}")]
    Mismatch(String),
}

/// Size, resolution (world units per cell side) and origin (world coordinates of the lower-left
/// corner of cell (0, 0)) of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Cells along x, at least 1.
    pub width: u32,
    /// Cells along y, at least 1.
    pub height: u32,
    /// Side of one cell, world units, finite and > 0.
    pub resolution: f64,
    /// World x of the left edge of column 0.
    pub origin_x: f64,
    /// World y of the bottom edge of row 0.
    pub origin_y: f64,
}

impl GridSpec {
    /// A grid of `width × height` cells of side `resolution` (world units) whose lower-left
    /// corner is at (`origin_x`, `origin_y`), checked with [`GridSpec::validate`].
    pub fn new(
        width: u32,
        height: u32,
        resolution: f64,
        origin_x: f64,
        origin_y: f64,
    ) -> Result<Self, GridError> {
        let spec = GridSpec {
            width,
            height,
            resolution,
            origin_x,
            origin_y,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// A grid of `cells × cells` covering the square `[0, side]²`.
    pub fn square(side: f64, cells: u32) -> Result<Self, GridError> {
        Self::new(cells, cells, side / cells as f64, 0.0, 0.0)
    }

    /// Checks the grid has at least one and at most [`MAX_CELLS`] cells, a finite resolution > 0
    /// and a finite origin.
    pub fn validate(&self) -> Result<(), GridError> {
        let (width, height) = (self.width, self.height);
        if width == 0 || height == 0 {
            return Err(GridError::ZeroSize { width, height });
        }
        if width as u64 * height as u64 > MAX_CELLS {
            return Err(GridError::TooLarge { width, height });
        }
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return Err(GridError::BadResolution(self.resolution));
        }
        if !(self.origin_x.is_finite() && self.origin_y.is_finite()) {
            return Err(GridError::BadOrigin(self.origin_x, self.origin_y));
        }
        Ok(())
    }

    /// Number of cells, `width · height`.
    pub fn cells(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Row-major index of cell (ix, iy).
    #[inline]
    pub fn index(&self, ix: u32, iy: u32) -> usize {
        iy as usize * self.width as usize + ix as usize
    }

    /// The cell containing world point (x, y), if it lies on the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(u32, u32)> {
        let fx = ((x - self.origin_x) / self.resolution).floor();
        let fy = ((y - self.origin_y) / self.resolution).floor();
        if fx >= 0.0 && fy >= 0.0 && fx < self.width as f64 && fy < self.height as f64 {
            Some((fx as u32, fy as u32))
        } else {
            None
        }
    }

    /// World coordinates of the centre of cell (ix, iy).
    pub fn cell_center(&self, ix: u32, iy: u32) -> (f64, f64) {
        (
            self.origin_x + (ix as f64 + 0.5) * self.resolution,
            self.origin_y + (iy as f64 + 0.5) * self.resolution,
        )
    }

    /// World extent `(x_max, y_max)` of the upper-right corner.
    pub fn far_corner(&self) -> (f64, f64) {
        (
            self.origin_x + self.width as f64 * self.resolution,
            self.origin_y + self.height as f64 * self.resolution,
        )
    }

    /// Errors unless `other` describes the same grid.
    pub fn ensure_same(&self, other: &GridSpec) -> Result<(), GridError> {
        if self == other {
            Ok(())
        } else {
            Err(GridError::Mismatch(format!("{self:?} vs {other:?}")))
        }
    }
}

/// A symbolic tag of the hybrid map (§3.2.2), referenced from band b3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "tag", rename_all = "snake_case")]
pub enum Tag {
    /// A danger to robots.
    Hazard,
    /// Terrain of a known traction.
    Terrain {
        /// The terrain's traction, a plain number (this crate gives it no scale of its own).
        traction: f64,
    },
    /// Where a dynamic (moving) object was seen.
    DynamicObject,
    /// Where a waypoint stands.
    Waypoint {
        /// The waypoint's id, as its answers name it.
        id: u32,
    },
    /// Free text.
    Note {
        /// The note, UTF-8; a map message carries at most 65535 bytes of it.
        text: String,
    },
}

/// The table band b3 indexes into. Index 0 is reserved for "no label", so `LabelId(i)` with `i ≥ 1`
/// is `tags[i - 1]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LabelTable {
    /// The tags, `tags[i - 1]` for label `i`; at most 255 ([`LabelTable::add`] stops there, and a
    /// map message carries no more).
    pub tags: Vec<Tag>,
}

impl LabelTable {
    /// Adds a tag and returns its label, or `None` once all 255 labels are used.
    pub fn add(&mut self, tag: Tag) -> Option<crate::LabelId> {
        if self.tags.len() >= 255 {
            return None;
        }
        self.tags.push(tag);
        Some(crate::LabelId(self.tags.len() as u8))
    }

    /// The tag `label` stands for; `None` for label 0 ("no label") or a label not in the table.
    pub fn get(&self, label: crate::LabelId) -> Option<&Tag> {
        (label.0 as usize)
            .checked_sub(1)
            .and_then(|i| self.tags.get(i))
    }
}

/// A borrowed occupancy/known pair, what the metrics read. Both slices are `spec.cells()` long.
#[derive(Debug, Clone, Copy)]
pub struct MapView<'a> {
    /// The grid the bands are on.
    pub spec: &'a GridSpec,
    /// Band b1: 0 free … 255 occupied, 0 on unknown cells.
    pub occupancy: &'a [u8],
    /// Band b2: 1 known, 0 unknown.
    pub known: &'a [u8],
}

impl MapView<'_> {
    /// Known cells mapped as free (b1 below [`OCCUPIED_THRESHOLD`]).
    pub fn known_free_cells(&self) -> usize {
        self.known
            .iter()
            .zip(self.occupancy)
            .filter(|&(&k, &b1)| k != 0 && b1 < OCCUPIED_THRESHOLD)
            .count()
    }
}

/// A robot's own map: b1 occupancy, b2 known, b3 label (§3.2.4). It is only ever painted from the
/// robot's own statement log, never from received or global data (Fig. 24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalMap {
    spec: GridSpec,
    occupancy: Vec<u8>,
    known: Vec<u8>,
    labels: Vec<u8>,
    /// The tags band b3 refers to.
    pub label_table: LabelTable,
}

impl LocalMap {
    /// An all-unknown map on `spec`.
    pub fn new(spec: GridSpec) -> Result<Self, GridError> {
        spec.validate()?;
        let n = spec.cells();
        Ok(LocalMap {
            spec,
            occupancy: vec![FREE; n],
            known: vec![0; n],
            labels: vec![0; n],
            label_table: LabelTable::default(),
        })
    }

    /// Builds a map from its three bands, checking lengths and band values.
    pub fn from_bands(
        spec: GridSpec,
        occupancy: Vec<u8>,
        known: Vec<u8>,
        labels: Vec<u8>,
    ) -> Result<Self, GridError> {
        spec.validate()?;
        let n = spec.cells();
        for (name, len) in [
            ("occupancy", occupancy.len()),
            ("known", known.len()),
            ("labels", labels.len()),
        ] {
            if len != n {
                return Err(GridError::Mismatch(format!(
                    "band {name} has {len} cells, the grid has {n}"
                )));
            }
        }
        if let Some(i) = known.iter().position(|&k| k > 1) {
            return Err(GridError::Mismatch(format!(
                "band known holds {} at cell {i}; only 0 and 1 are allowed",
                known[i]
            )));
        }
        if let Some(i) = (0..n).find(|&i| known[i] == 0 && occupancy[i] != FREE) {
            return Err(GridError::Mismatch(format!(
                "cell {i} is unknown but holds occupancy {}; unknown cells hold 0",
                occupancy[i]
            )));
        }
        Ok(LocalMap {
            spec,
            occupancy,
            known,
            labels,
            label_table: LabelTable::default(),
        })
    }

    /// The grid the map is on.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }
    /// Band b1, one value a cell in storage order: 0 free … 255 occupied, 0 on unknown cells.
    pub fn occupancy(&self) -> &[u8] {
        &self.occupancy
    }
    /// Band b2, one value a cell: 1 known, 0 unknown.
    pub fn known(&self) -> &[u8] {
        &self.known
    }
    /// Band b3, one value a cell: a label into [`LocalMap::label_table`], 0 for none.
    pub fn labels(&self) -> &[u8] {
        &self.labels
    }

    /// The occupancy and known bands, as the metrics read them.
    pub fn view(&self) -> MapView<'_> {
        MapView {
            spec: &self.spec,
            occupancy: &self.occupancy,
            known: &self.known,
        }
    }

    /// Forgets everything: all cells unknown, unlabelled. Keeps the allocation.
    pub fn clear(&mut self) {
        self.occupancy.fill(FREE);
        self.known.fill(0);
        self.labels.fill(0);
    }

    /// Number of known cells.
    pub fn known_cells(&self) -> usize {
        self.known.iter().map(|&k| k as usize).sum()
    }

    /// Mutable access to the three bands for the painter and the message decoder, which keep the
    /// band invariants themselves.
    pub(crate) fn bands_mut(&mut self) -> (&GridSpec, &mut [u8], &mut [u8], &mut [u8]) {
        (
            &self.spec,
            &mut self.occupancy,
            &mut self.known,
            &mut self.labels,
        )
    }
}

/// The fused map of Eq. 16: b1 is the known-weighted mean of the agents' b1, b2 is 1 where at least
/// one contributing agent knew the cell. Unknown cells hold 0 in b1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalMap {
    /// The grid the map is on.
    pub spec: GridSpec,
    /// Band b1, `spec.cells()` values: the fused occupancy, 0 free … 255 occupied, 0 where unknown.
    pub occupancy: Vec<u8>,
    /// Band b2, `spec.cells()` values: 1 where any contributing agent knew the cell, else 0.
    pub known: Vec<u8>,
}

impl GlobalMap {
    /// An all-unknown map on `spec`.
    pub fn new(spec: GridSpec) -> Result<Self, GridError> {
        spec.validate()?;
        let n = spec.cells();
        Ok(GlobalMap {
            spec,
            occupancy: vec![FREE; n],
            known: vec![0; n],
        })
    }

    /// The occupancy and known bands, as the metrics read them.
    pub fn view(&self) -> MapView<'_> {
        MapView {
            spec: &self.spec,
            occupancy: &self.occupancy,
            known: &self.known,
        }
    }

    /// Number of known cells.
    pub fn known_cells(&self) -> usize {
        self.known.iter().map(|&k| k as usize).sum()
    }
}

/// Ground truth: 255 where the world is occupied, 0 where it is free.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthGrid {
    /// The grid the truth is rasterised on.
    pub spec: GridSpec,
    /// One value a cell in storage order: [`OCCUPIED`] or [`FREE`].
    pub occupied: Vec<u8>,
}

/// Whether a known cell of value `b1` agrees with the truth's value `truth` there: mapped as
/// occupied (b1 ≥ [`OCCUPIED_THRESHOLD`]) exactly where the truth is occupied.
pub fn cell_agrees(b1: u8, truth: u8) -> bool {
    (b1 >= OCCUPIED_THRESHOLD) == (truth == OCCUPIED)
}

/// The coverage map's cell values, in ROS map_server's trinary convention (white, black, grey) as
/// `mdlsim export --map coverage` writes them and the Python module returns them: agreement ...
pub const COVERAGE_AGREE: u8 = 254;
/// ... disagreement ...
pub const COVERAGE_DISAGREE: u8 = 0;
/// ... and a cell the map does not know.
pub const COVERAGE_UNKNOWN: u8 = 205;

impl TruthGrid {
    /// Whether `map` agrees with the truth at cell `i` (the coverage map of Fig. 46): `None` where
    /// the map does not know the cell, else [`cell_agrees`].
    pub fn agreement(&self, map: MapView<'_>, i: usize) -> Option<bool> {
        (map.known[i] != 0).then(|| cell_agrees(map.occupancy[i], self.occupied[i]))
    }

    /// The coverage map of `map` (Fig. 46), one value a cell in storage order:
    /// [`COVERAGE_AGREE`], [`COVERAGE_DISAGREE`] or [`COVERAGE_UNKNOWN`].
    pub fn coverage_cells(&self, map: MapView<'_>) -> Vec<u8> {
        (0..map.spec.cells())
            .map(|i| match self.agreement(map, i) {
                Some(true) => COVERAGE_AGREE,
                Some(false) => COVERAGE_DISAGREE,
                None => COVERAGE_UNKNOWN,
            })
            .collect()
    }

    /// Rasterises `is_occupied(x, y)` at every cell centre.
    pub fn from_fn(
        spec: GridSpec,
        mut is_occupied: impl FnMut(f64, f64) -> bool,
    ) -> Result<Self, GridError> {
        spec.validate()?;
        let mut occupied = vec![FREE; spec.cells()];
        for iy in 0..spec.height {
            for ix in 0..spec.width {
                let (x, y) = spec.cell_center(ix, iy);
                if is_occupied(x, y) {
                    occupied[spec.index(ix, iy)] = OCCUPIED;
                }
            }
        }
        Ok(TruthGrid { spec, occupied })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_is_unknown_where_the_map_does_not_know_and_compares_occupancy_elsewhere() {
        let spec = GridSpec::square(4.0, 2).unwrap();
        let truth = TruthGrid {
            spec,
            occupied: vec![OCCUPIED, FREE, OCCUPIED, FREE],
        };
        // Cell 0: unknown. 1: known free over free. 2: known, just below the threshold, over an
        // obstacle. 3: known at the threshold over free space.
        let occupancy = [255, 0, OCCUPIED_THRESHOLD - 1, OCCUPIED_THRESHOLD];
        let known = [0, 1, 1, 1];
        let map = MapView {
            spec: &spec,
            occupancy: &occupancy,
            known: &known,
        };
        let got: Vec<_> = (0..4).map(|i| truth.agreement(map, i)).collect();
        assert_eq!(got, [None, Some(true), Some(false), Some(false)]);
        // The same cells as map_server values: grey, white, black, black.
        assert_eq!(truth.coverage_cells(map), [205, 254, 0, 0]);
        assert!(cell_agrees(OCCUPIED_THRESHOLD, OCCUPIED));
        assert!(!cell_agrees(FREE, OCCUPIED));
        // Known and below the threshold: cells 1 and 2; cell 0 is unknown however free its b1.
        let free_unknown = [FREE, 0, OCCUPIED_THRESHOLD - 1, OCCUPIED_THRESHOLD];
        let view = MapView {
            occupancy: &free_unknown,
            ..map
        };
        assert_eq!(view.known_free_cells(), 2);
    }
}
