//! Reads an MCAP recording written by `mdlsim run --record` (docs/cli.md) into a [`Mission`].
//!
//! Log times count from the recording's epoch ([`LOG_TIME_EPOCH_NS`](mdl_agents::recording::LOG_TIME_EPOCH_NS),
//! or 0 in recordings written before it existed), which is subtracted. A recording cut short (it
//! does not end with the MCAP magic) is read up to its last complete chunk, and says so
//! ([`Mission::truncated`]).
//!
//! The recording's chunks are uncompressed, so the `mcap` crate is built without its C compressors
//! and this works in the browser too. The logs are rebuilt statement by statement and the recorded
//! fixes re-applied where they were taken, with the scenario's TDT, so a recording can be
//! re-corrected and repainted at any time exactly like a mission run in the app. Each statement's
//! `true_location` (ground truth, for the position error) is read when every statement has one;
//! recordings written before it existed have none, and show no position error.
//!
//! The work is split along the way a file is read: `framing` checks the raw MCAP records before
//! the `mcap` crate parses them, `decode` sorts the messages into channels reading each field
//! with `fields`, and [`read`] here checks the channels against the scenario and rebuilds each
//! robot's track.

mod decode;
mod fields;
mod framing;
#[cfg(test)]
mod tests;

use mdl_agents::recording::{epoch_of, RobotTopic, NS_PER_MICROSECOND};
use mdl_agents::PathSample;
use mdl_core::log::MdlLog;
use mdl_core::paint::Painter;
use mdl_core::tdt::TdtKind;
use mdl_core::{GridSpec, RobotSpec};
use mdl_sim::clock::seconds;

use crate::mission::{Mission, RobotTrack};
use decode::{Channels, RobotChannels};
use framing::check_framing;

/// What was kept of a recording cut short: every message of its complete chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Truncated {
    /// The messages read.
    pub messages: u64,
    /// Where its complete records end, bytes from the start.
    pub complete_bytes: usize,
    /// The file's length, bytes.
    pub bytes: usize,
}

impl std::fmt::Display for Truncated {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "truncated after {} messages (its complete chunks end at byte {} of {})",
            self.messages, self.complete_bytes, self.bytes
        )
    }
}

/// Reads a whole recording, or what is complete of one cut short. `source` names it in messages
/// and, for one cut short, becomes "`source` (truncated after N messages)".
pub fn read(source: &str, bytes: &[u8]) -> Result<Mission, String> {
    if bytes.is_empty() {
        return Err(format!(
            "{source}: the file is empty (0 bytes), not a recording"
        ));
    }
    let complete = check_framing(bytes).map_err(|e| format!("{source}: damaged recording: {e}"))?;
    let kept = &bytes[..complete.unwrap_or(bytes.len()).min(bytes.len())];
    let channels = decode::channels(source, kept, complete.is_some())?;
    let truncated = complete.map(|n| Truncated {
        messages: channels.messages,
        complete_bytes: n,
        bytes: bytes.len(),
    });
    match (assemble(source, channels), truncated) {
        (Ok(mut m), Some(t)) => {
            m.source = format!("{source} ({})", t.short());
            m.truncated = Some(t);
            Ok(m)
        }
        (Ok(m), None) => Ok(m),
        (Err(e), Some(t)) => Err(format!("{source}: {t}; what is left cannot be shown: {e}")),
        (Err(e), None) => Err(e),
    }
}

impl Truncated {
    /// "truncated after N messages".
    fn short(&self) -> String {
        format!("truncated after {} messages", self.messages)
    }
}

