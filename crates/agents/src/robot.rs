//! The robot a program drives: its mapping agent and its I/O port, with one `async` method per
//! command. Each method notes the command with the agent, gives it through the port, waits for it
//! to complete in simulated time, and has the agent record the statement it makes (Table 5's "Add
//! MDL Entry").
//!
//! The agent sits in a `RefCell` because the runner uses it too while the program waits (map
//! exchange, exclusions, path samples). A program borrows it between commands
//! ([`Robot::agent`], [`Robot::agent_mut`]) and never across an `.await` — clippy's
//! `await_holding_refcell_ref`, denied in CI, checks that.

use std::cell::{Cell, Ref, RefCell, RefMut};

use mdl_core::WaypointAnswer;
use mdl_sim::Command;

use crate::agent::{MappingAgent, Pose};
use crate::shell::RobotShell;

/// A robot as its program drives it: the mapping agent that records every command, and the
/// port ([`RobotShell`]) the commands go through.
pub struct Robot {
    agent: RefCell<MappingAgent>,
    shell: RobotShell,
    /// The program is still placing its waypoints (§5.2.2): the dissertation's coverage
    /// cut-off waits until no robot is.
    deploying: Cell<bool>,
}

impl Robot {
    /// A robot with `agent` and a fresh port, not deploying.
    pub fn new(agent: MappingAgent) -> Self {
        Robot {
            agent: RefCell::new(agent),
            shell: RobotShell::new(),
            deploying: Cell::new(false),
        }
    }

    /// The agent, to read between commands.
    pub fn agent(&self) -> Ref<'_, MappingAgent> {
        self.agent.borrow()
    }

    /// The agent, to change between commands (apply a fix, report a tunnel).
    pub fn agent_mut(&self) -> RefMut<'_, MappingAgent> {
        self.agent.borrow_mut()
    }

    /// The agent, once the mission is over (the runner scores it).
    pub fn into_agent(self) -> MappingAgent {
        self.agent.into_inner()
    }

    /// Whether the program says it is still deploying waypoints (false unless it says so).
    pub fn deploying(&self) -> bool {
        self.deploying.get()
    }

    /// A program's word that it is (or is no longer) deploying waypoints.
    pub fn set_deploying(&self, deploying: bool) {
        self.deploying.set(deploying);
    }

    /// The port between the program and the mission runner.
    pub fn shell(&self) -> &RobotShell {
        &self.shell
    }

    /// The mission clock, seconds.
    pub fn clock(&self) -> f64 {
        self.shell.clock()
    }

    /// The pose the robot navigates by ([`MappingAgent::pose`]).
    pub fn pose(&self) -> Pose {
        self.agent().pose()
    }

    /// Gives `command` and waits for it: returns when it started, when it ended, what came back
    /// and the dead-reckoned pose it started from.
    async fn run(&self, command: Command) -> (f64, f64, mdl_sim::Reading, Pose) {
        let at = {
            let mut agent = self.agent_mut();
            agent.count_command();
            agent.dead_reckoned()
        };
        let started = self.shell.clock();
        let reading = self.shell.execute(command).await;
        (started, self.shell.clock(), reading, at)
    }

    /// Fires the sonar ring; `None` ranges are no echo.
    pub async fn sonar(&self) -> Vec<Option<f64>> {
        let (clock, _, reading, at) = self.run(Command::Sonar).await;
        self.agent_mut().note_sonar(clock, at, reading)
    }

    /// Reads the contact sensor.
    pub async fn contact(&self) -> bool {
        let (clock, _, reading, at) = self.run(Command::Contact).await;
        self.agent_mut().note_contact(clock, at, reading)
    }

    /// Drives `distance` ahead; returns what the encoders counted and whether the body bumped.
    pub async fn move_by(&self, distance: f64) -> (f64, bool) {
        let (clock, ended, reading, at) = self.run(Command::Move { distance }).await;
        self.agent_mut()
            .note_move((clock, ended), at, distance, reading)
    }

    /// Turns in place; returns the reported angle.
    pub async fn rotate_by(&self, angle: f64) -> f64 {
        let (clock, _, reading, at) = self.run(Command::Rotate { angle }).await;
        self.agent_mut().note_rotate(clock, at, angle, reading)
    }

    /// Asks for a waypoint; records the query and returns the answer with the index of the
    /// statement that holds it.
    pub async fn query_waypoint(&self) -> Option<(usize, WaypointAnswer)> {
        let (clock, _, reading, at) = self.run(Command::QueryWaypoint).await;
        self.agent_mut().note_query(clock, at, reading)
    }

    /// Drops a waypoint here; returns its id, or `None` when the robot carries none.
    pub async fn deploy_waypoint(&self) -> Option<u32> {
        let (_, _, reading, _) = self.run(Command::DeployWaypoint).await;
        self.agent_mut().note_deploy(reading)
    }

    /// Waits the robot's idle time, recording nothing.
    pub async fn idle(&self) {
        self.run(Command::Idle).await;
    }

    /// Waits at this instant, recording nothing, until the mission's pause hook has run
    /// ([`RobotShell::hold`]): how a stepping front end gets to decide the next command.
    pub async fn hold(&self) {
        self.shell.hold().await;
    }

    /// Waits `seconds`, recording nothing.
    pub async fn wait(&self, seconds: f64) {
        self.run(Command::Wait { seconds }).await;
    }
}
