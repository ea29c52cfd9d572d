//! `run --record FILE.mcap`: one mission as an MCAP recording for Foxglove and the `mcap` tools.
//!
//! Every channel carries JSON messages (message encoding `json`) described by a small JSON Schema
//! (schema encoding `jsonschema`). Time is the mission clock: a message's log time (and publish
//! time, the same) is its instant in nanoseconds from the mission's start (not the Unix epoch), so
//! seconds × 10⁹; the mission's instants are whole microseconds, so every log time is a whole number
//! of microseconds × 1000. The `time` fields of the messages are the same instant in seconds (a
//! JSON number).
//!
//! | topic | messages |
//! |---|---|
//! | `/robot<i>/statements` | every statement of robot i's log, with its index, the pose correction painting applies to it and the robot's true location `[x, y]` when it took it (ground truth) |
//! | `/robot<i>/pose/perceived` | the pose recorded in each statement that has a location (x, y, theta) |
//! | `/robot<i>/fixes` | each applied fix, at the time of the statement it was taken at |
//! | `/robot<i>/pose/true` | the true pose (ground truth) at 0 s and at every instant it changed (a command's completion, a kill) |
//! | `/robot<i>/pose/believed` | the robot's belief of its pose, corrected by every fix so far, at the same instants |
//! | `/robot<i>/map/local_corrected`, `/robot<i>/map/global` | one `foxglove.Grid` snapshot at the mission's end (its duration, seconds) |
//! | `/truth` | the ground truth as one `foxglove.Grid` at the mission's end |
//! | `/scenario` | the scenario the mission ran (TOML, overrides and seed applied) at 0 s, so a viewer can repaint the logs with each robot's sensor geometry |
//! | `/radio/counters` | one message at the mission's end with the radio's totals |
//! | `/radio/events` | every send, and what happened to each copy: lost, out of range, or delivered (with the true corruption flag) |
//!
//! Grids have two UINT8 fields interleaved per cell (cell stride 2): `occupancy` (band b1, 0 free …
//! 255 occupied) and `known` (band b2, 0 or 1; the truth is known everywhere). Rows run along +y
//! from the grid's lower-left corner, which is the grid pose, in frame `map`.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{Context, Result};
use base64::Engine as _;
use mdl_agents::recording::{
    log_time_ns, log_time_ns_of_micros, RobotTopic, RADIO_COUNTERS, RADIO_EVENTS, SCENARIO, TRUTH,
};
use mdl_agents::{MissionResult, Scenario};
use mdl_core::GridSpec;
use mdl_sim::clock::seconds;
use mdl_sim::radio::{Destination, RadioEvent, RadioEventKind};
use serde_json::{json, Value};

const NUM: &str = r#"{"type": "number"}"#;

fn schema_statement() -> Value {
    json!({
        "title": "mdlsim.Statement",
        "description": "One Map Description Statement (Eq. 19) of a robot's log",
        "type": "object",
        "properties": {
            "index": {"type": "integer", "minimum": 0, "description": "Position in the log"},
            "time": seconds_schema(),
            "statement": {"type": "object", "description": "The statement: time (seconds), position, action_reaction, brush, corfac"},
            "effective_pose_correction": pose_correction_schema(),
            "true_location": {
                "type": "array",
                "items": {"type": "number"},
                "minItems": 2,
                "maxItems": 2,
                "description": "[x, y]: where the robot truly was when it took the statement (ground truth)",
            },
        },
        "required": ["index", "time", "statement", "effective_pose_correction", "true_location"],
    })
}

/// A `time` field: seconds of mission clock from the mission's start.
fn seconds_schema() -> Value {
    json!({"type": "number", "minimum": 0, "description": "Seconds of mission clock from the mission's start"})
}

fn pose_correction_schema() -> Value {
    let n: Value = serde_json::from_str(NUM).expect("valid JSON");
    json!({
        "type": "object",
        "properties": {"dx": n, "dy": n, "dtheta": n},
    })
}

fn schema_perceived() -> Value {
    json!({
        "title": "mdlsim.PerceivedPose",
        "description": "The pose a statement records (the robot's belief, uncorrected)",
        "type": "object",
        "properties": {
            "index": {"type": "integer", "minimum": 0},
            "x": {"type": "number"},
            "y": {"type": "number"},
            "theta": {"type": ["number", "null"], "description": "Radians, counter-clockwise from +x; null when not recorded"},
        },
        "required": ["index", "x", "y"],
    })
}

fn schema_fix() -> Value {
    json!({
        "title": "mdlsim.AppliedFix",
        "description": "A fix applied to the log: the registry point and the correction it caused",
        "type": "object",
        "properties": {
            "fix": {"type": "integer", "minimum": 0, "description": "Order of the fix"},
            "at": {"type": "integer", "minimum": 0, "description": "Statement index of the registry point"},
            "fixed": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "rotation": {"type": "number"}}},
            "delta": pose_correction_schema(),
            "total": pose_correction_schema(),
            "block_start": {"type": "integer", "minimum": 0},
        },
        "required": ["fix", "at", "fixed", "delta", "total", "block_start"],
    })
}

