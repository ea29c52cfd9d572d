//! A loaded mission and what the viewer derives from it and keeps between frames: each robot's
//! timed map and coverage row, the panels' textures, the selected statement's footprint, the
//! last fused global map, the instants the time keys step to and the plots' series.
//!
//! It is separate from the viewer's state because all of it is built afresh for each mission and
//! dropped with it, and it is what the panels and the inspector draw from.

use std::collections::HashMap;

use egui::TextureHandle;
use mdl_core::metrics::{paper_coverage, position_error};
use mdl_core::{GlobalMap, LocalMap};

use super::series::Series;
use crate::mission::Mission;
use crate::timeline::TimedMap;

/// What scoring one cell ([`CoverageRow::score`]) costs, in cell writes of painting: it reads each
/// cell three times (map, known, truth).
pub(super) const SCORE_CELL_COST: u64 = 3;

/// Coverage numbers of one robot's local map at the scrubbed time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageRow {
    /// The [`TimedMap::version`] of the map scored: the row is stale once the map's differs.
    pub version: u64,
    /// The dissertation's coverage Cov (mdl-core's `metrics::paper_coverage`): 0 for a perfect
    /// map, lower is better; NaN if mdl-core could not score the map.
    pub paper_coverage: f64,
    /// Cells the map knows.
    pub known_cells: usize,
    /// Known cells whose value agrees with the truth (black on the coverage map).
    pub agreeing_cells: usize,
    /// The statements' position error (mdl-core's `metrics::position_error`) of the log as it
    /// stands at the scrubbed time, in the shown mode: mean distance, world units, from where the
    /// log places each statement to where the robot truly was. `None` without ground truth (an
    /// older recording) or before any statement with a location.
    pub position_error: Option<f64>,
}

impl CoverageRow {
    /// Scores the shown map of `map` against the truth: Cov from mdl-core, and in one pass the
    /// known cells and those agreeing with the truth (as the coverage map colours them); and the
    /// position error of the log behind it against the first `log.len()` of `true_locations`.
    pub(super) fn score(
        map: &TimedMap,
        truth: &mdl_core::TruthGrid,
        true_locations: Option<&[[f64; 2]]>,
    ) -> CoverageRow {
        let view = map.map().view();
        let (mut known, mut agreeing) = (0usize, 0usize);
        for ((&b1, &b2), &e) in view.occupancy.iter().zip(view.known).zip(&truth.occupied) {
            if b2 != 0 {
                known += 1;
                agreeing += usize::from(mdl_core::grid::cell_agrees(b1, e));
            }
        }
        CoverageRow {
            version: map.version(),
            paper_coverage: paper_coverage(view, truth).unwrap_or(f64::NAN),
            known_cells: known,
            agreeing_cells: agreeing,
            position_error: true_locations
                .and_then(|t| t.get(..map.log().len()))
                .and_then(|t| position_error(map.log(), t, map.mode()).ok().flatten()),
        }
    }
}

/// A cell under the pointer or clicked, in one panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum PanelKind {
    Environment,
    Local,
    Global,
    Coverage,
}

impl PanelKind {
    /// The accessible name of the panel's map, which the UI tests find it by.
    pub(super) fn view_name(self) -> &'static str {
        match self {
            PanelKind::Environment => "Environment view",
            PanelKind::Local => "Local map view",
            PanelKind::Global => "Global map view",
            PanelKind::Coverage => "Coverage map view",
        }
    }
}

/// The cells the selected statement painted, keyed by (robot, statement, map version and mode),
/// with its texture once drawn.
type Footprint = ((usize, usize, u64), LocalMap, Option<TextureHandle>);

/// A loaded mission and everything derived from it.
pub(super) struct Loaded {
    pub(super) mission: Mission,
    pub(super) maps: Vec<TimedMap>,
    pub(super) coverage: Vec<Option<CoverageRow>>,
    pub(super) textures: HashMap<(PanelKind, usize), (u64, TextureHandle)>,
    pub(super) footprint: Option<Footprint>,
    pub(super) global: Option<(Vec<u64>, GlobalMap)>,
    /// The robot whose coverage row is refreshed first next frame.
    pub(super) next_score: usize,
    /// Every distinct time of any robot's statements, increasing: the instants at which some map
    /// changes, which the ← and → keys step between.
    pub(super) instants: Vec<f64>,
    /// The plots' series, from the first frame the plots are shown.
    pub(super) series: Option<Series>,
}

impl Loaded {
    /// The instants of [`Loaded::instants`] for `mission`.
    pub(super) fn statement_instants(mission: &Mission) -> Vec<f64> {
        let mut instants: Vec<f64> = mission
            .robots
            .iter()
            .flat_map(|r| r.log.statements().iter().map(|m| m.time.0))
            .collect();
        instants.sort_by(f64::total_cmp);
        instants.dedup();
        instants
    }
}
