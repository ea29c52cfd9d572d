//! "Travel back in time" (§4.1): a robot's local map at any point of the mission, repainted from
//! its log up to that statement, raw or corrected with any TDT.
//!
//! [`TimedMap`] keeps the log *as the robot had it* after the first `n` statements: those
//! statements, with the corrections of the registry points among them only, made by the chosen
//! engine. Moving forward appends statements and applies the fixes met on the way, exactly as the
//! robot did; moving backward or switching the TDT rebuilds it. Painting is incremental and
//! bounded per call by a budget of cell writes, so the UI thread never stalls on a big map (there
//! are no threads in the browser): a forward move with no fix in between only paints the new
//! statements over the shown map; anything that changes an already painted statement's correction
//! is repainted into a back buffer, and the shown map is swapped when that is complete.

use mdl_core::log::MdlLog;
use mdl_core::paint::PaintMode;
use mdl_core::tdt::TdtKind;
use mdl_core::LocalMap;

use crate::mission::RobotTrack;

/// One robot's local map at a chosen statement count, painted within a budget per frame.
#[derive(Debug, Clone)]
pub struct TimedMap {
    tdt: TdtKind,
    mode: PaintMode,
    /// The log as it was after `log.len()` statements.
    log: MdlLog,
    /// Registry points of the source log already applied to `log`.
    fixes_applied: usize,
    /// Bumped whenever painted statements may have changed: a fix, a TDT or mode switch, a rebuild.
    generation: u64,
    /// Statements wanted on the shown map.
    target: usize,
    shown: Canvas,
    building: Option<Canvas>,
    /// Bumped every time `shown` changes, so textures and metrics know when to refresh.
    version: u64,
}

#[derive(Debug, Clone)]
struct Canvas {
    map: LocalMap,
    painted: usize,
    generation: u64,
}

impl TimedMap {
    /// A map at zero statements, painted in `mode` with `tdt`; `map`, blank, is the canvas shown
    /// (its grid is the one every statement is painted on).
    pub fn new(map: LocalMap, tdt: TdtKind, mode: PaintMode) -> Self {
        TimedMap {
            tdt,
            mode,
            log: MdlLog::new(),
            fixes_applied: 0,
            generation: 0,
            target: 0,
            shown: Canvas {
                map,
                painted: 0,
                generation: 0,
            },
            building: None,
            version: 0,
        }
    }

    /// The shown map: exactly the target once [`TimedMap::is_settled`]. Before that, new
    /// statements are painted onto it directly; anything else is repainted in a back buffer that
    /// replaces it when complete.
    pub fn map(&self) -> &LocalMap {
        &self.shown.map
    }

    /// The log as the robot had it at the target, with its corrections.
    pub fn log(&self) -> &MdlLog {
        &self.log
    }

    /// Bumped every time the shown map changes, so textures and coverage rows know when to
    /// refresh.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Whether the map is painted raw or corrected (the last mode asked for).
    pub fn mode(&self) -> PaintMode {
        self.mode
    }

    /// Statements on the shown map, and the statements wanted.
    pub fn progress(&self) -> (usize, usize) {
        let painted = if self.shown.generation == self.generation {
            self.shown.painted
        } else {
            self.building
                .as_ref()
                .filter(|b| b.generation == self.generation)
                .map_or(0, |b| b.painted)
        };
        (painted.min(self.target), self.target)
    }

    /// Whether the shown map is exactly the target.
    pub fn is_settled(&self) -> bool {
        self.shown.generation == self.generation && self.shown.painted == self.target
    }

    /// Asks for the map after the first `n` statements of `track`, painted in `mode` with `tdt`.
    /// Cheap: the painting happens in [`TimedMap::step`].
    pub fn set_target(&mut self, track: &RobotTrack, n: usize, mode: PaintMode, tdt: &TdtKind) {
        let n = n.min(track.log.len());
        if mode != self.mode {
            self.mode = mode;
            self.generation += 1;
        }
        if *tdt != self.tdt {
            self.tdt = tdt.clone();
            if self.log.reapply(&self.tdt).is_err() {
                // An engine that cannot correct this log leaves it uncorrected; rebuild raw.
                self.rebuild(track, 0);
            }
            if self.mode == PaintMode::Corrected {
                self.generation += 1;
            }
        }
        if n < self.log.len() {
            self.rebuild(track, n);
        } else {
            self.extend(track, n);
        }
        self.target = n;
    }

    /// Starts the log over and extends it to `n` statements.
    fn rebuild(&mut self, track: &RobotTrack, n: usize) {
        self.log = MdlLog::new();
        self.fixes_applied = 0;
        self.generation += 1;
        self.extend(track, n);
    }

    /// Appends statements up to `n`, applying each registry point right after its statement, as
    /// the robot did.
    fn extend(&mut self, track: &RobotTrack, n: usize) {
        let points = track.log.registry_points();
        for i in self.log.len()..n {
            let mut m = track.log.statements()[i].clone();
            // The source carries the final corrections of the mission's engine; ours are rebuilt.
            m.corfac.pose = None;
            if self.log.append(m).is_err() {
                // The source log was validated when it was built, so this cannot happen; stop
                // rather than paint a log that differs from it.
                return;
            }
            while let Some(p) = points.get(self.fixes_applied).filter(|p| p.at == i) {
                // A fix the engine cannot apply leaves that block uncorrected, as it would have.
                let _ = self.log.apply_fix(p.at, p.fixed, &self.tdt);
                self.fixes_applied += 1;
                if self.mode == PaintMode::Corrected {
                    self.generation += 1;
                }
            }
        }
    }

