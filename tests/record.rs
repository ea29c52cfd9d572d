//! End to end: `mdlsim run --record` writes an MCAP file that the mcap crate reads back, with the
//! expected channels, schemas and message counts, matching the same mission run through the
//! library.

mod common;

use common::potato;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

/// The documented epoch of log times: 2001-01-01T00:00:00Z, nanoseconds from the Unix epoch.
const EPOCH_NS: u64 = 978_307_200_000_000_000;

/// The log time of an instant of `seconds` of mission clock: nanoseconds from the epoch.
/// The clock counts whole microseconds, so this is exact.
fn ns(seconds: f64) -> u64 {
    let us = (seconds * 1e6).round();
    assert!(
        (us / 1e6 - seconds).abs() <= 1e-9 * seconds.max(1.0),
        "{seconds} s is not a whole number of microseconds"
    );
    EPOCH_NS + us as u64 * 1000
}

fn temp_mcap(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mdlsim-record-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Per topic: schema name, message encoding, and each message's (log time, publish time, JSON).
type Channels = BTreeMap<String, (String, String, Vec<(u64, u64, serde_json::Value)>)>;

fn read_back(bytes: &[u8]) -> Channels {
    let mut out = Channels::new();
    for m in mcap::MessageStream::new(bytes).expect("valid MCAP") {
        let m = m.expect("readable message");
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema", "{}", m.channel.topic);
        let schema_json: serde_json::Value =
            serde_json::from_slice(&schema.data).expect("schema is JSON");
        assert_eq!(schema_json["title"], schema.name.as_str());
        let body: serde_json::Value = serde_json::from_slice(&m.data).unwrap_or_else(|e| {
            panic!("{}: message is not JSON: {e}", m.channel.topic);
        });
        let entry = out.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                schema.name.clone(),
                m.channel.message_encoding.clone(),
                Vec::new(),
            )
        });
        entry.2.push((m.log_time, m.publish_time, body));
    }
    out
}

