//! The Map Description Statement (Eq. 19) and its five elements.
//!
//! Every element the dissertation allows to be empty (its ∅) is an `Option` here. The one exception is
//! the time stamp: the log is a *sequence* ordered by time (§4.2), so a statement without a time could
//! not be placed in it.

use serde::{Deserialize, Serialize};

/// When a statement was taken (Eq. 20): seconds on the robot's clock. Robots need not share a
/// clock; a log only requires its times to be finite, at least 0 and monotone non-decreasing.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
pub struct Time(pub f64);

/// Index of a robot configuration `P_C` in its [`RobotSpec`](crate::RobotSpec).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ConfigId(pub u16);

/// Index into a local map's label table (band b3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct LabelId(pub u8);

/// `P_L`: location in world units. `z` is ∅ in the planar world the simulator models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Location {
    /// East–west coordinate, world units.
    pub x: f64,
    /// North–south coordinate, world units.
    pub y: f64,
    /// Height, world units; `None` (∅) in the planar world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
}

impl Location {
    /// A planar location at (`x`, `y`), world units, with `z` ∅.
    pub fn xy(x: f64, y: f64) -> Self {
        Self { x, y, z: None }
    }
}

/// The position element (Eq. 21): `(P_L, P_R, P_C)`. Rotation is about the vertical axis, radians,
/// counter-clockwise from the +x axis ("due east").
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Position {
    /// `P_L`, where the robot believes it is; `None` when it does not know. A statement without a
    /// location cannot be painted or fixed.
    pub location: Option<Location>,
    /// `P_R`, the heading the robot believes it has, radians; `None` when unknown.
    pub rotation: Option<f64>,
    /// `P_C`, the configuration the robot was in; `None` is configuration 0.
    pub config: Option<ConfigId>,
}

impl Position {
    /// A planar pose in the default configuration.
    pub fn pose(x: f64, y: f64, rotation: f64) -> Self {
        Self {
            location: Some(Location::xy(x, y)),
            rotation: Some(rotation),
            config: None,
        }
    }

    /// `Some(name)` of the first non-finite coordinate, so callers can name the bad field.
    pub fn first_non_finite(&self) -> Option<&'static str> {
        if let Some(l) = &self.location {
            if !l.x.is_finite() {
                return Some("position.location.x");
            }
            if !l.y.is_finite() {
                return Some("position.location.y");
            }
            if l.z.is_some_and(|z| !z.is_finite()) {
                return Some("position.location.z");
            }
        }
        if self.rotation.is_some_and(|r| !r.is_finite()) {
            return Some("position.rotation");
        }
        None
    }
}

/// What a waypoint answered to a query (§3.2.1): its locked position and the range and bearing the
/// robot measured to it. Bearing is relative to the robot's heading, radians, counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaypointAnswer {
    /// Id of the waypoint that answered.
    pub waypoint: u32,
    /// x of the position the waypoint has locked (the one it believes and announces), world units.
    pub locked_x: f64,
    /// y of the position the waypoint has locked, world units.
    pub locked_y: f64,
    /// Measured distance from the robot to the waypoint, world units.
    pub range: f64,
    /// Measured direction of the waypoint relative to the robot's heading, radians,
    /// counter-clockwise.
    pub bearing: f64,
}

/// The action/reaction pair (Eq. 22). The intended value (the action) and the accomplished value (the
/// reaction) are both kept; a reaction may be ∅ (the command failed or returned nothing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ActionReaction {
    /// Move straight ahead. `reported` is what the encoders say was travelled, world units.
    Move {
        /// The distance commanded, world units (negative: backwards).
        commanded: f64,
        /// The distance the encoders counted, world units; `None` when the move reported nothing.
        reported: Option<f64>,
    },
    /// Turn in place, radians, counter-clockwise positive.
    Rotate {
        /// The angle commanded, radians, counter-clockwise positive.
        commanded: f64,
        /// The angle the encoders counted, radians; `None` when the rotation reported nothing.
        reported: Option<f64>,
    },
    /// Fire the whole sonar ring; one entry per mount of the current configuration. `None` is "no echo
    /// within the maximum range".
    SonarRing {
        /// Ranges in world units, in the order of the configuration's sonar mounts.
        ranges: Vec<Option<f64>>,
    },
    /// Fire one laser; `None` is "no return within the maximum range".
    Laser {
        /// Index of the laser in the configuration's list of laser mounts.
        mount: u8,
        /// Range in world units; `None` is no return within the maximum range.
        range: Option<f64>,
    },
    /// Read the contact (bump) sensor.
    Contact {
        /// Whether the sensor touched something.
        hit: bool,
    },
    /// Query for a waypoint; `None` when no waypoint was in range and line of sight.
    WaypointFix {
        /// The waypoint's answer; `None` when no waypoint was in range and line of sight.
        answer: Option<WaypointAnswer>,
    },
    /// A system event (reboot, self-test, reconfiguration …) with its status text.
    System {
        /// What happened or was asked for, as text.
        action: String,
        /// The status it ended with; `None` when there was none.
        status: Option<String>,
    },
}

