//! Tests of the recording reader as a whole: recordings written here with the `mcap` crate from a
//! real mission, some with fields changed, made hostile or cut off, must be read back as written or
//! refused with an error naming what is wrong, never panic.
//!
//! They are separate from the reader's parts because they go through [`super::read`] end to end,
//! and they outweigh the code they test.

use std::collections::BTreeMap;

use base64::Engine as _;
use mdl_agents::{MissionResult, Scenario};
use mdl_core::GridSpec;
use serde_json::{json, Value};

use super::framing::OP_CHUNK;
use super::read;

#[test]
fn a_string_longer_than_its_record_is_refused_before_the_reader_allocates_it() {
    // Found by fuzzing: 27 bytes whose header record declares a 1.7 GB profile string,
    // which the mcap crate allocated before checking the record holds it.
    let file =
        include_bytes!("../../../../fuzz/regressions/recording_read/mcap-string-length-alloc");
    let Err(e) = read("fuzzed", file) else {
        panic!("the fuzzed file was read")
    };
    assert!(e.contains("declares a field longer than itself"), "{e}");
}

/// The channels of a recording of `exp1-potato` that the reader needs (the scenario, the
/// truth, robot 0's statements), each statement's `true_location` what `truth(k, true
/// location)` gives, or no such field for `None`: (topic, time in seconds, message) in the order written.
fn messages(
    truth: impl Fn(usize, [f64; 2]) -> Option<Value>,
) -> (&'static MissionResult, Vec<(String, f64, Value)>) {
    static RUN: std::sync::OnceLock<(Scenario, MissionResult)> = std::sync::OnceLock::new();
    let (scenario, result) = RUN.get_or_init(|| {
        let scenario = mdl_agents::preset("exp1-potato").unwrap().unwrap();
        let result = mdl_agents::run(&scenario).unwrap();
        (scenario, result)
    });
    let mut messages = Vec::new();
    messages.push((
        "/scenario".to_string(),
        0.0,
        json!({"name": scenario.name, "toml": scenario.to_toml_string()}),
    ));
    let spec = result.truth.spec;
    let data: Vec<u8> = result.truth.occupied.iter().flat_map(|&o| [o, 1]).collect();
    messages.push((
        "/truth".to_string(),
        result.duration,
        grid_message(&spec, &data),
    ));
    let x = &result.robots[0];
    for (k, (m, t)) in x.log.statements().iter().zip(&x.true_locations).enumerate() {
        let mut body = json!({"index": k, "time": m.time.0, "statement": m});
        if let Some(t) = truth(k, *t) {
            body["true_location"] = t;
        }
        messages.push(("/robot0/statements".to_string(), m.time.0, body));
    }
    (result, messages)
}

/// A `foxglove.Grid` message as the recorder writes it, of `data` (two bytes a cell).
fn grid_message(spec: &GridSpec, data: &[u8]) -> Value {
    json!({
        "column_count": spec.width,
        "cell_size": {"x": spec.resolution, "y": spec.resolution},
        "pose": {"position": {"x": spec.origin_x, "y": spec.origin_y, "z": 0.0}},
        "data": base64::engine::general_purpose::STANDARD.encode(data),
    })
}

/// The MCAP file of `messages`, log times from 0 (as recordings were before their epoch), in one
/// chunk.
fn mcap(messages: &[(String, f64, Value)]) -> Vec<u8> {
    mcap_with(messages, 0, None)
}

/// The MCAP file of `messages`, log times from `epoch` (nanoseconds), in chunks of about
/// `chunk_size` bytes (the `mcap` crate's default without).
fn mcap_with(messages: &[(String, f64, Value)], epoch: u64, chunk_size: Option<u64>) -> Vec<u8> {
    let mut options = mcap::WriteOptions::new().compression(None);
    if chunk_size.is_some() {
        options = options.chunk_size(chunk_size);
    }
    let mut w = options.create(std::io::Cursor::new(Vec::new())).unwrap();
    let schema = w.add_schema("test", "jsonschema", b"{}").unwrap();
    let mut channels = BTreeMap::new();
    for (sequence, (topic, time, body)) in messages.iter().enumerate() {
        let channel = *channels.entry(topic.clone()).or_insert_with(|| {
            w.add_channel(schema, topic, "json", &BTreeMap::new())
                .unwrap()
        });
        // Nanoseconds from the start, on the mission clock's microsecond grid.
        let t = epoch + (time * 1e6).round() as u64 * 1000;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: sequence as u32,
                log_time: t,
                publish_time: t,
            },
            serde_json::to_string(body).unwrap().as_bytes(),
        )
        .unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// A recording of `exp1-potato`, as [`messages`] describes.
