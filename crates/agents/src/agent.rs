//! The mapping agent: the MDL bookkeeping every robot program runs on (Table 5's "Add MDL Entry").
//!
//! Every command a program gives goes through the agent, which records it and its reading as a Map
//! Description Statement at the pose the robot *believed* it had, paints the statement into the raw
//! and the corrected local map at once, and keeps its dead-reckoned pose. Recorded poses are pure
//! dead reckoning and are never reset; a fix only changes correction factors. The pose a program
//! navigates by is the dead-reckoned pose plus the correction in force since the last fix, so
//! navigation continues from the corrected pose while the raw record stays raw.

use std::collections::BTreeMap;
use std::sync::Arc;

use mdl_core::fusion::Fusion;
use mdl_core::log::{AppliedFix, FixedPose, LogError, MdlLog};
use mdl_core::message::{encode, DecodedMap, MapHeader, DEFAULT_TILE_SIZE};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::robot_id::RobotId;
use mdl_core::tdt::TdtKind;
use mdl_core::{
    ActionReaction, EnvRegister, GlobalMap, GridSpec, LocalMap, Location, Mds, Position, RobotSpec,
    SpecError, Time, WaypointAnswer,
};
use mdl_sim::radio::Destination;
use mdl_sim::{Message, Reading};

use crate::decoded::DecodedMaps;
use crate::notes::{self, Note};
use crate::tunnel::{is_tunnel_message, Tunnel};
use mdl_core::math;

/// A planar pose: position and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// x of the body's centre, world units.
    pub x: f64,
    /// y of the body's centre, world units.
    pub y: f64,
    /// Radians, counter-clockwise from +x; not wrapped (turns add up).
    pub heading: f64,
}

/// Counts of what the agent did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct AgentCounters {
    /// Commands given, of every kind (waits and idles included).
    pub commands: u64,
    /// Moves given, whether or not they bumped.
    pub moves: u64,
    /// Rotations given.
    pub rotations: u64,
    /// Sonar rings fired.
    pub scans: u64,
    /// Moves that ended against something (the contact sensor fired as the body stopped).
    pub bumps: u64,
    /// Waypoint queries given, answered or not.
    pub waypoint_queries: u64,
    /// Fixes applied to the log ([`MappingAgent::apply_fix`]).
    pub fixes: u64,
    /// Waypoints dropped.
    pub deployed: u64,
    /// Local maps broadcast.
    pub maps_sent: u64,
    /// Local maps received and used.
    pub maps_received: u64,
    /// Tiles of received maps dropped as damaged (their previous content was kept).
    pub tiles_dropped: u64,
    /// Messages that could not be read at all (damaged header, damaged tunnel message).
    pub messages_unreadable: u64,
    /// Tunnels this robot found and put on the team's queue (§3.3.1).
    pub tunnels_found: u64,
    /// Tunnels first learnt of from another robot's broadcast.
    pub tunnels_heard: u64,
    /// Notes its program sent the team ([`crate::notes`]).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub notes_sent: u64,
    /// Notes received intact from teammates.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub notes_received: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// What an agent knows of its team (§3.2.4, Fig. 24): the newest local map received from each
/// other robot, and the global map fused from those and its own. Nothing here ever flows back into
/// the agent's local maps.
struct Team {
    /// Each robot's newest map and its version: shared with every teammate that decoded the same
    /// broadcast ([`DecodedMaps`]), private where a damaged tile was patched.
    received: BTreeMap<u32, (u32, Arc<LocalMap>)>,
    fusion: Fusion,
    global: GlobalMap,
    last_best: GlobalMap,
    /// Version counter of the maps this agent sends.
    version: u32,
    /// The team's tunnel queue as this agent knows it, in the order it learnt of them.
    tunnels: Vec<Tunnel>,
    /// Notes the program queued, to go out with the next broadcast.
    outbox: Vec<Vec<u8>>,
    /// Notes heard and not yet read by the program.
    inbox: Vec<Note>,
}

/// One robot's mapping agent: its MDL log (each statement with its pose epoch), the raw and the
/// corrected local map painted from that log, its dead-reckoned pose, the TDT it corrects with at
/// registry points, and what it knows of its team (received maps, the fused global map, the
/// tunnel queue).
pub struct MappingAgent {
    id: u32,
    team: Team,
    spec: RobotSpec,
    painter: Painter,
    log: MdlLog,
    /// For each statement, how many of this robot's commands had been carried out when it was at
    /// the pose the statement records: what lets the runner pair the log with the true path.
    pose_epochs: Vec<u64>,
    raw: LocalMap,
    corrected: LocalMap,
    /// Pure dead reckoning from the start pose.
    dead_reckoned: Pose,
    tdt: TdtKind,
    counters: AgentCounters,
    /// Waypoints the robot set out with (what it knows it carries).
    waypoints_carried: u32,
}