/// The mission the channels of recording `source` hold.
fn assemble(source: &str, channels: Channels) -> Result<Mission, String> {
    let Channels {
        scenario,
        robots,
        truth,
        radio_events,
        first_ns,
        end_ns,
        messages: _,
    } = channels;
    let end_ns = end_ns.saturating_sub(epoch_of(first_ns));
    let scenario = scenario.ok_or_else(|| {
        format!(
            "{source} has no /scenario channel (it was written by an older mdlsim); \
             record it again with `mdlsim run --record` to view it"
        )
    })?;
    let truth = truth.ok_or_else(|| format!("{source} has no /truth grid"))?;
    let tdt = scenario.tdt_kind().map_err(|e| e.to_string())?;
    let grid_spec = scenario.grid().map_err(|e| e.to_string())?;
    truth
        .spec
        .ensure_same(&grid_spec)
        .map_err(|e| format!("{source}: /truth is not on the scenario's grid: {e}"))?;
    if robots.len() != scenario.robots.len() {
        return Err(format!(
            "{source}: the recording has {} robot(s), its scenario {}",
            robots.len(),
            scenario.robots.len()
        ));
    }
    // Channels are paired with the scenario's robots by number, so the numbers must be 0..n.
    if let Some((k, _)) = robots.iter().enumerate().find(|(k, (i, _))| *k != **i) {
        return Err(format!(
            "{source}: the recording has channels of robot {} but none of robot {k}; its \
             scenario's robots are numbered 0 to {}",
            robots.keys().nth(k).copied().unwrap_or(k),
            scenario.robots.len().saturating_sub(1)
        ));
    }
    let mut tracks = Vec::new();
    let mut odometry = None;
    // The fixes are re-applied as each robot applied them: with its own engine.
    let engines = scenario
        .engines(&scenario.tdt, &mut odometry)
        .map_err(|e| e.to_string())?;
    for (i, ((entry, (_, ch)), own)) in scenario.robots.iter().zip(robots).zip(&engines).enumerate()
    {
        tracks.push(track(source, i, entry.robot_spec(), ch, &grid_spec, own)?);
    }
    let odometry = odometry.unwrap_or_else(|| scenario.odometry_models());
    Ok(Mission {
        source: source.to_string(),
        scenario,
        grid: grid_spec,
        truth,
        tdt,
        odometry,
        robots: tracks,
        duration: seconds(end_ns / NS_PER_MICROSECOND),
        radio_events,
        truncated: None,
    })
}

/// Robot `i`'s track from its channels `ch`: the log rebuilt statement by statement with the
/// recorded fixes re-applied where they were taken, corrected with `tdt`, and its path.
fn track(
    source: &str,
    i: usize,
    spec: RobotSpec,
    mut ch: RobotChannels,
    grid_spec: &GridSpec,
    tdt: &TdtKind,
) -> Result<RobotTrack, String> {
    let (statements_topic, fixes_topic) = (RobotTopic::Statements.of(i), RobotTopic::Fixes.of(i));
    // The viewer looks cells of the mission's grid up in this map.
    if let Some(g) = &ch.global {
        g.spec.ensure_same(grid_spec).map_err(|e| {
            format!(
                "{source}: {} is not on the scenario's grid: {e}",
                RobotTopic::Global.of(i)
            )
        })?;
    }
    let painter = Painter::new(&spec).map_err(|e| format!("robot {i}: {e}"))?;
    ch.statements.sort_by_key(|(index, _, _)| *index);
    ch.fixes.sort_by_key(|(at, _)| *at);
    let mut log = MdlLog::new();
    let mut fixes = ch.fixes.iter().peekable();
    // Ground truth only when every statement carries it (recordings before it carry none).
    let mut true_locations = Some(Vec::with_capacity(ch.statements.len()));
    for (k, (index, mut m, truth)) in ch.statements.into_iter().enumerate() {
        if index != k as u64 {
            return Err(format!("{statements_topic}: statement {k} is missing"));
        }
        true_locations = true_locations.zip(truth).map(|(mut all, t)| {
            all.push(t);
            all
        });
        m.corfac.pose = None;
        log.append(m)
            .map_err(|e| format!("{statements_topic}: {e}"))?;
        while let Some((at, fixed)) = fixes.next_if(|(at, _)| *at == k) {
            log.apply_fix(*at, *fixed, tdt)
                .map_err(|e| format!("{fixes_topic}: {e}"))?;
        }
    }
    if let Some((at, _)) = fixes.next() {
        return Err(format!(
            "{fixes_topic}: a fix at statement {at} lies past the log's end"
        ));
    }
    let path = ch
        .true_poses
        .iter()
        .zip(&ch.believed)
        .map(|((time, true_pose), (_, believed))| PathSample {
            time: *time,
            true_pose: *true_pose,
            believed: *believed,
        })
        .collect();
    Ok(RobotTrack {
        spec,
        painter,
        log,
        path,
        global_at_end: ch.global,
        true_locations,
    })
}
