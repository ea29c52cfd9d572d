//! `mdl-sim` owns the simulated world: a Rapier2D scene of walls, obstacles and terrain patches,
//! round robots with sonar rings, lasers and contact sensors, the dissertation's seeded error models,
//! waypoint beacons and a lossy radio. It hands agent code only *perceived* values through a robot
//! I/O handle; ground truth stays with the mission runner and the metrics. It builds on `mdl-core`
//! and must never depend on `mdl-agents`, and Rapier types must never appear in its public API.

pub mod errors;
pub mod geometry;
pub mod radio;
pub mod rng;
pub mod world;
