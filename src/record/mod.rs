//! `run --record FILE.mcap`: one mission as an MCAP recording for Foxglove and the `mcap` tools.
//!
//! Every channel carries JSON messages (message encoding `json`) described by a JSON Schema
//! (schema encoding `jsonschema`): Foxglove's well-known `foxglove.*` schemas as it publishes them
//! (descriptions left out) where one fits, so Foxglove draws them as they are, and mdlsim's own
//! `mdlsim.*` schemas for what only mdlsim reads. A message's log time (and publish time, the same)
//! is its instant of mission clock in nanoseconds plus a fixed epoch,
//! [`LOG_TIME_EPOCH_NS`](mdl_agents::recording::LOG_TIME_EPOCH_NS) (2001-01-01T00:00:00Z): never
//! the wall clock, so one scenario and seed give the same file byte for byte. The mission's
//! instants are whole microseconds, so every log time is too. The `timestamp` of a `foxglove.*`
//! message is its log time as `{sec, nsec}`; the `time` fields of the `mdlsim.*` messages are
//! seconds of mission clock from the mission's start (a JSON number).
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/robot<i>/statements` | `mdlsim.Statement` | every statement of robot i's log, with its index, the pose correction painting applies to it and the robot's true location `[x, y]` when it took it (ground truth) |
//! | `/robot<i>/pose/perceived` | `mdlsim.PerceivedPose` | the pose recorded in each statement that has a location (x, y, theta) |
//! | `/robot<i>/fixes` | `mdlsim.AppliedFix` | each applied fix, at the time of the statement it was taken at |
//! | `/robot<i>/pose/true` | `mdlsim.TruePose` | the true pose (ground truth) at 0 s and at every instant it changed (a command's completion, a kill) |
//! | `/robot<i>/pose/believed` | `mdlsim.BelievedPose` | the robot's belief of its pose, corrected by every fix so far, at the same instants |
//! | `/robot<i>/pose/true_foxglove`, `/robot<i>/pose/believed_foxglove` | `foxglove.PoseInFrame` | the same two poses in frame `map`, at the same instants |
//! | `/tf` | `foxglove.FrameTransform` | `map` → `robot<i>/true` and `map` → `robot<i>/believed` for every robot, at the same instants |
//! | `/robot<i>/scene` | `foxglove.SceneUpdate` | robot i drawn whole at every instant its pose changed, it applied a fix or a waypoint answered: its true and believed body and heading, both paths so far (at most 256 points each), its fixes and the waypoints' locked positions so far |
//! | `/robot<i>/sonar` | `foxglove.SceneUpdate` | the cones of each sonar ring scan, out to the echo (red) or the transducer's range (grey), from the robot's true pose |
//! | `/robot<i>/map/local_corrected` | `foxglove.Grid` | the corrected local map as it stood (the fixes so far re-applied): every 10 s of mission clock with something new, at each fix and at the mission's end (thinned, with a note, past 64 MiB of snapshots) |
//! | `/robot<i>/coverage` | `mdlsim.Coverage` | each snapshot's Cov and known cells: the last is the summary's Cov corr. |
//! | `/robot<i>/map/global` | `foxglove.Grid` | one snapshot at the mission's end |
//! | `/truth` | `foxglove.Grid` | the ground truth at 0 s and, if it changed (moving obstacles), the truth the maps were scored against at the mission's end |
//! | `/scenario` | `mdlsim.Scenario` | the scenario the mission ran (TOML, overrides and seed applied) at 0 s, so a viewer can repaint the logs with each robot's sensor geometry |
//! | `/radio/counters` | `mdlsim.RadioCounters` | one message at the mission's end with the radio's totals |
//! | `/radio/events` | `mdlsim.RadioEvent` | every send, and what happened to each copy: lost, out of range, or delivered (with the true corruption flag) |
//!
//! Grids have two UINT8 fields interleaved per cell (cell stride 2): `occupancy` (band b1, 0 free …
//! 255 occupied) and `known` (band b2, 0 or 1; the truth is known everywhere). Rows run along +y
//! from the grid's lower-left corner, which is the grid pose, in frame `map`.
//!
//! The file is written in uncompressed chunks of about [`CHUNK_BYTES`], each message in log time
//! order, with the summary section's indexes; a file cut short keeps every complete chunk. A
//! metadata record `mdlsim` names the epoch, the snapshot period and any thinning.

mod foxglove;
mod scene;
mod schemas;
mod snapshots;

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{Context, Result};
use mdl_agents::recording::{
    log_time_ns, log_time_ns_of_micros, RobotTopic, LOG_TIME_EPOCH_NS, RADIO_COUNTERS,
    RADIO_EVENTS, SCENARIO, TF, TRUTH,
};
use mdl_agents::{MissionResult, RobotResult, Scenario};
use mdl_core::tdt::TdtKind;
use mdl_sim::clock::micros;
use serde_json::{json, Value};

use foxglove::{frame_transform, grid_message, pose_in_frame};
use schemas::*;
use snapshots::Plan;

/// The target size of a chunk, bytes: a chunk is closed once it passes this, so a file cut short
/// loses at most this much and one message.
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// One message waiting to be written: channel id, log time (ns), JSON body.
struct Pending {
    channel: u16,
    log_time: u64,
    body: Value,
}

struct Recorder<W: std::io::Write + std::io::Seek> {
    writer: mcap::Writer<W>,
    pending: Vec<Pending>,
}

impl<W: std::io::Write + std::io::Seek> Recorder<W> {
    fn channel(&mut self, topic: &str, schema: &Value) -> Result<u16> {
        let name = schema["title"].as_str().expect("every schema has a title");
        let schema_id = self.writer.add_schema(
            name,
            "jsonschema",
            serde_json::to_string(schema)?.as_bytes(),
        )?;
        Ok(self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())?)
    }

    /// Queues `body` on `channel` at `log_time` (nanoseconds from the Unix epoch).
    fn push(&mut self, channel: u16, log_time: u64, body: Value) {
        self.pending.push(Pending {
            channel,
            log_time,
            body,
        });
    }

    /// Writes every pending message in log time order (stable, so equal times keep the order
    /// they were pushed in), with per-channel sequence numbers from 0, then `metadata`.
    fn finish(mut self, metadata: BTreeMap<String, String>) -> Result<()> {
        self.pending.sort_by_key(|p| p.log_time);
        let mut sequence: BTreeMap<u16, u32> = BTreeMap::new();
        for p in &self.pending {
            let seq = sequence.entry(p.channel).or_insert(0);
            let t = p.log_time;
            self.writer.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: p.channel,
                    sequence: *seq,
                    log_time: t,
                    publish_time: t,
                },
                serde_json::to_string(&p.body)?.as_bytes(),
            )?;
            *seq += 1;
        }
        self.writer.write_metadata(&mcap::records::Metadata {
            name: "mdlsim".into(),
            metadata,
        })?;
        self.writer.finish()?;
        // The last buffered bytes reach the file only here; dropping the buffer instead would
        // lose a write error (a full disk) and leave a truncated recording behind a success.
        self.writer
            .into_inner()
            .flush()
            .context("cannot flush the recording")?;
        Ok(())
    }
}

/// Writes the mission as an MCAP file at `path`.
pub fn write_recording(path: &Path, s: &Scenario, r: &MissionResult) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    // Any failed write below (a full disk) names the file.
    record_into(BufWriter::new(file), s, r, &mut |note| {
        crate::output::note(note)
    })
    .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes the mission as MCAP into `out`, telling `note` what it had to leave out.
fn record_into<W: std::io::Write + std::io::Seek>(
    out: W,
    s: &Scenario,
    r: &MissionResult,
    note: &mut dyn FnMut(&str),
) -> Result<()> {
    // Uncompressed chunks: the browser viewer reads recordings with the mcap crate built without
    // its C compression libraries, which do not build for wasm32.
    let writer = mcap::WriteOptions::new()
        .compression(None)
        .chunk_size(Some(CHUNK_BYTES))
        .library(concat!("mdlsim ", env!("CARGO_PKG_VERSION")))
        .create(out)?;
    let mut rec = Recorder {
        writer,
        pending: Vec::new(),
    };
    // The snapshots at the mission's end: its duration, on the clock's microsecond grid.
    let end = log_time_ns(r.duration);
    let start = log_time_ns(0.0);
    let scenario = rec.channel(SCENARIO, &schema_scenario())?;
    rec.push(
        scenario,
        start,
        json!({"name": s.name, "toml": s.to_toml_string()}),
    );
    let grid = foxglove::schema(foxglove::GRID);
    let truth = rec.channel(TRUTH, &grid)?;
    let spec = &r.truth.spec;
    let at_start = s.world.truth(*spec, 0.0)?;
    rec.push(
        truth,
        start,
        grid_message(spec, &at_start.occupied, None, start),
    );
    if at_start.occupied != r.truth.occupied {
        rec.push(truth, end, grid_message(spec, &r.truth.occupied, None, end));
    }
    let tf = rec.channel(TF, &foxglove::schema(foxglove::FRAME_TRANSFORM))?;
    let engines = s.engines(&s.tdt, &mut None)?;
    let plan = Plan::new(&r.robots, spec, micros(r.duration));
    if let Some(text) = plan.thinned() {
        note(&text);
    }
    for (i, x) in r.robots.iter().enumerate() {
        record_log(&mut rec, i, x, end)?;
        record_path(&mut rec, i, x, tf)?;
        record_scene(&mut rec, i, x)?;
        let engine = engines.get(i).context("a robot without a TDT engine")?;
        let maps = (engine, plan.instants.get(i).map_or(&[][..], Vec::as_slice));
        record_maps(&mut rec, i, x, r, maps, end)?;
    }
    let radio = rec.channel(RADIO_COUNTERS, &schema_radio())?;
    rec.push(radio, end, serde_json::to_value(r.radio)?);
    let radio_events = rec.channel(RADIO_EVENTS, &schema_radio_event())?;
    for e in &r.radio_events {
        rec.push(
            radio_events,
            log_time_ns_of_micros(e.at_us),
            radio_event_message(e),
        );
    }
    let metadata = [
        ("log_time_epoch_ns", LOG_TIME_EPOCH_NS.to_string()),
        ("log_time_epoch", "2001-01-01T00:00:00Z".to_string()),
        (
            "map_snapshot_period_s",
            snapshots::PERIOD_US.div_ceil(1_000_000).to_string(),
        ),
        (
            "map_snapshots_thinned",
            plan.thinned().unwrap_or_else(|| "no".into()),
        ),
    ];
    rec.finish(
        metadata
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

/// Robot `i`'s log: its statements and perceived poses at their times, and its fixes at the times
/// of the statements they were taken at (`end` for one past the log, which cannot happen).
fn record_log<W: std::io::Write + std::io::Seek>(
    rec: &mut Recorder<W>,
    i: usize,
    x: &RobotResult,
    end: u64,
) -> Result<()> {
    let statements = rec.channel(&RobotTopic::Statements.of(i), &schema_statement())?;
    let perceived = rec.channel(&RobotTopic::PerceivedPose.of(i), &schema_perceived())?;
    let fixes = rec.channel(&RobotTopic::Fixes.of(i), &schema_fix())?;
    let log = &x.log;
    anyhow::ensure!(
        x.true_locations.len() == log.len(),
        "robot {i} has {} statements but {} true locations",
        log.len(),
        x.true_locations.len()
    );
    for (k, (m, truth)) in log.statements().iter().zip(&x.true_locations).enumerate() {
        let time = m.time.0;
        let at = log_time_ns(time);
        rec.push(
            statements,
            at,
            json!({
                "index": k,
                "time": time,
                "statement": m,
                "effective_pose_correction": log.effective_pose_correction(k),
                "true_location": truth,
            }),
        );
        if let Some(loc) = m.position.location {
            rec.push(
                perceived,
                at,
                json!({"index": k, "x": loc.x, "y": loc.y, "theta": m.position.rotation}),
            );
        }
    }
    for (n, f) in log.applied_fixes().iter().enumerate() {
        let at = log.get(f.point.at).map_or(end, |m| log_time_ns(m.time.0));
        rec.push(
            fixes,
            at,
            json!({
                "fix": n,
                "at": f.point.at,
                "fixed": f.point.fixed,
                "delta": f.delta,
                "total": f.total,
                "block_start": f.block_start,
            }),
        );
    }
    Ok(())
}

/// Robot `i`'s true and believed path: as mdlsim's poses, as Foxglove poses, and as its frames on
/// channel `tf`.
fn record_path<W: std::io::Write + std::io::Seek>(
    rec: &mut Recorder<W>,
    i: usize,
    x: &RobotResult,
    tf: u16,
) -> Result<()> {
    let true_pose = rec.channel(&RobotTopic::TruePose.of(i), &schema_true_pose())?;
    let believed = rec.channel(&RobotTopic::BelievedPose.of(i), &schema_believed())?;
    let in_frame = foxglove::schema(foxglove::POSE_IN_FRAME);
    let true_fox = rec.channel(&RobotTopic::TruePoseInFrame.of(i), &in_frame)?;
    let believed_fox = rec.channel(&RobotTopic::BelievedPoseInFrame.of(i), &in_frame)?;
    let (true_frame, believed_frame) = (format!("robot{i}/true"), format!("robot{i}/believed"));
    for p in &x.path {
        let at = log_time_ns(p.time);
        let t = p.true_pose;
        rec.push(
            true_pose,
            at,
            json!({"time": p.time, "x": t.x, "y": t.y, "heading": t.heading, "config": t.config, "alive": t.alive}),
        );
        rec.push(true_fox, at, pose_in_frame(at, t.x, t.y, t.heading));
        rec.push(
            tf,
            at,
            frame_transform(at, &true_frame, t.x, t.y, t.heading),
        );
        let b = p.believed;
        rec.push(
            believed,
            at,
            json!({"time": p.time, "x": b.x, "y": b.y, "heading": b.heading}),
        );
        rec.push(believed_fox, at, pose_in_frame(at, b.x, b.y, b.heading));
        rec.push(
            tf,
            at,
            frame_transform(at, &believed_frame, b.x, b.y, b.heading),
        );
    }
    Ok(())
}

/// Robot `i` drawn for Foxglove: its scene and its sonar cones.
fn record_scene<W: std::io::Write + std::io::Seek>(
    rec: &mut Recorder<W>,
    i: usize,
    x: &RobotResult,
) -> Result<()> {
    let update = foxglove::schema(foxglove::SCENE_UPDATE);
    let scene = rec.channel(&RobotTopic::Scene.of(i), &update)?;
    let sonar = rec.channel(&RobotTopic::Sonar.of(i), &update)?;
    for (at, body) in scene::scene(i, x) {
        rec.push(scene, at, body);
    }
    for (at, body) in scene::sonar(i, x) {
        rec.push(sonar, at, body);
    }
    Ok(())
}

/// Robot `i`'s maps: the corrected local map at each of its snapshot instants (`maps`: its TDT
/// engine and the instants) with its coverage, and its global map at the mission's `end`.
fn record_maps<W: std::io::Write + std::io::Seek>(
    rec: &mut Recorder<W>,
    i: usize,
    x: &RobotResult,
    r: &MissionResult,
    (engine, instants): (&TdtKind, &[u64]),
    end: u64,
) -> Result<()> {
    let grid = foxglove::schema(foxglove::GRID);
    let corrected = rec.channel(&RobotTopic::LocalCorrected.of(i), &grid)?;
    let coverage = rec.channel(&RobotTopic::Coverage.of(i), &schema_coverage())?;
    let global = rec.channel(&RobotTopic::Global.of(i), &grid)?;
    let spec = *x.corrected.spec();
    let all = snapshots::snapshots(x, engine, spec, &r.truth, instants)
        .with_context(|| format!("robot {i}'s map snapshots"))?;
    for snap in all {
        let at = log_time_ns_of_micros(snap.us);
        rec.push(corrected, at, snap.grid);
        rec.push(
            coverage,
            at,
            json!({"time": snapshots::time_of(snap.us), "cov_corrected": snap.cov, "known_cells": snap.known_cells}),
        );
    }
    let v = x.global.view();
    rec.push(
        global,
        end,
        grid_message(v.spec, v.occupancy, Some(v.known), end),
    );
    Ok(())
}
