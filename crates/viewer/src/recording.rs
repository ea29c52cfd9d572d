//! Reads an MCAP recording written by `mdlsim run --record` (docs/cli.md) into a [`Mission`].
//!
//! The recording's chunks are uncompressed, so the `mcap` crate is built without its C compressors
//! and this works in the browser too. The logs are rebuilt statement by statement and the recorded
//! fixes re-applied where they were taken, with the scenario's TDT, so a recording can be
//! re-corrected and repainted at any time exactly like a mission run in the app. Each statement's
//! `true_location` (ground truth, for the position error) is read when every statement has one;
//! recordings written before it existed have none, and show no position error.

use std::collections::BTreeMap;

use base64::Engine as _;
use mdl_agents::{PathSample, Pose, Scenario};
use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::paint::Painter;
use mdl_core::{ConfigId, GlobalMap, GridSpec, Mds, TruthGrid};
use mdl_sim::clock::{micros, seconds};
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::TruePose;
use serde_json::Value;

use crate::mission::{Mission, RobotTrack};

/// Nanoseconds of one microsecond of mission clock: a recording's log times are nanoseconds from
/// the mission's start, on the clock's microsecond grid.
const NS_PER_MICROSECOND: u64 = 1_000;

/// What one robot's channels held.
#[derive(Default)]
struct RobotChannels {
    /// Each statement with its index and, when recorded, its true location.
    statements: Vec<(u64, Mds, Option<[f64; 2]>)>,
    fixes: Vec<(usize, FixedPose)>,
    /// Each true pose with its time, seconds.
    true_poses: Vec<(f64, TruePose)>,
    /// Each believed pose with its time, seconds.
    believed: Vec<(f64, Pose)>,
    global: Option<GlobalMap>,
}

fn field<'a>(v: &'a Value, topic: &str, key: &str) -> Result<&'a Value, String> {
    v.get(key)
        .ok_or_else(|| format!("{topic}: a message has no field `{key}`"))
}

fn number(v: &Value, topic: &str, key: &str) -> Result<f64, String> {
    field(v, topic, key)?
        .as_f64()
        .ok_or_else(|| format!("{topic}: field `{key}` is not a number"))
}

/// Field `key`, an instant in seconds of mission clock: a number, at least 0.
fn time(v: &Value, topic: &str, key: &str) -> Result<f64, String> {
    let t = number(v, topic, key)?;
    if t >= 0.0 {
        Ok(t)
    } else {
        Err(format!(
            "{topic}: field `{key}` is {t}, a time before the mission's start"
        ))
    }
}

fn integer(v: &Value, topic: &str, key: &str) -> Result<u64, String> {
    field(v, topic, key)?
        .as_u64()
        .ok_or_else(|| format!("{topic}: field `{key}` is not a non-negative integer"))
}

/// Field `key`, a non-negative integer that fits `T` (no silent truncation of a value that does
/// not).
fn integer_as<T: TryFrom<u64>>(v: &Value, topic: &str, key: &str) -> Result<T, String> {
    let n = integer(v, topic, key)?;
    T::try_from(n).map_err(|_| {
        format!(
            "{topic}: field `{key}` is {n}, more than this field can hold ({})",
            std::any::type_name::<T>()
        )
    })
}

/// The optional field `key`, an `[x, y]` pair of numbers: `None` when absent (older recordings).
fn point(v: &Value, topic: &str, key: &str) -> Result<Option<[f64; 2]>, String> {
    let Some(p) = v.get(key) else {
        return Ok(None);
    };
    match p.as_array().map(Vec::as_slice) {
        Some([x, y]) => x.as_f64().zip(y.as_f64()).map(|(x, y)| Some([x, y])),
        _ => None,
    }
    .ok_or_else(|| format!("{topic}: field `{key}` is not a pair of numbers [x, y]"))
}

