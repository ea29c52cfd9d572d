//! What the viewer shows, whatever it came from: a mission run in the app or a recording. A
//! [`Mission`] holds each robot's statement log with its registry points (so it can be repainted
//! at any time and re-corrected with any TDT), its paths, and the ground truth (the truth grid and,
//! when known, where each robot truly was at each statement).

use mdl_agents::{MissionResult, PathSample, Pose, Scenario};
use mdl_core::log::MdlLog;
use mdl_core::paint::Painter;
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, GlobalMap, GridSpec, RobotSpec, TruthGrid};
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::world::TerrainPatch;

/// One robot as the viewer sees it.
#[derive(Debug, Clone)]
pub struct RobotTrack {
    pub spec: RobotSpec,
    pub painter: Painter,
    /// The whole log with the corrections of the mission's TDT and every registry point.
    pub log: MdlLog,
    /// True and believed pose over the mission, by tick.
    pub path: Vec<PathSample>,
    /// The robot's own fused global map at the end of the mission.
    pub global_at_end: Option<GlobalMap>,
    /// Where the robot truly was at each statement of `log` (ground truth, one per statement), for
    /// the statements' position error; `None` from a recording that does not carry it.
    pub true_locations: Option<Vec<[f64; 2]>>,
}

impl RobotTrack {
    /// Number of statements with time ≤ `tick`.
    pub fn statements_until(&self, tick: u64) -> usize {
        self.log.statements().partition_point(|m| m.time.0 <= tick)
    }

    /// The path sample in force at `tick` (the last one at or before it).
    pub fn pose_at(&self, tick: u64) -> Option<&PathSample> {
        let k = self.path.partition_point(|p| p.tick <= tick);
        k.checked_sub(1).and_then(|k| self.path.get(k))
    }
}

/// A mission ready to be viewed.
#[derive(Debug, Clone)]
pub struct Mission {
    /// Where it came from, for the title bar (a preset name, a file name).
    pub source: String,
    pub scenario: Scenario,
    pub grid: GridSpec,
    pub truth: TruthGrid,
    /// The TDT the mission ran with.
    pub tdt: TdtKind,
    pub robots: Vec<RobotTrack>,
    pub end_tick: u64,
    /// Every radio event, for who had heard from whom by a given tick.
    pub radio_events: Vec<RadioEvent>,
}

impl Mission {
    /// Runs `scenario` to its end in this process.
    pub fn run(source: &str, scenario: Scenario) -> Result<Mission, String> {
        let result = mdl_agents::run(&scenario).map_err(|e| e.to_string())?;
        Mission::from_result(source, scenario, result)
    }

    /// Wraps a finished run.
    pub fn from_result(
        source: &str,
        scenario: Scenario,
        result: MissionResult,
    ) -> Result<Mission, String> {
        let tdt = scenario.tdt_kind().map_err(|e| e.to_string())?;
        let grid = scenario.grid().map_err(|e| e.to_string())?;
        let robots = result
            .robots
            .into_iter()
            .map(|r| {
                Ok(RobotTrack {
                    painter: Painter::new(&r.spec).map_err(|e| e.to_string())?,
                    spec: r.spec,
                    log: r.log,
                    path: r.path,
                    global_at_end: Some(r.global),
                    true_locations: Some(r.true_locations),
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Mission {
            source: source.to_string(),
            scenario,
            grid,
            truth: result.truth,
            tdt,
            robots,
            end_tick: result.ticks,
            radio_events: result.radio_events,
        })
    }

    pub fn terrain(&self) -> &[TerrainPatch] {
        &self.scenario.world.terrain
    }

    /// Waypoints known to the mission: those placed by the scenario and the locked positions every
    /// waypoint answer up to `tick` reported, once each.
    pub fn waypoints_until(&self, tick: u64) -> Vec<(u32, f64, f64)> {
        let mut out: Vec<(u32, f64, f64)> = Vec::new();
        for r in &self.robots {
            for m in r.log.statements().iter().take_while(|m| m.time.0 <= tick) {
                if let Some(ActionReaction::WaypointFix { answer: Some(a) }) = &m.action_reaction {
                    if !out.iter().any(|w| w.0 == a.waypoint) {
                        out.push((a.waypoint, a.locked_x, a.locked_y));
                    }
                }
            }
        }
        out.sort_by_key(|w| w.0);
        out
    }

    /// Whether robot `receiver` had been handed at least one undamaged map message from `sender`
    /// by `tick` (a robot always knows its own map).
    pub fn heard_from(&self, receiver: u32, sender: u32, tick: u64) -> bool {
        receiver == sender
            || self.radio_events.iter().any(|e| {
                e.tick <= tick
                    && e.from == sender
                    && matches!(e.kind, RadioEventKind::Delivered { to, corrupted: false } if to == receiver)
            })
    }

    /// The believed pose of robot `i` at `tick`.
    pub fn believed_at(&self, i: usize, tick: u64) -> Option<Pose> {
        self.robots.get(i)?.pose_at(tick).map(|p| p.believed)
    }
}
