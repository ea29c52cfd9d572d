//! The robot I/O trait — the dissertation's "algorithm shell" (§5.1.2): what a robot program may do
//! with its robot. Every value that comes back is perceived (encoders, noisy ranges, waypoint
//! answers, radio messages as delivered); nothing here can reach ground truth.

use mdl_sim::radio::Destination;
use mdl_sim::{Command, Message, Reading, RobotIo};

/// Sense, move, rotate, query waypoints (all through [`RobotShell::execute`]), send, receive and
/// read the clock.
pub trait RobotShell {
    /// The mission clock, in ticks.
    fn clock(&self) -> u64;
    /// Carries out one command and returns what the robot perceives.
    fn execute(&mut self, command: &Command) -> Reading;
    fn send(&mut self, to: Destination, payload: Vec<u8>);
    /// Messages delivered by now, oldest first.
    fn receive(&mut self) -> Vec<Message>;
}

impl RobotShell for RobotIo<'_> {
    fn clock(&self) -> u64 {
        RobotIo::clock(self)
    }
    fn execute(&mut self, command: &Command) -> Reading {
        RobotIo::execute(self, command)
    }
    fn send(&mut self, to: Destination, payload: Vec<u8>) {
        RobotIo::send(self, to, payload)
    }
    fn receive(&mut self) -> Vec<Message> {
        RobotIo::receive(self)
    }
}