impl MappingAgent {
    /// Robot `id`'s agent, which believes it starts at `start` (the start pose is assumed
    /// accurate, §4.9).
    pub fn new(
        id: u32,
        spec: RobotSpec,
        start: Pose,
        grid: GridSpec,
        tdt: TdtKind,
    ) -> Result<Self, SpecError> {
        let painter = Painter::new(&spec)?;
        let raw = LocalMap::new(grid).expect("grid validated by the scenario");
        let global = GlobalMap::new(grid).expect("grid validated by the scenario");
        Ok(MappingAgent {
            id,
            team: Team {
                received: BTreeMap::new(),
                fusion: Fusion::new(),
                last_best: global.clone(),
                global,
                version: 0,
                tunnels: Vec::new(),
                outbox: Vec::new(),
                inbox: Vec::new(),
            },
            corrected: raw.clone(),
            raw,
            spec,
            painter,
            log: MdlLog::new(),
            pose_epochs: Vec::new(),
            dead_reckoned: start,
            tdt,
            counters: AgentCounters::default(),
            waypoints_carried: 0,
        })
    }

    /// The agent of a robot that sets out carrying `n` waypoints to deploy.
    pub fn carrying(mut self, n: u32) -> Self {
        self.waypoints_carried = n;
        self
    }

    /// Waypoints the robot still carries: those it set out with less those it has deployed.
    pub fn waypoints_left(&self) -> u32 {
        self.waypoints_carried
            .saturating_sub(self.counters.deployed.min(u32::MAX as u64) as u32)
    }

    /// The robot's id: its index in the scenario's robots, which stamps the maps it sends.
    pub fn id(&self) -> u32 {
        self.id
    }

    /// The fused global map (Eq. 16): for navigation and completion only.
    pub fn global_map(&self) -> &GlobalMap {
        &self.team.global
    }

    /// The global map with the most known cells seen so far (§5.3.2's "last, best" map).
    pub fn last_best_map(&self) -> &GlobalMap {
        &self.team.last_best
    }

    /// Robots whose maps this agent has received.
    pub fn heard_from(&self) -> Vec<u32> {
        self.team.received.keys().copied().collect()
    }

    /// The broadcasts of the corrected local map as a tiled map message (§4.8, Table 6 line 51),
    /// stamped `clock_us` microseconds, and of the tunnels this robot found: what the runner sends.
    pub fn share(&mut self, clock_us: u64) -> Vec<(Destination, Vec<u8>)> {
        let mut out = Vec::new();
        self.team.version += 1;
        let header = MapHeader {
            robot: self.id,
            version: self.team.version,
            time: clock_us,
            spec: *self.corrected.spec(),
            tile_size: DEFAULT_TILE_SIZE,
        };
        if let Ok(bytes) = encode(&self.corrected, &header) {
            out.push((Destination::Broadcast, bytes));
            self.counters.maps_sent += 1;
        }
        // The queue is shared by broadcast (§3.3.1); resending the tunnels this robot found with
        // every map lets a robot that lost a copy, or joined late, still learn of them.
        for t in self.team.tunnels.iter().filter(|t| t.finder == self.id) {
            out.push((Destination::Broadcast, t.encode()));
        }
        out.extend(self.queued_notes());
        out
    }

    /// The notes the program queued, as broadcasts, taken: a finished robot sends these even
    /// though it sends no more maps.
    pub fn queued_notes(&mut self) -> Vec<(Destination, Vec<u8>)> {
        self.team
            .outbox
            .drain(..)
            .map(|note| (Destination::Broadcast, note))
            .collect()
    }

    /// Queues a note to the team, to go out with the next broadcast ([`crate::notes`]); false
    /// when the text is longer than [`notes::MAX_NOTE_BYTES`] (nothing is queued).
    pub fn post_note(&mut self, text: &str) -> bool {
        let Some(bytes) = notes::encode(self.id, text) else {
            return false;
        };
        self.team.outbox.push(bytes);
        self.counters.notes_sent += 1;
        true
    }

    /// The notes heard since the last call, in the order they were heard.
    pub fn take_notes(&mut self) -> Vec<Note> {
        std::mem::take(&mut self.team.inbox)
    }

    /// The team's tunnels this agent knows of.
    pub fn tunnels(&self) -> &[Tunnel] {
        &self.team.tunnels
    }