fn schema_true_pose() -> Value {
    json!({
        "title": "mdlsim.TruePose",
        "description": "Where the robot really was (ground truth), from this time until the next message",
        "type": "object",
        "properties": {
            "time": seconds_schema(),
            "x": {"type": "number"},
            "y": {"type": "number"},
            "heading": {"type": "number", "description": "Radians, unwrapped"},
            "config": {"type": "integer"},
            "alive": {"type": "boolean"},
        },
    })
}

fn schema_believed() -> Value {
    json!({
        "title": "mdlsim.BelievedPose",
        "description": "Where the robot believed it was, corrected by every fix so far, from this time until the next message",
        "type": "object",
        "properties": {
            "time": seconds_schema(),
            "x": {"type": "number"},
            "y": {"type": "number"},
            "heading": {"type": "number", "description": "Radians, counter-clockwise from +x"},
        },
        "required": ["time", "x", "y", "heading"],
    })
}

fn schema_scenario() -> Value {
    json!({
        "title": "mdlsim.Scenario",
        "description": "The scenario the mission ran, as TOML (overrides and seed applied)",
        "type": "object",
        "properties": {
            "name": {"type": "string"},
            "toml": {"type": "string", "description": "The scenario file format of docs/scenarios.md"},
        },
        "required": ["name", "toml"],
    })
}

fn schema_radio_event() -> Value {
    let n = json!({"type": "integer", "minimum": 0});
    json!({
        "title": "mdlsim.RadioEvent",
        "description": "One radio event: a send, or what happened to one copy of a message",
        "type": "object",
        "properties": {
            "time": seconds_schema(), "from": n, "seq": n,
            "event": {"enum": ["sent", "lost", "out_of_range", "delivered"]},
            "to": {"type": ["integer", "string"], "description": "Recipient id, or \"broadcast\" on a send"},
            "bytes": {"type": "integer", "minimum": 0, "description": "Payload size, on a send"},
            "corrupted": {"type": "boolean", "description": "Ground truth, on a delivery"},
        },
        "required": ["time", "from", "seq", "event", "to"],
    })
}

fn radio_event_message(e: &RadioEvent) -> Value {
    let (time, from, seq) = (seconds(e.at_us), e.from, e.seq);
    match e.kind {
        RadioEventKind::Sent { to, bytes } => {
            let to = match to {
                Destination::Broadcast => json!("broadcast"),
                Destination::Robot(id) => json!(id),
            };
            json!({"time": time, "from": from, "seq": seq, "event": "sent", "to": to, "bytes": bytes})
        }
        RadioEventKind::Lost { to } => {
            json!({"time": time, "from": from, "seq": seq, "event": "lost", "to": to})
        }
        RadioEventKind::OutOfRange { to } => {
            json!({"time": time, "from": from, "seq": seq, "event": "out_of_range", "to": to})
        }
        RadioEventKind::Delivered { to, corrupted } => json!({
            "time": time, "from": from, "seq": seq, "event": "delivered", "to": to, "corrupted": corrupted,
        }),
    }
}

fn schema_radio() -> Value {
    let n = json!({"type": "integer", "minimum": 0});
    json!({
        "title": "mdlsim.RadioCounters",
        "description": "The radio's totals over the mission",
        "type": "object",
        "properties": {
            "sent": n, "delivered": n, "lost": n, "corrupted": n, "out_of_range": n,
        },
    })
}

/// The JSON Schema of `foxglove.Grid` (as the foxglove/schemas repository publishes it, trimmed of
/// descriptions).
fn schema_grid() -> Value {
    let n: Value = serde_json::from_str(NUM).expect("valid JSON");
    let uint = json!({"type": "integer", "minimum": 0});
    let numeric_types: Vec<Value> = [
        "UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64",
    ]
    .iter()
    .enumerate()
    .map(|(i, t)| json!({"title": t, "const": i}))
    .collect();
    json!({
        "title": "foxglove.Grid",
        "description": "A 2D grid of data",
        "$comment": "Generated by https://github.com/foxglove/schemas",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object", "title": "time",
                "properties": {
                    "sec": {"type": "integer", "minimum": 0},
                    "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
                },
            },
            "frame_id": {"type": "string"},
            "pose": {
                "title": "foxglove.Pose", "type": "object",
                "properties": {
                    "position": {"title": "foxglove.Vector3", "type": "object",
                        "properties": {"x": n, "y": n, "z": n}},
                    "orientation": {"title": "foxglove.Quaternion", "type": "object",
                        "properties": {"x": n, "y": n, "z": n, "w": n}},
                },
            },
            "column_count": uint,
            "cell_size": {"title": "foxglove.Vector2", "type": "object",
                "properties": {"x": n, "y": n}},
            "row_stride": uint,
            "cell_stride": uint,
            "fields": {
                "type": "array",
                "items": {
                    "title": "foxglove.PackedElementField", "type": "object",
                    "properties": {
                        "name": {"type": "string"},
                        "offset": uint,
                        "type": {"title": "foxglove.NumericType", "oneOf": numeric_types},
                    },
                },
            },
            "data": {"type": "string", "contentEncoding": "base64"},
        },
    })
}

