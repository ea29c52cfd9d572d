//! What the painter must know about a robot to interpret its statements: body radius and sensor
//! mounting geometry for each configuration `P_C` (§4.3, Fig. 16). A reconfigured robot's readings are
//! painted with the mounts of the configuration recorded in each statement.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::bounds::{Bound, MAX_CONFIGS, MAX_SENSORS};
use crate::math;
use crate::statement::ConfigId;

/// A sonar transducer: where it sits on the body and how it sees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarMount {
    /// Offset from the body centre in the robot frame (+x ahead, +y left), world units.
    pub offset_x: f64,
    /// Offset to the left of the body centre (+y in the robot frame), world units.
    pub offset_y: f64,
    /// Direction of the beam axis relative to the robot heading, radians.
    pub heading: f64,
    /// Full opening angle of the cone, radians, in (0, π).
    pub beam_width: f64,
    /// Longest range the transducer reports, world units.
    pub max_range: f64,
}

/// A laser range finder: a single ray.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserMount {
    /// Offset ahead of the body centre (+x in the robot frame), world units.
    pub offset_x: f64,
    /// Offset to the left of the body centre (+y in the robot frame), world units.
    pub offset_y: f64,
    /// Direction of the ray relative to the robot heading, radians, counter-clockwise.
    pub heading: f64,
    /// Longest range the laser reports, world units.
    pub max_range: f64,
}

/// The contact (bump) sensor at the front of the body; on a hit it paints a patch `width` wide and
/// `depth` deep directly ahead of the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactMount {
    /// Width of the patch across the heading, centred on it, world units.
    pub width: f64,
    /// Depth of the patch along the heading, from the body's rim outwards, world units.
    pub depth: f64,
}

/// A traction sensor (a wheel-slip detector): each move reports the traction factor of the
/// ground it started on — the factor a terrain patch multiplies the distance part of the move's
/// loss by (Eq. 41), 1 on plain ground — off by up to `noise` of it either way. The robot learns
/// where the ground is slippery, which a terrain-weighted TDT can use (§3.2.2, §4.7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionMount {
    /// The reading's relative error range: it is the true factor times `1 + noise·(2u − 1)`, `u`
    /// uniform in `[0, 1)`; in `[0, 1]`.
    pub noise: f64,
}

/// One configuration of the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigSpec {
    /// Body radius in this configuration, world units.
    pub radius: f64,
    /// The sonar ring, in the order a ring reading lists its ranges; at most
    /// [`MAX_SENSORS`].
    #[serde(default)]
    pub sonars: Vec<SonarMount>,
    /// The lasers, indexed by a laser reading's `mount`; at most [`MAX_SENSORS`].
    #[serde(default)]
    pub lasers: Vec<LaserMount>,
    /// The contact sensor; `None` when this configuration has none.
    #[serde(default)]
    pub contact: Option<ContactMount>,
    /// Half thickness of the occupied arc a sonar echo paints, world units. The painter never paints
    /// an arc thinner than one cell, so every cell the arc passes through is marked.
    #[serde(default)]
    pub echo_half_thickness: f64,
    /// The traction sensor; `None` (the dissertation's robot) when this configuration has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traction: Option<TractionMount>,
}

/// Everything the painter needs about one robot. Configuration `ConfigId(i)` is `configs[i]`; a
/// statement whose configuration is ∅ uses configuration 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The configurations `P_C`, at least one and at most [`MAX_CONFIGS`].
    pub configs: Vec<ConfigSpec>,
}

/// Why a [`RobotSpec`] was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpecError {
    /// The spec lists no configuration at all.
    #[error("robot spec has no configurations")]
    NoConfigs,
    /// A number, or a count of configurations or sensors, is out of range.
    #[error("robot spec field `{field}` is {}: {why}", crate::bounds::show(*value))]
    Invalid {
        /// Path of the field, as `configs[0].sonars[3].max_range`.
        field: String,
        /// The value refused (for a count, the count).
        value: f64,
        /// What the value must be, as "must be a finite number in (0, 1e6]".
        why: String,
    },
}

impl RobotSpec {
    /// The dissertation's robot (§5.1.2): radius 5 in a 100 × 100 world, a ring of 8 sonars equally
    /// spaced round the body, a contact sensor ahead. Beam width 30° and range 30 are this project's
    /// choice; the dissertation does not state them.
    pub fn paper_robot() -> Self {
        Self::ring_robot(5.0, 8, 30f64.to_radians(), 30.0)
    }