    /// CheckForTunnels' EnQueue (§3.3.1): puts a tunnel this robot found on the queue unless it
    /// is already there; it goes out with the next map broadcast. Returns whether it was new.
    pub fn report_tunnel(&mut self, mut tunnel: Tunnel) -> bool {
        tunnel.finder = self.id;
        if self.team.tunnels.iter().any(|t| t.same_place(&tunnel)) {
            return false;
        }
        self.team.tunnels.push(tunnel);
        self.counters.tunnels_found += 1;
        true
    }

    /// Reads delivered messages, keeping the newest map of each robot; a damaged tile keeps that
    /// robot's previous content there. Hearing a list at once or in pieces, in the same order,
    /// leaves the agent the same: what it keeps of a robot is that robot's newest map (patched
    /// where a tile was damaged), and that is all fusion needs.
    pub fn hear(&mut self, messages: Vec<Message>) {
        self.hear_decoding(messages, &mut DecodedMaps::new());
    }

    /// [`MappingAgent::hear`], decoding maps through `maps`, which the agents of one mission share:
    /// a broadcast is decoded once for all of them, and they keep its map by reference. The agent
    /// ends up exactly as [`MappingAgent::hear`] leaves it.
    pub fn hear_decoding(&mut self, messages: Vec<Message>, maps: &mut DecodedMaps) {
        for m in messages {
            if notes::is_note_message(&m.payload) {
                match notes::decode(&m.payload) {
                    Some((from, text)) if from != self.id => {
                        self.counters.notes_received += 1;
                        self.team.inbox.push(Note {
                            from,
                            sent_at: m.sent_at,
                            text,
                        });
                    }
                    Some(_) => {}
                    None => self.counters.messages_unreadable += 1,
                }
                continue;
            }
            if is_tunnel_message(&m.payload) {
                match Tunnel::decode(&m.payload) {
                    Some(t) if t.finder != self.id => {
                        if !self.team.tunnels.iter().any(|q| q.same_place(&t)) {
                            self.team.tunnels.push(t);
                            self.counters.tunnels_heard += 1;
                        }
                    }
                    Some(_) => {}
                    None => self.counters.messages_unreadable += 1,
                }
                continue;
            }
            // decode refuses a map on any grid but this robot's own.
            let shared = maps.decode(&m.payload, self.corrected.spec());
            let Ok(decoded) = shared.as_ref() else {
                self.counters.messages_unreadable += 1;
                continue;
            };
            let from = decoded.header.robot;
            if from == self.id {
                continue;
            }
            let version = decoded.header.version;
            if self
                .team
                .received
                .get(&from)
                .is_some_and(|(v, _)| *v >= version)
            {
                continue;
            }
            self.counters.tiles_dropped += decoded.dropped_tiles.len() as u64;
            let map = match self.team.received.get(&from) {
                // Patching fills the damaged tiles from the previous map: a map of its own.
                Some((_, previous)) if !decoded.dropped_tiles.is_empty() => Arc::new(
                    DecodedMap {
                        header: decoded.header.clone(),
                        map: LocalMap::clone(&decoded.map),
                        dropped_tiles: decoded.dropped_tiles.clone(),
                    }
                    .patched_with(previous),
                ),
                _ => Arc::clone(&decoded.map),
            };
            self.team.received.insert(from, (version, map));
            self.counters.maps_received += 1;
        }
    }

    /// [`MappingAgent::fuse`], from the running sums `maps` keeps when this agent's received maps
    /// are the ones summed there ([`DecodedMaps::sums_for`]) and it fuses by the paper's equal
    /// vote: one pass over the cells instead of one a map. The global map is the same bytes
    /// either way.
    pub fn fuse_decoded(&mut self, maps: &DecodedMaps) {
        let from_sums = self
            .team
            .fusion
            .is_equal_vote()
            .then(|| maps.sums_for(self.id, self.received_maps()))
            .flatten();
        let Some((sums, own_broadcast)) = from_sums else {
            return self.fuse();
        };
        if Fusion::fuse_sums_into(sums, own_broadcast, &self.corrected, &mut self.team.global)
            .is_err()
        {
            return self.fuse();
        }
        self.keep_last_best();
    }

    fn keep_last_best(&mut self) {
        if self.team.global.known_cells() >= self.team.last_best.known_cells() {
            self.team.last_best.clone_from(&self.team.global);
        }
    }

    /// Each robot's newest map this agent received, with its version.
    pub(crate) fn received_maps(&self) -> &BTreeMap<u32, (u32, Arc<LocalMap>)> {
        &self.team.received
    }

