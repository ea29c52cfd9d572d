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
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::TruePose;
use serde_json::Value;

use crate::mission::{Mission, RobotTrack};

/// Nanoseconds of one tick of mission clock in a recording.
const NS_PER_TICK: u64 = 1_000_000_000;

/// What one robot's channels held.
#[derive(Default)]
struct RobotChannels {
    /// Each statement with its index and, when recorded, its true location.
    statements: Vec<(u64, Mds, Option<[f64; 2]>)>,
    fixes: Vec<(usize, FixedPose)>,
    true_poses: Vec<(u64, TruePose)>,
    believed: Vec<(u64, Pose)>,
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

fn integer(v: &Value, topic: &str, key: &str) -> Result<u64, String> {
    field(v, topic, key)?
        .as_u64()
        .ok_or_else(|| format!("{topic}: field `{key}` is not a non-negative integer"))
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

/// Reads a whole recording. `source` names it in messages.
pub fn read(source: &str, bytes: &[u8]) -> Result<Mission, String> {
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
                        tick: integer(&v, topic, "tick")?,
                        from: integer(&v, topic, "from")? as u32,
                        seq: integer(&v, topic, "seq")?,
                        kind: RadioEventKind::Delivered {
                            to: integer(&v, topic, "to")? as u32,
                            corrupted: field(&v, topic, "corrupted")?.as_bool().unwrap_or(false),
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
                        r.fixes.push((integer(&v, topic, "at")? as usize, fixed));
                    }
                    "pose/true" => {
                        let pose = TruePose {
                            x: number(&v, topic, "x")?,
                            y: number(&v, topic, "y")?,
                            heading: number(&v, topic, "heading")?,
                            config: ConfigId(integer(&v, topic, "config").unwrap_or(0) as u16),
                            alive: v.get("alive").and_then(Value::as_bool).unwrap_or(true),
                        };
                        r.true_poses.push((integer(&v, topic, "tick")?, pose));
                    }
                    "pose/believed" => {
                        let pose = Pose {
                            x: number(&v, topic, "x")?,
                            y: number(&v, topic, "y")?,
                            heading: number(&v, topic, "heading")?,
                        };
                        r.believed.push((integer(&v, topic, "tick")?, pose));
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
    let mut tracks = Vec::new();
    for (i, (entry, (_, mut ch))) in scenario.robots.iter().zip(robots).enumerate() {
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
            .map(|((tick, true_pose), (_, believed))| PathSample {
                tick: *tick,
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
        end_tick: end_ns / NS_PER_TICK,
        radio_events,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mdl_agents::MissionResult;
    use serde_json::json;

    /// A recording of `exp1-potato` with the channels the reader needs (the scenario, the truth,
    /// robot 0's statements), each statement's `true_location` what `truth(k, true location)`
    /// gives, or no such field for `None`.
    fn recording(
        truth: impl Fn(usize, [f64; 2]) -> Option<Value>,
    ) -> (&'static MissionResult, Vec<u8>) {
        static RUN: std::sync::OnceLock<(Scenario, MissionResult)> = std::sync::OnceLock::new();
        let (scenario, result) = RUN.get_or_init(|| {
            let scenario = mdl_agents::preset("exp1-potato").unwrap().unwrap();
            let result = mdl_agents::run(&scenario).unwrap();
            (scenario, result)
        });
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .create(std::io::Cursor::new(Vec::new()))
            .unwrap();
        let schema = w.add_schema("test", "jsonschema", b"{}").unwrap();
        let mut messages = Vec::new();
        messages.push((
            "/scenario",
            0,
            json!({"name": scenario.name, "toml": scenario.to_toml_string()}),
        ));
        let spec = result.truth.spec;
        let data: Vec<u8> = result.truth.occupied.iter().flat_map(|&o| [o, 1]).collect();
        messages.push((
            "/truth",
            result.ticks,
            json!({
                "column_count": spec.width,
                "cell_size": {"x": spec.resolution, "y": spec.resolution},
                "pose": {"position": {"x": spec.origin_x, "y": spec.origin_y, "z": 0.0}},
                "data": base64::engine::general_purpose::STANDARD.encode(&data),
            }),
        ));
        let x = &result.robots[0];
        for (k, (m, t)) in x.log.statements().iter().zip(&x.true_locations).enumerate() {
            let mut body = json!({"index": k, "tick": m.time.0, "statement": m});
            if let Some(t) = truth(k, *t) {
                body["true_location"] = t;
            }
            messages.push(("/robot0/statements", m.time.0, body));
        }
        let mut channels = BTreeMap::new();
        for (sequence, (topic, tick, body)) in messages.into_iter().enumerate() {
            let channel = *channels.entry(topic).or_insert_with(|| {
                w.add_channel(schema, topic, "json", &BTreeMap::new())
                    .unwrap()
            });
            let t = tick * NS_PER_TICK;
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: sequence as u32,
                    log_time: t,
                    publish_time: t,
                },
                serde_json::to_string(&body).unwrap().as_bytes(),
            )
            .unwrap();
        }
        w.finish().unwrap();
        (result, w.into_inner().into_inner())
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
            let err = read("bad.mcap", &bytes).unwrap_err();
            assert!(
                err.contains("/robot0/statements") && err.contains("`true_location`"),
                "{bad}: {err}"
            );
        }
    }
}
