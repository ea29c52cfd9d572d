//! Robot programs: deterministic state machines the mission runner drives, one iteration per call.
//! A program sees the world only through its [`Robot`]: its mapping agent and perceived values.
//!
//! An iteration is an `async` block: each command it gives suspends it until the command completes
//! in simulated time (see [`crate::shell`]), so robots act at the same time while each program
//! reads as a plain sequence of commands.

pub mod external;
pub mod spacefill;
pub mod trace;
pub mod wander;

use std::future::Future;
use std::pin::Pin;

use mdl_core::bounds::{Bound, MAX_ANGLE_DEG};
use serde::{Deserialize, Serialize};

use crate::robot::Robot;

/// One iteration of a program, as a future the runner drives.
pub type StepFuture<'a> = Pin<Box<dyn Future<Output = ProgramStatus> + 'a>>;

/// Whether a program wants more iterations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ProgramStatus {
    /// The program goes on: the runner gives it another iteration.
    Running,
    /// The program has ended: it gets no more iterations, and its robot stays where it is, its
    /// radio on.
    Done,
}

/// A robot program: a deterministic state machine that the mission runner drives one iteration at
/// a time, seeing the world only through its [`Robot`].
pub trait Program {
    /// The program's name: the scenario's `program.name` for a built-in program (`trace`,
    /// `wander`, `attracted_wander`, `space_fill`), `external` for one a controller decides.
    fn name(&self) -> &'static str;
    /// One iteration of the program's loop (a pass through Table 5's `while`). An iteration that
    /// gives no command is followed by the robot's idle wait, so time always moves on.
    fn step<'a>(&'a mut self, robot: &'a Robot) -> StepFuture<'a>;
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
    /// The program every robot of the scenario runs.
    pub name: ProgramName,
    /// Object trace's parameters (`[program.trace]`).
    #[serde(default)]
    pub trace: trace::TraceParams,
    /// Wander's and attracted wander's parameters (`[program.wander]`).
    #[serde(default)]
    pub wander: wander::WanderParams,
    /// Space-fill's parameters (`[program.space_fill]`).
    #[serde(default)]
    pub space_fill: spacefill::SpaceFillParams,
}

impl ProgramSpec {
    /// The program `name` with every program's default parameters.
    pub fn new(name: ProgramName) -> Self {
        ProgramSpec {
            name,
            trace: Default::default(),
            wander: Default::default(),
            space_fill: Default::default(),
        }
    }

    /// Every parameter of the named program must lie in its range ([`mdl_core::bounds`]):
    /// lengths in (0, 1e6], angles as documented in docs/scenarios.md.
    pub fn validate(&self) -> Result<(), crate::ScenarioError> {
        let t = &self.trace;
        let w = &self.wander;
        let params: Vec<(&str, f64, Bound)> = match self.name {
            ProgramName::Trace => vec![
                ("program.trace.standoff", t.standoff, Bound::LENGTH),
                ("program.trace.step", t.step, Bound::LENGTH),
                ("program.trace.fix_range", t.fix_range, Bound::LENGTH),
                ("program.trace.min_loop", t.min_loop, Bound::LENGTH),
                ("program.trace.close_radius", t.close_radius, Bound::LENGTH),
                (
                    "program.trace.close_waypoint_margin",
                    t.close_waypoint_margin,
                    Bound::LENGTH,
                ),
                (
                    "program.trace.gain_deg",
                    t.gain_deg,
                    Bound::above(0.0, MAX_ANGLE_DEG),
                ),
                (
                    "program.trace.max_turn_deg",
                    t.max_turn_deg,
                    Bound::above(0.0, 360.0),
                ),
                (
                    "program.trace.approach_heading_deg",
                    t.approach_heading_deg,
                    Bound::ANGLE_DEG,
                ),
            ],
            ProgramName::Wander | ProgramName::AttractedWander => vec![
                ("program.wander.step", w.step, Bound::LENGTH),
                ("program.wander.clearance", w.clearance, Bound::LENGTH),
            ],
            ProgramName::SpaceFill => {
                self.space_fill.validate()?;
                vec![]
            }
        };
        for (field, v, bound) in params {
            bound
                .check(v)
                .map_err(|why| crate::ScenarioError::Invalid {
                    field: field.into(),
                    value: mdl_core::bounds::show(v),
                    why,
                })?;
        }
        Ok(())
    }

    /// The named program, with its parameters, for robot `robot` of a mission of seed `seed`:
    /// wander and space-fill draw their random choices from a stream of their own derived from
    /// the two, so those choices never disturb the world's noise.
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
