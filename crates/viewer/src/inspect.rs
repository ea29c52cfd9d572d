//! The statement inspector's arithmetic: one-line summaries of statements, the cells one statement
//! paints (its footprint) and the provenance of a cell (every statement that painted it, in order).
//!
//! Both use the painter's own single-statement call, [`Painter::paint_statement`], into a scratch
//! map, so what is highlighted is exactly what the painter writes. Provenance paints each statement
//! into a one-cell map lying exactly on the clicked cell (same resolution, origin on the cell's
//! corner), which makes asking "did statement i paint this cell?" cost a few row tests, not a
//! whole-map clear.

use mdl_core::log::MdlLog;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::{ActionReaction, BrushKind, GridSpec, LocalMap, Mds, PoseCorrection};

/// A short description of a statement's action and reaction.
pub fn action_summary(m: &Mds) -> String {
    let deg = |r: f64| r.to_degrees();
    match &m.action_reaction {
        None => "none".into(),
        Some(ActionReaction::Move {
            commanded,
            reported,
        }) => match reported {
            Some(r) => format!("move {commanded:.2} -> {r:.2}"),
            None => format!("move {commanded:.2} -> none"),
        },
        Some(ActionReaction::Rotate {
            commanded,
            reported,
        }) => match reported {
            Some(r) => format!("rotate {:.1}° -> {:.1}°", deg(*commanded), deg(*r)),
            None => format!("rotate {:.1}° -> none", deg(*commanded)),
        },
        Some(ActionReaction::SonarRing { ranges }) => {
            let echoes = ranges.iter().filter(|r| r.is_some()).count();
            format!("sonar {echoes}/{} echoes", ranges.len())
        }
        Some(ActionReaction::Laser { mount, range }) => match range {
            Some(r) => format!("laser {mount} {r:.2}"),
            None => format!("laser {mount} no return"),
        },
        Some(ActionReaction::Contact { hit }) => {
            format!("contact {}", if *hit { "hit" } else { "clear" })
        }
        Some(ActionReaction::WaypointFix { answer }) => match answer {
            Some(a) => format!(
                "waypoint {} at ({:.1}, {:.1})",
                a.waypoint, a.locked_x, a.locked_y
            ),
            None => "waypoint query: none".into(),
        },
        Some(ActionReaction::System { action, status }) => {
            format!("system {action}: {}", status.as_deref().unwrap_or("none"))
        }
    }
}

/// The brush kind's name as the inspector's brush column shows it.
pub fn brush_name(kind: BrushKind) -> &'static str {
    match kind {
        BrushKind::Laser => "laser",
        BrushKind::SonarArc => "sonar arc",
        BrushKind::Contact => "contact",
        BrushKind::Footprint => "footprint",
        BrushKind::Null => "null",
    }
}

/// The statement's recorded position as text.
pub fn position_summary(m: &Mds) -> String {
    let loc = m
        .position
        .location
        .map_or("none".to_string(), |l| format!("({:.2}, {:.2})", l.x, l.y));
    let rot = m
        .position
        .rotation
        .map_or("none".to_string(), |r| format!("{:.1}°", r.to_degrees()));
    format!("{loc} {rot}")
}

/// A pose correction as text: "none" for zero, else dx and dy in world units and dθ in degrees.
pub fn correction_summary(c: PoseCorrection) -> String {
    if c == PoseCorrection::ZERO {
        "none".into()
    } else {
        format!(
            "dx {:+.2} dy {:+.2} dθ {:+.2}°",
            c.dx,
            c.dy,
            c.dtheta.to_degrees()
        )
    }
}

/// The pose correction painting gives statement `i` of `log` in `mode`.
pub fn correction_of(log: &MdlLog, i: usize, mode: PaintMode) -> Option<PoseCorrection> {
    match mode {
        PaintMode::Raw => None,
        PaintMode::Corrected => Some(log.effective_pose_correction(i)),
    }
}

/// The cells statement `index` of `log` paints on `grid`, as the known band of a fresh map.
pub fn footprint(
    painter: &Painter,
    log: &MdlLog,
    index: usize,
    mode: PaintMode,
    grid: GridSpec,
) -> Option<LocalMap> {
    let m = log.get(index)?;
    let mut map = LocalMap::new(grid).ok()?;
    painter.paint_statement(m, correction_of(log, index, mode), &mut map);
    Some(map)
}

/// One statement that painted a cell.
#[derive(Debug, Clone, PartialEq)]
pub struct PaintedBy {
    /// The statement's index in the robot's log.
    pub index: usize,
    /// The statement's time, seconds.
    pub time: f64,
    /// The b1 value it wrote (0 free, 255 occupied).
    pub value: u8,
    /// The pose correction it was painted with ([`correction_of`]); `None` when painted raw.
    pub correction: Option<PoseCorrection>,
    /// Its action and reaction, as [`action_summary`] gives them.
    pub summary: String,
}

/// Every statement among the first `n` of `log` that paints cell `(ix, iy)` of `grid`, in order:
/// the last one decides the cell.
pub fn provenance(
    painter: &Painter,
    log: &MdlLog,
    n: usize,
    mode: PaintMode,
    grid: &GridSpec,
    (ix, iy): (u32, u32),
) -> Vec<PaintedBy> {
    let corner_x = grid.origin_x + ix as f64 * grid.resolution;
    let corner_y = grid.origin_y + iy as f64 * grid.resolution;
    let Ok(cell) = GridSpec::new(1, 1, grid.resolution, corner_x, corner_y) else {
        return Vec::new();
    };
    let Ok(mut scratch) = LocalMap::new(cell) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (i, m) in log.statements().iter().enumerate().take(n) {
        if m.brush.kind == BrushKind::Null {
            continue;
        }
        scratch.clear();
        let correction = correction_of(log, i, mode);
        painter.paint_statement(m, correction, &mut scratch);
        if scratch.known()[0] != 0 {
            out.push(PaintedBy {
                index: i,
                time: m.time.0,
                value: scratch.occupancy()[0],
                correction,
                summary: action_summary(m),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::Mission;

    #[test]
    fn the_last_statement_of_a_cells_provenance_wrote_what_the_map_holds() {
        let s = mdl_agents::preset("exp2-2robots-full").unwrap().unwrap();
        let m = Mission::run("test", s).unwrap();
        let track = &m.robots[0];
        let mut map = LocalMap::new(m.grid).unwrap();
        let mode = PaintMode::Corrected;
        track.painter.paint_log(&track.log, mode, &mut map);
        let mut checked = 0;
        for iy in (0..m.grid.height).step_by(7) {
            for ix in (0..m.grid.width).step_by(7) {
                let i = m.grid.index(ix, iy);
                let p = provenance(
                    &track.painter,
                    &track.log,
                    track.log.len(),
                    mode,
                    &m.grid,
                    (ix, iy),
                );
                match p.last() {
                    None => assert_eq!(map.known()[i], 0, "cell ({ix}, {iy})"),
                    Some(last) => {
                        assert_eq!(map.known()[i], 1, "cell ({ix}, {iy})");
                        assert_eq!(last.value, map.occupancy()[i], "cell ({ix}, {iy})");
                        checked += 1;
                    }
                }
                // Every listed statement's footprint holds the cell.
                if let Some(first) = p.first() {
                    let f =
                        footprint(&track.painter, &track.log, first.index, mode, m.grid).unwrap();
                    assert_eq!(f.known()[i], 1);
                }
            }
        }
        assert!(checked > 20, "only {checked} painted cells sampled");
    }
}
