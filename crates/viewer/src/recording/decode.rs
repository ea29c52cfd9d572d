//! The messages of a recording sorted into its channels: the scenario, the truth grid, the radio's
//! deliveries and, per robot, its statements, fixes, true and believed poses and global map.
//!
//! It is separate from the reader's assembly (`super::read`) because it takes each message as it
//! comes, one topic at a time, and checks only what one message can show; whether the channels
//! agree with each other and with the scenario is decided once they are all in.

use std::collections::BTreeMap;

use mdl_agents::{Pose, Scenario};
use mdl_core::log::FixedPose;
use mdl_core::{ConfigId, GlobalMap, Mds, TruthGrid};
use mdl_sim::clock::micros;
use mdl_sim::radio::{RadioEvent, RadioEventKind};
use mdl_sim::TruePose;
use serde_json::Value;

use super::fields::{field, grid, integer, integer_as, number, point, time};
use mdl_agents::recording::{RobotTopic, RADIO_EVENTS, SCENARIO, TRUTH};

/// What one robot's channels held.
#[derive(Default)]
pub(super) struct RobotChannels {
    /// Each statement with its index and, when recorded, its true location.
    pub(super) statements: Vec<(u64, Mds, Option<[f64; 2]>)>,
    pub(super) fixes: Vec<(usize, FixedPose)>,
    /// Each true pose with its time, seconds.
    pub(super) true_poses: Vec<(f64, TruePose)>,
    /// Each believed pose with its time, seconds.
    pub(super) believed: Vec<(f64, Pose)>,
    pub(super) global: Option<GlobalMap>,
}

/// What the channels of a whole recording held, as read.
pub(super) struct Channels {
    pub(super) scenario: Option<Scenario>,
    pub(super) robots: BTreeMap<usize, RobotChannels>,
    pub(super) truth: Option<TruthGrid>,
    pub(super) radio_events: Vec<RadioEvent>,
    /// The earliest and the latest log time of any message, nanoseconds from the Unix epoch (the
    /// recording's epoch, [`epoch_of`](mdl_agents::recording::epoch_of), tells the mission's start).
    pub(super) first_ns: u64,
    pub(super) end_ns: u64,
    /// How many messages were read.
    pub(super) messages: u64,
}

/// Reads every message of `bytes` into its channel. `source` names the recording in messages.
/// A recording `cut` short ends in an error of the `mcap` crate after its last complete chunk:
/// there reading stops, with what came before.
pub(super) fn channels(source: &str, bytes: &[u8], cut: bool) -> Result<Channels, String> {
    let stream = mcap::MessageStream::new(bytes)
        .map_err(|e| format!("{source} is not an MCAP recording: {e}"))?;
    let mut scenario: Option<Scenario> = None;
    let mut robots: BTreeMap<usize, RobotChannels> = BTreeMap::new();
    let mut truth: Option<TruthGrid> = None;
    let mut radio_events = Vec::new();
    let (mut first_ns, mut end_ns, mut messages) = (u64::MAX, 0u64, 0u64);
    for message in stream {
        let message = match message {
            Ok(m) => m,
            Err(_) if cut => break,
            Err(e) => return Err(format!("{source}: damaged recording: {e}")),
        };
        messages += 1;
        let topic = message.channel.topic.as_str();
        first_ns = first_ns.min(message.log_time);
        end_ns = end_ns.max(message.log_time);
        let v: Value = serde_json::from_slice(&message.data)
            .map_err(|e| format!("{source}: {topic}: message is not JSON: {e}"))?;
        match topic {
            SCENARIO => {
                let text = field(&v, topic, "toml")?
                    .as_str()
                    .ok_or_else(|| format!("{topic}: field `toml` is not a string"))?;
                scenario = Some(
                    Scenario::from_toml_str(text)
                        .map_err(|e| format!("{source}: recorded scenario: {e}"))?,
                );
            }
            TRUTH => {
                let (spec, occupied, _) = grid(&v, topic)?;
                truth = Some(TruthGrid { spec, occupied });
            }
            RADIO_EVENTS => {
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
                let Some((i, kind)) = RobotTopic::parse(topic) else {
                    continue;
                };
                robots.entry(i).or_default().add(kind, topic, &v)?;
            }
        }
    }
    Ok(Channels {
        scenario,
        robots,
        truth,
        radio_events,
        first_ns,
        end_ns,
        messages,
    })
}

impl RobotChannels {
    /// Adds the message `v` of `topic`, the robot's channel `kind`; a channel the viewer does
    /// not show is passed over.
    fn add(&mut self, kind: RobotTopic, topic: &str, v: &Value) -> Result<(), String> {
        match kind {
            RobotTopic::Statements => {
                let m: Mds = serde_json::from_value(field(v, topic, "statement")?.clone())
                    .map_err(|e| format!("{topic}: bad statement: {e}"))?;
                let truth = point(v, topic, "true_location")?;
                self.statements
                    .push((integer(v, topic, "index")?, m, truth));
            }
            RobotTopic::Fixes => {
                let fixed: FixedPose = serde_json::from_value(field(v, topic, "fixed")?.clone())
                    .map_err(|e| format!("{topic}: bad fix: {e}"))?;
                self.fixes.push((integer_as(v, topic, "at")?, fixed));
            }
            RobotTopic::TruePose => {
                let pose = TruePose {
                    x: number(v, topic, "x")?,
                    y: number(v, topic, "y")?,
                    heading: number(v, topic, "heading")?,
                    // Both absent from recordings older than reconfiguration and
                    // deaths: the first configuration, alive.
                    config: ConfigId(match v.get("config") {
                        None => 0,
                        Some(_) => integer_as(v, topic, "config")?,
                    }),
                    alive: match v.get("alive") {
                        None => true,
                        Some(a) => a.as_bool().ok_or_else(|| {
                            format!("{topic}: field `alive` is not true or false")
                        })?,
                    },
                };
                self.true_poses.push((time(v, topic, "time")?, pose));
            }
            RobotTopic::BelievedPose => {
                let pose = Pose {
                    x: number(v, topic, "x")?,
                    y: number(v, topic, "y")?,
                    heading: number(v, topic, "heading")?,
                };
                self.believed.push((time(v, topic, "time")?, pose));
            }
            RobotTopic::Global => {
                let (spec, occupancy, known) = grid(v, topic)?;
                self.global = Some(GlobalMap {
                    spec,
                    occupancy,
                    known,
                });
            }
            // Foxglove's drawings of what the channels above hold, and what the viewer
            // repaints from the log itself.
            RobotTopic::PerceivedPose
            | RobotTopic::LocalCorrected
            | RobotTopic::TruePoseInFrame
            | RobotTopic::BelievedPoseInFrame
            | RobotTopic::Scene
            | RobotTopic::Sonar
            | RobotTopic::Coverage => {}
        }
        Ok(())
    }
}
