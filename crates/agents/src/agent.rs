//! The mapping agent: the MDL bookkeeping every robot program runs on (Table 5's "Add MDL Entry").
//!
//! Every command a program gives goes through the agent, which records it and its reading as a Map
//! Description Statement at the pose the robot *believed* it had, paints the statement into the raw
//! and the corrected local map at once, and keeps its dead-reckoned pose. Recorded poses are pure
//! dead reckoning and are never reset; a fix only changes correction factors. The pose a program
//! navigates by is the dead-reckoned pose plus the correction in force since the last fix, so
//! navigation continues from the corrected pose while the raw record stays raw.

use mdl_core::log::{AppliedFix, FixedPose, LogError, MdlLog};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::{
    ActionReaction, GridSpec, LocalMap, Mds, Position, RobotSpec, SpecError, Time, WaypointAnswer,
};
use mdl_sim::{Command, Reading};

use crate::shell::RobotShell;

/// A planar pose: position and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
}

/// Counts of what the agent did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct AgentCounters {
    pub commands: u64,
    pub moves: u64,
    pub rotations: u64,
    pub scans: u64,
    pub bumps: u64,
    pub waypoint_queries: u64,
    pub fixes: u64,
}

pub struct MappingAgent {
    spec: RobotSpec,
    painter: Painter,
    log: MdlLog,
    raw: LocalMap,
    corrected: LocalMap,
    /// Pure dead reckoning from the start pose.
    dead_reckoned: Pose,
    tdt: TdtKind,
    counters: AgentCounters,
}

