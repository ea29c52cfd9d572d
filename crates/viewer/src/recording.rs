//! Reads an MCAP recording written by `mdlsim run --record` (docs/cli.md) into a [`Mission`].
//!
//! The recording's chunks are uncompressed, so the `mcap` crate is built without its C compressors
//! and this works in the browser too. The logs are rebuilt statement by statement and the recorded
//! fixes re-applied where they were taken, with the scenario's TDT, so a recording can be
//! re-corrected and repainted at any time exactly like a mission run in the app.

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
    statements: Vec<(u64, Mds)>,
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
                        r.statements.push((integer(&v, topic, "index")?, m));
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
        ch.statements.sort_by_key(|(index, _)| *index);
        ch.fixes.sort_by_key(|(at, _)| *at);
        let mut log = MdlLog::new();
        let mut fixes = ch.fixes.iter().peekable();
        for (k, (index, mut m)) in ch.statements.into_iter().enumerate() {
            if index != k as u64 {
                return Err(format!("/robot{i}/statements: statement {k} is missing"));
            }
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
