//! Map quality against ground truth: the dissertation's coverage statistic Cov (Eq. 36) and the
//! figures derived from it (absolute and percentage gain, normalised gain Eq. 43, NGOTLF Eq. 44),
//! plus three metrics a reader can interpret directly: accuracy over known cells, occupied-cell
//! IoU, and the mean distance from mapped obstacle cells to the nearest true obstacle. One metric
//! scores the log rather than a map: [`position_error`], how far each statement's recorded (or
//! corrected) location is from where the robot really was — the error the TDTs exist to remove.
//!
//! Every map metric reads a [`MapView`] (local or global map) and a [`TruthGrid`] on the same grid.
//! A cell counts as known when b2 ≠ 0 and as mapped occupied when it is known and
//! b1 ≥ [`OCCUPIED_THRESHOLD`]; a truth cell is occupied when it holds ≥ [`OCCUPIED_THRESHOLD`]
//! (truth grids hold 0 or 255).
//!
//! **The coverage convention.** The simulator chapter (§5, Eq. 36) stores maps the other way round
//! from this crate: in the paper's maps 255 is free and 0 occupied, and since its maps start all 0,
//! a cell never sensed is 0 too — it reads as occupied. The environment uses 255 occupied, 0 free,
//! as our [`TruthGrid`] does. Translating our map to the paper's,
//!
//! ```text
//! paper_map(cell) = 255 − b1   if known,     0   if unknown
//! Cov = Σ |255 − E − paper_map| / 255 · R,   R = 2
//! ```
//!
//! so a perfect map scores 0, its exact inverse R·W·H, and an unknown cell costs R when the truth
//! is free and nothing when it is occupied. Lower is better.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::grid::{MapView, TruthGrid, OCCUPIED_THRESHOLD};
use crate::log::MdlLog;
use crate::math;
use crate::paint::PaintMode;

/// The dissertation's scaling factor R in Eq. 36.
pub const COVERAGE_SCALE: f64 = 2.0;

/// Why a metric could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MetricError {
    /// The map and the truth are on different grids (both given, as text).
    #[error("map and ground truth are on different grids: {0}")]
    SpecMismatch(String),
    /// A band of the map, or the truth, does not have one value per cell.
    #[error("{what} has {len} cells, its grid has {cells}")]
    BandLength {
        /// Which: `map occupancy band`, `map known band` or `ground truth`.
        what: &'static str,
        /// Its length.
        len: usize,
        /// Cells of the grid.
        cells: usize,
    },
    /// An input number is NaN or infinite.
    #[error("{what} is {value}; it must be finite")]
    NotFinite {
        /// Which input, as `the corrected coverage`.
        what: &'static str,
        /// The value refused.
        value: f64,
    },
    /// The percentage gain divides by the uncorrected coverage, which is 0.
    #[error("the percentage gain is undefined when the uncorrected coverage is 0")]
    ZeroCoverage,
    /// The normalised gain was asked for over no runs.
    #[error("the normalised gain needs at least one run's gain")]
    NoGains,
    /// The normalised gain was asked for over a map of 0 pixels.
    #[error("the normalised gain needs a pixel count > 0")]
    ZeroPixels,
    /// The traction loss factor (given here) of NGOTLF is not finite and > 0.
    #[error("the traction loss factor is {0}; it must be a finite number > 0")]
    BadTractionLossFactor(f64),
    /// NGOTLF was asked for over a map with no cells.
    #[error("map size {width} x {height} is empty")]
    ZeroSize {
        /// Width given, cells.
        width: u32,
        /// Height given, cells.
        height: u32,
    },
    /// [`position_error`] was given a number of true locations other than one per statement.
    #[error("the log has {statements} statements but {truths} true locations were given")]
    TruthLength {
        /// Statements in the log.
        statements: usize,
        /// True locations given.
        truths: usize,
    },
}

/// Checks that `map` and `truth` share a grid and that every band has one value per cell.
fn check(map: &MapView<'_>, truth: &TruthGrid) -> Result<usize, MetricError> {
    if map.spec != &truth.spec {
        return Err(MetricError::SpecMismatch(format!(
            "{:?} vs {:?}",
            map.spec, truth.spec
        )));
    }
    let cells = truth.spec.cells();
    for (what, len) in [
        ("map occupancy band", map.occupancy.len()),
        ("map known band", map.known.len()),
        ("ground truth", truth.occupied.len()),
    ] {
        if len != cells {
            return Err(MetricError::BandLength { what, len, cells });
        }
    }
    Ok(cells)
}