impl MappingAgent {
    /// An agent that believes it starts at `start` (the start pose is assumed accurate, §4.9).
    pub fn new(
        spec: RobotSpec,
        start: Pose,
        grid: GridSpec,
        tdt: TdtKind,
    ) -> Result<Self, SpecError> {
        let painter = Painter::new(&spec)?;
        let raw = LocalMap::new(grid).expect("grid validated by the scenario");
        Ok(MappingAgent {
            corrected: raw.clone(),
            raw,
            spec,
            painter,
            log: MdlLog::new(),
            dead_reckoned: start,
            tdt,
            counters: AgentCounters::default(),
        })
    }

    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }
    pub fn log(&self) -> &MdlLog {
        &self.log
    }
    pub fn raw_map(&self) -> &LocalMap {
        &self.raw
    }
    pub fn corrected_map(&self) -> &LocalMap {
        &self.corrected
    }
    pub fn counters(&self) -> AgentCounters {
        self.counters
    }
    pub fn tdt(&self) -> &TdtKind {
        &self.tdt
    }

    /// The pose the robot navigates by: dead reckoning plus the correction in force.
    pub fn pose(&self) -> Pose {
        let c = self.log.carry();
        Pose {
            x: self.dead_reckoned.x + c.dx,
            y: self.dead_reckoned.y + c.dy,
            heading: self.dead_reckoned.heading + c.dtheta,
        }
    }

    /// The uncorrected dead-reckoned pose.
    pub fn dead_reckoned(&self) -> Pose {
        self.dead_reckoned
    }

    fn record(&mut self, clock: u64, pose: Pose, ar: ActionReaction) -> usize {
        let mds = Mds::new(
            Time(clock),
            Position::pose(pose.x, pose.y, pose.heading),
            ar,
        );
        let i = self
            .log
            .append(mds)
            .expect("agent statements are time-ordered and finite");
        self.painter
            .paint_range(&self.log, i..i + 1, PaintMode::Raw, &mut self.raw);
        self.painter.paint_range(
            &self.log,
            i..i + 1,
            PaintMode::Corrected,
            &mut self.corrected,
        );
        i
    }

    fn run(&mut self, shell: &mut dyn RobotShell, command: Command) -> (u64, Reading) {
        self.counters.commands += 1;
        let clock = shell.clock();
        (clock, shell.execute(&command))
    }

    /// Fires the sonar ring; `None` ranges are no echo.
    pub fn sonar(&mut self, shell: &mut dyn RobotShell) -> Vec<Option<f64>> {
        let at = self.dead_reckoned;
        let (clock, reading) = self.run(shell, Command::Sonar);
        self.counters.scans += 1;
        match reading {
            Reading::Sonar { ranges } => {
                self.record(
                    clock,
                    at,
                    ActionReaction::SonarRing {
                        ranges: ranges.clone(),
                    },
                );
                ranges
            }
            _ => Vec::new(),
        }
    }

    /// Reads the contact sensor.
    pub fn contact(&mut self, shell: &mut dyn RobotShell) -> bool {
        let at = self.dead_reckoned;
        let (clock, reading) = self.run(shell, Command::Contact);
        let hit = matches!(reading, Reading::Contact { hit: true });
        if matches!(reading, Reading::Contact { .. }) {
            self.record(clock, at, ActionReaction::Contact { hit });
        }
        hit
    }

    /// Drives `distance` ahead; returns what the encoders counted and whether the body bumped.
    pub fn move_by(&mut self, shell: &mut dyn RobotShell, distance: f64) -> (f64, bool) {
        let at = self.dead_reckoned;
        let (clock, reading) = self.run(shell, Command::Move { distance });
        self.counters.moves += 1;
        let Reading::Moved {
            reported, bumped, ..
        } = reading
        else {
            return (0.0, false);
        };
        self.record(
            clock,
            at,
            ActionReaction::Move {
                commanded: distance,
                reported: Some(reported),
            },
        );
        if bumped {
            self.counters.bumps += 1;
            // The contact sensor fired: record it where the robot believes it stopped.
            let (s, c) = at.heading.sin_cos();
            let stop = Pose {
                x: at.x + reported * c,
                y: at.y + reported * s,
                heading: at.heading,
            };
            self.record(clock, stop, ActionReaction::Contact { hit: true });
        }
        self.dead_reckoned.x += reported * at.heading.cos();
        self.dead_reckoned.y += reported * at.heading.sin();
        (reported, bumped)
    }

    /// Turns in place; returns the reported angle.
    pub fn rotate_by(&mut self, shell: &mut dyn RobotShell, angle: f64) -> f64 {
        let at = self.dead_reckoned;
        let (clock, reading) = self.run(shell, Command::Rotate { angle });
        self.counters.rotations += 1;
        let Reading::Rotated { reported, .. } = reading else {
            return 0.0;
        };
        self.record(
            clock,
            at,
            ActionReaction::Rotate {
                commanded: angle,
                reported: Some(reported),
            },
        );
        self.dead_reckoned.heading += reported;
        reported
    }

    /// Asks for a waypoint; records the query and returns the answer with the index of the
    /// statement that holds it.
    pub fn query_waypoint(
        &mut self,
        shell: &mut dyn RobotShell,
    ) -> Option<(usize, WaypointAnswer)> {
        let at = self.dead_reckoned;
        let (clock, reading) = self.run(shell, Command::QueryWaypoint);
        self.counters.waypoint_queries += 1;
        let Reading::Waypoint { answer } = reading else {
            return None;
        };
        let i = self.record(clock, at, ActionReaction::WaypointFix { answer });
        answer.map(|a| (i, a))
    }

    /// Where a waypoint's answer puts the robot, reading the bearing against the heading it
    /// navigates by.
    pub fn position_from(&self, answer: &WaypointAnswer) -> FixedPose {
        let a = self.pose().heading + answer.bearing;
        FixedPose {
            x: answer.locked_x - answer.range * a.cos(),
            y: answer.locked_y - answer.range * a.sin(),
            rotation: None,
        }
    }

    /// Applies a fix taken at statement `at` with the agent's TDT and repaints the corrected map.
    pub fn apply_fix(&mut self, at: usize, fixed: FixedPose) -> Result<AppliedFix, LogError> {
        let applied = self.log.apply_fix(at, fixed, &self.tdt)?;
        self.counters.fixes += 1;
        self.painter
            .paint_log(&self.log, PaintMode::Corrected, &mut self.corrected);
        Ok(applied)
    }

    /// Re-corrects the whole log with another engine (the raw record is untouched) and repaints.
    pub fn recorrect(&mut self, tdt: TdtKind) -> Result<(), LogError> {
        self.log.reapply(&tdt)?;
        self.tdt = tdt;
        self.painter
            .paint_log(&self.log, PaintMode::Corrected, &mut self.corrected);
        Ok(())
    }
}