fn recording(
    truth: impl Fn(usize, [f64; 2]) -> Option<Value>,
) -> (&'static MissionResult, Vec<u8>) {
    let (result, messages) = messages(truth);
    (result, mcap(&messages))
}

#[test]
fn true_locations_are_read_when_every_statement_has_one() {
    let (result, bytes) = recording(|_, t| Some(json!(t)));
    let m = read("potato.mcap", &bytes).unwrap();
    let want = &result.robots[0].true_locations;
    assert!(want.len() > 10);
    let got = m.robots[0].true_locations.as_ref().expect("read");
    assert_eq!(got.len(), want.len());
    for (k, (a, b)) in got.iter().zip(want).enumerate() {
        for (a, b) in a.iter().zip(b) {
            // serde_json's default float parser may be one ulp off.
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "statement {k}");
        }
    }
}

#[test]
fn a_recording_without_true_locations_or_missing_one_has_none() {
    let (_, older) = recording(|_, _| None);
    assert_eq!(
        read("old.mcap", &older).unwrap().robots[0].true_locations,
        None
    );
    let (_, gap) = recording(|k, t| (k != 3).then(|| json!(t)));
    assert_eq!(
        read("gap.mcap", &gap).unwrap().robots[0].true_locations,
        None
    );
}

#[test]
fn a_malformed_true_location_is_an_error_naming_topic_and_field() {
    for bad in [
        json!([1.0]),
        json!([1.0, "y"]),
        json!({"x": 1.0, "y": 2.0}),
        json!(null),
    ] {
        let (_, bytes) = recording(|k, t| Some(if k == 5 { bad.clone() } else { json!(t) }));
        let err = refused("bad.mcap", &bytes);
        assert!(
            err.contains("/robot0/statements") && err.contains("`true_location`"),
            "{bad}: {err}"
        );
    }
}

/// The error reading `bytes` gives (the mission it read would print a whole map on failure).
fn refused(source: &str, bytes: &[u8]) -> String {
    match read(source, bytes) {
        Ok(_) => panic!("{source} was read"),
        Err(e) => e,
    }
}

/// `messages` with `extra` appended.
fn with(mut messages: Vec<(String, f64, Value)>, extra: Vec<(&str, f64, Value)>) -> Vec<u8> {
    messages.extend(extra.into_iter().map(|(t, k, v)| (t.to_string(), k, v)));
    mcap(&messages)
}

/// A global map message of `spec` with every cell known and free.
fn global(spec: &GridSpec) -> Value {
    grid_message(spec, &vec![[0u8, 1]; spec.cells()].concat())
}

#[test]
fn a_global_map_on_the_scenario_grid_is_read() {
    let (result, messages) = messages(|_, t| Some(json!(t)));
    let spec = result.truth.spec;
    let bytes = with(messages, vec![("/robot0/map/global", 9.0, global(&spec))]);
    let m = read("global.mcap", &bytes).unwrap();
    let g = m.robots[0].global_at_end.as_ref().expect("read");
    assert_eq!(g.spec, m.grid);
    assert_eq!(g.known_cells(), spec.cells());
}

#[test]
fn a_global_map_on_another_grid_is_an_error() {
    // The viewer shows a hovered cell of the mission's grid in this map: on a smaller or
    // differently placed grid that cell is another one, or past the map's end (a panic).
    let (result, messages) = messages(|_, t| Some(json!(t)));
    let spec = result.truth.spec;
    let mut narrower = spec;
    narrower.width -= 1;
    let mut moved = spec;
    moved.origin_x += spec.resolution;
    let mut finer = spec;
    finer.resolution /= 2.0;
    for other in [narrower, moved, finer] {
        let bytes = with(
            messages.clone(),
            vec![("/robot0/map/global", 9.0, global(&other))],
        );
        let err = refused("global.mcap", &bytes);
        assert!(
            err.contains("/robot0/map/global") && err.contains("not on the scenario's grid"),
            "{other:?}: {err}"
        );
    }
}

