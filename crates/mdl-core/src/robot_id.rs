//! Which robot something belongs to: one identity across the crates — the simulator's robots,
//! the mapping agents, the maps a robot fuses from its team and its fusion weights.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A robot's number, from 0, in scenario order.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct RobotId(pub u32);

impl fmt::Display for RobotId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "robot {}", self.0)
    }
}
