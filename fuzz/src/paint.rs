//! The painter given any statement: a robot spec, a small grid and statements built field by field
//! from the fuzzer's bytes (mirror types deriving `Arbitrary`, so mdl-core needs no fuzzing code).

use arbitrary::{Arbitrary, Result, Unstructured};
use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::{
    ActionReaction, Brush, BrushCorrection, BrushKind, ConfigId, ConfigSpec, ContactMount, CorFac,
    GridSpec, LabelId, LaserMount, LocalMap, Location, Mds, PoseCorrection, Position,
    ReactionCorrection, RobotSpec, SonarMount, Time, WaypointAnswer,
};

/// A number as the fuzzer should try it: mostly of the size a world has, sometimes one of the
/// values that break arithmetic, sometimes any bit pattern.
#[derive(Debug, Clone, Copy)]
struct Num(f64);

const SPECIAL: [f64; 14] = [
    0.0,
    -0.0,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-12,
    1e6,
    1e12,
    -1e12,
    1e300,
];

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(Num(match u.int_in_range(0..=7u8)? {
            0..=4 => f64::from(u.arbitrary::<i16>()?) / 64.0,
            5 => *u.choose(&SPECIAL)?,
            6 => f64::from(u.arbitrary::<i32>()?) / 1024.0,
            _ => f64::from_bits(u.arbitrary()?),
        }))
    }
}

/// A count up to `N`, so lists stay short whatever the input.
#[derive(Debug, Clone, Copy)]
struct Few<const N: u8>(usize);

impl<'a, const N: u8> Arbitrary<'a> for Few<N> {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(Few(usize::from(u.int_in_range(0..=N)?)))
    }
}

fn list<'a, T: Arbitrary<'a>, const N: u8>(u: &mut Unstructured<'a>) -> Result<Vec<T>> {
    let Few(n) = u.arbitrary::<Few<N>>()?;
    (0..n).map(|_| u.arbitrary()).collect()
}

#[derive(Debug, Arbitrary)]
struct FuzzSonar {
    offset_x: Num,
    offset_y: Num,
    heading: Num,
    beam_width: Num,
    max_range: Num,
}

#[derive(Debug, Arbitrary)]
struct FuzzLaser {
    offset_x: Num,
    offset_y: Num,
    heading: Num,
    max_range: Num,
}

#[derive(Debug)]
struct FuzzConfig {
    radius: Num,
    sonars: Vec<FuzzSonar>,
    lasers: Vec<FuzzLaser>,
    contact: Option<(Num, Num)>,
    echo_half_thickness: Num,
}

impl<'a> Arbitrary<'a> for FuzzConfig {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(FuzzConfig {
            radius: u.arbitrary()?,
            sonars: list::<_, 12>(u)?,
            lasers: list::<_, 3>(u)?,
            contact: u.arbitrary()?,
            echo_half_thickness: u.arbitrary()?,
        })
    }
}

impl FuzzConfig {
    fn spec(&self) -> ConfigSpec {
        ConfigSpec {
            radius: self.radius.0,
            sonars: self
                .sonars
                .iter()
                .map(|s| SonarMount {
                    offset_x: s.offset_x.0,
                    offset_y: s.offset_y.0,
                    heading: s.heading.0,
                    beam_width: s.beam_width.0,
                    max_range: s.max_range.0,
                })
                .collect(),
            lasers: self
                .lasers
                .iter()
                .map(|l| LaserMount {
                    offset_x: l.offset_x.0,
                    offset_y: l.offset_y.0,
                    heading: l.heading.0,
                    max_range: l.max_range.0,
                })
                .collect(),
            contact: self.contact.map(|(w, d)| ContactMount {
                width: w.0,
                depth: d.0,
            }),
            echo_half_thickness: self.echo_half_thickness.0,
            // The painter never reads it.
            traction: None,
        }
    }
}

#[derive(Debug)]
enum FuzzAction {
    Move(Num, Option<Num>),
    Rotate(Num, Option<Num>),
    SonarRing(Vec<Option<Num>>),
    Laser(u8, Option<Num>),
    Contact(bool),
    WaypointFix(Option<(u32, Num, Num, Num, Num)>),
    System(String, Option<String>),
}