    /// Paints towards the target until about `budget` cell writes are spent. Returns whether work
    /// is left.
    pub fn step(&mut self, painter: &mdl_core::paint::Painter, budget: u64) -> bool {
        self.step_within(painter, budget, &mut 0)
    }

    /// Like [`TimedMap::step`], for a budget shared with other work: paints while `spent` (cell
    /// writes, added to as it paints) is below `budget`. Returns whether work is left.
    pub fn step_within(
        &mut self,
        painter: &mdl_core::paint::Painter,
        budget: u64,
        spent: &mut u64,
    ) -> bool {
        let target = self.target;
        let generation = self.generation;
        if self.shown.generation == generation && self.shown.painted <= target {
            self.building = None;
            if self.shown.painted < target {
                paint_slices(
                    painter,
                    &self.log,
                    self.mode,
                    &mut self.shown,
                    target,
                    budget,
                    spent,
                );
                self.version += 1;
            }
            return self.shown.painted < target;
        }
        let back = self.building.get_or_insert_with(|| Canvas {
            map: self.shown.map.clone(),
            painted: usize::MAX,
            generation: u64::MAX,
        });
        if back.generation != generation || back.painted > target {
            back.map.clear();
            back.painted = 0;
            back.generation = generation;
        }
        paint_slices(painter, &self.log, self.mode, back, target, budget, spent);
        if back.painted == target {
            if let Some(done) = self.building.take() {
                let old = std::mem::replace(&mut self.shown, done);
                // Keep the old allocation for the next rebuild.
                self.building = Some(Canvas {
                    map: old.map,
                    painted: usize::MAX,
                    generation: u64::MAX,
                });
            }
            self.version += 1;
            return false;
        }
        true
    }

    /// Paints until settled, with no budget (for tests and benchmarks).
    pub fn finish(&mut self, painter: &mdl_core::paint::Painter) {
        while self.step(painter, u64::MAX) {}
    }
}

/// Paints `canvas` towards `target` until the budget is spent, checking it after every statement
/// (one sonar ring on a 1000 × 1000 map writes up to a few hundred thousand cells, so a frame
/// overshoots its budget by at most that). Returns whether the target was reached.
fn paint_slices(
    painter: &mdl_core::paint::Painter,
    log: &MdlLog,
    mode: PaintMode,
    canvas: &mut Canvas,
    target: usize,
    budget: u64,
    spent: &mut u64,
) -> bool {
    while canvas.painted < target && *spent < budget {
        let i = canvas.painted;
        let stats = painter.paint_range(log, i..i + 1, mode, &mut canvas.map);
        canvas.painted = i + 1;
        // A statement that paints nothing still costs its call.
        *spent = spent.saturating_add(stats.cells_written.max(1));
    }
    canvas.painted == target
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::Mission;

    fn mission() -> Mission {
        let s = mdl_agents::preset("exp2-2robots-full").unwrap().unwrap();
        Mission::run("test", s).unwrap()
    }

    /// The map painted in one go from the log as the robot had it after `n` statements.
    fn reference(m: &Mission, r: usize, n: usize, mode: PaintMode, tdt: &TdtKind) -> LocalMap {
        let track = &m.robots[r];
        let mut log = MdlLog::new();
        let points = track.log.registry_points();
        for (i, s) in track.log.statements()[..n].iter().enumerate() {
            let mut s = s.clone();
            s.corfac.pose = None;
            log.append(s).unwrap();
            for p in points.iter().filter(|p| p.at == i) {
                log.apply_fix(p.at, p.fixed, tdt).unwrap();
            }
        }
        let mut map = LocalMap::new(m.grid).unwrap();
        track.painter.paint_log(&log, mode, &mut map);
        map
    }

    #[test]
    fn small_budgets_forward_backward_and_tdt_switches_end_on_the_reference_map() {
        let m = mission();
        let blank = LocalMap::new(m.grid).unwrap();
        let linear = TdtKind::LINEAR;
        let stepped = TdtKind::Stepped;
        for (r, track) in m.robots.iter().enumerate() {
            let len = track.log.len();
            let mut t = TimedMap::new(blank.clone(), linear.clone(), PaintMode::Corrected);
            let plan = [
                (len, PaintMode::Corrected, &linear),
                (len / 3, PaintMode::Corrected, &linear),
                (len / 2, PaintMode::Raw, &linear),
                (len * 2 / 3, PaintMode::Corrected, &stepped),
                (len, PaintMode::Corrected, &stepped),
                (len / 4, PaintMode::Corrected, &linear),
            ];
            for (n, mode, tdt) in plan {
                t.set_target(track, n, mode, tdt);
                // A tiny budget: many frames, each painting one statement.
                let mut frames = 0;
                while t.step(&track.painter, 1) {
                    frames += 1;
                    assert!(frames < 100_000, "the repaint never finishes");
                }
                assert!(t.is_settled());
                assert_eq!(t.progress(), (n, n));
                let want = reference(&m, r, n, mode, tdt);
                assert_eq!(
                    t.map(),
                    &want,
                    "robot {r}, {n} statements, {mode:?}, {tdt:?}"
                );
            }
        }
    }

    #[test]
    fn the_whole_log_corrected_with_the_missions_engine_is_the_robots_corrected_log() {
        let m = mission();
        let blank = LocalMap::new(m.grid).unwrap();
        for track in &m.robots {
            let mut t = TimedMap::new(blank.clone(), m.tdt.clone(), PaintMode::Corrected);
            t.set_target(track, track.log.len(), PaintMode::Corrected, &m.tdt);
            t.finish(&track.painter);
            let mut want = LocalMap::new(m.grid).unwrap();
            track
                .painter
                .paint_log(&track.log, PaintMode::Corrected, &mut want);
            assert_eq!(t.map(), &want);
        }
    }
}
