//! Robot programs: deterministic state machines the mission runner steps, one iteration per call.
//! A program sees the world only through its [`MappingAgent`] and [`RobotShell`]: perceived values.

pub mod spacefill;
pub mod trace;
pub mod wander;

use serde::{Deserialize, Serialize};

use crate::agent::MappingAgent;
use crate::shell::RobotShell;

/// Whether a program wants more iterations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ProgramStatus {
    Running,
    Done,
}

pub trait Program {
    fn name(&self) -> &'static str;
    /// One iteration of the program's loop (a pass through Table 5's `while`).
    fn step(&mut self, agent: &mut MappingAgent, shell: &mut dyn RobotShell) -> ProgramStatus;
}

/// The programs a scenario can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProgramName {
    /// Object trace (Table 5).
    Trace,
    /// UROSYS algorithm 1: drive, and turn a random way on a bump.
    Wander,
    /// UROSYS algorithm 2: like wander, but turn towards unmapped space.
    AttractedWander,
    /// Multi-agent space-fill (Table 6) with waypoint deployment (§5.2.2).
    SpaceFill,
}

/// A scenario's `[program]` table: which program, and each program's parameters in its own
/// sub-table (only the named program's are used).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramSpec {
    pub name: ProgramName,
    #[serde(default)]
    pub trace: trace::TraceParams,
    #[serde(default)]
    pub wander: wander::WanderParams,
    #[serde(default)]
    pub space_fill: spacefill::SpaceFillParams,
}

impl ProgramSpec {
    pub fn new(name: ProgramName) -> Self {
        ProgramSpec {
            name,
            trace: Default::default(),
            wander: Default::default(),
            space_fill: Default::default(),
        }
    }

    /// Every parameter of the named program must be a finite number > 0.
    pub fn validate(&self) -> Result<(), crate::ScenarioError> {
        let t = &self.trace;
        let w = &self.wander;
        let params: Vec<(&str, f64)> = match self.name {
            ProgramName::Trace => vec![
                ("program.trace.standoff", t.standoff),
                ("program.trace.step", t.step),
                ("program.trace.fix_range", t.fix_range),
                ("program.trace.min_loop", t.min_loop),
                ("program.trace.close_radius", t.close_radius),
                (
                    "program.trace.close_waypoint_margin",
                    t.close_waypoint_margin,
                ),
                ("program.trace.gain_deg", t.gain_deg),
                ("program.trace.max_turn_deg", t.max_turn_deg),
            ],
            ProgramName::Wander | ProgramName::AttractedWander => vec![
                ("program.wander.step", w.step),
                ("program.wander.clearance", w.clearance),
            ],
            ProgramName::SpaceFill => {
                self.space_fill.validate()?;
                vec![]
            }
        };
        for (field, v) in params {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::ScenarioError::Invalid {
                    field: field.into(),
                    value: v.to_string(),
                    why: "must be a finite number > 0".into(),
                });
            }
        }
        if !t.approach_heading_deg.is_finite() {
            return Err(crate::ScenarioError::Invalid {
                field: "program.trace.approach_heading_deg".into(),
                value: t.approach_heading_deg.to_string(),
                why: "must be a finite number".into(),
            });
        }
        Ok(())
    }

    pub fn build(&self, seed: u64, robot: u32) -> Box<dyn Program> {
        match self.name {
            ProgramName::Trace => Box::new(trace::Trace::new(self.trace.clone())),
            ProgramName::Wander => {
                Box::new(wander::Wander::new(self.wander.clone(), false, seed, robot))
            }
            ProgramName::AttractedWander => {
                Box::new(wander::Wander::new(self.wander.clone(), true, seed, robot))
            }
            ProgramName::SpaceFill => Box::new(spacefill::SpaceFill::new(
                self.space_fill.clone(),
                seed,
                robot,
            )),
        }
    }
}
