//! `/robot<i>/map/local_corrected` over the mission: the robot's corrected local map as it stood
//! at each snapshot instant (its statements so far, with the fixes so far re-applied by its own
//! TDT engine, as the viewer re-applies them), and `/robot<i>/coverage`, that map's Cov.
//!
//! Snapshots are taken every [`PERIOD_US`] of mission clock when anything was recorded since the
//! last one, at every fix (after it is applied) and at the mission's end. Each is a whole grid, so
//! their count is bounded: past [`MAX_SNAPSHOT_BYTES`] the instants are thinned evenly (the end's
//! always kept) and the recorder says so on standard error and in the file's metadata.

use anyhow::{Context, Result};
use mdl_agents::recording::log_time_ns_of_micros;
use mdl_agents::RobotResult;
use mdl_core::log::MdlLog;
use mdl_core::metrics::paper_coverage;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::{GridSpec, LocalMap, TruthGrid};
use mdl_sim::clock::{micros, seconds};
use serde_json::Value;

use super::foxglove::grid_message;

/// The snapshot period, microseconds of mission clock: 10 s.
pub(super) const PERIOD_US: u64 = 10_000_000;
/// The most grid data all the snapshots of a recording may hold, bytes (two a cell): 64 MiB.
pub(super) const MAX_SNAPSHOT_BYTES: u64 = 64 << 20;

/// When each robot's map is snapshot, microseconds of mission clock, and what thinning left out.
pub(super) struct Plan {
    /// Per robot, the instants in order.
    pub(super) instants: Vec<Vec<u64>>,
    /// Every `stride`-th instant was kept (1: all).
    pub(super) stride: usize,
    /// The instants before thinning, over all robots.
    pub(super) planned: usize,
}

impl Plan {
    /// The instants of every robot of a mission of `end_us` on `grid`.
    pub(super) fn new(robots: &[RobotResult], grid: &GridSpec, end_us: u64) -> Plan {
        let mut instants: Vec<Vec<u64>> = robots.iter().map(|x| instants(x, end_us)).collect();
        let planned: usize = instants.iter().map(Vec::len).sum();
        let bytes_each = grid.cells() as u64 * 2;
        let total = (planned as u64).saturating_mul(bytes_each);
        let stride = total.div_ceil(MAX_SNAPSHOT_BYTES).max(1) as usize;
        if stride > 1 {
            for list in &mut instants {
                let last = list.pop();
                *list = list.iter().copied().step_by(stride).collect();
                list.extend(last);
            }
        }
        Plan {
            instants,
            stride,
            planned,
        }
    }

    /// What thinning did, in a sentence; `None` when every snapshot was kept.
    pub(super) fn thinned(&self) -> Option<String> {
        let kept: usize = self.instants.iter().map(Vec::len).sum();
        (self.stride > 1).then(|| {
            format!(
                "recording: {} map snapshots would pass the {} MiB limit of snapshot data; kept \
                 every {}th and each robot's last ({kept} in all)",
                self.planned,
                MAX_SNAPSHOT_BYTES >> 20,
                self.stride
            )
        })
    }
}

/// Robot `x`'s snapshot instants: each period with a statement since the last snapshot, each
/// fix, and `end_us`.
fn instants(x: &RobotResult, end_us: u64) -> Vec<u64> {
    let statements = x.log.statements();
    let until = |us: u64| statements.partition_point(|m| micros(m.time.0) <= us);
    let mut out: Vec<u64> = (x.log.applied_fixes().iter())
        .filter_map(|f| x.log.get(f.point.at).map(|m| micros(m.time.0)))
        .filter(|&us| us <= end_us)
        .collect();
    let mut previous = 0;
    for k in 1..=end_us / PERIOD_US {
        let us = k * PERIOD_US;
        let n = until(us);
        if n > previous && us < end_us {
            out.push(us);
        }
        previous = n;
    }
    out.push(end_us);
    out.sort_unstable();
    out.dedup();
    out
}

/// One snapshot: its instant, the map as a `foxglove.Grid` message, and the map's Cov against
/// the truth and its known cells.
pub(super) struct Snapshot {
    pub(super) us: u64,
    pub(super) grid: Value,
    pub(super) cov: f64,
    pub(super) known_cells: usize,
}

/// Robot `x`'s corrected local map at each of `instants` on `grid`, its log rebuilt statement by
/// statement and its fixes re-applied with `engine`, scored against `truth`.
pub(super) fn snapshots(
    x: &RobotResult,
    engine: &TdtKind,
    grid: GridSpec,
    truth: &TruthGrid,
    instants: &[u64],
) -> Result<Vec<Snapshot>> {
    let painter = Painter::new(&x.spec)?;
    let statements = x.log.statements();
    let mut fixes: Vec<_> = x.log.applied_fixes().iter().map(|f| f.point).collect();
    fixes.sort_by_key(|p| p.at);
    let mut fixes = fixes.into_iter().peekable();
    let mut log = MdlLog::new();
    let mut map = LocalMap::new(grid)?;
    let mut out = Vec::with_capacity(instants.len());
    for &us in instants {
        let (start, mut repaint) = (log.len(), false);
        while let Some(m) = statements.get(log.len()).filter(|m| micros(m.time.0) <= us) {
            let mut m = m.clone();
            // Recorded with every fix's correction: rebuilt, it gets only those so far.
            m.corfac.pose = None;
            let k = log.append(m)?;
            while let Some(p) = fixes.next_if(|p| p.at == k) {
                log.apply_fix(p.at, p.fixed, engine)
                    .with_context(|| format!("re-applying the fix at statement {}", p.at))?;
                repaint = true;
            }
        }
        if repaint {
            painter.paint_log(&log, PaintMode::Corrected, &mut map);
        } else {
            painter.paint_range(&log, start..log.len(), PaintMode::Corrected, &mut map);
        }
        let v = map.view();
        out.push(Snapshot {
            us,
            grid: grid_message(
                v.spec,
                v.occupancy,
                Some(v.known),
                log_time_ns_of_micros(us),
            ),
            cov: paper_coverage(v, truth)?,
            known_cells: map.known_cells(),
        });
    }
    Ok(out)
}

/// The instant `us` in seconds, for a message's `time` field.
pub(super) fn time_of(us: u64) -> f64 {
    seconds(us)
}