/// A `foxglove.Grid` message as written by the recorder: b1 and b2 interleaved per cell.
fn grid(v: &Value, topic: &str) -> Result<(GridSpec, Vec<u8>, Vec<u8>), String> {
    let width = integer(v, topic, "column_count")?;
    let res = number(field(v, topic, "cell_size")?, topic, "x")?;
    let position = field(field(v, topic, "pose")?, topic, "position")?;
    let (ox, oy) = (number(position, topic, "x")?, number(position, topic, "y")?);
    let data = field(v, topic, "data")?
        .as_str()
        .ok_or_else(|| format!("{topic}: field `data` is not a string"))?;
    let data = base64::engine::general_purpose::STANDARD
        .decode(data)
        .map_err(|e| format!("{topic}: field `data` is not base64: {e}"))?;
    let row = width.saturating_mul(2);
    if row == 0 || !(data.len() as u64).is_multiple_of(row) {
        return Err(format!(
            "{topic}: {} bytes of data do not make rows of {width} cells (2 bytes each)",
            data.len()
        ));
    }
    let height = data.len() as u64 / row;
    let spec = GridSpec::new(
        u32::try_from(width).map_err(|_| format!("{topic}: {width} columns is too many"))?,
        u32::try_from(height).map_err(|_| format!("{topic}: {height} rows is too many"))?,
        res,
        ox,
        oy,
    )
    .map_err(|e| format!("{topic}: {e}"))?;
    let occupancy = data.iter().step_by(2).copied().collect();
    let known = data.iter().skip(1).step_by(2).copied().collect();
    Ok((spec, occupancy, known))
}

/// Parses `/robot<i>/<rest>` into `(i, rest)`.
fn robot_topic(topic: &str) -> Option<(usize, &str)> {
    let rest = topic.strip_prefix("/robot")?;
    let slash = rest.find('/')?;
    Some((rest[..slash].parse().ok()?, &rest[slash + 1..]))
}

/// Opcode of an MCAP chunk record.
const OP_CHUNK: u8 = 0x06;

/// Checks that every record length in `bytes` lies within what holds it: each file record within
/// the file and, in each uncompressed chunk, each record within the chunk's records. The `mcap`
/// crate's reader adds and subtracts these lengths unchecked (a length near 2⁶⁴ overflows), so a
/// file is only handed to it once they are known to fit. Reading stops quietly where the file is
/// too short to say more (a truncated file); the crate reports that.
/// One field of a record's body, as far as its length goes.
#[derive(Clone, Copy)]
enum Field {
    /// A fixed number of bytes.
    Fixed(usize),
    /// A u32 length, then that many bytes (a string, a byte array or a map of fixed entries).
    Prefixed32,
    /// A u64 length, then that many bytes.
    Prefixed64,
    /// A u32 byte length, then string–string pairs, each string u32-prefixed.
    StringMap,
}

/// The fields of each record the reader may parse, up to the last length prefix (MCAP
/// specification, records by opcode). The `mcap` crate allocates a string or byte array of the
/// declared length before checking the record holds it, so a 27-byte file could ask for 1.7 GB.
fn layout(opcode: u8) -> &'static [Field] {
    use Field::*;
    match opcode {
        0x01 => &[Prefixed32, Prefixed32],
        0x03 => &[Fixed(2), Prefixed32, Prefixed32, Prefixed32],
        0x04 => &[Fixed(4), Prefixed32, Prefixed32, StringMap],
        0x06 => &[Fixed(28), Prefixed32, Prefixed64],
        0x07 => &[Fixed(2), Prefixed32],
        0x08 => &[Fixed(32), Prefixed32, Fixed(8), Prefixed32],
        0x09 => &[Fixed(16), Prefixed32, Prefixed32, Prefixed64],
        0x0A => &[Fixed(40), Prefixed32, Prefixed32],
        0x0B => &[Fixed(42), Prefixed32],
        0x0C => &[Prefixed32, StringMap],
        0x0D => &[Fixed(16), Prefixed32],
        _ => &[],
    }
}

