//! `mdl-agents` owns the robot programs (object trace, wander, attracted wander, space-fill, and
//! programs whose commands a front end's controller decides), the MDL mapping
//! agent that records every event as a Map Description Statement and corrects its own log at
//! registry points, the scenario format with its overrides, size limits and shipped presets, the
//! mission runner and sweeps of missions over seeds and scenario keys. Programs see the world only
//! through the robot I/O trait ([`shell::RobotShell`]), which returns perceived values; only the
//! runner holds the simulation's ground-truth capability. A mission can also be stepped from
//! outside, slice by slice ([`stepping`]), on a thread of its own. This crate must never depend on the CLI,
//! the viewer or the Python module, nor on anything that prints or draws (progress bars,
//! `anyhow`): front ends get typed errors and a progress callback.

#![warn(missing_docs)]

pub mod agent;
pub mod decoded;
pub mod limits;
pub mod notes;
pub mod overrides;
pub mod presets;
pub mod programs;
pub mod recording;
pub mod robot;
pub mod runner;
pub mod scenario;
pub mod shell;
pub mod stats;
pub mod stepping;
pub mod sweep;
pub mod tunnel;

pub use agent::{MappingAgent, Pose};
pub use overrides::{Override, OverrideError};
pub use presets::{preset, preset_names, PRESETS};
pub use runner::{
    run, run_until, run_with, EndReason, MissionHooks, MissionResult, PathSample, RobotResult,
};
pub use scenario::{Scenario, ScenarioError};
pub use sweep::{
    run_grid, run_grid_jobs, run_sweep, run_sweep_jobs, sweep_job_count, GridFile, GridRow, Job,
    Progress, RunRow, Score, SweepError,
};