fn finite(what: &'static str, value: f64) -> Result<f64, MetricError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MetricError::NotFinite { what, value })
    }
}

#[inline]
fn truth_occupied(v: u8) -> bool {
    v >= OCCUPIED_THRESHOLD
}

/// Iterates (known, mapped occupied, truly occupied) per cell.
fn cell_states<'a>(
    map: &MapView<'a>,
    truth: &'a TruthGrid,
) -> impl Iterator<Item = (bool, bool, bool)> + 'a {
    map.occupancy
        .iter()
        .zip(map.known)
        .zip(&truth.occupied)
        .map(|((&b1, &b2), &t)| {
            let known = b2 != 0;
            (known, known && b1 >= OCCUPIED_THRESHOLD, truth_occupied(t))
        })
}

/// The dissertation's coverage Cov (Eq. 36, R = 2) in its own map convention (see the module doc):
/// 0 for a perfect map, 2·W·H for its inverse. Lower is better.
pub fn paper_coverage(map: MapView<'_>, truth: &TruthGrid) -> Result<f64, MetricError> {
    check(&map, truth)?;
    // Σ |255 − E − M| is an exact integer; scaling once at the end keeps the sum exact.
    let sum: u64 = map
        .occupancy
        .iter()
        .zip(map.known)
        .zip(&truth.occupied)
        .map(|((&b1, &b2), &e)| {
            let m = if b2 != 0 { 255 - b1 as i32 } else { 0 };
            (255 - e as i32 - m).unsigned_abs() as u64
        })
        .sum();
    Ok(sum as f64 / 255.0 * COVERAGE_SCALE)
}

/// Absolute coverage gain of a correction: `cov_raw − cov_corrected`. Coverage is lower-is-better,
/// so a positive gain means the correction helped.
pub fn coverage_gain_abs(cov_raw: f64, cov_corrected: f64) -> f64 {
    cov_raw - cov_corrected
}

/// Percentage coverage gain: `100 · (cov_raw − cov_corrected) / cov_raw`.
pub fn coverage_gain_pct(cov_raw: f64, cov_corrected: f64) -> Result<f64, MetricError> {
    finite("the uncorrected coverage", cov_raw)?;
    finite("the corrected coverage", cov_corrected)?;
    if cov_raw == 0.0 {
        return Err(MetricError::ZeroCoverage);
    }
    Ok(100.0 * coverage_gain_abs(cov_raw, cov_corrected) / cov_raw)
}

/// Normalised gain (Eq. 43): the mean coverage gain over a set of runs divided by the number of
/// pixels `pixels` of the map.
pub fn normalised_gain(gains: &[f64], pixels: usize) -> Result<f64, MetricError> {
    if gains.is_empty() {
        return Err(MetricError::NoGains);
    }
    if pixels == 0 {
        return Err(MetricError::ZeroPixels);
    }
    for &g in gains {
        finite("a coverage gain", g)?;
    }
    let mean = gains.iter().sum::<f64>() / gains.len() as f64;
    Ok(mean / pixels as f64)
}

/// Normalised Gain Over Traction Loss Factor (Eq. 44):
/// `coverage_improvement / (TLF · width · height)`.
pub fn ngotlf(
    coverage_improvement: f64,
    traction_loss_factor: f64,
    width: u32,
    height: u32,
) -> Result<f64, MetricError> {
    finite("the coverage improvement", coverage_improvement)?;
    if !(traction_loss_factor.is_finite() && traction_loss_factor > 0.0) {
        return Err(MetricError::BadTractionLossFactor(traction_loss_factor));
    }
    if width == 0 || height == 0 {
        return Err(MetricError::ZeroSize { width, height });
    }
    Ok(coverage_improvement / (traction_loss_factor * width as f64 * height as f64))
}

