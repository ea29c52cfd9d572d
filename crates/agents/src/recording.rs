//! What a mission's recording is made of: its topics and its time base. `mdlsim run --record`
//! writes a mission as MCAP under these names and on this clock, and the viewer reads it back;
//! both take them from here, so the writer and the reader cannot drift apart. The messages
//! themselves (JSON, with a JSON Schema per channel) are described where they are written
//! (the CLI's `record` module).

use mdl_sim::clock::micros;

/// Nanoseconds in a microsecond of mission clock: a message's log time is its instant in
/// nanoseconds from the mission's start (not the Unix epoch), on the clock's microsecond grid.
pub const NS_PER_MICROSECOND: u64 = 1_000;

/// The log time of an instant in microseconds of mission clock.
pub fn log_time_ns_of_micros(us: u64) -> u64 {
    us.saturating_mul(NS_PER_MICROSECOND)
}

/// The log time of an instant in seconds: through the whole microseconds the mission clock counts
/// in ([`micros`]), so an instant reported in seconds gets exactly the log time of the
/// microseconds it came from.
pub fn log_time_ns(seconds: f64) -> u64 {
    log_time_ns_of_micros(micros(seconds))
}

/// The scenario the mission ran (TOML, with overrides and seed applied), at 0 s.
pub const SCENARIO: &str = "/scenario";
/// The ground truth, one grid at the mission's end.
pub const TRUTH: &str = "/truth";
/// The radio's totals, one message at the mission's end.
pub const RADIO_COUNTERS: &str = "/radio/counters";
/// Every send and what became of each copy.
pub const RADIO_EVENTS: &str = "/radio/events";

/// A robot's channels: `/robot<i>/<suffix>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotTopic {
    /// Every statement of its log, with its index, correction and true location.
    Statements,
    /// The pose recorded in each statement that has a location.
    PerceivedPose,
    /// Each applied fix, at the time of its statement.
    Fixes,
    /// The true pose (ground truth) at 0 s and whenever it changed.
    TruePose,
    /// The robot's belief of its pose, corrected by every fix so far.
    BelievedPose,
    /// The corrected local map at the mission's end.
    LocalCorrected,
    /// The global map at the mission's end.
    Global,
}

impl RobotTopic {
    /// Every robot channel, in the order they are written.
    pub const ALL: [RobotTopic; 7] = [
        RobotTopic::Statements,
        RobotTopic::PerceivedPose,
        RobotTopic::Fixes,
        RobotTopic::TruePose,
        RobotTopic::BelievedPose,
        RobotTopic::LocalCorrected,
        RobotTopic::Global,
    ];

    /// What follows `/robot<i>/`.
    pub fn suffix(self) -> &'static str {
        match self {
            RobotTopic::Statements => "statements",
            RobotTopic::PerceivedPose => "pose/perceived",
            RobotTopic::Fixes => "fixes",
            RobotTopic::TruePose => "pose/true",
            RobotTopic::BelievedPose => "pose/believed",
            RobotTopic::LocalCorrected => "map/local_corrected",
            RobotTopic::Global => "map/global",
        }
    }

    /// Robot `robot`'s channel of this kind.
    pub fn of(self, robot: usize) -> String {
        format!("/robot{robot}/{}", self.suffix())
    }

    /// The robot and channel a topic names; `None` for any other topic.
    pub fn parse(topic: &str) -> Option<(usize, RobotTopic)> {
        let rest = topic.strip_prefix("/robot")?;
        let slash = rest.find('/')?;
        let index = &rest[..slash];
        // Digits only: `parse` would also take a sign.
        if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let suffix = &rest[slash + 1..];
        let kind = RobotTopic::ALL.into_iter().find(|k| k.suffix() == suffix)?;
        Some((index.parse().ok()?, kind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_robot_topic_parses_back_and_nothing_else_does() {
        for kind in RobotTopic::ALL {
            for robot in [0, 7, 123] {
                assert_eq!(RobotTopic::parse(&kind.of(robot)), Some((robot, kind)));
            }
        }
        for other in [
            SCENARIO,
            TRUTH,
            RADIO_EVENTS,
            "/robot/statements",
            "/robot+1/fixes",
            "/robot1/pose",
            "/robot1/statements/x",
            "/robots1/fixes",
        ] {
            assert_eq!(RobotTopic::parse(other), None, "{other}");
        }
    }

    #[test]
    fn log_times_are_whole_microseconds_in_nanoseconds() {
        assert_eq!(log_time_ns(0.0), 0);
        assert_eq!(log_time_ns(1.5), 1_500_000_000);
        assert_eq!(log_time_ns_of_micros(u64::MAX), u64::MAX);
    }
}