    /// A disc of `radius` with `n` sonars equally spaced on its rim, the first pointing ahead.
    pub fn ring_robot(radius: f64, n: usize, beam_width: f64, max_range: f64) -> Self {
        let sonars = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                SonarMount {
                    offset_x: radius * math::cos(a),
                    offset_y: radius * math::sin(a),
                    heading: a,
                    beam_width,
                    max_range,
                }
            })
            .collect();
        RobotSpec {
            configs: vec![ConfigSpec {
                radius,
                sonars,
                lasers: vec![LaserMount {
                    offset_x: radius,
                    offset_y: 0.0,
                    heading: 0.0,
                    max_range: 2.0 * max_range,
                }],
                contact: Some(ContactMount {
                    width: radius,
                    depth: 1.0,
                }),
                echo_half_thickness: 0.5,
                traction: None,
            }],
        }
    }

    /// The configuration a statement refers to, or `None` if the spec has no such configuration.
    pub fn config(&self, id: Option<ConfigId>) -> Option<&ConfigSpec> {
        self.configs.get(id.map_or(0, |c| c.0 as usize))
    }

    /// Checks every number is finite and in range ([`crate::bounds`]), and that the spec is
    /// not larger than [`MAX_CONFIGS`] configurations of [`MAX_SENSORS`] sonars and lasers each,
    /// naming the first bad field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.configs.is_empty() {
            return Err(SpecError::NoConfigs);
        }
        let bad =
            |field: String, value: f64, why: String| Err(SpecError::Invalid { field, value, why });
        let check = |field: String, value: f64, bound: Bound| match bound.check(value) {
            Ok(()) => Ok(()),
            Err(why) => bad(field, value, why),
        };
        let count = |field: String, n: usize, max: usize| {
            if n > max {
                bad(field, n as f64, format!("at most {max} are allowed"))
            } else {
                Ok(())
            }
        };
        count("configs".into(), self.configs.len(), MAX_CONFIGS)?;
        for (ci, c) in self.configs.iter().enumerate() {
            let p = format!("configs[{ci}]");
            check(format!("{p}.radius"), c.radius, Bound::LENGTH)?;
            check(
                format!("{p}.echo_half_thickness"),
                c.echo_half_thickness,
                Bound::LENGTH_OR_ZERO,
            )?;
            count(format!("{p}.sonars"), c.sonars.len(), MAX_SENSORS)?;
            count(format!("{p}.lasers"), c.lasers.len(), MAX_SENSORS)?;
            for (si, s) in c.sonars.iter().enumerate() {
                let q = format!("{p}.sonars[{si}]");
                check(format!("{q}.offset_x"), s.offset_x, Bound::COORDINATE)?;
                check(format!("{q}.offset_y"), s.offset_y, Bound::COORDINATE)?;
                check(format!("{q}.heading"), s.heading, Bound::ANGLE_RAD)?;
                if !(s.beam_width > 0.0 && s.beam_width < std::f64::consts::PI) {
                    return bad(
                        format!("{q}.beam_width"),
                        s.beam_width,
                        "must be in (0, π) radians".into(),
                    );
                }
                check(format!("{q}.max_range"), s.max_range, Bound::LENGTH)?;
            }
            for (li, l) in c.lasers.iter().enumerate() {
                let q = format!("{p}.lasers[{li}]");
                check(format!("{q}.offset_x"), l.offset_x, Bound::COORDINATE)?;
                check(format!("{q}.offset_y"), l.offset_y, Bound::COORDINATE)?;
                check(format!("{q}.heading"), l.heading, Bound::ANGLE_RAD)?;
                check(format!("{q}.max_range"), l.max_range, Bound::LENGTH)?;
            }
            if let Some(k) = &c.contact {
                check(format!("{p}.contact.width"), k.width, Bound::LENGTH)?;
                check(format!("{p}.contact.depth"), k.depth, Bound::LENGTH)?;
            }
            if let Some(t) = &c.traction {
                check(
                    format!("{p}.traction.noise"),
                    t.noise,
                    Bound::from(0.0, 1.0),
                )?;
            }
        }
        Ok(())
    }
}