#[test]
fn values_a_field_cannot_hold_are_errors_naming_the_field() {
    let (_, messages) = messages(|_, t| Some(json!(t)));
    let event = |from: Value, to: Value, corrupted: Value| {
        json!({"time": 3.5, "event": "delivered", "from": from, "seq": 0, "to": to,
               "corrupted": corrupted})
    };
    let pose = |config: Value, alive: Value| {
        json!({"time": 0.0, "x": 1.0, "y": 2.0, "heading": 0.0, "config": config,
               "alive": alive})
    };
    let too_big = json!(1u64 << 32);
    for (topic, body, key) in [
        // Were truncated to 1 by `as u32` / `as u16`, or read as false / true.
        (
            "/radio/events",
            event(too_big.clone(), json!(0), json!(false)),
            "`from`",
        ),
        (
            "/radio/events",
            event(json!(0), too_big.clone(), json!(false)),
            "`to`",
        ),
        (
            "/radio/events",
            event(json!(0), json!(1), json!("yes")),
            "`corrupted`",
        ),
        (
            "/robot0/pose/true",
            pose(json!(65536), json!(true)),
            "`config`",
        ),
        (
            "/robot0/pose/true",
            pose(json!(-1), json!(true)),
            "`config`",
        ),
        ("/robot0/pose/true", pose(json!(0), json!(1)), "`alive`"),
    ] {
        let bytes = with(messages.clone(), vec![(topic, 3.5, body.clone())]);
        let err = refused("bad.mcap", &bytes);
        assert!(err.contains(topic) && err.contains(key), "{body}: {err}");
    }
    // Absent, `config` and `alive` keep their defaults (recordings older than them).
    let bytes = with(
        messages,
        vec![(
            "/robot0/pose/true",
            0.0,
            json!({"time": 0.0, "x": 1.0, "y": 2.0, "heading": 0.0}),
        )],
    );
    read("old.mcap", &bytes).unwrap();
}

#[test]
fn times_are_read_back_in_seconds() {
    let (result, messages) = messages(|_, t| Some(json!(t)));
    let pose = |t: f64, x: f64| json!({"time": t, "x": x, "y": 2.0, "heading": 0.0, "config": 0, "alive": true});
    let belief = |t: f64, x: f64| json!({"time": t, "x": x, "y": 2.0, "heading": 0.0});
    let delivery = |t: f64, from: u32| {
        json!({"time": t, "event": "delivered", "from": from, "seq": 0, "to": 0,
               "corrupted": false})
    };
    // The last message, later than every statement: a whole number of microseconds.
    let end = result.duration.ceil() + 0.125;
    let bytes = with(
        messages,
        vec![
            ("/robot0/pose/true", 0.0, pose(0.0, 1.0)),
            ("/robot0/pose/believed", 0.0, belief(0.0, 1.5)),
            ("/robot0/pose/true", 2.345678, pose(2.345678, 5.0)),
            ("/robot0/pose/believed", 2.345678, belief(2.345678, 5.5)),
            ("/radio/events", 1.5, delivery(1.5, 1)),
            ("/radio/events", 1.75, delivery(1.75, 2)),
            ("/radio/counters", end, json!({})),
        ],
    );
    let m = read("times.mcap", &bytes).unwrap();
    assert_eq!(m.duration, end);
    let track = &m.robots[0];
    let times: Vec<f64> = track.path.iter().map(|p| p.time).collect();
    assert_eq!(times.len(), 2);
    assert_eq!(times[0], 0.0);
    assert!((times[1] - 2.345678).abs() < 1e-12, "{times:?}");
    // The sample in force is the last at or before the time asked.
    assert_eq!(track.pose_at(2.3).unwrap().true_pose.x, 1.0);
    assert_eq!(track.pose_at(2.35).unwrap().true_pose.x, 5.0);
    assert_eq!(m.believed_at(0, 2.35).unwrap().x, 5.5);
    assert!(!m.heard_from(0, 1, 1.499_999));
    assert!(m.heard_from(0, 1, 1.5));
    assert!(!m.heard_from(0, 2, 1.7));
    assert!(m.heard_from(0, 2, end));
    // Statements are counted up to a time in seconds, fractions included.
    let statements = track.log.statements();
    let k = (statements.len() / 2..statements.len())
        .find(|&k| statements[k].time.0.fract() != 0.0)
        .expect("a statement between whole seconds");
    let t = statements[k].time.0;
    let upto = statements.iter().filter(|s| s.time.0 <= t).count();
    assert_eq!(track.statements_until(t), upto);
    assert!(track.statements_until(t - 1e-6) < upto);
}