impl ActionReaction {
    /// Distance the robot believes it moved, for TDTs keyed to movement: the encoder report, else the
    /// command. `None` for anything that is not a move.
    pub fn moved_distance(&self) -> Option<f64> {
        match self {
            ActionReaction::Move {
                commanded,
                reported,
            } => Some(reported.unwrap_or(*commanded).abs()),
            _ => None,
        }
    }

    /// Whether this is a [`ActionReaction::Move`].
    pub fn is_move(&self) -> bool {
        matches!(self, ActionReaction::Move { .. })
    }

    /// The brush a reaction of this kind paints with (Fig. 19).
    pub fn natural_brush(&self) -> BrushKind {
        match self {
            ActionReaction::Move { .. } => BrushKind::Footprint,
            ActionReaction::SonarRing { .. } => BrushKind::SonarArc,
            ActionReaction::Laser { .. } => BrushKind::Laser,
            ActionReaction::Contact { .. } => BrushKind::Contact,
            ActionReaction::Rotate { .. }
            | ActionReaction::WaypointFix { .. }
            | ActionReaction::System { .. } => BrushKind::Null,
        }
    }

    /// `Some(name)` of the first non-finite number in the pair.
    pub fn first_non_finite(&self) -> Option<&'static str> {
        let bad = |v: f64| !v.is_finite();
        match self {
            ActionReaction::Move {
                commanded,
                reported,
            } => {
                if bad(*commanded) {
                    Some("move.commanded")
                } else if reported.is_some_and(bad) {
                    Some("move.reported")
                } else {
                    None
                }
            }
            ActionReaction::Rotate {
                commanded,
                reported,
            } => {
                if bad(*commanded) {
                    Some("rotate.commanded")
                } else if reported.is_some_and(bad) {
                    Some("rotate.reported")
                } else {
                    None
                }
            }
            ActionReaction::SonarRing { ranges } => ranges
                .iter()
                .any(|r| r.is_some_and(bad))
                .then_some("sonar_ring.ranges"),
            ActionReaction::Laser { range, .. } => range.is_some_and(bad).then_some("laser.range"),
            ActionReaction::WaypointFix { answer: Some(a) } => {
                if [a.locked_x, a.locked_y, a.range, a.bearing]
                    .into_iter()
                    .any(bad)
                {
                    Some("waypoint_fix.answer")
                } else {
                    None
                }
            }
            _ => None,
        }
    }
}

/// How a reaction is painted (Fig. 19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BrushKind {
    /// Free ray to the range, occupied dot at its end.
    Laser,
    /// Free cone to the range, occupied arc at the range.
    SonarArc,
    /// Occupied patch directly ahead of the body.
    Contact,
    /// Free area swept by the body during a move.
    Footprint,
    /// Paints nothing (rotations, system events, waypoint queries).
    Null,
}

/// One environmental register sampled at the time of the event (humidity, surface type …).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvRegister {
    /// Which register, as [`Brush::register`] and the register-weighted TDT look it up.
    pub name: String,
    /// The value sampled; its unit is the register's own.
    pub value: f64,
}

/// The brush element (Eq. 23): the brush shape, the environment registers that may change its meaning,
/// and an optional symbolic label written into band b3 where the brush paints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Brush {
    /// The shape painted; it must fit the reaction, or the statement is skipped.
    pub kind: BrushKind,
    /// Environment registers sampled with the statement; empty when none were recorded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub environment: Vec<EnvRegister>,
    /// The label written into band b3 of every cell the brush paints; `None` leaves b3 as it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<LabelId>,
}

impl Brush {
    /// A brush of `kind` with no environment registers and no label.
    pub fn new(kind: BrushKind) -> Self {
        Self {
            kind,
            environment: Vec::new(),
            label: None,
        }
    }

