//! `mdl-agents` owns the robot programs (object trace, space-fill, wander, waypoint deployment), the
//! mapping agent that records every event as a Map Description Statement and corrects its own log at
//! beacons, and the mission runner and parameter sweeps. Agents talk only over message channels and
//! see the world only through `mdl-sim`'s robot I/O handle; this crate must never reach for ground
//! truth from agent code, and must never depend on the CLI, the viewer or the Python module.
//!
//! Not built yet: this crate is a placeholder until its issues are worked.