/// Fraction of known cells whose occupancy (b1 ≥ threshold) agrees with the truth; `None` when no
/// cell is known.
pub fn known_accuracy(map: MapView<'_>, truth: &TruthGrid) -> Result<Option<f64>, MetricError> {
    check(&map, truth)?;
    let (mut known, mut right) = (0usize, 0usize);
    for (k, occ, t) in cell_states(&map, truth) {
        known += k as usize;
        right += (k && occ == t) as usize;
    }
    Ok((known > 0).then(|| right as f64 / known as f64))
}

/// Intersection over union of the mapped occupied cells and the truly occupied cells; `None` when
/// both sets are empty.
pub fn occupied_iou(map: MapView<'_>, truth: &TruthGrid) -> Result<Option<f64>, MetricError> {
    check(&map, truth)?;
    let (mut inter, mut union) = (0usize, 0usize);
    for (_, occ, t) in cell_states(&map, truth) {
        inter += (occ && t) as usize;
        union += (occ || t) as usize;
    }
    Ok((union > 0).then(|| inter as f64 / union as f64))
}

/// Mean Euclidean distance, in world units, from each mapped occupied cell to the nearest truly
/// occupied cell (0 for a cell that is itself truly occupied), measured between cell centres.
/// `None` when the map has no occupied cell or the truth has none. O(cells): one exact Euclidean
/// distance transform of the truth.
pub fn mean_obstacle_distance(
    map: MapView<'_>,
    truth: &TruthGrid,
) -> Result<Option<f64>, MetricError> {
    mean_obstacle_distance_to(map, &TruthDistances::new(truth))
}

/// The truth's distance transform, computed the first time a map needs it and shared by every map
/// scored against the same truth: a mission scores three maps a robot, and a transform costs
/// O(cells) each time, the bulk of scoring a large world.
#[derive(Debug)]
pub struct TruthDistances<'a> {
    truth: &'a TruthGrid,
    /// Squared distance, cells², from every cell to the nearest truly occupied cell.
    d2: std::sync::OnceLock<Vec<u64>>,
}

impl<'a> TruthDistances<'a> {
    /// Distances to `truth`'s obstacles, not yet computed: the transform runs on first use.
    pub fn new(truth: &'a TruthGrid) -> Self {
        TruthDistances {
            truth,
            d2: std::sync::OnceLock::new(),
        }
    }

    /// The truth the distances are measured in.
    pub fn truth(&self) -> &'a TruthGrid {
        self.truth
    }

    fn squared(&self) -> &[u64] {
        self.d2.get_or_init(|| {
            let truth = self.truth;
            let sites: Vec<bool> = truth.occupied.iter().map(|&t| truth_occupied(t)).collect();
            crate::distance::squared_edt(
                &sites,
                truth.spec.width as usize,
                truth.spec.height as usize,
            )
        })
    }
}

/// [`mean_obstacle_distance`] with the truth's distance transform shared across maps.
pub fn mean_obstacle_distance_to(
    map: MapView<'_>,
    distances: &TruthDistances<'_>,
) -> Result<Option<f64>, MetricError> {
    let truth = distances.truth;
    check(&map, truth)?;
    let mapped = cell_states(&map, truth).filter(|s| s.1).count();
    if mapped == 0 || !truth.occupied.iter().any(|&t| truth_occupied(t)) {
        return Ok(None);
    }
    let d2 = distances.squared();
    let total: f64 = cell_states(&map, truth)
        .zip(d2)
        .filter(|(s, _)| s.1)
        .map(|(_, &d)| (d as f64).sqrt())
        .sum();
    Ok(Some(total / mapped as f64 * truth.spec.resolution))
}

