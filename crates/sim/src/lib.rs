//! `mdl-sim` owns the simulated world: a Rapier2D scene of walls, obstacles and terrain patches,
//! round robots with sonar rings, lasers and contact sensors, the dissertation's seeded error models,
//! waypoint beacons and a lossy radio. It hands agent code only *perceived* values through a robot
//! I/O handle; ground truth stays with the mission runner and the metrics. It builds on `mdl-core`
//! and must never depend on `mdl-agents`, and Rapier types must never appear in its public API.
//!
//! Ground truth is a capability, not a convention: reading it needs a [`TruthAccess`], which only
//! [`Sim::new`] creates. Robot code cannot make one:
//!
//! ```compile_fail
//! let forged = mdl_sim::TruthAccess(());
//! ```

#![warn(missing_docs)]

pub mod clock;
pub mod geometry;
pub mod io;
pub mod noise;
mod physics;
pub mod radio;
mod raster;
pub mod rng;
pub mod sim;
pub mod world;

pub use io::{Command, Message, Reading, Refusal, RobotId, RobotIo};
pub use sim::{
    CommandTimes, RobotDef, Sim, SimConfig, SimError, StartPose, TruePose, TruthAccess,
    WaypointConfig, WaypointState,
};