#[test]
fn a_time_before_the_start_is_an_error_naming_the_field() {
    let (_, messages) = messages(|_, t| Some(json!(t)));
    let bytes = with(
        messages,
        vec![(
            "/robot0/pose/believed",
            0.0,
            json!({"time": -0.5, "x": 1.0, "y": 2.0, "heading": 0.0}),
        )],
    );
    let err = refused("early.mcap", &bytes);
    assert!(
        err.contains("/robot0/pose/believed") && err.contains("`time`"),
        "{err}"
    );
}

#[test]
fn robot_channels_must_be_numbered_like_the_scenario_robots() {
    // exp1-potato has one robot: channels of robot 1 alone were paired with it.
    let (_, messages) = messages(|_, t| Some(json!(t)));
    let renamed: Vec<_> = messages
        .into_iter()
        .map(|(t, k, v)| (t.replace("/robot0/", "/robot1/"), k, v))
        .collect();
    let err = refused("renamed.mcap", &mcap(&renamed));
    assert!(
        err.contains("robot 1") && err.contains("none of robot 0"),
        "{err}"
    );
}

/// splitmix64: deterministic test data without a dependency.
/// Test data from mdl-core's splitmix64, drawn as indices.
struct SplitMix(mdl_core::splitmix::SplitMix64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn below(&mut self, n: usize) -> usize {
        self.0.below(n as u64) as usize
    }
}

/// Replaces one value somewhere inside `v` (chosen by `rng`) with a hostile one.
fn mutate(v: &mut Value, rng: &mut SplitMix) {
    let hostile = [
        json!(null),
        json!(-1),
        json!(u64::MAX),
        json!(1u64 << 32),
        json!(1e308),
        json!(-1e308),
        json!(0),
        json!(""),
        json!("AAAA"),
        json!([]),
        json!({}),
        json!([1e308, -1e308]),
    ];
    let mut at = v;
    loop {
        let children = match at {
            Value::Array(a) if !a.is_empty() => a.len(),
            Value::Object(o) if !o.is_empty() => o.len(),
            _ => 0,
        };
        // Stop here one time in three, or at a leaf.
        if children == 0 || rng.below(3) == 0 {
            break;
        }
        let k = rng.below(children);
        at = match at {
            Value::Array(a) => &mut a[k],
            Value::Object(o) => o.values_mut().nth(k).unwrap(),
            _ => unreachable!(),
        };
    }
    *at = hostile[rng.below(hostile.len())].clone();
}