    /// Fuses the own corrected local map with every received one into the global map (Γ).
    pub fn fuse(&mut self) {
        let mut maps: Vec<(RobotId, &LocalMap)> = vec![(RobotId(self.id), &self.corrected)];
        maps.extend(
            self.team
                .received
                .iter()
                .map(|(&r, (_, m))| (RobotId(r), m.as_ref())),
        );
        self.team
            .fusion
            .fuse_into(&maps, &mut self.team.global)
            .expect("every map is on the agent's own grid");
        self.keep_last_best();
    }

    /// Stops using robot `robot`'s data (a robot declared defective); takes effect at the next
    /// fusion.
    pub fn exclude(&mut self, robot: u32) {
        self.team.fusion = std::mem::take(&mut self.team.fusion).exclude(RobotId(robot));
    }

    /// The robot's body and sensors, every configuration of them.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }
    /// The MDL log: every statement recorded so far, with the correction factors of every fix.
    pub fn log(&self) -> &MdlLog {
        &self.log
    }
    /// For each statement of the log, the number of commands this robot had carried out when it
    /// was where the statement says: 0 for the start pose, `k` for the pose right after its `k`th
    /// command. Only commands move a robot, so this pairs every statement with one true pose.
    pub fn pose_epochs(&self) -> &[u64] {
        &self.pose_epochs
    }
    /// The local map painted from the statements exactly as recorded (pure dead reckoning).
    pub fn raw_map(&self) -> &LocalMap {
        &self.raw
    }
    /// The local map painted from the statements with every correction applied: the map this
    /// agent broadcasts and fuses.
    pub fn corrected_map(&self) -> &LocalMap {
        &self.corrected
    }
    /// What the agent has done so far.
    pub fn counters(&self) -> AgentCounters {
        self.counters
    }
    /// The TDT engine the agent corrects its log with at each fix.
    pub fn tdt(&self) -> &TdtKind {
        &self.tdt
    }

    /// The pose the robot navigates by: dead reckoning plus the correction in force.
    pub fn pose(&self) -> Pose {
        let c = self
            .log
            .carry_at(Location::xy(self.dead_reckoned.x, self.dead_reckoned.y));
        Pose {
            x: self.dead_reckoned.x + c.dx,
            y: self.dead_reckoned.y + c.dy,
            heading: self.dead_reckoned.heading + c.dtheta,
        }
    }

    /// The uncorrected dead-reckoned pose.
    pub fn dead_reckoned(&self) -> Pose {
        self.dead_reckoned
    }

    /// Records a statement taken at `clock` seconds at `pose`, the pose before the command just
    /// carried out.
    fn record(&mut self, clock: f64, pose: Pose, ar: ActionReaction) -> usize {
        self.record_at_epoch(clock, pose, ar, self.counters.commands - 1)
    }

    fn record_at_epoch(&mut self, clock: f64, pose: Pose, ar: ActionReaction, epoch: u64) -> usize {
        let mds = Mds::new(
            Time(clock),
            Position::pose(pose.x, pose.y, pose.heading),
            ar,
        );
        self.record_statement(mds, epoch)
    }

    fn record_statement(&mut self, mds: Mds, epoch: u64) -> usize {
        self.pose_epochs.push(epoch);
        let i = self
            .log
            .append(mds)
            .expect("agent statements are time-ordered and finite");
        self.painter
            .paint_range(&self.log, i..i + 1, PaintMode::Raw, &mut self.raw);
        self.painter.paint_range(
            &self.log,
            i..i + 1,
            PaintMode::Corrected,
            &mut self.corrected,
        );
        i
    }

    /// Counts a command given now; the statement it makes is recorded when its reading is in.
    pub(crate) fn count_command(&mut self) {
        self.counters.commands += 1;
    }

    /// A sonar ring fired at `clock` from `at` read `reading`; returns the ranges (`None`: no
    /// echo).
    pub(crate) fn note_sonar(
        &mut self,
        clock: f64,
        at: Pose,
        reading: Reading,
    ) -> Vec<Option<f64>> {
        self.counters.scans += 1;
        match reading {
            Reading::Sonar { ranges } => {
                self.record(
                    clock,
                    at,
                    ActionReaction::SonarRing {
                        ranges: ranges.clone(),
                    },
                );
                ranges
            }
            _ => Vec::new(),
        }
    }

