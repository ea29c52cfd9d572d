//! Each robot's numbers over the whole mission, for the plots: at every instant its log gains a
//! statement, the fixes in its log and the side panel's coverage row for its raw map and for its
//! map corrected with the chosen TDT, exactly as the viewer shows them when scrubbed there.
//!
//! It is separate from the viewer's per-frame state because it is computed once per mission (the
//! corrected half once more per TDT chosen while the plots are shown), in budgeted slices over
//! many frames, and then only read: drawing a plot never paints or scores a map.

use mdl_core::paint::PaintMode;
use mdl_core::tdt::{Tdt as _, TdtKind};
use mdl_core::LocalMap;

use super::loaded::{CoverageRow, SCORE_CELL_COST};
use crate::mission::{Mission, RobotTrack};
use crate::timeline::TimedMap;

/// One robot's numbers at every instant its map can change.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSeries {
    /// The instants, seconds of mission clock, increasing: the mission's start, then every
    /// distinct time of the robot's statements. Between one instant and the next, nothing the
    /// viewer shows for this robot changes.
    pub times: Vec<f64>,
    /// Statements in the log at each instant: those whose time is at or before it.
    pub statements: Vec<usize>,
    /// Waypoint fixes (registry points) in the log at each instant.
    pub fixes: Vec<usize>,
    /// The side panel's coverage row at each instant for the raw map; filled in as it is computed,
    /// so it may cover only the first instants. `version` is that of the map it was scored on.
    pub raw: Vec<CoverageRow>,
    /// The same for the map corrected with the TDT the series were computed for.
    pub corrected: Vec<CoverageRow>,
}

impl RobotSeries {
    fn new(track: &RobotTrack) -> RobotSeries {
        let mut times = vec![0.0];
        for m in track.log.statements() {
            if m.time.0 > times[times.len() - 1] {
                times.push(m.time.0);
            }
        }
        let statements: Vec<usize> = times.iter().map(|&t| track.statements_until(t)).collect();
        // A fix joins the log right after the statement it was taken at.
        let points = track.log.registry_points();
        let fixes = statements
            .iter()
            .map(|&n| points.iter().filter(|p| p.at < n).count())
            .collect();
        RobotSeries {
            times,
            statements,
            fixes,
            raw: Vec::new(),
            corrected: Vec::new(),
        }
    }

    fn rows_mut(&mut self, mode: PaintMode) -> &mut Vec<CoverageRow> {
        match mode {
            PaintMode::Raw => &mut self.raw,
            PaintMode::Corrected => &mut self.corrected,
        }
    }
}

/// Every robot's series of one mission, and the maps they are being computed on.
pub(super) struct Series {
    robots: Vec<RobotSeries>,
    /// The TDT of the corrected rows.
    tdt: TdtKind,
    /// Per robot, the map its raw rows are scored on, moved from one instant to the next; made
    /// when its first row is computed and dropped after its last, so that a finished series holds
    /// no map. It keeps the mission's TDT, whatever is chosen: raw painting and the raw position
    /// error ignore corrections.
    raw_maps: Vec<Option<TimedMap>>,
    /// Per robot, the map its corrected rows are scored on, made and dropped likewise.
    corrected_maps: Vec<Option<TimedMap>>,
    blank: LocalMap,
}

impl Series {
    /// The instants and fixes of every robot of `mission`, with no coverage row computed yet.
    pub(super) fn new(mission: &Mission, blank: LocalMap, tdt: TdtKind) -> Series {
        let robots = mission.robots.len();
        Series {
            robots: mission.robots.iter().map(RobotSeries::new).collect(),
            tdt,
            raw_maps: vec![None; robots],
            corrected_maps: vec![None; robots],
            blank,
        }
    }

    pub(super) fn robots(&self) -> &[RobotSeries] {
        &self.robots
    }

    pub(super) fn tdt(&self) -> &TdtKind {
        &self.tdt
    }

    /// Starts the corrected rows over for `tdt` (the raw ones do not depend on it).
    pub(super) fn set_tdt(&mut self, tdt: &TdtKind) {
        if *tdt == self.tdt {
            return;
        }
        self.tdt = tdt.clone();
        for (robot, map) in self.robots.iter_mut().zip(&mut self.corrected_maps) {
            robot.corrected.clear();
            *map = None;
        }
    }

    /// Coverage rows computed, and rows wanted (two per robot and instant: raw and corrected).
    pub(super) fn progress(&self) -> (usize, usize) {
        self.robots.iter().fold((0, 0), |(done, want), r| {
            (
                done + r.raw.len() + r.corrected.len(),
                want + 2 * r.times.len(),
            )
        })
    }

    /// Computes rows, corrected before raw and robot after robot, until about `budget` cell
    /// writes are spent: painting, and [`SCORE_CELL_COST`] for each cell of a row scored.
    /// Returns whether rows are left.
    pub(super) fn compute(&mut self, mission: &Mission, budget: u64) -> bool {
        let score_cost = (mission.grid.cells() as u64).saturating_mul(SCORE_CELL_COST);
        let mut spent = 0u64;
        let Series {
            robots,
            tdt,
            raw_maps,
            corrected_maps,
            blank,
        } = self;
        for (mode, engine, maps) in [
            (PaintMode::Corrected, &*tdt, corrected_maps),
            (PaintMode::Raw, &mission.tdt, raw_maps),
        ] {
            for (i, ((series, slot), track)) in
                robots.iter_mut().zip(maps).zip(&mission.robots).enumerate()
            {
                // Each robot's own engine, as the maps use (`Mission::engine`).
                let own = mission
                    .engine(engine.name(), i)
                    .unwrap_or_else(|| engine.clone());
                let engine = &own;
                loop {
                    let k = series.rows_mut(mode).len();
                    let Some(&n) = series.statements.get(k) else {
                        // Every row of this robot is in: its map is no longer needed.
                        *slot = None;
                        break;
                    };
                    if spent >= budget {
                        return true;
                    }
                    let map = slot
                        .get_or_insert_with(|| TimedMap::new(blank.clone(), engine.clone(), mode));
                    map.set_target(track, n, mode, engine);
                    if map.step_within(&track.painter, budget, &mut spent) {
                        return true;
                    }
                    let row =
                        CoverageRow::score(map, &mission.truth, track.true_locations.as_deref());
                    series.rows_mut(mode).push(row);
                    spent = spent.saturating_add(score_cost);
                }
            }
        }
        false
    }
}