#[test]
fn mutated_recordings_are_read_or_refused_never_a_panic() {
    // Structure-aware: one value of one message replaced (so most files still parse as MCAP
    // and JSON and reach the reader's own checks), then bytes flipped or cut off.
    let (result, mut base) = messages(|_, t| Some(json!(t)));
    base.push(("/robot0/map/global".into(), 9.0, global(&result.truth.spec)));
    base.push((
        "/robot0/fixes".into(),
        9.0,
        json!({"at": 3, "fixed": {"x": 20.0, "y": 20.0}}),
    ));
    base.push((
        "/robot0/pose/true".into(),
        0.0,
        json!({"time": 0.0, "x": 1.0, "y": 2.0, "heading": 0.0, "config": 0, "alive": true}),
    ));
    base.push((
        "/radio/events".into(),
        1.25,
        json!({"time": 1.25, "event": "delivered", "from": 0, "seq": 0, "to": 0,
               "corrupted": false}),
    ));
    // The scenario's own keys are the scenario validation's to bound; the TOML text is kept.
    let mutable: Vec<usize> = (1..base.len()).collect();
    let mut rng = SplitMix(mdl_core::splitmix::SplitMix64(14));
    let (mut read_ok, mut refused) = (0, 0);
    for case in 0..400 {
        let mut messages = base.clone();
        for _ in 0..1 + rng.below(3) {
            let k = mutable[rng.below(mutable.len())];
            mutate(&mut messages[k].2, &mut rng);
        }
        let mut bytes = mcap(&messages);
        match case % 4 {
            1 => {
                for _ in 0..1 + rng.below(8) {
                    let i = rng.below(bytes.len());
                    bytes[i] ^= 1 << rng.below(8);
                }
            }
            2 => bytes.truncate(rng.below(bytes.len())),
            3 => {
                // A length, count or offset field made huge: mostly in the first or last
                // kilobyte, where MCAP keeps its header, chunk, schema, channel, summary and
                // footer records, else anywhere (message record headers).
                let n = bytes.len();
                let i = match rng.below(3) {
                    0 => rng.below(1024.min(n - 8)),
                    1 => n - 8 - rng.below(1024.min(n - 8)),
                    _ => rng.below(n - 8),
                };
                let v = [u64::MAX, 1 << 40, u64::from(u32::MAX), rng.next()][rng.below(4)];
                bytes[i..i + 8].copy_from_slice(&v.to_le_bytes());
            }
            _ => {}
        }
        match read("mutated.mcap", &bytes) {
            Ok(_) => read_ok += 1,
            Err(e) => {
                assert!(!e.is_empty());
                refused += 1;
            }
        }
    }
    assert!(
        read_ok > 0 && refused > 100,
        "{read_ok} read, {refused} refused"
    );
}

/// Byte offsets of the first chunk record and of the first record inside it.
fn first_chunk(bytes: &[u8]) -> (usize, usize) {
    let mut at = mcap::MAGIC.len();
    loop {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == OP_CHUNK {
            let body = at + 9;
            let compression = u32::from_le_bytes(bytes[body + 28..body + 32].try_into().unwrap());
            return (at, body + 32 + compression as usize + 8);
        }
        at += 9 + len;
    }
}

#[test]
fn record_lengths_past_their_chunk_or_file_are_errors() {
    // The mcap crate's reader added and subtracted these unchecked: a debug build panicked
    // ("attempt to add with overflow" in its linear reader), a release build read on from
    // wrapped offsets.
    let (_, bytes) = recording(|_, t| Some(json!(t)));
    let (chunk, inner) = first_chunk(&bytes);
    let patch = |at: usize, len: u64| {
        let mut bad = bytes.clone();
        bad[at + 1..at + 9].copy_from_slice(&len.to_le_bytes());
        refused("bad.mcap", &bad)
    };
    for len in [u64::MAX, u64::MAX - 8, 1 << 40, bytes.len() as u64 - 100] {
        let err = patch(inner, len);
        assert!(err.contains("runs past the chunk's end"), "{len}: {err}");
        let err = patch(chunk, len);
        assert!(err.contains("damaged recording"), "{len}: {err}");
    }
    let err = patch(mcap::MAGIC.len(), u64::MAX);
    assert!(err.contains("runs past the file's end"), "{err}");
}

#[test]
fn an_empty_file_is_called_empty_not_damaged() {
    assert_eq!(
        refused("nothing.mcap", &[]),
        "nothing.mcap: the file is empty (0 bytes), not a recording"
    );
    // One byte of the magic is a recording cut short, another byte not a recording at all.
    let cut = refused("one.mcap", &[0x89]);
    assert!(cut.contains("truncated after 0 messages"), "{cut}");
    assert!(refused("zero.mcap", &[0]).contains("damaged recording"));
}

