//! The painter against brute-force geometry, and its correction semantics.

use mdl_core::log::{FixedPose, MdlLog};
use mdl_core::math;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::{
    ActionReaction, BrushCorrection, ConfigId, ConfigSpec, GridSpec, LabelId, LocalMap, Mds,
    Position, ReactionCorrection, RobotSpec, SonarMount, Time, OCCUPIED,
};
use proptest::prelude::*;

/// A 100 × 100 world at 0.5 units per cell.
fn grid() -> GridSpec {
    GridSpec::new(200, 200, 0.5, 0.0, 0.0).unwrap()
}

fn one_sonar_robot(width_deg: f64) -> RobotSpec {
    RobotSpec {
        configs: vec![ConfigSpec {
            radius: 2.0,
            sonars: vec![SonarMount {
                offset_x: 2.0,
                offset_y: 0.0,
                heading: 0.0,
                beam_width: width_deg.to_radians(),
                max_range: 30.0,
            }],
            lasers: vec![],
            contact: None,
            echo_half_thickness: 0.5,
            traction: None,
        }],
    }
}

fn statement(t: u64, x: f64, y: f64, th: f64, ar: ActionReaction) -> Mds {
    Mds::new(Time(t as f64), Position::pose(x, y, th), ar)
}

fn paint_one(spec: &RobotSpec, m: Mds) -> LocalMap {
    let mut map = LocalMap::new(grid()).unwrap();
    let log = MdlLog::from_statements([m]).unwrap();
    let stats = Painter::new(spec)
        .unwrap()
        .paint_log(&log, PaintMode::Raw, &mut map);
    assert_eq!((stats.painted, stats.skipped), (1, 0));
    map
}

/// Checks `map` against a membership function with a margin: cells clearly inside (`inside` says
/// so at distance `margin` inward) must hold `value`, cells clearly outside must be unknown.
fn check_shape(map: &LocalMap, value: u8, signed_dist: impl Fn(f64, f64) -> f64) {
    let spec = *map.spec();
    let margin = 1e-6;
    let (mut inside, mut checked) = (0, 0);
    for iy in 0..spec.height {
        for ix in 0..spec.width {
            let (x, y) = spec.cell_center(ix, iy);
            let d = signed_dist(x, y);
            let i = spec.index(ix, iy);
            if d < -margin {
                assert_eq!(
                    map.known()[i],
                    1,
                    "cell ({ix},{iy}) at ({x},{y}) inside but unknown"
                );
                assert_eq!(map.occupancy()[i], value, "cell ({ix},{iy}) inside");
                inside += 1;
            } else if d > margin {
                assert_eq!(
                    map.known()[i],
                    0,
                    "cell ({ix},{iy}) at ({x},{y}) outside but painted"
                );
            }
            checked += 1;
        }
    }
    assert!(
        inside > 10 && checked > inside,
        "shape too small to test: {inside}"
    );
}

fn seg_dist(px: f64, py: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (vx, vy) = (b.0 - a.0, b.1 - a.1);
    let t = (((px - a.0) * vx + (py - a.1) * vy) / (vx * vx + vy * vy)).clamp(0.0, 1.0);
    ((px - a.0 - t * vx).powi(2) + (py - a.1 - t * vy).powi(2)).sqrt()
}

#[test]
fn move_paints_the_swept_disc_free() {
    let spec = one_sonar_robot(30.0);
    for (th, d) in [(0.3f64, 20.0f64), (2.0, 15.0), (-1.2, 9.0), (0.7, -6.0)] {
        let (x, y) = (40.0, 50.0);
        let m = statement(
            0,
            x,
            y,
            th,
            ActionReaction::Move {
                commanded: d,
                reported: Some(d),
            },
        );
        let map = paint_one(&spec, m);
        let end = (x + d * math::cos(th), y + d * math::sin(th));
        check_shape(&map, 0, |px, py| seg_dist(px, py, (x, y), end) - 2.0);
    }
}

