//! The planning grid of FindRegion and MoveTo ([`Planner`]): a map's known-free cells inflated
//! by the body's radius, and the Dijkstra searches over it (nearest frontier, a path to a cell, a
//! frontier near a cell) with the shortcut of a cell path into straight segments.

use mdl_core::grid::{MapView, OCCUPIED_THRESHOLD};
use mdl_core::math;

/// The planning grid: the known-free cells of a map inflated by the robot radius.
///
/// A cell is *blocked* when its centre lies within the robot radius of a known occupied cell (one
/// that is not sonar smear, see `SpaceFillParams::smear_reach`) or of the map's edge (the
/// world's bounds, outside which everything is occupied). Paths run over known-free cells that are not
/// blocked, and end on an unknown cell that is not blocked (a frontier cell), entered from such a
/// cell. Near the start (within two radii) any known cell may be crossed, at a cost, so a robot
/// that stopped against something — or believes it did — can leave.
pub(super) struct Planner<'a> {
    pub(super) view: MapView<'a>,
    pub(super) blocked: Vec<bool>,
    pub(super) start: (u32, u32),
    /// Squared radius of the start zone, in cells².
    zone2: f64,
}

/// Step costs: straight, diagonal; and the factors for crossing blocked known-free and occupied
/// cells in the start zone.
pub(super) const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;
const ZONE_BLOCKED: u32 = 3;
const ZONE_OCCUPIED: u32 = 10;

/// Whether `c` lies within two cells of any of `cells`.
fn near_any(cells: &[(u32, u32)], c: &(u32, u32)) -> bool {
    cells
        .iter()
        .any(|f| (f.0 as i64 - c.0 as i64).abs() <= 2 && (f.1 as i64 - c.1 as i64).abs() <= 2)
}

impl<'a> Planner<'a> {
    /// `own` is the robot's own corrected map: what it has itself seen free is free for planning,
    /// whatever others' echoes left in the global map (a narrow gap another robot's sonar smeared
    /// shut stays open to the robot that looked through it).
    pub(super) fn new(
        view: MapView<'a>,
        own: Option<MapView<'_>>,
        radius: f64,
        smear_reach: f64,
        from: (f64, f64),
    ) -> Self {
        let spec = *view.spec;
        let res = spec.resolution;
        let (w, h) = (spec.width as i64, spec.height as i64);
        // A believed pose off the grid plans from the nearest cell on it.
        let clamp = |v: f64, lo: f64, cells: i64| {
            (((v - lo) / res).floor() as i64).clamp(0, cells - 1) as u32
        };
        let start = (
            clamp(from.0, spec.origin_x, w),
            clamp(from.1, spec.origin_y, h),
        );
        let rc = radius / res;
        let r2 = rc * rc;
        Planner {
            view,
            blocked: blocked_cells(view, own, rc, smear_reach),
            start,
            zone2: 4.0 * r2,
        }
    }

    fn in_zone(&self, c: (u32, u32)) -> bool {
        let (dx, dy) = (
            c.0 as f64 - self.start.0 as f64,
            c.1 as f64 - self.start.1 as f64,
        );
        dx * dx + dy * dy <= self.zone2
    }

    /// The factor on the cost of entering `c`, or `None` where a path may not run through it.
    pub(super) fn through(&self, c: (u32, u32)) -> Option<u32> {
        let i = self.view.spec.index(c.0, c.1);
        let known = self.view.known[i] == 1;
        let occupied = self.view.occupancy[i] >= OCCUPIED_THRESHOLD;
        if c == self.start || (known && !occupied && !self.blocked[i]) {
            Some(1)
        } else if known && self.in_zone(c) {
            Some(if occupied {
                ZONE_OCCUPIED
            } else {
                ZONE_BLOCKED
            })
        } else {
            None
        }
    }

    /// A frontier cell: unknown, and the robot's body fits on it.
    fn frontier(&self, c: (u32, u32)) -> bool {
        let i = self.view.spec.index(c.0, c.1);
        self.view.known[i] == 0 && !self.blocked[i] && c != self.start
    }

