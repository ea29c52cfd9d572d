//! `mdl-core` is the Map Description Language of Smailus (2001) and nothing else: the typed 5-tuple
//! statements (Eq. 19), the append-only statement log with its block pointer, the Time Dependent
//! Transforms that turn a detected position error into correction factors (§4.7), the engines that
//! fit corrected poses to the record beyond the TDTs (heading, pose-graph smoothing), the painter Ψ
//! that turns a log into a three-band local map (Eq. 18), fusion Γ of local maps into a global map
//! (Eq. 16), the dissertation's coverage metric and better ones (among them the position error of a
//! log against the robot's true path, which scores a correction itself), and the tiled, checksummed
//! map messages robots broadcast (§4.8); also the ranges every scenario number is held to
//! (`bounds`), which every crate checks its keys against.
//!
//! It must never depend on physics, I/O, threads or anything heavier than serde and nalgebra's
//! small fixed-size matrices: the simulator, the agents, the CLI, the viewer (also in wasm32) and
//! the Python module all build on it.

#![warn(missing_docs)]

pub mod bounds;
pub mod distance;
pub mod fusion;
pub mod grid;
pub mod log;
pub mod math;
pub mod message;
pub mod metrics;
pub mod paint;
pub mod palette;
pub mod pose_fit;
pub mod robot_id;
pub mod spec;
pub mod splitmix;
pub mod statement;
pub mod tdt;

pub use grid::{
    GlobalMap, GridError, GridSpec, LabelTable, LocalMap, MapView, Tag, TruthGrid, FREE, OCCUPIED,
};
pub use spec::{
    ConfigSpec, ContactMount, LaserMount, RobotSpec, SonarMount, SpecError, TractionMount,
};
pub use statement::{
    ActionReaction, Brush, BrushCorrection, BrushKind, ConfigId, CorFac, EnvRegister, LabelId,
    Location, Mds, PoseCorrection, Position, ReactionCorrection, Time, WaypointAnswer,
};
