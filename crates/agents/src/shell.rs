//! The robot I/O port — the dissertation's "algorithm shell" (§5.1.2): how a robot program gives
//! its robot a command and waits for what the robot perceives. Every value that comes back is
//! perceived (encoders, noisy ranges, waypoint answers); nothing here can reach ground truth.
//!
//! Commands take simulated time, and robots act at the same time, so a program cannot call the
//! world and get an answer back at once. A program is a deterministic state machine written as an
//! `async` function: [`RobotShell::execute`] posts the command and suspends the program; the
//! mission runner starts the command in the simulation, runs the clock until it completes (or a
//! bump interrupts it) and resumes the program with the reading. Nothing else can wake a program,
//! so no executor, thread or timer is involved and the order of everything is the runner's.

use std::cell::{Cell, RefCell};
use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};

use mdl_sim::{Command, Reading};

/// One robot's port between its program and the mission runner.
#[derive(Debug, Default)]
pub struct RobotShell {
    /// The mission clock when the program was last resumed, seconds.
    clock: Cell<f64>,
    /// The command the program is waiting on, until the runner takes it.
    pending: RefCell<Option<Command>>,
    /// What the robot perceived, until the program takes it.
    reading: RefCell<Option<Reading>>,
    /// Commands given so far.
    issued: Cell<u64>,
    /// The program waits, at this instant, for the mission's pause hook ([`RobotShell::hold`]).
    held: Cell<bool>,
}

impl RobotShell {
    /// A port with nothing pending, the clock at 0 and no command given yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The mission clock, seconds: the instant the program was resumed (a command's start).
    pub fn clock(&self) -> f64 {
        self.clock.get()
    }

    /// Commands given so far.
    pub fn issued(&self) -> u64 {
        self.issued.get()
    }

    /// Gives the robot `command` and waits until it completes; returns what the robot perceived.
    pub fn execute(&self, command: Command) -> Execute<'_> {
        Execute {
            shell: self,
            command: Some(command),
        }
    }

    /// Waits, without a command and without moving the clock, until the runner has called its
    /// pause hook at this instant (a front end stepping the mission decides what comes next) and
    /// released the program.
    pub fn hold(&self) -> Hold<'_> {
        Hold {
            shell: self,
            asked: false,
        }
    }

    /// The runner's side: whether the program waits for the pause hook.
    pub fn is_held(&self) -> bool {
        self.held.get()
    }

    /// The runner's side: the pause hook has run; a held program may go on.
    pub fn release(&self) {
        self.held.set(false);
    }

    /// The runner's side: the command the program waits on, taken once.
    pub fn take_command(&self) -> Option<Command> {
        self.pending.borrow_mut().take()
    }

    /// The runner's side: the command completed at `clock` seconds with `reading`; the program
    /// may be resumed.
    pub fn complete(&self, clock: f64, reading: Reading) {
        self.clock.set(clock);
        *self.reading.borrow_mut() = Some(reading);
    }

    /// The runner's side: the clock before a program's first step.
    pub fn set_clock(&self, clock: f64) {
        self.clock.set(clock);
    }
}

/// The future of [`RobotShell::execute`]: pending until the runner completes the command.
#[must_use = "a command is given only when its future is awaited"]
pub struct Execute<'a> {
    shell: &'a RobotShell,
    command: Option<Command>,
}

impl Future for Execute<'_> {
    type Output = Reading;

    fn poll(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Reading> {
        if let Some(command) = self.command.take() {
            *self.shell.reading.borrow_mut() = None;
            *self.shell.pending.borrow_mut() = Some(command);
            self.shell.issued.set(self.shell.issued.get() + 1);
            return Poll::Pending;
        }
        match self.shell.reading.borrow_mut().take() {
            Some(reading) => Poll::Ready(reading),
            None => Poll::Pending,
        }
    }
}

/// The future of [`RobotShell::hold`]: pending until the runner releases the program.
#[must_use = "a program holds only when the future is awaited"]
pub struct Hold<'a> {
    shell: &'a RobotShell,
    asked: bool,
}

impl Future for Hold<'_> {
    type Output = ();

    fn poll(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<()> {
        if !self.asked {
            self.asked = true;
            self.shell.held.set(true);
            return Poll::Pending;
        }
        if self.shell.held.get() {
            Poll::Pending
        } else {
            Poll::Ready(())
        }
    }
}

/// Polls a program's future once, with a waker that does nothing: the runner knows when a
/// program can go on (its command completed) and polls it then.
pub fn poll_once<F: Future + ?Sized>(future: Pin<&mut F>) -> Poll<F::Output> {
    let mut cx = Context::from_waker(std::task::Waker::noop());
    future.poll(&mut cx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_suspends_the_program_until_the_runner_completes_it() {
        let shell = RobotShell::new();
        let mut program = Box::pin(async {
            let a = shell.execute(Command::Sonar).await;
            let b = shell.execute(Command::Contact).await;
            (a, b)
        });
        assert!(poll_once(program.as_mut()).is_pending());
        assert_eq!(shell.take_command(), Some(Command::Sonar));
        // Polled again before the reading is in, it stays where it was and gives nothing new.
        assert!(poll_once(program.as_mut()).is_pending());
        assert_eq!(shell.take_command(), None);
        shell.complete(0.5, Reading::Idle);
        assert!(poll_once(program.as_mut()).is_pending());
        assert_eq!(shell.take_command(), Some(Command::Contact));
        assert_eq!(shell.clock(), 0.5);
        shell.complete(0.51, Reading::Contact { hit: true });
        assert_eq!(
            poll_once(program.as_mut()),
            Poll::Ready((Reading::Idle, Reading::Contact { hit: true }))
        );
        assert_eq!(shell.issued(), 2);
    }

    #[test]
    fn a_hold_gives_no_command_and_waits_for_the_release() {
        let shell = RobotShell::new();
        let mut program = Box::pin(async {
            shell.hold().await;
            shell.execute(Command::Sonar).await
        });
        assert!(poll_once(program.as_mut()).is_pending());
        assert!(shell.is_held());
        assert_eq!(shell.take_command(), None);
        assert!(poll_once(program.as_mut()).is_pending());
        assert_eq!(shell.take_command(), None);
        shell.release();
        assert!(poll_once(program.as_mut()).is_pending());
        assert_eq!(shell.take_command(), Some(Command::Sonar));
        assert_eq!(shell.issued(), 1);
    }
}