#[test]
fn run_record_writes_mcap_matching_the_library_run() {
    let path = temp_mcap("potato.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .args(["run", "exp1-potato", "--record"])
        .arg(&path)
        .output()
        .expect("mdlsim runs");
    assert!(
        out.status.success(),
        "mdlsim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).expect("the recording was written");
    let channels = read_back(&bytes);
    let r = potato();
    assert_eq!(r.robots.len(), 1, "exp1-potato has one robot");
    let x = &r.robots[0];
    let end_ns = ns(r.duration);
    assert!(r.duration > 0.0);
    let snapshots = channels
        .get("/robot0/map/local_corrected")
        .map_or(0, |c| c.2.len());
    let sonar_scans = (x.log.statements().iter())
        .filter(|m| {
            matches!(
                m.action_reaction,
                Some(mdl_core::ActionReaction::SonarRing { .. })
            )
        })
        .count();

    let expected: BTreeMap<&str, (&str, usize)> = [
        ("/robot0/statements", ("mdlsim.Statement", x.log.len())),
        (
            "/robot0/pose/perceived",
            (
                "mdlsim.PerceivedPose",
                x.log
                    .statements()
                    .iter()
                    .filter(|m| m.position.location.is_some())
                    .count(),
            ),
        ),
        (
            "/robot0/fixes",
            ("mdlsim.AppliedFix", x.log.applied_fixes().len()),
        ),
        ("/robot0/pose/true", ("mdlsim.TruePose", x.path.len())),
        (
            "/robot0/pose/believed",
            ("mdlsim.BelievedPose", x.path.len()),
        ),
        ("/robot0/map/local_corrected", ("foxglove.Grid", snapshots)),
        ("/robot0/coverage", ("mdlsim.Coverage", snapshots)),
        ("/robot0/map/global", ("foxglove.Grid", 1)),
        (
            "/robot0/pose/true_foxglove",
            ("foxglove.PoseInFrame", x.path.len()),
        ),
        (
            "/robot0/pose/believed_foxglove",
            ("foxglove.PoseInFrame", x.path.len()),
        ),
        ("/tf", ("foxglove.FrameTransform", 2 * x.path.len())),
        ("/robot0/scene", ("foxglove.SceneUpdate", scene_instants(x))),
        ("/robot0/sonar", ("foxglove.SceneUpdate", sonar_scans)),
        ("/truth", ("foxglove.Grid", 1)),
        ("/scenario", ("mdlsim.Scenario", 1)),
        ("/radio/counters", ("mdlsim.RadioCounters", 1)),
        ("/radio/events", ("mdlsim.RadioEvent", r.radio_events.len())),
    ]
    .into_iter()
    .collect();
    assert_eq!(
        channels.keys().map(String::as_str).collect::<Vec<_>>(),
        expected.keys().copied().collect::<Vec<_>>(),
        "topics"
    );
    for (topic, (schema, count)) in &expected {
        let (got_schema, encoding, msgs) = &channels[*topic];
        assert_eq!(got_schema, schema, "{topic}: schema name");
        assert_eq!(encoding, "json", "{topic}: message encoding");
        assert_eq!(msgs.len(), *count, "{topic}: message count");
        for w in msgs.windows(2) {
            assert!(w[0].0 <= w[1].0, "{topic}: log times go back");
        }
        for (log_time, publish_time, _) in msgs {
            assert_eq!(log_time, publish_time, "{topic}");
            assert!(*log_time <= end_ns, "{topic}: message after the end");
        }
    }
    assert!(x.log.len() > 10 && !x.log.applied_fixes().is_empty());

    // Statements: the right index, time, correction and true location, in order, each at its time.
    assert_eq!(x.true_locations.len(), x.log.len());
    for (k, (log_time, _, body)) in channels["/robot0/statements"].2.iter().enumerate() {
        let m = &x.log.statements()[k];
        assert_eq!(body["index"], k as u64, "statement {k}");
        assert_eq!(*log_time, ns(m.time.0), "statement {k}");
        assert_close(
            &body["time"],
            &serde_json::json!(m.time.0),
            &format!("time {k}"),
        );
        assert_close(
            &body["statement"],
            &serde_json::to_value(m).unwrap(),
            &format!("statement {k}"),
        );
        let c = x.log.effective_pose_correction(k);
        assert_close(
            &body["effective_pose_correction"],
            &serde_json::to_value(c).unwrap(),
            &format!("correction {k}"),
        );
        assert_close(
            &body["true_location"],
            &serde_json::json!(x.true_locations[k]),
            &format!("true location {k}"),
        );
    }
    let fixes = &channels["/robot0/fixes"].2;
    for (f, (_, _, body)) in x.log.applied_fixes().iter().zip(fixes) {
        assert_eq!(body["at"], f.point.at as u64);
        assert_close(
            &body["total"],
            &serde_json::to_value(f.total).unwrap(),
            "fix total",
        );
    }

    // Commands take fractions of a second, so most statements fall between whole seconds: the
    // log times keep them (not rounded to seconds).
    let between = channels["/robot0/statements"]
        .2
        .iter()
        .filter(|m| m.0 % 1_000_000_000 != 0)
        .count();
    assert!(
        between > x.log.len() / 2,
        "only {between} of {} statements between whole seconds",
        x.log.len()
    );

    // Snapshots at the mission's end, the truth at its start (the world does not move); the
    // truth grid decodes to the library's truth.
    for topic in ["/radio/counters", "/robot0/map/global"] {
        assert_eq!(channels[topic].2[0].0, end_ns, "{topic}");
    }
    assert_eq!(channels["/truth"].2[0].0, EPOCH_NS, "/truth");
    for (log_time, _, body) in channels.values().flat_map(|c| &c.2) {
        if let Some(stamp) = body.get("timestamp") {
            let (sec, nsec) = (
                stamp["sec"].as_u64().unwrap(),
                stamp["nsec"].as_u64().unwrap(),
            );
            assert!(nsec < 1_000_000_000, "{stamp}");
            assert_eq!(
                sec * 1_000_000_000 + nsec,
                *log_time,
                "a timestamp off its log time"
            );
        }
    }
    check_snapshots(&channels, x, end_ns);
    // Poses: one message per path sample, at its time, with its time.
    for topic in ["/robot0/pose/true", "/robot0/pose/believed"] {
        for (k, (p, (log_time, _, body))) in x.path.iter().zip(&channels[topic].2).enumerate() {
            assert_eq!(*log_time, ns(p.time), "{topic} {k}");
            assert_close(
                &body["time"],
                &serde_json::json!(p.time),
                &format!("{topic} {k}"),
            );
        }
    }
    // The true path: it ends where the robot really ended, and it moves (the trace goes round).
    let true_path = &channels["/robot0/pose/true"].2;
    let last = &true_path.last().expect("a true path").2;
    assert_close(
        &last["x"],
        &serde_json::json!(x.true_pose.x),
        "final true x",
    );
    assert_close(
        &last["y"],
        &serde_json::json!(x.true_pose.y),
        "final true y",
    );
    let believed = &channels["/robot0/pose/believed"].2.last().unwrap().2;
    assert_close(
        &believed["x"],
        &serde_json::json!(x.believed_pose.x),
        "final belief x",
    );
    let xs: Vec<f64> = true_path
        .iter()
        .map(|m| m.2["x"].as_f64().unwrap())
        .collect();
    let span =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span > 20.0, "the true path spans only {span} in x");
    assert_eq!(
        channels["/radio/counters"].2[0].2,
        serde_json::to_value(r.radio).unwrap()
    );
    let truth = &channels["/truth"].2[0].2;
    let spec = &r.truth.spec;
    assert_eq!(truth["frame_id"], "map");
    assert_eq!(truth["column_count"], spec.width);
    assert_eq!(truth["cell_stride"], 2);
    assert_eq!(truth["row_stride"], spec.width * 2);
    assert_eq!(truth["fields"][0]["name"], "occupancy");
    assert_eq!(truth["fields"][1]["name"], "known");
    let data = base64_decode(truth["data"].as_str().unwrap());
    assert_eq!(data.len(), spec.cells() * 2);
    let occupancy: Vec<u8> = data.iter().step_by(2).copied().collect();
    assert_eq!(occupancy, r.truth.occupied);
    let global = &channels["/robot0/map/global"].2[0].2;
    let data = base64_decode(global["data"].as_str().unwrap());
    let known: Vec<u8> = data.iter().skip(1).step_by(2).copied().collect();
    assert_eq!(known, x.global.known);

    let _ = std::fs::remove_file(&path);
}

/// The instants robot `x`'s scene is drawn at: where its pose changed, a fix was applied or a
/// waypoint first answered.
fn scene_instants(x: &mdl_agents::RobotResult) -> usize {
    let statements = x.log.statements();
    let mut times: Vec<u64> = x.path.iter().map(|p| ns(p.time)).collect();
    for f in x.log.applied_fixes() {
        times.push(ns(statements[f.point.at].time.0));
    }
    let mut answered = Vec::new();
    for m in statements {
        if let Some(mdl_core::ActionReaction::WaypointFix { answer: Some(a) }) = &m.action_reaction
        {
            if !answered.contains(&a.waypoint) {
                answered.push(a.waypoint);
                times.push(ns(m.time.0));
            }
        }
    }
    times.sort_unstable();
    times.dedup();
    times.len()
}

/// The corrected local map's snapshots: one at each fix and at the end, none 10 s apart or
/// more without one between, the last the library's corrected map and its coverage the
/// library's Cov corr.
fn check_snapshots(channels: &Channels, x: &mdl_agents::RobotResult, end_ns: u64) {
    let snaps = &channels["/robot0/map/local_corrected"].2;
    let times: Vec<u64> = snaps.iter().map(|m| m.0).collect();
    assert_eq!(times.last(), Some(&end_ns));
    for f in x.log.applied_fixes() {
        let at = ns(x.log.statements()[f.point.at].time.0);
        assert!(times.contains(&at), "no snapshot at the fix at {at}");
    }
    for w in std::iter::once(EPOCH_NS)
        .chain(times.iter().copied())
        .collect::<Vec<_>>()
        .windows(2)
    {
        let between = x.log.statements().iter().any(|m| {
            let t = ns(m.time.0);
            t > w[0] && t <= w[1] - 10_000_000_000.min(w[1])
        });
        assert!(
            !between,
            "more than 10 s of statements without a snapshot: {w:?}"
        );
    }
    let last = &snaps.last().unwrap().2;
    let data = base64_decode(last["data"].as_str().unwrap());
    let occupancy: Vec<u8> = data.iter().step_by(2).copied().collect();
    let known: Vec<u8> = data.iter().skip(1).step_by(2).copied().collect();
    assert_eq!(
        occupancy,
        x.corrected.occupancy(),
        "the last snapshot's occupancy"
    );
    assert_eq!(
        known,
        x.corrected.known(),
        "the last snapshot's known cells"
    );
    let coverage = &channels["/robot0/coverage"].2;
    assert_eq!(
        coverage.iter().map(|m| m.0).collect::<Vec<_>>(),
        times,
        "coverage at the snapshots"
    );
    let cov = coverage.last().unwrap().2["cov_corrected"]
        .as_f64()
        .unwrap();
    let want = x.metrics_corrected.paper_coverage;
    assert!(
        (cov - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{cov} != {want}"
    );
    let known_cells = coverage.last().unwrap().2["known_cells"].as_u64().unwrap();
    assert_eq!(known_cells as usize, x.metrics_corrected.known_cells);
}

/// JSON equality with numbers compared to 1e-12 relative: serde_json's default float parser may
/// be one ulp off (it is not built with `float_roundtrip` here).
fn assert_close(got: &serde_json::Value, want: &serde_json::Value, what: &str) {
    use serde_json::Value;
    match (got, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0),
                "{what}: {a} != {b}"
            );
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{what}: array length");
            for (a, b) in a.iter().zip(b) {
                assert_close(a, b, what);
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            assert_eq!(
                a.keys().collect::<Vec<_>>(),
                b.keys().collect::<Vec<_>>(),
                "{what}: keys"
            );
            for (k, v) in a {
                assert_close(v, &b[k], &format!("{what}.{k}"));
            }
        }
        _ => assert_eq!(got, want, "{what}"),
    }
}