/// Mean distance, world units, from where the log places each located statement to where the
/// robot truly was when it took it (`truth[i]` for statement `i`): the absolute trajectory error
/// of SLAM evaluation, taken over statements. With [`PaintMode::Corrected`] each location gets the
/// pose correction painting gives it. `None` when no statement has a location.
///
/// Cov counts cells, and a correction that moves a wall by a fraction of a cell changes no cell;
/// this measures the correction itself, so it tells TDTs apart that Cov scores alike. Statements
/// without a location (a system event) are skipped.
pub fn position_error(
    log: &MdlLog,
    truth: &[[f64; 2]],
    mode: PaintMode,
) -> Result<Option<f64>, MetricError> {
    if truth.len() != log.len() {
        return Err(MetricError::TruthLength {
            statements: log.len(),
            truths: truth.len(),
        });
    }
    let (mut total, mut located) = (0.0, 0usize);
    for ((mds, correction), t) in log.corrected(0..log.len()).zip(truth) {
        let Some(at) = mds.position.location else {
            continue;
        };
        let (x, y) = match mode {
            PaintMode::Raw => (at.x, at.y),
            PaintMode::Corrected => (at.x + correction.dx, at.y + correction.dy),
        };
        total += math::hypot(x - t[0], y - t[1]);
        located += 1;
    }
    Ok((located > 0).then(|| total / located as f64))
}

/// All the metrics of one map against the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapMetrics {
    /// Eq. 36 with R = 2, the paper's convention; lower is better.
    pub paper_coverage: f64,
    /// Number of known cells (b2 ≠ 0).
    pub known_cells: usize,
    /// [`known_accuracy`], in [0, 1]; `None` when no cell is known.
    pub known_accuracy: Option<f64>,
    /// [`occupied_iou`], in [0, 1]; `None` when neither map nor truth has an occupied cell.
    pub occupied_iou: Option<f64>,
    /// [`mean_obstacle_distance`], world units; `None` when the map or the truth has no occupied
    /// cell.
    pub mean_obstacle_distance: Option<f64>,
}

impl MapMetrics {
    /// Every metric of `map` against `truth`, both on the same grid.
    pub fn compute(map: MapView<'_>, truth: &TruthGrid) -> Result<Self, MetricError> {
        Self::compute_with(map, &TruthDistances::new(truth))
    }

