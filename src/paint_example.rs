//! `mdlsim paint-example`: the rectangle journey of §4.9 replayed with a known drift, so a reader
//! can see a correction work before any simulator is involved.
//!
//! A robot of the dissertation's kind (radius 5, a ring of 8 sonars) circles a 40 × 24 rectangle
//! counter-clockwise in a 100 × 100 world, scanning after every 5-unit move. It believes its
//! encoders, but slips: each leg it really travels a few percent farther than reported, and two of
//! one corner turns a little too far. Sonar ranges come from the true pose (the centre ray of each
//! beam against the rectangle). Back at its start it gets a fix there — the "A = A′" reasoning of
//! §4.9, here a waypoint at the start — and a TDT spreads the detected error over the journey.

use std::f64::consts::FRAC_PI_2;

use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::math;
use mdl_core::tdt::TdtKind;
use mdl_core::{
    ActionReaction, GridSpec, Mds, Position, RobotSpec, Time, TruthGrid, WaypointAnswer,
};

/// The obstacle: x in [30, 70], y in [38, 62].
pub const RECT: (f64, f64, f64, f64) = (30.0, 38.0, 70.0, 62.0);
pub const START: (f64, f64) = (20.0, 75.0);
const STEP: f64 = 5.0;

/// The drift the journey is built with.
#[derive(Debug, Clone, Copy)]
pub struct Drift {
    /// Fraction by which each leg's true moves exceed the reported ones (left, bottom, right, top).
    pub slip: [f64; 4],
    /// Extra true rotation at each of the three corners, radians.
    pub turn_error: [f64; 3],
}

impl Drift {
    /// The default journey's drift, scaled by `k` (1 = the default).
    pub fn scaled(k: f64) -> Self {
        Drift {
            // Gravel along the bottom: most of the error is picked up on one leg.
            slip: [0.01 * k, 0.12 * k, 0.02 * k, 0.0],
            turn_error: [0.0, 1f64.to_radians() * k, 0.0],
        }
    }
}

/// Distance from `(x, y)` along `(dx, dy)` (unit) to the rectangle, if it is hit.
fn ray_to_rect(x: f64, y: f64, dx: f64, dy: f64) -> Option<f64> {
    let (x0, y0, x1, y1) = RECT;
    let slab = |p: f64, d: f64, lo: f64, hi: f64| -> (f64, f64) {
        if d.abs() < 1e-12 {
            if p >= lo && p <= hi {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            }
        } else {
            let (a, b) = ((lo - p) / d, (hi - p) / d);
            (a.min(b), a.max(b))
        }
    };
    let (ax, bx) = slab(x, dx, x0, x1);
    let (ay, by) = slab(y, dy, y0, y1);
    let (t0, t1) = (ax.max(ay), bx.min(by));
    (t0 <= t1 && t0 >= 0.0).then_some(t0)
}

pub fn truth(spec: GridSpec) -> TruthGrid {
    let (x0, y0, x1, y1) = RECT;
    TruthGrid::from_fn(spec, |x, y| x >= x0 && x <= x1 && y >= y0 && y <= y1)
        .expect("spec validated by caller")
}

/// The journey's log (poses as the robot believed them) and the true pose at its end.
pub fn journey(spec: &RobotSpec, drift: Drift) -> (MdlLog, FixedPose) {
    let sonars = &spec.configs[0].sonars;
    let mut log = MdlLog::new();
    let mut t = 0u64;
    let (mut px, mut py, mut pth) = (START.0, START.1, -FRAC_PI_2); // perceived
    let (mut tx, mut ty, mut tth) = (px, py, pth); // true
    let mut push = |log: &mut MdlLog, ar: ActionReaction, p: (f64, f64, f64)| {
        t += 1;
        log.append(Mds::new(Time(t as f64), Position::pose(p.0, p.1, p.2), ar))
            .expect("journey statements are well-formed");
    };
    let scan = |tx: f64, ty: f64, tth: f64| {
        let ranges = sonars
            .iter()
            .map(|s| {
                let (sin, cos) = math::sin_cos(tth);
                let sx = tx + s.offset_x * cos - s.offset_y * sin;
                let sy = ty + s.offset_x * sin + s.offset_y * cos;
                let (dsin, dcos) = math::sin_cos(tth + s.heading);
                ray_to_rect(sx, sy, dcos, dsin).filter(|&r| r <= s.max_range)
            })
            .collect();
        ActionReaction::SonarRing { ranges }
    };
    // Down the left side, along the bottom, up the right side, back along the top.
    let legs = [50.0, 60.0, 50.0, 60.0];
    for (leg, &length) in legs.iter().enumerate() {
        for _ in 0..(length / STEP) as usize {
            push(&mut log, scan(tx, ty, tth), (px, py, pth));
            push(
                &mut log,
                ActionReaction::Move {
                    commanded: STEP,
                    reported: Some(STEP),
                },
                (px, py, pth),
            );
            let true_step = STEP * (1.0 + drift.slip[leg]);
            tx += true_step * math::cos(tth);
            ty += true_step * math::sin(tth);
            px += STEP * math::cos(pth);
            py += STEP * math::sin(pth);
        }
        if leg < 3 {
            push(
                &mut log,
                ActionReaction::Rotate {
                    commanded: FRAC_PI_2,
                    reported: Some(FRAC_PI_2),
                },
                (px, py, pth),
            );
            pth += FRAC_PI_2;
            tth += FRAC_PI_2 + drift.turn_error[leg];
        }
    }
    push(&mut log, scan(tx, ty, tth), (px, py, pth));
    // The waypoint at the start answers with its position and the true range and bearing to it.
    let (rx, ry) = (START.0 - tx, START.1 - ty);
    let answer = WaypointAnswer {
        waypoint: 0,
        locked_x: START.0,
        locked_y: START.1,
        range: math::hypot(rx, ry),
        bearing: math::atan2(ry, rx) - tth,
    };
    push(
        &mut log,
        ActionReaction::WaypointFix {
            answer: Some(answer),
        },
        (px, py, pth),
    );
    // The waypoint locates the robot (it ranges the robot as waypoints range each other, §5.2.2);
    // only location is corrected, as in §4.9.
    let fixed = FixedPose {
        x: tx,
        y: ty,
        rotation: None,
    };
    (log, fixed)
}

/// The journey with its fix applied by `engine`.
pub fn corrected_journey(spec: &RobotSpec, drift: Drift, engine: &TdtKind) -> MdlLog {
    let (mut log, fixed) = journey(spec, drift);
    let at = log.len() - 1;
    log.apply_fix(at, fixed, engine)
        .expect("the fix statement has a location");
    log
}