/// Standard base64 with padding, independent of the encoder under test.
fn base64_decode(s: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => (c - b'A') as u32,
            b'a'..=b'z' => (c - b'a' + 26) as u32,
            b'0'..=b'9' => (c - b'0' + 52) as u32,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let bytes = s.as_bytes();
    assert_eq!(bytes.len() % 4, 0);
    let mut out = Vec::with_capacity(bytes.len() / 4 * 3);
    for chunk in bytes.chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk[..4 - pad]
            .iter()
            .fold(0u32, |acc, &c| (acc << 6) | value(c))
            << (6 * pad);
        let three = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&three[..3 - pad]);
    }
    out
}

/// A team with a lossy radio: the recorded radio events itemise the counters exactly.
#[test]
fn radio_events_itemise_the_counters() {
    let path = temp_mcap("team.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .args([
            "run",
            "exp2-2robots-full",
            "--set",
            "radio.loss=0.3",
            "--set",
            "time_limit=400",
            "--record",
        ])
        .arg(&path)
        .output()
        .expect("mdlsim runs");
    assert!(
        out.status.success(),
        "mdlsim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let channels = read_back(&std::fs::read(&path).unwrap());
    let counters = &channels["/radio/counters"].2[0].2;
    let events = &channels["/radio/events"].2;
    let count = |kind: &str| events.iter().filter(|m| m.2["event"] == kind).count() as u64;
    for (kind, field) in [
        ("sent", "sent"),
        ("delivered", "delivered"),
        ("lost", "lost"),
        ("out_of_range", "out_of_range"),
    ] {
        assert_eq!(Some(count(kind)), counters[field].as_u64(), "{kind}");
    }
    let corrupted = events.iter().filter(|m| m.2["corrupted"] == true).count() as u64;
    assert_eq!(Some(corrupted), counters["corrupted"].as_u64());
    assert!(count("sent") > 10 && count("lost") > 0 && count("delivered") > 0);
    // Each event is logged at its time.
    for m in events {
        assert_eq!(m.0, ns(m.2["time"].as_f64().unwrap()), "{}", m.2);
    }
    // Every delivery and loss belongs to a send of the same sequence number at or before it.
    let sent: BTreeMap<u64, f64> = events
        .iter()
        .filter(|m| m.2["event"] == "sent")
        .map(|m| (m.2["seq"].as_u64().unwrap(), m.2["time"].as_f64().unwrap()))
        .collect();
    for m in events.iter().filter(|m| m.2["event"] != "sent") {
        let seq = m.2["seq"].as_u64().unwrap();
        assert!(sent[&seq] <= m.2["time"].as_f64().unwrap(), "{}", m.2);
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn run_record_to_an_unwritable_path_fails_with_one_line() {
    let blocker = temp_mcap("not-a-dir");
    std::fs::write(&blocker, b"x").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_mdlsim"))
        .args(["run", "exp1-potato", "--record"])
        .arg(blocker.join("x.mcap"))
        .output()
        .expect("mdlsim runs");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: "), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}