/// Whether every length prefix in `body` stays within it. A body too short for a fixed field
/// passes: the crate reports that itself, without allocating.
fn lengths_fit(mut body: &[u8], fields: &[Field]) -> bool {
    /// The bytes after a `width`-byte length prefix and what it covers: `None` if they do not
    /// fit, `Some(None)` if the prefix itself is cut off.
    fn prefixed(body: &[u8], width: usize) -> Option<Option<(&[u8], &[u8])>> {
        let Some((len, rest)) = body.split_at_checked(width) else {
            return Some(None);
        };
        let mut n = [0u8; 8];
        n[..width].copy_from_slice(len);
        let n = usize::try_from(u64::from_le_bytes(n)).ok()?;
        rest.split_at_checked(n).map(Some)
    }
    for field in fields {
        let step = match field {
            Field::Fixed(n) => Some(body.get(*n..).map(|rest| (&[][..], rest))),
            Field::Prefixed32 => prefixed(body, 4),
            Field::Prefixed64 => prefixed(body, 8),
            Field::StringMap => match prefixed(body, 4) {
                Some(Some((mut map, rest))) => {
                    // Keys and values alike: each string within the map.
                    let mut fits = true;
                    while fits && !map.is_empty() {
                        match prefixed(map, 4) {
                            Some(Some((_, after))) => map = after,
                            _ => fits = false,
                        }
                    }
                    fits.then_some(Some((&[][..], rest)))
                }
                other => other,
            },
        };
        match step {
            None => return false,
            Some(None) => return true,
            Some(Some((_, rest))) => body = rest,
        }
    }
    true
}

fn check_framing(bytes: &[u8]) -> Result<(), String> {
    /// One record: opcode, body, and the bytes after it.
    struct Record<'a> {
        opcode: u8,
        body: &'a [u8],
        after: &'a [u8],
    }
    /// The first record of `data`: `None` when fewer than 9 bytes remain, its length when the
    /// body would run past `data`.
    fn record(data: &[u8]) -> Option<Result<Record<'_>, u64>> {
        let (&opcode, rest) = data.split_first()?;
        let (len, rest) = rest.split_first_chunk::<8>()?;
        let len = u64::from_le_bytes(*len);
        Some(
            usize::try_from(len)
                .ok()
                .and_then(|n| rest.split_at_checked(n))
                .map(|(body, after)| Record {
                    opcode,
                    body,
                    after,
                })
                .ok_or(len),
        )
    }
    // Without the magic it is not MCAP at all, which the crate says.
    let Some(mut rest) = bytes.strip_prefix(mcap::MAGIC) else {
        return Ok(());
    };
    while rest != mcap::MAGIC {
        let Record {
            opcode,
            body,
            after,
        } = match record(rest) {
            None => break,
            Some(Ok(r)) => r,
            Some(Err(len)) => {
                return Err(format!(
                    "a record of {len} bytes at byte {} runs past the file's end",
                    bytes.len() - rest.len()
                ))
            }
        };
        if !lengths_fit(body, layout(opcode)) {
            return Err(format!(
                "a record (opcode {opcode:#04x}) at byte {} declares a field longer than itself",
                bytes.len() - rest.len()
            ));
        }
        if opcode == OP_CHUNK {
            // Start and end time, uncompressed size, uncompressed CRC, the compression (a
            // string), then the records (a byte array).
            let records = body
                .get(28..)
                .and_then(|b| b.split_first_chunk::<4>())
                .and_then(|(n, b)| b.get(u32::from_le_bytes(*n) as usize..).map(|b| (n, b)))
                .and_then(|(n, b)| {
                    let (len, b) = b.split_first_chunk::<8>()?;
                    let len = usize::try_from(u64::from_le_bytes(*len)).ok()?;
                    Some((*n == [0; 4], b.get(..len)?))
                });
            let at = bytes.len() - rest.len();
            let Some((uncompressed, mut inner)) = records else {
                return Err(format!("the chunk at byte {at} is longer than its record"));
            };
            while uncompressed && !inner.is_empty() {
                match record(inner) {
                    Some(Ok(r)) if lengths_fit(r.body, layout(r.opcode)) => inner = r.after,
                    _ => {
                        return Err(format!(
                            "a record in the chunk at byte {at} runs past the chunk's end or \
                             declares a field longer than itself"
                        ))
                    }
                }
            }
        }
        rest = after;
    }
    Ok(())
}

