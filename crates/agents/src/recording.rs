//! What a mission's recording is made of: its topics and its time base. `mdlsim run --record`
//! writes a mission as MCAP under these names and on this clock, and the viewer reads it back;
//! both take them from here, so the writer and the reader cannot drift apart. The messages
//! themselves (JSON, with a JSON Schema per channel) are described where they are written
//! (the CLI's `record` module).

use mdl_sim::clock::micros;

/// Nanoseconds in a microsecond of mission clock: log times are on the clock's microsecond grid.
pub const NS_PER_MICROSECOND: u64 = 1_000;

/// The log time of the mission's start, nanoseconds from the Unix epoch: 2001-01-01T00:00:00Z (the
/// year of the dissertation). A message's log time is this plus its instant of mission clock, so
/// tools that show log times as dates (Foxglove) show a fixed date, the same for every run: never
/// the wall clock, which would make two runs of one scenario and seed differ.
pub const LOG_TIME_EPOCH_NS: u64 = 978_307_200 * 1_000_000_000;

/// The log time of an instant in microseconds of mission clock: [`LOG_TIME_EPOCH_NS`] plus the
/// instant in nanoseconds.
pub fn log_time_ns_of_micros(us: u64) -> u64 {
    us.saturating_mul(NS_PER_MICROSECOND)
        .saturating_add(LOG_TIME_EPOCH_NS)
}

/// The log time of an instant in seconds: through the whole microseconds the mission clock counts
/// in ([`micros`]), so an instant reported in seconds gets exactly the log time of the
/// microseconds it came from.
pub fn log_time_ns(seconds: f64) -> u64 {
    log_time_ns_of_micros(micros(seconds))
}

/// The epoch of a recording whose earliest log time is `earliest`: [`LOG_TIME_EPOCH_NS`], or 0 for
/// a recording written before log times had an epoch (its log times start at 0, which is 1970).
pub fn epoch_of(earliest: u64) -> u64 {
    if earliest >= LOG_TIME_EPOCH_NS {
        LOG_TIME_EPOCH_NS
    } else {
        0
    }
}

/// A log time as Foxglove's JSON `time`: `{"sec": …, "nsec": …}` (seconds and nanoseconds from the
/// Unix epoch).
pub fn sec_nsec(log_time: u64) -> (u64, u32) {
    (log_time / 1_000_000_000, (log_time % 1_000_000_000) as u32)
}

/// The scenario the mission ran (TOML, with overrides and seed applied), at 0 s.
pub const SCENARIO: &str = "/scenario";
/// The ground truth as a grid: the world at 0 s and, when it changed (moving obstacles), the world
/// the maps were scored against at the mission's end.
pub const TRUTH: &str = "/truth";
/// Every robot's frames as `foxglove.FrameTransform`s: `map` → `robot<i>/true` and `map` →
/// `robot<i>/believed`, at 0 s and whenever the pose changed.
pub const TF: &str = "/tf";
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
    /// The corrected local map as it stood (its fixes so far applied) over the mission.
    LocalCorrected,
    /// The global map at the mission's end.
    Global,
    /// The true pose as `foxglove.PoseInFrame`, at the instants of [`RobotTopic::TruePose`].
    TruePoseInFrame,
    /// The believed pose as `foxglove.PoseInFrame`, at the instants of
    /// [`RobotTopic::BelievedPose`].
    BelievedPoseInFrame,
    /// The robot drawn as a `foxglove.SceneUpdate`: its body, paths, fixes and waypoints so far.
    Scene,
    /// The sonar cones of each ring scan as a `foxglove.SceneUpdate`.
    Sonar,
    /// The coverage of the corrected local map at each of its snapshots.
    Coverage,
}

impl RobotTopic {
    /// Every robot channel, in the order they are written.
    pub const ALL: [RobotTopic; 12] = [
        RobotTopic::Statements,
        RobotTopic::PerceivedPose,
        RobotTopic::Fixes,
        RobotTopic::TruePose,
        RobotTopic::BelievedPose,
        RobotTopic::LocalCorrected,
        RobotTopic::Global,
        RobotTopic::TruePoseInFrame,
        RobotTopic::BelievedPoseInFrame,
        RobotTopic::Scene,
        RobotTopic::Sonar,
        RobotTopic::Coverage,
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
            RobotTopic::TruePoseInFrame => "pose/true_foxglove",
            RobotTopic::BelievedPoseInFrame => "pose/believed_foxglove",
            RobotTopic::Scene => "scene",
            RobotTopic::Sonar => "sonar",
            RobotTopic::Coverage => "coverage",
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
            TF,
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
    fn log_times_are_whole_microseconds_in_nanoseconds_from_the_epoch() {
        // 2001-01-01T00:00:00Z: 31 years of 365 days and the 8 leap days of 1972 … 2000.
        assert_eq!(LOG_TIME_EPOCH_NS, (31 * 365 + 8) * 86_400 * 1_000_000_000);
        assert_eq!(log_time_ns(0.0), LOG_TIME_EPOCH_NS);
        assert_eq!(log_time_ns(1.5), LOG_TIME_EPOCH_NS + 1_500_000_000);
        assert_eq!(log_time_ns_of_micros(u64::MAX), u64::MAX);
        assert_eq!(sec_nsec(log_time_ns(2.000_001)), (978_307_202, 1_000));
    }

    #[test]
    fn recordings_from_before_the_epoch_start_at_zero() {
        assert_eq!(epoch_of(0), 0);
        assert_eq!(epoch_of(LOG_TIME_EPOCH_NS - 1), 0);
        assert_eq!(epoch_of(LOG_TIME_EPOCH_NS), LOG_TIME_EPOCH_NS);
        assert_eq!(epoch_of(u64::MAX), LOG_TIME_EPOCH_NS);
    }
}