    pub(super) fn neighbours(&self, c: (u32, u32)) -> Vec<((u32, u32), u32)> {
        if self.through(c).is_none() {
            // A frontier cell is a goal, never a way through.
            return Vec::new();
        }
        let spec = self.view.spec;
        let (w, h) = (spec.width as i64, spec.height as i64);
        let enter = |x: i64, y: i64| -> Option<u32> {
            if x < 0 || y < 0 || x >= w || y >= h {
                return None;
            }
            let n = (x as u32, y as u32);
            self.through(n).or_else(|| self.frontier(n).then_some(1))
        };
        let (cx, cy) = (c.0 as i64, c.1 as i64);
        let mut out = Vec::with_capacity(8);
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let Some(k) = enter(cx + dx, cy + dy) else {
                continue;
            };
            let n = ((cx + dx) as u32, (cy + dy) as u32);
            if dx != 0 && dy != 0 {
                // No squeezing diagonally between two closed cells.
                if enter(cx + dx, cy).is_none() || enter(cx, cy + dy).is_none() {
                    continue;
                }
                out.push((n, k * DIAGONAL));
            } else {
                out.push((n, k * STRAIGHT));
            }
        }
        out
    }

    /// The frontier cell nearest by path length and the cell path to it, skipping cells near
    /// `excluded` ones.
    pub(super) fn nearest_frontier(&self, excluded: &[(u32, u32)]) -> Option<Vec<(u32, u32)>> {
        pathfinding::prelude::dijkstra(
            &self.start,
            |&c| self.neighbours(c),
            |c| self.frontier(*c) && !near_any(excluded, c),
        )
        .map(|(path, _)| path)
    }

    /// The cell path from the start to `goal`, if the body can get there.
    pub(super) fn path_to(&self, goal: (u32, u32)) -> Option<Vec<(u32, u32)>> {
        pathfinding::prelude::dijkstra(&self.start, |&c| self.neighbours(c), |&c| c == goal)
            .map(|(path, _)| path)
    }

    /// The frontier cell nearest by path length to `from` (a cell the body fits on), at most
    /// `max_cost` (in step-cost units) away, skipping cells near `excluded` ones.
    pub(super) fn frontier_near(
        &self,
        from: (u32, u32),
        max_cost: u32,
        excluded: &[(u32, u32)],
    ) -> Option<(u32, u32)> {
        // A body that does not fit at `from` cannot search from there.
        self.through(from)?;
        pathfinding::prelude::dijkstra_reach(&from, |&c| self.neighbours(c))
            .take_while(|item| item.total_cost <= max_cost)
            .map(|item| item.node)
            .find(|c| self.frontier(*c) && !near_any(excluded, c))
    }

    /// Whether the straight line from `a` to `b` (world points) crosses only cells a path may run
    /// through, or the goal cell `goal`.
    fn line_clear(&self, a: (f64, f64), b: (f64, f64), goal: (u32, u32)) -> bool {
        let spec = self.view.spec;
        let len = math::hypot(b.0 - a.0, b.1 - a.1);
        let n = (len / (0.25 * spec.resolution)).ceil().max(1.0) as usize;
        (1..=n).all(|k| {
            let t = k as f64 / n as f64;
            spec.cell_of(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                .is_some_and(|c| c == goal || self.through(c).is_some())
        })
    }

    /// The cell path as straight segments from `from`: each segment reaches the furthest path
    /// cell in line of sight, at most `max_len` long.
    pub(super) fn segments(
        &self,
        from: (f64, f64),
        path: &[(u32, u32)],
        max_len: f64,
    ) -> Vec<(f64, f64)> {
        let spec = self.view.spec;
        let goal = *path.last().expect("a path has its goal");
        let centres: Vec<(f64, f64)> = path.iter().map(|&(x, y)| spec.cell_center(x, y)).collect();
        let mut out = Vec::new();
        let mut here = from;
        let mut i = 0;
        while i + 1 < centres.len() {
            let mut best = i + 1;
            for (j, &c) in centres.iter().enumerate().skip(i + 1) {
                if math::hypot(c.0 - here.0, c.1 - here.1) > max_len {
                    break;
                }
                if self.line_clear(here, c, goal) {
                    best = j;
                }
            }
            here = centres[best];
            out.push(here);
            i = best;
        }
        out
    }
}