    /// The value of the named environment register, if it was recorded.
    pub fn register(&self, name: &str) -> Option<f64> {
        self.environment
            .iter()
            .find(|r| r.name == name)
            .map(|r| r.value)
    }
}

/// `CF_P`: a correction added to the recorded pose.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseCorrection {
    /// Added to the recorded x, world units.
    pub dx: f64,
    /// Added to the recorded y, world units.
    pub dy: f64,
    /// Heading correction, radians.
    #[serde(default)]
    pub dtheta: f64,
}

impl PoseCorrection {
    /// No correction: the recorded pose as it is.
    pub const ZERO: PoseCorrection = PoseCorrection {
        dx: 0.0,
        dy: 0.0,
        dtheta: 0.0,
    };

    /// `self + f · (other − self)`: the point a fraction `f` of the way towards `other`.
    pub fn lerp(self, other: PoseCorrection, f: f64) -> PoseCorrection {
        PoseCorrection {
            dx: self.dx + f * (other.dx - self.dx),
            dy: self.dy + f * (other.dy - self.dy),
            dtheta: self.dtheta + f * (other.dtheta - self.dtheta),
        }
    }
}

/// `CF_AR`: a correction of the reaction, `value · scale + offset` (a detected systematic sensor bias).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReactionCorrection {
    /// Factor on the recorded value (1 leaves it unscaled); the painter applies the correction to
    /// sonar and laser ranges.
    pub scale: f64,
    /// Added after scaling, in the reaction's unit (world units for a range).
    pub offset: f64,
}

/// `CF_B`: a correction of the brush, e.g. ignoring echoes beyond a range the sensor is no longer
/// trusted at.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BrushCorrection {
    /// Longest range still trusted, world units: a reading beyond it is painted as no echo, free
    /// out to this range. `None` keeps the mount's own maximum range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_range: Option<f64>,
}

/// The correction factor (Eq. 24): `(CF_T, CF_P, CF_AR, CF_B)`. All start ∅.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CorFac {
    /// `CF_T`: seconds to add to the statement's time (a clock offset learnt later). The mission
    /// clock is shared and exact, so no engine sets it yet; it is kept so a log can carry one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// `CF_P`: the pose correction a TDT wrote for this statement; `None` inherits the carry of
    /// the last fix before it (see [`crate::log::MdlLog::effective_pose_correction`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseCorrection>,
    /// `CF_AR`: the reaction correction; `None` paints the reaction as recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reaction: Option<ReactionCorrection>,
    /// `CF_B`: the brush correction; `None` paints the brush as recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brush: Option<BrushCorrection>,
}

impl CorFac {
    /// Whether all four elements are ∅.
    pub fn is_empty(&self) -> bool {
        self.time.is_none()
            && self.pose.is_none()
            && self.reaction.is_none()
            && self.brush.is_none()
    }
}

/// A Map Description Statement (Eq. 19): `(Time, Position, A/R, Brush, CorFac)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mds {
    /// When the statement was taken.
    pub time: Time,
    /// The pose as the robot recorded it; never edited, corrections go into `corfac`.
    pub position: Position,
    /// What was done and what came of it; `None` (∅) paints nothing.
    pub action_reaction: Option<ActionReaction>,
    /// How the reaction is painted.
    pub brush: Brush,
    /// The correction factors; all ∅ until something corrects the statement (a fix writes the
    /// pose element).
    #[serde(default, skip_serializing_if = "CorFac::is_empty")]
    pub corfac: CorFac,
}

impl Mds {
    /// A statement whose brush is the natural one for its action and whose correction is ∅.
    pub fn new(time: Time, position: Position, action_reaction: ActionReaction) -> Self {
        let brush = Brush::new(action_reaction.natural_brush());
        Self {
            time,
            position,
            action_reaction: Some(action_reaction),
            brush,
            corfac: CorFac::default(),
        }
    }

    /// Whether the statement's action is a move.
    pub fn is_move(&self) -> bool {
        self.action_reaction
            .as_ref()
            .is_some_and(ActionReaction::is_move)
    }

    /// [`ActionReaction::moved_distance`] of the statement's action, world units; `None` when it
    /// is not a move or has no action.
    pub fn moved_distance(&self) -> Option<f64> {
        self.action_reaction
            .as_ref()
            .and_then(ActionReaction::moved_distance)
    }
}