/// A `foxglove.Grid` message of one map: b1 and b2 interleaved, row 0 at the bottom.
/// `log_time` (nanoseconds from the mission's start) is the grid's timestamp too.
fn grid_message(spec: &GridSpec, occupancy: &[u8], known: Option<&[u8]>, log_time: u64) -> Value {
    let mut data = Vec::with_capacity(occupancy.len() * 2);
    for (i, &o) in occupancy.iter().enumerate() {
        data.push(o);
        data.push(known.map_or(1, |k| k[i]));
    }
    json!({
        "timestamp": {"sec": log_time / 1_000_000_000, "nsec": log_time % 1_000_000_000},
        "frame_id": "map",
        "pose": {
            "position": {"x": spec.origin_x, "y": spec.origin_y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
        "column_count": spec.width,
        "cell_size": {"x": spec.resolution, "y": spec.resolution},
        "row_stride": spec.width as u64 * 2,
        "cell_stride": 2,
        "fields": [
            {"name": "occupancy", "offset": 0, "type": 1},
            {"name": "known", "offset": 1, "type": 1},
        ],
        "data": base64::engine::general_purpose::STANDARD.encode(&data),
    })
}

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

    /// Queues `body` on `channel` at `log_time` (nanoseconds from the mission's start).
    fn push(&mut self, channel: u16, log_time: u64, body: Value) {
        self.pending.push(Pending {
            channel,
            log_time,
            body,
        });
    }

    /// Writes every pending message in log time order (stable, so equal times keep the order
    /// they were pushed in), with per-channel sequence numbers from 0.
    fn finish(mut self) -> Result<()> {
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
    record_into(file, s, r).with_context(|| format!("cannot write {}", path.display()))
}

fn record_into(file: std::fs::File, s: &Scenario, r: &MissionResult) -> Result<()> {
    // Uncompressed chunks: the browser viewer reads recordings with the mcap crate built without
    // its C compression libraries, which do not build for wasm32.
    let writer = mcap::WriteOptions::new()
        .compression(None)
        .library(concat!("mdlsim ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))?;
    let mut rec = Recorder {
        writer,
        pending: Vec::new(),
    };
    // The snapshots at the mission's end: its duration, on the clock's microsecond grid.
    let end = log_time_ns(r.duration);
    let scenario = rec.channel(SCENARIO, &schema_scenario())?;
    rec.push(
        scenario,
        0,
        json!({"name": s.name, "toml": s.to_toml_string()}),
    );
    let grid = schema_grid();
    for (i, x) in r.robots.iter().enumerate() {
        record_robot(&mut rec, i, x, &grid, end)?;
    }
    let truth = rec.channel(TRUTH, &grid)?;
    rec.push(
        truth,
        end,
        grid_message(&r.truth.spec, &r.truth.occupied, None, end),
    );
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
    rec.finish()
}

/// Robot `i`'s channels: its statements and perceived poses at their times, its fixes, its true
/// and believed path, and its corrected local and global maps at the mission's `end`.
fn record_robot<W: std::io::Write + std::io::Seek>(
    rec: &mut Recorder<W>,
    i: usize,
    x: &mdl_agents::RobotResult,
    grid: &Value,
    end: u64,
) -> Result<()> {
    let statements = rec.channel(&RobotTopic::Statements.of(i), &schema_statement())?;
    let perceived = rec.channel(&RobotTopic::PerceivedPose.of(i), &schema_perceived())?;
    let fixes = rec.channel(&RobotTopic::Fixes.of(i), &schema_fix())?;
    let true_pose = rec.channel(&RobotTopic::TruePose.of(i), &schema_true_pose())?;
    let believed = rec.channel(&RobotTopic::BelievedPose.of(i), &schema_believed())?;
    let corrected = rec.channel(&RobotTopic::LocalCorrected.of(i), grid)?;
    let global = rec.channel(&RobotTopic::Global.of(i), grid)?;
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
    for p in &x.path {
        let at = log_time_ns(p.time);
        let t = p.true_pose;
        rec.push(
            true_pose,
            at,
            json!({"time": p.time, "x": t.x, "y": t.y, "heading": t.heading, "config": t.config, "alive": t.alive}),
        );
        let b = p.believed;
        rec.push(
            believed,
            at,
            json!({"time": p.time, "x": b.x, "y": b.y, "heading": b.heading}),
        );
    }
    let v = x.corrected.view();
    rec.push(
        corrected,
        end,
        grid_message(v.spec, v.occupancy, Some(v.known), end),
    );
    let v = x.global.view();
    rec.push(
        global,
        end,
        grid_message(v.spec, v.occupancy, Some(v.known), end),
    );
    Ok(())
}
