//! `mdl-agents` owns the robot programs (object trace, wander, attracted wander), the MDL mapping
//! agent that records every event as a Map Description Statement and corrects its own log at
//! registry points, the scenario format with its shipped presets, and the mission runner. Programs
//! see the world only through the robot I/O trait ([`shell::RobotShell`]), which returns perceived
//! values; only the runner holds the simulation's ground-truth capability. This crate must never
//! depend on the CLI, the viewer or the Python module.

pub mod agent;
pub mod presets;
pub mod programs;
pub mod runner;
pub mod scenario;
pub mod shell;

pub use agent::{MappingAgent, Pose};
pub use presets::{preset, preset_names, PRESETS};
pub use runner::{run, EndReason, MissionResult, PathSample, RobotResult};
pub use scenario::{Scenario, ScenarioError};