    /// [`MapMetrics::compute`] against `distances.truth()`, sharing its distance transform with
    /// every other map scored with the same `distances`: the same numbers, one transform.
    pub fn compute_with(
        map: MapView<'_>,
        distances: &TruthDistances<'_>,
    ) -> Result<Self, MetricError> {
        let truth = distances.truth;
        check(&map, truth)?;
        Ok(MapMetrics {
            paper_coverage: paper_coverage(map, truth)?,
            known_cells: map.known.iter().filter(|&&k| k != 0).count(),
            known_accuracy: known_accuracy(map, truth)?,
            occupied_iou: occupied_iou(map, truth)?,
            mean_obstacle_distance: mean_obstacle_distance_to(map, distances)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{GridSpec, LocalMap, OCCUPIED};

    fn spec(w: u32, h: u32) -> GridSpec {
        GridSpec::new(w, h, 0.5, 0.0, 0.0).unwrap()
    }

    /// Truth from a picture: '#' occupied, anything else free. Rows listed bottom row first.
    fn truth_of(w: u32, rows: &[&str]) -> TruthGrid {
        let h = rows.len() as u32;
        let occupied = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| if c == '#' { OCCUPIED } else { 0 }))
            .collect::<Vec<_>>();
        assert_eq!(occupied.len(), (w * h) as usize);
        TruthGrid {
            spec: spec(w, h),
            occupied,
        }
    }

    /// Map from a picture: '#' known occupied, '.' known free, '?' unknown.
    fn map_of(w: u32, rows: &[&str]) -> LocalMap {
        let h = rows.len() as u32;
        let cells: Vec<char> = rows.iter().flat_map(|r| r.chars()).collect();
        let occ = cells
            .iter()
            .map(|&c| if c == '#' { 255 } else { 0 })
            .collect();
        let known = cells.iter().map(|&c| (c != '?') as u8).collect();
        LocalMap::from_bands(spec(w, h), occ, known, vec![0; cells.len()]).unwrap()
    }

    const TRUTH: [&str; 3] = ["#..#", ".#..", "...."];

    #[test]
    fn coverage_of_perfect_inverse_and_unknown_maps() {
        let truth = truth_of(4, &TRUTH);
        let perfect = map_of(4, &TRUTH);
        assert_eq!(paper_coverage(perfect.view(), &truth).unwrap(), 0.0);
        // The exact inverse: every cell contributes |255 − E − M| = 255, i.e. R = 2.
        let inverse = map_of(4, &[".##.", "#.##", "####"]);
        assert_eq!(paper_coverage(inverse.view(), &truth).unwrap(), 2.0 * 12.0);
        // Unknown cells are 0 in the paper's map, which reads as occupied: they cost 2 on the 9
        // free cells and nothing on the 3 occupied ones.
        let unknown = map_of(4, &["????", "????", "????"]);
        assert_eq!(paper_coverage(unknown.view(), &truth).unwrap(), 2.0 * 9.0);
        // One wrong known cell and one unknown free cell: 2 + 2.
        let partial = map_of(4, &["#..#", "##..", "...?"]);
        assert_eq!(paper_coverage(partial.view(), &truth).unwrap(), 4.0);
    }

    #[test]
    fn coverage_of_grey_values() {
        // A fused cell of b1 = 128 over free truth: paper value 127, |255 − 0 − 127| = 128.
        let truth = truth_of(1, &["."]);
        let s = truth.spec;
        let (occ, known) = (vec![128u8], vec![1u8]);
        let view = MapView {
            spec: &s,
            occupancy: &occ,
            known: &known,
        };
        let cov = paper_coverage(view, &truth).unwrap();
        assert!((cov - 128.0 / 255.0 * 2.0).abs() < 1e-12, "{cov}");
    }

    #[test]
    fn gains_by_hand() {
        assert_eq!(coverage_gain_abs(300.0, 240.0), 60.0);
        assert_eq!(coverage_gain_abs(100.0, 130.0), -30.0);
        assert_eq!(coverage_gain_pct(300.0, 240.0).unwrap(), 20.0);
        assert_eq!(coverage_gain_pct(200.0, 250.0).unwrap(), -25.0);
        assert_eq!(
            coverage_gain_pct(0.0, 5.0).unwrap_err(),
            MetricError::ZeroCoverage
        );
        assert!(matches!(
            coverage_gain_pct(f64::NAN, 5.0),
            Err(MetricError::NotFinite { .. })
        ));
        assert!(matches!(
            coverage_gain_pct(5.0, f64::INFINITY),
            Err(MetricError::NotFinite { .. })
        ));

        // Three runs on a 100 × 100 map: mean gain 200, over 10 000 pixels.
        assert_eq!(
            normalised_gain(&[100.0, 200.0, 300.0], 10_000).unwrap(),
            0.02
        );
        assert_eq!(normalised_gain(&[], 10).unwrap_err(), MetricError::NoGains);
        assert_eq!(
            normalised_gain(&[1.0], 0).unwrap_err(),
            MetricError::ZeroPixels
        );
        assert!(matches!(
            normalised_gain(&[1.0, f64::NAN], 4),
            Err(MetricError::NotFinite { .. })
        ));

        // 500 improvement at TLF 0.25 on 100 × 100: 500 / 2500 = 0.2.
        assert_eq!(ngotlf(500.0, 0.25, 100, 100).unwrap(), 0.2);
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    ngotlf(1.0, bad, 10, 10),
                    Err(MetricError::BadTractionLossFactor(_))
                ),
                "{bad}"
            );
        }
        assert!(matches!(
            ngotlf(1.0, 0.5, 0, 10),
            Err(MetricError::ZeroSize { .. })
        ));
    }

    #[test]
    fn accuracy_and_iou_by_hand() {
        let truth = truth_of(4, &TRUTH);
        // Cell by cell against the truth:
        //   row 0 "#.?." vs "#..#": # ok, . ok, ? -, . wrong (truth #)
        //   row 1 "##.?" vs ".#..": # wrong, # ok, . ok, ? -
        //   row 2 "..??" vs "....": . ok, . ok
        // Known 8, right 6.
        let map = map_of(4, &["#.?.", "##.?", "..??"]);
        assert_eq!(known_accuracy(map.view(), &truth).unwrap(), Some(6.0 / 8.0));
        // Mapped occupied {(0,0), (0,1), (1,1)}; true {(0,0), (3,0), (1,1)}: 2 / 4.
        assert_eq!(occupied_iou(map.view(), &truth).unwrap(), Some(0.5));

        let unknown = map_of(4, &["????", "????", "????"]);
        assert_eq!(known_accuracy(unknown.view(), &truth).unwrap(), None);
        // Nothing mapped occupied: IoU 0 over the 3 true cells.
        assert_eq!(occupied_iou(unknown.view(), &truth).unwrap(), Some(0.0));
        let empty_truth = truth_of(2, &[".."]);
        let free = map_of(2, &[".?"]);
        assert_eq!(occupied_iou(free.view(), &empty_truth).unwrap(), None);
        assert_eq!(
            known_accuracy(free.view(), &empty_truth).unwrap(),
            Some(1.0)
        );
    }

    #[test]
    fn obstacle_distance_by_hand() {
        // Truth: one obstacle at (0, 0) in a 5 × 3 grid, resolution 0.5.
        let truth = truth_of(5, &["#....", ".....", "....."]);
        // Mapped occupied at (0,0) (distance 0), (3,0) (3 cells) and (4,2) (√(16 + 4) cells).
        let map = map_of(5, &["#..#.", "?????", "....#"]);
        let want = (0.0 + 3.0 + 20f64.sqrt()) / 3.0 * 0.5;
        let got = mean_obstacle_distance(map.view(), &truth).unwrap().unwrap();
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");

        let no_occupied = map_of(5, &[".....", "?????", "....."]);
        assert_eq!(
            mean_obstacle_distance(no_occupied.view(), &truth).unwrap(),
            None
        );
        let free_truth = truth_of(5, &[".....", ".....", "....."]);
        assert_eq!(
            mean_obstacle_distance(map.view(), &free_truth).unwrap(),
            None
        );
    }

    #[test]
    fn shared_distances_score_every_map_as_alone_and_refuse_another_grid() {
        let truth = truth_of(5, &["#....", "..#..", "....."]);
        let distances = TruthDistances::new(&truth);
        // The second map needs the transform the first one computed; the third needs none.
        for rows in [
            ["#..#.", "?????", "....#"],
            ["?.#??", "#...#", "??..."],
            [".....", "?????", "....."],
        ] {
            let map = map_of(5, &rows);
            let alone = MapMetrics::compute(map.view(), &truth).unwrap();
            assert_eq!(
                MapMetrics::compute_with(map.view(), &distances).unwrap(),
                alone
            );
        }
        assert_eq!(
            mean_obstacle_distance_to(map_of(5, &["#....", ".....", "....#"]).view(), &distances)
                .unwrap(),
            // (0,0) on an obstacle; (4,2) is √(4 + 1) cells from (2,1); resolution 0.5.
            Some((0.0 + 5f64.sqrt()) / 2.0 * 0.5)
        );
        let other = map_of(4, &["....", "....", "...."]);
        assert!(MapMetrics::compute_with(other.view(), &distances).is_err());
    }

    #[test]
    fn map_metrics_bundle() {
        let truth = truth_of(4, &TRUTH);
        let perfect = map_of(4, &TRUTH);
        let m = MapMetrics::compute(perfect.view(), &truth).unwrap();
        assert_eq!(
            m,
            MapMetrics {
                paper_coverage: 0.0,
                known_cells: 12,
                known_accuracy: Some(1.0),
                occupied_iou: Some(1.0),
                mean_obstacle_distance: Some(0.0),
            }
        );
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(serde_json::from_str::<MapMetrics>(&json).unwrap(), m);
    }

    #[test]
    fn mismatched_grids_are_typed_errors() {
        let truth = truth_of(4, &TRUTH);
        let other = map_of(3, &["...", "...", "..."]);
        for r in [
            paper_coverage(other.view(), &truth).map(|_| ()),
            known_accuracy(other.view(), &truth).map(|_| ()),
            occupied_iou(other.view(), &truth).map(|_| ()),
            mean_obstacle_distance(other.view(), &truth).map(|_| ()),
            MapMetrics::compute(other.view(), &truth).map(|_| ()),
        ] {
            assert!(matches!(r, Err(MetricError::SpecMismatch(_))), "{r:?}");
        }
        let mut short = truth.clone();
        short.occupied.pop();
        let map = map_of(4, &TRUTH);
        assert_eq!(
            paper_coverage(map.view(), &short).unwrap_err(),
            MetricError::BandLength {
                what: "ground truth",
                len: 11,
                cells: 12
            }
        );
    }
}