    /// The contact sensor read at `clock` from `at`.
    pub(crate) fn note_contact(&mut self, clock: f64, at: Pose, reading: Reading) -> bool {
        let hit = matches!(reading, Reading::Contact { hit: true });
        if matches!(reading, Reading::Contact { .. }) {
            self.record(clock, at, ActionReaction::Contact { hit });
        }
        hit
    }

    /// A move of `distance` started at `clock` from `at` and ended at `ended`; returns what the
    /// encoders counted and whether the body bumped.
    pub(crate) fn note_move(
        &mut self,
        (clock, ended): (f64, f64),
        at: Pose,
        distance: f64,
        reading: Reading,
    ) -> (f64, bool) {
        self.counters.moves += 1;
        let Reading::Moved {
            reported,
            bumped,
            traction,
            ..
        } = reading
        else {
            return (0.0, false);
        };
        let mut mds = Mds::new(
            Time(clock),
            Position::pose(at.x, at.y, at.heading),
            ActionReaction::Move {
                commanded: distance,
                reported: Some(reported),
            },
        );
        if let Some(t) = traction {
            // What the traction sensor read goes with the move, for the `traction` TDT.
            mds.brush.environment.push(EnvRegister {
                name: TdtKind::TRACTION_REGISTER.to_string(),
                value: t,
            });
        }
        self.record_statement(mds, self.counters.commands - 1);
        if bumped {
            self.counters.bumps += 1;
            // The contact sensor fired when the body stopped: record it there and then, where the
            // robot believes it stopped.
            let (s, c) = math::sin_cos(at.heading);
            let stop = Pose {
                x: at.x + reported * c,
                y: at.y + reported * s,
                heading: at.heading,
            };
            let after_this_move = self.counters.commands;
            self.record_at_epoch(
                ended,
                stop,
                ActionReaction::Contact { hit: true },
                after_this_move,
            );
        }
        self.dead_reckoned.x += reported * math::cos(at.heading);
        self.dead_reckoned.y += reported * math::sin(at.heading);
        (reported, bumped)
    }

    /// A rotation by `angle` started at `clock` from `at`; returns the reported angle.
    pub(crate) fn note_rotate(
        &mut self,
        clock: f64,
        at: Pose,
        angle: f64,
        reading: Reading,
    ) -> f64 {
        self.counters.rotations += 1;
        let Reading::Rotated { reported, .. } = reading else {
            return 0.0;
        };
        self.record(
            clock,
            at,
            ActionReaction::Rotate {
                commanded: angle,
                reported: Some(reported),
            },
        );
        self.dead_reckoned.heading += reported;
        reported
    }

    /// A waypoint query at `clock` from `at`; records it and returns the answer with the index of
    /// the statement that holds it.
    pub(crate) fn note_query(
        &mut self,
        clock: f64,
        at: Pose,
        reading: Reading,
    ) -> Option<(usize, WaypointAnswer)> {
        self.counters.waypoint_queries += 1;
        let Reading::Waypoint { answer } = reading else {
            return None;
        };
        let i = self.record(clock, at, ActionReaction::WaypointFix { answer });
        answer.map(|a| (i, a))
    }

    /// A waypoint deployment; returns its id, or `None` when the robot carried none.
    pub(crate) fn note_deploy(&mut self, reading: Reading) -> Option<u32> {
        match reading {
            Reading::Deployed { waypoint } => {
                self.counters.deployed += 1;
                Some(waypoint)
            }
            _ => None,
        }
    }

    /// Where a waypoint's answer puts the robot, reading the bearing against the heading it
    /// navigates by.
    pub fn position_from(&self, answer: &WaypointAnswer) -> FixedPose {
        let a = self.pose().heading + answer.bearing;
        FixedPose {
            x: answer.locked_x - answer.range * math::cos(a),
            y: answer.locked_y - answer.range * math::sin(a),
            rotation: None,
        }
    }

    /// Applies a fix taken at statement `at` with the agent's TDT and repaints the corrected map.
    pub fn apply_fix(&mut self, at: usize, fixed: FixedPose) -> Result<AppliedFix, LogError> {
        let applied = self.log.apply_fix(at, fixed, &self.tdt)?;
        self.counters.fixes += 1;
        self.painter
            .paint_log(&self.log, PaintMode::Corrected, &mut self.corrected);
        Ok(applied)
    }

    /// Re-corrects the whole log with another engine (the raw record is untouched) and repaints.
    pub fn recorrect(&mut self, tdt: TdtKind) -> Result<(), LogError> {
        self.log.reapply(&tdt)?;
        self.tdt = tdt;
        self.painter
            .paint_log(&self.log, PaintMode::Corrected, &mut self.corrected);
        Ok(())
    }
}
