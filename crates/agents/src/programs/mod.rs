//! Robot programs: deterministic state machines the mission runner steps, one iteration per call.
//! A program sees the world only through its [`MappingAgent`] and [`RobotShell`]: perceived values.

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
}

impl ProgramSpec {
    pub fn new(name: ProgramName) -> Self {
        ProgramSpec {
            name,
            trace: Default::default(),
            wander: Default::default(),
        }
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
        }
    }
}