/// Byte offsets where each chunk record of `bytes` ends, with the messages in it.
fn chunk_ends(bytes: &[u8]) -> Vec<(usize, u64)> {
    let mut out = Vec::new();
    let mut at = mcap::MAGIC.len();
    while at + 9 <= bytes.len() - mcap::MAGIC.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == OP_CHUNK {
            let body = &bytes[at + 9..at + 9 + len];
            let compression = u32::from_le_bytes(body[28..32].try_into().unwrap()) as usize;
            let mut inner = &body[32 + compression + 8..];
            let mut messages = 0;
            while !inner.is_empty() {
                let n = u64::from_le_bytes(inner[1..9].try_into().unwrap()) as usize;
                messages += u64::from(inner[0] == 0x05);
                inner = &inner[9 + n..];
            }
            out.push((at + 9 + len, messages));
        }
        at += 9 + len;
    }
    out
}

/// The messages a read of `bytes` kept: all of a whole recording's, or what a cut one says.
fn kept(bytes: &[u8], all: u64) -> u64 {
    match read("cut.mcap", bytes) {
        Ok(m) => m.truncated.map_or(all, |t| {
            assert_eq!(
                m.source,
                format!("cut.mcap (truncated after {} messages)", t.messages)
            );
            t.messages
        }),
        Err(e) => {
            let n = e
                .split_once("truncated after ")
                .and_then(|(_, rest)| rest.split(' ').next()?.parse().ok());
            n.unwrap_or_else(|| panic!("a cut recording refused without saying so: {e}"))
        }
    }
}

#[test]
fn a_recording_cut_anywhere_keeps_every_complete_chunk() {
    let (result, messages) = messages(|_, t| Some(json!(t)));
    let all = messages.len() as u64;
    let bytes = mcap_with(
        &messages,
        mdl_agents::recording::LOG_TIME_EPOCH_NS,
        Some(8 * 1024),
    );
    let chunks = chunk_ends(&bytes);
    assert!(chunks.len() > 4, "{} chunks", chunks.len());
    assert_eq!(chunks.iter().map(|c| c.1).sum::<u64>(), all);
    // Every byte around each chunk's end, and every 251st byte.
    let mut cuts: Vec<usize> = (chunks.iter())
        .flat_map(|&(end, _)| [end - 1, end, end + 1])
        .chain((1..bytes.len()).step_by(251))
        .chain([bytes.len() - 1])
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut previous = 0;
    for &cut in &cuts {
        let n = kept(&bytes[..cut], all);
        assert!(
            n >= previous,
            "cut at {cut}: {n} messages kept, {previous} at an earlier cut"
        );
        // Exactly the messages of the chunks that end by the cut.
        let complete: u64 = chunks.iter().filter(|c| c.0 <= cut).map(|c| c.1).sum();
        assert_eq!(n, complete, "cut at {cut}");
        previous = n;
    }
    assert_eq!(kept(&bytes[..bytes.len() - 1], all), all);
    let whole = read("whole.mcap", &bytes).unwrap();
    assert_eq!(whole.truncated, None);
    assert_eq!(whole.duration, result.duration);
    // Cut after the first chunks: the mission up to there (the truth, written second here, is
    // in the first chunk, so the clock still ends at the mission's end).
    let (end, _) = chunks[chunks.len() / 2];
    let m = read("half.mcap", &bytes[..end]).unwrap();
    let t = m.truncated.expect("cut short");
    assert_eq!((t.complete_bytes, t.bytes), (end, end));
    let statements = m.robots[0].log.len();
    assert!(statements > 0 && statements < result.robots[0].log.len());
    assert!(m.robots[0]
        .log
        .statements()
        .iter()
        .all(|s| s.time.0 <= m.duration));
}

#[test]
fn log_times_from_the_epoch_and_from_zero_read_the_same() {
    let (_, messages) = messages(|_, t| Some(json!(t)));
    let old = read("old.mcap", &mcap_with(&messages, 0, None)).unwrap();
    let epoch = mdl_agents::recording::LOG_TIME_EPOCH_NS;
    let new = read("new.mcap", &mcap_with(&messages, epoch, None)).unwrap();
    assert!(old.duration > 10.0);
    assert_eq!(old.duration, new.duration);
    assert_eq!(old.robots[0].log, new.robots[0].log);
}
