//! The JSON Schemas of mdlsim's own channels (`mdlsim.*`), and the radio event message: what
//! Foxglove's well-known types do not describe (statements, fixes, the scenario, the radio).

use mdl_sim::clock::seconds;
use mdl_sim::radio::{Destination, RadioEvent, RadioEventKind};
use serde_json::{json, Value};

const NUM: &str = r#"{"type": "number"}"#;

pub(super) fn schema_statement() -> Value {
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

pub(super) fn schema_perceived() -> Value {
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

pub(super) fn schema_fix() -> Value {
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

pub(super) fn schema_true_pose() -> Value {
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

pub(super) fn schema_believed() -> Value {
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

pub(super) fn schema_scenario() -> Value {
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

pub(super) fn schema_radio_event() -> Value {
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

pub(super) fn radio_event_message(e: &RadioEvent) -> Value {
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

pub(super) fn schema_radio() -> Value {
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

pub(super) fn schema_coverage() -> Value {
    json!({
        "title": "mdlsim.Coverage",
        "description": "The corrected local map at one of its snapshots, scored against the truth",
        "type": "object",
        "properties": {
            "time": seconds_schema(),
            "cov_corrected": {"type": "number", "description": "Cov (Eq. 36) of the map: 0 is perfect, lower is better"},
            "known_cells": {"type": "integer", "minimum": 0, "description": "Cells the map knows"},
        },
        "required": ["time", "cov_corrected", "known_cells"],
    })
}