impl<'a> Arbitrary<'a> for FuzzAction {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(match u.int_in_range(0..=6u8)? {
            0 => FuzzAction::Move(u.arbitrary()?, u.arbitrary()?),
            1 => FuzzAction::Rotate(u.arbitrary()?, u.arbitrary()?),
            2 => FuzzAction::SonarRing(list::<_, 16>(u)?),
            3 => FuzzAction::Laser(u.int_in_range(0..=3)?, u.arbitrary()?),
            4 => FuzzAction::Contact(u.arbitrary()?),
            5 => FuzzAction::WaypointFix(u.arbitrary()?),
            _ => FuzzAction::System(u.arbitrary()?, u.arbitrary()?),
        })
    }
}

impl FuzzAction {
    fn reaction(&self) -> ActionReaction {
        match self {
            FuzzAction::Move(c, r) => ActionReaction::Move {
                commanded: c.0,
                reported: r.map(|r| r.0),
            },
            FuzzAction::Rotate(c, r) => ActionReaction::Rotate {
                commanded: c.0,
                reported: r.map(|r| r.0),
            },
            FuzzAction::SonarRing(ranges) => ActionReaction::SonarRing {
                ranges: ranges.iter().map(|r| r.map(|r| r.0)).collect(),
            },
            FuzzAction::Laser(mount, range) => ActionReaction::Laser {
                mount: *mount,
                range: range.map(|r| r.0),
            },
            FuzzAction::Contact(hit) => ActionReaction::Contact { hit: *hit },
            FuzzAction::WaypointFix(a) => ActionReaction::WaypointFix {
                answer: a.map(|(waypoint, x, y, range, bearing)| WaypointAnswer {
                    waypoint,
                    locked_x: x.0,
                    locked_y: y.0,
                    range: range.0,
                    bearing: bearing.0,
                }),
            },
            FuzzAction::System(action, status) => ActionReaction::System {
                action: action.clone(),
                status: status.clone(),
            },
        }
    }
}

/// The brush: usually the reaction's natural one (what the agent writes), sometimes any.
#[derive(Debug, Arbitrary)]
enum FuzzBrush {
    Natural,
    Laser,
    SonarArc,
    Contact,
    Footprint,
    Null,
}

#[derive(Debug, Arbitrary)]
struct FuzzMds {
    time_step: u8,
    location: Option<(Num, Num)>,
    rotation: Option<Num>,
    config: Option<u8>,
    action: Option<FuzzAction>,
    brush: FuzzBrush,
    label: Option<u8>,
    pose_correction: Option<(Num, Num, Num)>,
    reaction_correction: Option<(Num, Num)>,
    brush_correction: Option<Option<Num>>,
}

impl FuzzMds {
    fn mds(&self, time: u64) -> Mds {
        let action_reaction = self.action.as_ref().map(FuzzAction::reaction);
        let kind = match self.brush {
            FuzzBrush::Natural => action_reaction
                .as_ref()
                .map_or(BrushKind::Null, ActionReaction::natural_brush),
            FuzzBrush::Laser => BrushKind::Laser,
            FuzzBrush::SonarArc => BrushKind::SonarArc,
            FuzzBrush::Contact => BrushKind::Contact,
            FuzzBrush::Footprint => BrushKind::Footprint,
            FuzzBrush::Null => BrushKind::Null,
        };
        Mds {
            time: Time(time as f64),
            position: Position {
                location: self.location.map(|(x, y)| Location::xy(x.0, y.0)),
                rotation: self.rotation.map(|r| r.0),
                config: self.config.map(|c| ConfigId(u16::from(c))),
            },
            action_reaction,
            brush: Brush {
                kind,
                environment: Vec::new(),
                label: self.label.map(LabelId),
            },
            corfac: CorFac {
                time: None,
                pose: self.pose_correction.map(|(dx, dy, dt)| PoseCorrection {
                    dx: dx.0,
                    dy: dy.0,
                    dtheta: dt.0,
                }),
                reaction: self
                    .reaction_correction
                    .map(|(scale, offset)| ReactionCorrection {
                        scale: scale.0,
                        offset: offset.0,
                    }),
                brush: self.brush_correction.map(|m| BrushCorrection {
                    max_range: m.map(|m| m.0),
                }),
            },
        }
    }
}