/// Reads a whole recording. `source` names it in messages.
pub fn read(source: &str, bytes: &[u8]) -> Result<Mission, String> {
    check_framing(bytes).map_err(|e| format!("{source}: damaged recording: {e}"))?;
    let stream = mcap::MessageStream::new(bytes)
        .map_err(|e| format!("{source} is not an MCAP recording: {e}"))?;
    let mut scenario: Option<Scenario> = None;
    let mut robots: BTreeMap<usize, RobotChannels> = BTreeMap::new();
    let mut truth: Option<TruthGrid> = None;
    let mut radio_events = Vec::new();
    let mut end_ns = 0u64;
    for message in stream {
        let message = message.map_err(|e| format!("{source}: damaged recording: {e}"))?;
        let topic = message.channel.topic.as_str();
        end_ns = end_ns.max(message.log_time);
        let v: Value = serde_json::from_slice(&message.data)
            .map_err(|e| format!("{source}: {topic}: message is not JSON: {e}"))?;
        match topic {
            "/scenario" => {
                let text = field(&v, topic, "toml")?
                    .as_str()
                    .ok_or_else(|| format!("{topic}: field `toml` is not a string"))?;
                scenario = Some(
                    Scenario::from_toml_str(text)
                        .map_err(|e| format!("{source}: recorded scenario: {e}"))?,
                );
            }
            "/truth" => {
                let (spec, occupied, _) = grid(&v, topic)?;
                truth = Some(TruthGrid { spec, occupied });
            }
            "/radio/events" => {
                if field(&v, topic, "event")?.as_str() == Some("delivered") {
                    radio_events.push(RadioEvent {
                        at_us: micros(time(&v, topic, "time")?),
                        from: integer_as(&v, topic, "from")?,
                        seq: integer(&v, topic, "seq")?,
                        kind: RadioEventKind::Delivered {
                            to: integer_as(&v, topic, "to")?,
                            corrupted: field(&v, topic, "corrupted")?.as_bool().ok_or_else(
                                || format!("{topic}: field `corrupted` is not true or false"),
                            )?,
                        },
                    });
                }
            }
            _ => {
                let Some((i, rest)) = robot_topic(topic) else {
                    continue;
                };
                let r = robots.entry(i).or_default();
                match rest {
                    "statements" => {
                        let m: Mds = serde_json::from_value(field(&v, topic, "statement")?.clone())
                            .map_err(|e| format!("{topic}: bad statement: {e}"))?;
                        let truth = point(&v, topic, "true_location")?;
                        r.statements.push((integer(&v, topic, "index")?, m, truth));
                    }
                    "fixes" => {
                        let fixed: FixedPose =
                            serde_json::from_value(field(&v, topic, "fixed")?.clone())
                                .map_err(|e| format!("{topic}: bad fix: {e}"))?;
                        r.fixes.push((integer_as(&v, topic, "at")?, fixed));
                    }
                    "pose/true" => {
                        let pose = TruePose {
                            x: number(&v, topic, "x")?,
                            y: number(&v, topic, "y")?,
                            heading: number(&v, topic, "heading")?,
                            // Both absent from recordings older than reconfiguration and
                            // deaths: the first configuration, alive.
                            config: ConfigId(match v.get("config") {
                                None => 0,
                                Some(_) => integer_as(&v, topic, "config")?,
                            }),
                            alive: match v.get("alive") {
                                None => true,
                                Some(a) => a.as_bool().ok_or_else(|| {
                                    format!("{topic}: field `alive` is not true or false")
                                })?,
                            },
                        };
                        r.true_poses.push((time(&v, topic, "time")?, pose));
                    }
                    "pose/believed" => {
                        let pose = Pose {
                            x: number(&v, topic, "x")?,
                            y: number(&v, topic, "y")?,
                            heading: number(&v, topic, "heading")?,
                        };
                        r.believed.push((time(&v, topic, "time")?, pose));
                    }
                    "map/global" => {
                        let (spec, occupancy, known) = grid(&v, topic)?;
                        r.global = Some(GlobalMap {
                            spec,
                            occupancy,
                            known,
                        });
                    }
                    _ => {}
                }
            }
        }
    }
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
    for (i, (entry, (_, mut ch))) in scenario.robots.iter().zip(robots).enumerate() {
        // The viewer looks cells of the mission's grid up in this map.
        if let Some(g) = &ch.global {
            g.spec.ensure_same(&grid_spec).map_err(|e| {
                format!("{source}: /robot{i}/map/global is not on the scenario's grid: {e}")
            })?;
        }
        let spec = entry.robot_spec();
        let painter = Painter::new(&spec).map_err(|e| format!("robot {i}: {e}"))?;
        ch.statements.sort_by_key(|(index, _, _)| *index);
        ch.fixes.sort_by_key(|(at, _)| *at);
        let mut log = MdlLog::new();
        let mut fixes = ch.fixes.iter().peekable();
        // Ground truth only when every statement carries it (recordings before it carry none).
        let mut true_locations = Some(Vec::with_capacity(ch.statements.len()));
        for (k, (index, mut m, truth)) in ch.statements.into_iter().enumerate() {
            if index != k as u64 {
                return Err(format!("/robot{i}/statements: statement {k} is missing"));
            }
            true_locations = true_locations.zip(truth).map(|(mut all, t)| {
                all.push(t);
                all
            });
            m.corfac.pose = None;
            log.append(m)
                .map_err(|e| format!("/robot{i}/statements: {e}"))?;
            while let Some((at, fixed)) = fixes.next_if(|(at, _)| *at == k) {
                log.apply_fix(*at, *fixed, &tdt)
                    .map_err(|e| format!("/robot{i}/fixes: {e}"))?;
            }
        }
        if let Some((at, _)) = fixes.next() {
            return Err(format!(
                "/robot{i}/fixes: a fix at statement {at} lies past the log's end"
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
        tracks.push(RobotTrack {
            spec,
            painter,
            log,
            path,
            global_at_end: ch.global,
            true_locations,
        });
    }
    Ok(Mission {
        source: source.to_string(),
        scenario,
        grid: grid_spec,
        truth,
        tdt,
        robots: tracks,
        duration: seconds(end_ns / NS_PER_MICROSECOND),
        radio_events,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_longer_than_its_record_is_refused_before_the_reader_allocates_it() {
        // Found by fuzzing: 27 bytes whose header record declares a 1.7 GB profile string,
        // which the mcap crate allocated before checking the record holds it.
        let file =
            include_bytes!("../../../fuzz/regressions/recording_read/mcap-string-length-alloc");
        let Err(e) = read("fuzzed", file) else {
            panic!("the fuzzed file was read")
        };
        assert!(e.contains("declares a field longer than itself"), "{e}");
    }

    #[test]
    fn record_lengths_fit_their_fields() {
        use Field::*;
        let string = |s: &str| [&(s.len() as u32).to_le_bytes()[..], s.as_bytes()].concat();
        let body = [string("ros1"), string("mdlsim")].concat();
        assert!(lengths_fit(&body, layout(0x01)));
        // A string that claims one byte more than the record holds.
        let mut long = body.clone();
        long[body.len() - 10] += 1;
        assert!(!lengths_fit(&long, &[Prefixed32, Prefixed32]));
        // A map whose key runs past the map.
        let map = [
            &12u32.to_le_bytes()[..],
            &string("key")[..],
            &99u32.to_le_bytes()[..],
        ]
        .concat();
        assert!(!lengths_fit(&map, &[StringMap]));
        // Cut off inside a fixed field: left to the crate, which reports it.
        assert!(lengths_fit(&[0u8; 3], &[Fixed(4), Prefixed32]));
    }
    use mdl_agents::MissionResult;
    use serde_json::json;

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

    /// The MCAP file of `messages`.
    fn mcap(messages: &[(String, f64, Value)]) -> Vec<u8> {
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .create(std::io::Cursor::new(Vec::new()))
            .unwrap();
        let schema = w.add_schema("test", "jsonschema", b"{}").unwrap();
        let mut channels = BTreeMap::new();
        for (sequence, (topic, time, body)) in messages.iter().enumerate() {
            let channel = *channels.entry(topic.clone()).or_insert_with(|| {
                w.add_channel(schema, topic, "json", &BTreeMap::new())
                    .unwrap()
            });
            // Nanoseconds from the start, on the mission clock's microsecond grid.
            let t = (time * 1e6).round() as u64 * 1000;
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
                let compression =
                    u32::from_le_bytes(bytes[body + 28..body + 32].try_into().unwrap());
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
}