/// Signed distance-like membership of the cone: negative inside.
fn cone_dist(px: f64, py: f64, apex: (f64, f64), dir: f64, half: f64, r: f64) -> f64 {
    let (dx, dy) = (px - apex.0, py - apex.1);
    let dist = (dx * dx + dy * dy).sqrt();
    let ang = (math::atan2(dy, dx) - dir + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    // Angular excess converted to a distance at this radius.
    (dist - r).max((ang.abs() - half) * dist)
}

#[test]
fn sonar_without_echo_paints_the_free_cone_to_max_range() {
    for (width, th) in [
        (30.0f64, 0.0f64),
        (15.0, 1.0),
        (60.0, -2.5),
        (30.0, std::f64::consts::FRAC_PI_2),
    ] {
        let spec = one_sonar_robot(width);
        let (x, y) = (50.0, 50.0);
        let m = statement(
            0,
            x,
            y,
            th,
            ActionReaction::SonarRing { ranges: vec![None] },
        );
        let map = paint_one(&spec, m);
        let apex = (x + 2.0 * math::cos(th), y + 2.0 * math::sin(th));
        check_shape(&map, 0, |px, py| {
            cone_dist(px, py, apex, th, width.to_radians() / 2.0, 30.0)
        });
    }
}

#[test]
fn sonar_echo_paints_an_occupied_arc_at_the_range() {
    let spec = one_sonar_robot(30.0);
    let (x, y, th, r) = (30.0, 40.0, 0.8f64, 20.0);
    let m = statement(
        0,
        x,
        y,
        th,
        ActionReaction::SonarRing {
            ranges: vec![Some(r)],
        },
    );
    let map = paint_one(&spec, m);
    let apex = (x + 2.0 * math::cos(th), y + 2.0 * math::sin(th));
    let half = 15f64.to_radians();
    let g = *map.spec();
    let mut arc = 0;
    for iy in 0..g.height {
        for ix in 0..g.width {
            let (px, py) = g.cell_center(ix, iy);
            let i = g.index(ix, iy);
            let (dx, dy) = (px - apex.0, py - apex.1);
            let dist = (dx * dx + dy * dy).sqrt();
            let inside_angle = cone_dist(px, py, apex, th, half, 1e9) < -1e-6;
            if inside_angle && (dist - r).abs() < 0.5 - 1e-6 {
                assert_eq!(map.occupancy()[i], OCCUPIED, "arc cell ({ix},{iy})");
                arc += 1;
            }
            if inside_angle && dist < r - 0.5 - 1e-6 {
                assert_eq!(
                    (map.known()[i], map.occupancy()[i]),
                    (1, 0),
                    "free cell ({ix},{iy})"
                );
            }
            if dist > r + 0.5 + 1e-6 {
                assert_eq!(map.known()[i], 0, "beyond the echo ({ix},{iy})");
            }
        }
    }
    assert!(arc > 10);
}

#[test]
fn laser_paints_a_free_ray_and_an_occupied_dot() {
    let spec = RobotSpec::paper_robot();
    let (x, y, th) = (20.0, 20.0, 0.4f64);
    let m = statement(
        0,
        x,
        y,
        th,
        ActionReaction::Laser {
            mount: 0,
            range: Some(25.0),
        },
    );
    let map = paint_one(&spec, m);
    let g = *map.spec();
    let start = (x + 5.0 * math::cos(th), y + 5.0 * math::sin(th));
    let end = (
        start.0 + 25.0 * math::cos(th),
        start.1 + 25.0 * math::sin(th),
    );
    let (ex, ey) = g.cell_of(end.0, end.1).unwrap();
    assert_eq!(map.occupancy()[g.index(ex, ey)], OCCUPIED);
    let known: usize = map.known_cells();
    let occupied = map.occupancy().iter().filter(|&&v| v == OCCUPIED).count();
    assert_eq!(occupied, 1);
    // Every painted cell is crossed by the segment (its square is within half a diagonal of it).
    for iy in 0..g.height {
        for ix in 0..g.width {
            if map.known()[g.index(ix, iy)] == 1 {
                let (px, py) = g.cell_center(ix, iy);
                assert!(seg_dist(px, py, start, end) <= 0.5 * 0.5 * 2f64.sqrt() + 1e-9);
            }
        }
    }
    // A 25-unit ray at 0.5 per cell crosses at least 50 cells.
    assert!(known >= 50, "{known}");
}

#[test]
fn contact_paints_a_patch_ahead_only_on_a_hit() {
    let spec = RobotSpec::paper_robot(); // radius 5, patch 5 wide, 1 deep
    let (x, y, th) = (50.0, 50.0, 1.0f64);
    let miss = paint_one(
        &spec,
        statement(0, x, y, th, ActionReaction::Contact { hit: false }),
    );
    assert_eq!(miss.known_cells(), 0);
    let hit = paint_one(
        &spec,
        statement(0, x, y, th, ActionReaction::Contact { hit: true }),
    );
    let u = (math::cos(th), math::sin(th));
    check_shape(&hit, OCCUPIED, |px, py| {
        let (dx, dy) = (px - x, py - y);
        let along = dx * u.0 + dy * u.1;
        let across = (u.0 * dy - u.1 * dx).abs();
        (5.0 - along).max(along - 6.0).max(across - 2.5)
    });
}

#[test]
fn reconfigured_robot_paints_with_the_recorded_configuration() {
    // Configuration 1 mounts the sonar backwards.
    let mut spec = one_sonar_robot(30.0);
    let mut back = spec.configs[0].clone();
    back.sonars[0].heading = std::f64::consts::PI;
    back.sonars[0].offset_x = -2.0;
    spec.configs.push(back);
    let mut m = statement(
        0,
        50.0,
        50.0,
        0.0,
        ActionReaction::SonarRing { ranges: vec![None] },
    );
    m.position.config = Some(ConfigId(1));
    let map = paint_one(&spec, m);
    let g = *map.spec();
    let ahead = g.cell_of(70.0, 50.0).unwrap();
    let behind = g.cell_of(30.0, 50.0).unwrap();
    assert_eq!(map.known()[g.index(ahead.0, ahead.1)], 0);
    assert_eq!(map.known()[g.index(behind.0, behind.1)], 1);
    // A configuration the spec lacks is skipped, not guessed.
    let mut m = statement(
        0,
        50.0,
        50.0,
        0.0,
        ActionReaction::SonarRing { ranges: vec![None] },
    );
    m.position.config = Some(ConfigId(7));
    let log = MdlLog::from_statements([m]).unwrap();
    let mut map = LocalMap::new(grid()).unwrap();
    let stats = Painter::new(&spec)
        .unwrap()
        .paint_log(&log, PaintMode::Raw, &mut map);
    assert_eq!((stats.painted, stats.skipped, map.known_cells()), (0, 1, 0));
}

#[test]
fn later_statements_overwrite_earlier_ones_and_labels_persist() {
    let spec = one_sonar_robot(30.0);
    let mut log = MdlLog::new();
    // An echo at range 10 ahead, then the robot drives through that spot.
    log.append(statement(
        0,
        40.0,
        50.0,
        0.0,
        ActionReaction::SonarRing {
            ranges: vec![Some(10.0)],
        },
    ))
    .unwrap();
    let mut drive = statement(
        1,
        40.0,
        50.0,
        0.0,
        ActionReaction::Move {
            commanded: 20.0,
            reported: Some(20.0),
        },
    );
    drive.brush.label = Some(LabelId(3));
    log.append(drive).unwrap();
    let mut map = LocalMap::new(grid()).unwrap();
    let painter = Painter::new(&spec).unwrap();
    painter.paint_range(&log, 0..1, PaintMode::Raw, &mut map);
    let g = *map.spec();
    let (ix, iy) = g.cell_of(52.0, 50.0).unwrap();
    assert_eq!(map.occupancy()[g.index(ix, iy)], OCCUPIED);
    painter.paint_range(&log, 1..2, PaintMode::Raw, &mut map);
    assert_eq!(map.occupancy()[g.index(ix, iy)], 0);
    assert_eq!(map.labels()[g.index(ix, iy)], 3);
    // A later unlabelled sweep keeps the terrain label.
    log.append(statement(
        2,
        40.0,
        50.0,
        0.0,
        ActionReaction::SonarRing { ranges: vec![None] },
    ))
    .unwrap();
    painter.paint_range(&log, 2..3, PaintMode::Raw, &mut map);
    assert_eq!(map.labels()[g.index(ix, iy)], 3);
}

#[test]
fn reaction_and_brush_corrections_apply_only_when_corrected() {
    let spec = one_sonar_robot(30.0);
    let mut m = statement(
        0,
        40.0,
        50.0,
        0.0,
        ActionReaction::SonarRing {
            ranges: vec![Some(10.0)],
        },
    );
    m.corfac.reaction = Some(ReactionCorrection {
        scale: 1.0,
        offset: 5.0,
    });
    let log = MdlLog::from_statements([m.clone()]).unwrap();
    let painter = Painter::new(&spec).unwrap();
    let mut raw = LocalMap::new(grid()).unwrap();
    let mut cor = LocalMap::new(grid()).unwrap();
    painter.paint_log(&log, PaintMode::Raw, &mut raw);
    painter.paint_log(&log, PaintMode::Corrected, &mut cor);
    let g = grid();
    let at = |map: &LocalMap, x: f64| {
        map.occupancy()[{
            let (i, j) = g.cell_of(x, 50.0).unwrap();
            g.index(i, j)
        }]
    };
    assert_eq!((at(&raw, 52.0), at(&raw, 57.0)), (OCCUPIED, 0));
    assert_eq!((at(&cor, 52.0), at(&cor, 57.0)), (0, OCCUPIED));
    // A brush cut-off below the echo range: free to the cut-off, no echo at all.
    m.corfac.reaction = None;
    m.corfac.brush = Some(BrushCorrection {
        max_range: Some(6.0),
    });
    let log = MdlLog::from_statements([m]).unwrap();
    painter.paint_log(&log, PaintMode::Corrected, &mut cor);
    assert!(cor.occupancy().iter().all(|&v| v == 0));
    let (i, j) = g.cell_of(47.0, 50.0).unwrap();
    assert_eq!(cor.known()[g.index(i, j)], 1);
    let (i, j) = g.cell_of(50.0, 50.0).unwrap();
    assert_eq!(cor.known()[g.index(i, j)], 0);
}

#[test]
fn a_whole_cell_pose_correction_shifts_the_map_by_whole_cells() {
    let spec = RobotSpec::paper_robot();
    let mut log = MdlLog::new();
    for t in 0..10 {
        let x = 20.0 + 3.0 * t as f64;
        log.append(statement(
            2 * t,
            x,
            40.0,
            0.3,
            ActionReaction::SonarRing {
                ranges: (0..8)
                    .map(|k| {
                        if k % 3 == 0 {
                            Some(8.0 + k as f64)
                        } else {
                            None
                        }
                    })
                    .collect(),
            },
        ))
        .unwrap();
        log.append(statement(
            2 * t + 1,
            x,
            40.0,
            0.3,
            ActionReaction::Move {
                commanded: 3.0,
                reported: Some(3.0),
            },
        ))
        .unwrap();
    }
    // One fix at the very first statement corrects everything after it by the same amount.
    log.apply_fix(
        0,
        FixedPose {
            x: 22.0,
            y: 38.5,
            rotation: None,
        },
        &TdtKind::LINEAR,
    )
    .unwrap();
    let painter = Painter::new(&spec).unwrap();
    let mut raw = LocalMap::new(grid()).unwrap();
    let mut cor = LocalMap::new(grid()).unwrap();
    painter.paint_log(&log, PaintMode::Raw, &mut raw);
    painter.paint_log(&log, PaintMode::Corrected, &mut cor);
    let g = grid();
    let (sx, sy) = (4i64, -3i64); // +2.0, −1.5 world units at 0.5 per cell
    for iy in 0..g.height as i64 {
        for ix in 0..g.width as i64 {
            let (jx, jy) = (ix + sx, iy + sy);
            if jx < 0 || jy < 0 || jx >= g.width as i64 || jy >= g.height as i64 {
                continue;
            }
            let a = g.index(ix as u32, iy as u32);
            let b = g.index(jx as u32, jy as u32);
            assert_eq!(
                (raw.known()[a], raw.occupancy()[a]),
                (cor.known()[b], cor.occupancy()[b])
            );
        }
    }
    assert!(raw.known_cells() > 1000);
}

fn arb_log() -> impl Strategy<Value = Vec<(u8, f64, f64, f64, f64)>> {
    prop::collection::vec(
        (
            0u8..4,
            5.0..95.0f64,
            5.0..95.0f64,
            -3.2..3.2f64,
            0.0..25.0f64,
        ),
        1..25,
    )
}

fn build(items: &[(u8, f64, f64, f64, f64)]) -> MdlLog {
    let mut log = MdlLog::new();
    for (t, &(k, x, y, th, r)) in items.iter().enumerate() {
        let ar = match k {
            0 => ActionReaction::SonarRing {
                ranges: (0..8)
                    .map(|j| (j % 2 == 0).then_some(r + j as f64))
                    .collect(),
            },
            1 => ActionReaction::Move {
                commanded: r,
                reported: Some(r * 0.9),
            },
            2 => ActionReaction::Laser {
                mount: 0,
                range: Some(r + 1.0),
            },
            _ => ActionReaction::Contact { hit: true },
        };
        log.append(statement(t as u64, x, y, th, ar)).unwrap();
    }
    log
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// With every correction cleared, the corrected painting is the raw painting.
    #[test]
    fn cleared_corrections_paint_raw(items in arb_log(), fx in -5.0..5.0f64, fy in -5.0..5.0f64) {
        let mut log = build(&items);
        let at = log.len() - 1;
        let l = log.statements()[at].position.location.unwrap();
        log.apply_fix(at, FixedPose { x: l.x + fx, y: l.y + fy, rotation: None }, &TdtKind::ScaledStepped).unwrap();
        log.clear_corrections();
        let painter = Painter::new(&RobotSpec::paper_robot()).unwrap();
        let mut raw = LocalMap::new(grid()).unwrap();
        let mut cor = LocalMap::new(grid()).unwrap();
        painter.paint_log(&log, PaintMode::Raw, &mut raw);
        painter.paint_log(&log, PaintMode::Corrected, &mut cor);
        prop_assert_eq!(raw, cor);
    }

    /// Painting one statement at a time gives the same map as painting the whole log.
    #[test]
    fn incremental_painting_equals_whole_log(items in arb_log(), split in 0usize..25) {
        let log = build(&items);
        let painter = Painter::new(&RobotSpec::paper_robot()).unwrap();
        let mut whole = LocalMap::new(grid()).unwrap();
        painter.paint_log(&log, PaintMode::Corrected, &mut whole);
        let mut parts = LocalMap::new(grid()).unwrap();
        let split = split.min(log.len());
        painter.paint_range(&log, 0..split, PaintMode::Corrected, &mut parts);
        for i in split..log.len() {
            painter.paint_range(&log, i..i + 1, PaintMode::Corrected, &mut parts);
        }
        prop_assert_eq!(whole, parts);
    }
}

/// A robot whose sensors reach 10¹² units: a spec that validates (every value finite), so a
/// statement from it must paint in time bounded by the grid, not by the range.
/// The paper robot with every range and the contact patch as long as a spec allows
/// ([`mdl_core::bounds::MAX_LENGTH`]): 10⁴ times the 100-unit grid.
fn far_reaching_robot() -> RobotSpec {
    let far = mdl_core::bounds::MAX_LENGTH;
    let mut spec = RobotSpec::paper_robot();
    for c in &mut spec.configs {
        for s in &mut c.sonars {
            s.max_range = far;
        }
        for l in &mut c.lasers {
            l.max_range = far;
        }
        c.contact = Some(mdl_core::ContactMount {
            width: far,
            depth: far,
        });
    }
    spec
}

#[test]
fn a_laser_without_echo_and_a_huge_range_paints_the_ray_to_the_grid_edge() {
    // Before the walk was bounded by the grid this took 2·10⁶ steps (2·10¹² with a range of
    // 10¹², which a statement read from a file may still carry).
    let far = far_reaching_robot();
    let mut near = far.clone();
    near.configs[0].lasers[0].max_range = 1000.0; // well past the 100-unit grid
    let m = statement(
        0,
        20.0,
        30.0,
        0.3,
        ActionReaction::Laser {
            mount: 0,
            range: None,
        },
    );
    let far_map = paint_one(&far, m.clone());
    let near_map = paint_one(&near, m);
    assert!(far_map.known_cells() > 100);
    assert_eq!(far_map, near_map);
}

fn painter_sonars() -> u64 {
    far_reaching_robot().configs[0].sonars.len() as u64
}

#[test]
fn statements_with_extreme_values_paint_without_panicking() {
    // Every brush, with coordinates, headings, ranges, moves and corrections that are huge,
    // infinite or NaN: painting ends, paints only within the grid and keeps the band invariants.
    let painter = Painter::new(&far_reaching_robot()).unwrap();
    let values = [
        0.0,
        37.5,
        -1.0,
        1e12,
        -1e12,
        1e300,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let reactions = |v: f64| {
        vec![
            ActionReaction::Laser {
                mount: 0,
                range: Some(v),
            },
            ActionReaction::Laser {
                mount: 0,
                range: None,
            },
            ActionReaction::SonarRing {
                ranges: vec![Some(v), None, Some(v), Some(1.0), None, Some(v), None, None],
            },
            ActionReaction::Move {
                commanded: v,
                reported: None,
            },
            ActionReaction::Move {
                commanded: 1.0,
                reported: Some(v),
            },
            ActionReaction::Contact { hit: true },
        ]
    };
    let mut map = LocalMap::new(grid()).unwrap();
    let mut painted = 0;
    for (k, &v) in values.iter().enumerate() {
        let w = values[(k * 5 + 3) % values.len()];
        for ar in reactions(v) {
            for (x, y, th) in [(v, 50.0, 0.2), (50.0, v, w), (w, v, 1.0), (50.0, 50.0, v)] {
                let mut m = statement(0, x, y, th, ar.clone());
                for correction in [
                    None,
                    Some(mdl_core::PoseCorrection {
                        dx: w,
                        dy: v,
                        dtheta: w,
                    }),
                ] {
                    m.corfac.reaction = Some(ReactionCorrection {
                        scale: w,
                        offset: v,
                    });
                    m.corfac.brush = Some(BrushCorrection { max_range: Some(w) });
                    map.clear();
                    let stats = painter.paint_statement(&m, correction, &mut map);
                    painted += stats.painted;
                    // Whatever was painted stays a valid local map.
                    LocalMap::from_bands(
                        *map.spec(),
                        map.occupancy().to_vec(),
                        map.known().to_vec(),
                        map.labels().to_vec(),
                    )
                    .unwrap();
                    // At most each cone and arc of the ring, or the one ray, over the whole grid.
                    let brushes = 2 * painter_sonars() + 2;
                    assert!(stats.cells_written <= brushes * grid().cells() as u64);
                }
            }
        }
    }
    assert!(painted > 0);
}