#[derive(Debug)]
struct PaintInput {
    width: u8,
    height: u8,
    resolution: Num,
    origin: (Num, Num),
    configs: Vec<FuzzConfig>,
    statements: Vec<FuzzMds>,
    correction: (Num, Num, Num),
    fixes: Vec<(u8, Num, Num, Option<Num>)>,
    tdt: u8,
}

impl<'a> Arbitrary<'a> for PaintInput {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(PaintInput {
            width: u.arbitrary()?,
            height: u.arbitrary()?,
            resolution: u.arbitrary()?,
            origin: u.arbitrary()?,
            configs: list::<_, 2>(u)?,
            statements: list::<_, 12>(u)?,
            correction: u.arbitrary()?,
            fixes: list::<_, 3>(u)?,
            tdt: u.arbitrary()?,
        })
    }
}

/// Largest side of the fuzzed grid, cells.
pub const MAX_SIDE: u32 = 64;

/// What must hold of any painted map: band b2 is 0 or 1, and an unknown cell holds 0 in b1.
fn check_bands(map: &LocalMap) {
    for (i, (&k, &o)) in map.known().iter().zip(map.occupancy()).enumerate() {
        assert!(
            k == 1 || (k == 0 && o == 0),
            "painted cell {i}: known {k}, occupancy {o}"
        );
    }
}

/// Target `paint_statement`: a robot spec (one or two configurations), a grid of at most
/// [`MAX_SIDE`]² cells and up to 12 statements, all from the bytes. Each statement is painted raw
/// and with a pose correction by `Painter::paint_statement`; then the statements that a log accepts
/// are put in one, fixes applied with a TDT, and the log painted raw and corrected.
pub fn paint_statement(data: &[u8]) {
    let Ok(input) = Unstructured::new(data).arbitrary::<PaintInput>() else {
        return;
    };
    let spec = RobotSpec {
        configs: input.configs.iter().map(FuzzConfig::spec).collect(),
    };
    let Ok(painter) = Painter::new(&spec) else {
        return;
    };
    let side = |v: u8| 1 + u32::from(v) % MAX_SIDE;
    let Ok(grid) = GridSpec::new(
        side(input.width),
        side(input.height),
        input.resolution.0,
        input.origin.0 .0,
        input.origin.1 .0,
    ) else {
        return;
    };
    let mut map = LocalMap::new(grid).expect("a valid grid makes a map");
    let (dx, dy, dtheta) = input.correction;
    let correction = PoseCorrection {
        dx: dx.0,
        dy: dy.0,
        dtheta: dtheta.0,
    };
    let mut time = 0u64;
    let statements: Vec<Mds> = input
        .statements
        .iter()
        .map(|s| {
            time += u64::from(s.time_step);
            s.mds(time)
        })
        .collect();
    for m in &statements {
        painter.paint_statement(m, None, &mut map);
        painter.paint_statement(m, Some(correction), &mut map);
    }
    check_bands(&map);

    let mut log = MdlLog::new();
    for m in statements {
        let _ = log.append(m);
    }
    let tdt = TdtKind::from_name(TdtKind::NAMES[usize::from(input.tdt) % TdtKind::NAMES.len()])
        .expect("every listed TDT name parses");
    for (at, x, y, rotation) in &input.fixes {
        let fixed = FixedPose {
            x: x.0,
            y: y.0,
            rotation: rotation.map(|r| r.0),
        };
        let _ = log.apply_fix(usize::from(*at), fixed, &tdt);
    }
    for mode in [PaintMode::Raw, PaintMode::Corrected] {
        painter.paint_log(&log, mode, &mut map);
        check_bands(&map);
    }
}