/// The cells a body of `rc` cells' radius does not fit on: within its radius of the map's edge
/// or of an occupied cell in `view` that `own` has not seen free and that is not sonar smear
/// (known free cells within `smear_reach` on both sides).
fn blocked_cells(
    view: MapView<'_>,
    own: Option<MapView<'_>>,
    rc: f64,
    smear_reach: f64,
) -> Vec<bool> {
    let spec = *view.spec;
    let res = spec.resolution;
    let (w, h) = (spec.width as i64, spec.height as i64);
    let free = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < w && y < h && {
            let i = spec.index(x as u32, y as u32);
            view.known[i] == 1 && view.occupancy[i] < OCCUPIED_THRESHOLD
        }
    };
    // No cell beyond the grid is free, so looking farther than the grid's longer side finds
    // nothing more: the reach in cells is bounded by the grid, whatever smear_reach says.
    let smear = ((smear_reach / res).ceil() as i64).min(w.max(h));
    // An echo arc is painted across the beam's whole width, so it leaves thin occupied lines
    // in open space; such a cell has known free space on both sides across the line and
    // along both diagonals. A real edge has free space on one side only (an object's inside
    // is never seen), and the tip of a convex corner on one diagonal at most.
    let smeared = |ix: i64, iy: i64| {
        [(1, 0), (0, 1), (1, 1), (1, -1)]
            .iter()
            .filter(|&&(ax, ay)| {
                (1..=smear).any(|k| free(ix + k * ax, iy + k * ay))
                    && (1..=smear).any(|k| free(ix - k * ax, iy - k * ay))
            })
            .count()
            >= 2
    };
    let reach = rc.ceil() as i64;
    let r2 = rc * rc;
    // The disc of cell offsets within the radius, as one span per row: `half[dy + reach]` is
    // the largest |dx| with dx² + dy² < r², or `None` where no cell of that row qualifies.
    // Stamping spans instead of testing every offset keeps a fine grid (50-cell radii) cheap.
    let half: Vec<Option<i64>> = (-reach..=reach)
        .map(|dy| {
            (0..=reach)
                .take_while(|dx| ((dx * dx + dy * dy) as f64) < r2)
                .last()
        })
        .collect();
    let mut blocked = vec![false; spec.cells()];
    for iy in 0..h {
        for ix in 0..w {
            // The bounds: the centre is within the radius of the map's edge.
            let edge = (ix.min(w - 1 - ix).min(iy).min(h - 1 - iy) as f64) + 0.5;
            if edge < rc {
                blocked[spec.index(ix as u32, iy as u32)] = true;
            }
            let i = spec.index(ix as u32, iy as u32);
            let own_free =
                own.is_some_and(|o| o.known[i] == 1 && o.occupancy[i] < OCCUPIED_THRESHOLD);
            if view.known[i] == 0
                || view.occupancy[i] < OCCUPIED_THRESHOLD
                || own_free
                || (smear > 0 && smeared(ix, iy))
            {
                continue;
            }
            for (dy, span) in (-reach..=reach).zip(&half) {
                let y = iy + dy;
                let Some(hw) = *span else { continue };
                if y < 0 || y >= h {
                    continue;
                }
                let (x0, x1) = ((ix - hw).max(0), (ix + hw).min(w - 1));
                let row = spec.index(0, y as u32);
                blocked[row + x0 as usize..=row + x1 as usize].fill(true);
            }
        }
    }
    blocked
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use mdl_core::{GlobalMap, GridSpec};

    /// A 40 × 40 map, known free left of x = 30 and unknown from there on.
    pub(crate) fn open_map() -> GlobalMap {
        let spec = GridSpec::new(40, 40, 1.0, 0.0, 0.0).unwrap();
        let mut m = GlobalMap::new(spec).unwrap();
        for iy in 0..40 {
            for ix in 0..30 {
                m.known[spec.index(ix, iy)] = 1;
            }
        }
        m
    }

    pub(crate) fn set_occupied(m: &mut GlobalMap, ix: u32, iy: u32) {
        let i = m.spec.index(ix, iy);
        m.known[i] = 1;
        m.occupancy[i] = 255;
    }

    fn frontier(m: &GlobalMap, smear: f64) -> Option<Vec<(u32, u32)>> {
        Planner::new(m.view(), None, 5.0, smear, (5.5, 20.5)).nearest_frontier(&[])
    }

    #[test]
    fn the_nearest_frontier_is_found_through_open_space() {
        let path = frontier(&open_map(), 3.0).expect("a frontier");
        assert_eq!(path.first(), Some(&(5, 20)));
        assert_eq!(path.last(), Some(&(30, 20)));
        assert_eq!(path.len(), 26);
    }

    #[test]
    fn a_thin_echo_line_in_open_space_is_smear_but_a_solid_edge_is_not() {
        let mut m = open_map();
        for iy in 0..40 {
            set_occupied(&mut m, 15, iy);
        }
        assert!(frontier(&m, 3.0).is_some());
        assert!(frontier(&m, 0.0).is_none());
        // The same line with the object's unseen inside behind it.
        for iy in 0..40 {
            for ix in 16..19 {
                let i = m.spec.index(ix, iy);
                m.known[i] = 0;
            }
            set_occupied(&mut m, 19, iy);
        }
        assert!(frontier(&m, 3.0).is_none());
    }

    #[test]
    fn a_gap_narrower_than_the_robot_is_closed_and_a_wide_one_open() {
        let wall = |gap: std::ops::Range<u32>| {
            let mut m = open_map();
            for iy in (0..40).filter(|y| !gap.contains(y)) {
                set_occupied(&mut m, 15, iy);
                set_occupied(&mut m, 19, iy);
                for ix in 16..19 {
                    m.known[m.spec.index(ix, iy)] = 0;
                }
            }
            m
        };
        assert!(frontier(&wall(18..24), 3.0).is_none());
        let path = frontier(&wall(12..28), 3.0).expect("through the gap");
        assert!(path.iter().all(|&(_, y)| (15..25).contains(&y)));
    }

    #[test]
    fn segments_shortcut_the_cell_path_within_the_length_limit() {
        let m = open_map();
        let p = Planner::new(m.view(), None, 5.0, 3.0, (5.5, 20.5));
        let path = p.nearest_frontier(&[]).unwrap();
        let segs = p.segments((5.5, 20.5), &path, 20.0);
        assert_eq!(segs, vec![(25.5, 20.5), (30.5, 20.5)]);
    }
}
