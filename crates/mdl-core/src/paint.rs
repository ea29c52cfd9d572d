//! The painter Ψ (Eq. 18): turns statements into a local map with the brushes of Fig. 19.
//!
//! This is the hot loop of the whole system: every correction repaints a robot's whole log. Every
//! brush is a union of convex pieces (cone, disc, band, annulus sector), so it is rasterised row by
//! row: for each grid row one square root and a few divisions give the span of cells whose centres
//! lie inside, and the span is filled with `slice::fill` (a memset). Trigonometry is per statement
//! (one `sin_cos` of the heading; mount angles are pre-rotated once per painter), never per cell.
//! Painting allocates nothing.
//!
//! Painting is in time order and later statements overwrite earlier ones. Within one sonar ring
//! all free cones are painted before any echo arc, so one beam's cone never erases a neighbour's echo.
//! A brush's label (if any) is written to band b3 on every cell the statement paints; statements
//! without a label leave b3 alone, so a terrain tag survives later sensor sweeps.

use std::ops::Range;

use crate::grid::{LocalMap, FREE, OCCUPIED};
use crate::log::MdlLog;
use crate::math;
use crate::spec::{RobotSpec, SpecError};
use crate::statement::{ActionReaction, BrushKind, Mds, PoseCorrection};

/// Whether painting applies the correction factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PaintMode {
    /// Exactly what the robot recorded.
    Raw,
    /// Recorded values with every correction factor applied.
    Corrected,
}

/// What one painting call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PaintStats {
    /// Statements whose brush painted (a null brush counts as painted: it had nothing to paint).
    pub painted: usize,
    /// Statements that could not be painted: no location or heading, or a configuration the robot
    /// spec does not have.
    pub skipped: usize,
    /// Cell writes, counting a cell once per write (the benchmarks' work measure).
    pub cells_written: u64,
}

impl std::ops::AddAssign for PaintStats {
    fn add_assign(&mut self, o: Self) {
        self.painted += o.painted;
        self.skipped += o.skipped;
        self.cells_written += o.cells_written;
    }
}

#[derive(Debug, Clone, Copy)]
struct Mount {
    offset_x: f64,
    offset_y: f64,
    cos: f64,
    sin: f64,
    cos_half: f64,
    sin_half: f64,
    max_range: f64,
}

#[derive(Debug, Clone)]
struct PreparedConfig {
    radius: f64,
    sonars: Vec<Mount>,
    lasers: Vec<Mount>,
    contact: Option<(f64, f64)>,
    echo_half_thickness: f64,
}

/// A painter for one robot: its spec with every mount angle turned into a rotation once.
#[derive(Debug, Clone)]
pub struct Painter {
    configs: Vec<PreparedConfig>,
}

/// A 2-vector.
type V = (f64, f64);

/// `a > b`, false when either is NaN: a span with a NaN end is empty.
#[inline]
fn greater(a: f64, b: f64) -> bool {
    matches!(a.partial_cmp(&b), Some(std::cmp::Ordering::Greater))
}

#[inline]
fn rotate(v: V, c: f64, s: f64) -> V {
    (v.0 * c - v.1 * s, v.0 * s + v.1 * c)
}

/// Empty interval marker.
const NONE: V = (1.0, -1.0);

/// The half plane `a·dx + k·dy + c ≥ 0` as a bound on dx that is linear in the row offset dy, so a
/// row costs one multiply-add per edge instead of a division.
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// `dx ≥ m·dy + q`
    Lower(f64, f64),
    /// `dx ≤ m·dy + q`
    Upper(f64, f64),
    /// The edge is horizontal: the whole row is in when `k·dy + c ≥ 0`, else none of it.
    Row(f64, f64),
}

impl Bound {
    #[inline]
    fn new(a: f64, k: f64, c: f64) -> Bound {
        if a > 0.0 {
            Bound::Lower(-k / a, -c / a)
        } else if a < 0.0 {
            Bound::Upper(-k / a, -c / a)
        } else {
            Bound::Row(k, c)
        }
    }

    #[inline]
    fn clip(self, iv: V, dy: f64) -> V {
        match self {
            Bound::Lower(m, q) => (iv.0.max(m * dy + q), iv.1),
            Bound::Upper(m, q) => (iv.0, iv.1.min(m * dy + q)),
            Bound::Row(k, c) => {
                if k * dy + c >= 0.0 {
                    iv
                } else {
                    NONE
                }
            }
        }
    }
}

/// Row `dy` of the disc of squared radius `r2` round the origin.
#[inline]
fn disc_row(dy: f64, r2: f64) -> V {
    let s2 = r2 - dy * dy;
    if s2 < 0.0 {
        NONE
    } else {
        let s = s2.sqrt();
        (-s, s)
    }
}

/// The two edges of a cone with apex at the origin between the edge directions `right` (clockwise
/// edge) and `left`; the cone is narrower than a half plane.
#[inline]
fn cone_edges(left: V, right: V) -> [Bound; 2] {
    // cross(right, d) ≥ 0 and cross(d, left) ≥ 0.
    [
        Bound::new(-right.1, right.0, 0.0),
        Bound::new(left.1, -left.0, 0.0),
    ]
}

/// Row `dy` of the cone with edges `edges` cut at squared radius `r2`.
#[inline]
fn sector_row(dy: f64, r2: f64, edges: &[Bound; 2]) -> V {
    let iv = disc_row(dy, r2);
    if iv.0 > iv.1 {
        return iv;
    }
    edges[1].clip(edges[0].clip(iv, dy), dy)
}

/// The band `t_lo ≤ d·u ≤ t_hi`, `|u × d| ≤ half_w` (u a unit vector) as four edges.
#[inline]
fn band_edges(u: V, t_lo: f64, t_hi: f64, half_w: f64) -> [Bound; 4] {
    [
        Bound::new(u.0, u.1, -t_lo),
        Bound::new(-u.0, -u.1, t_hi),
        Bound::new(u.1, -u.0, half_w),
        Bound::new(-u.1, u.0, half_w),
    ]
}

#[inline]
fn band_row(dy: f64, edges: &[Bound; 4]) -> V {
    edges
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |iv, e| e.clip(iv, dy))
}

#[inline]
fn union(a: V, b: V) -> V {
    if a.0 > a.1 {
        b
    } else if b.0 > b.1 {
        a
    } else {
        (a.0.min(b.0), a.1.max(b.1))
    }
}

/// The three bands as mutable slices plus the grid geometry, for one painting call.
struct Canvas<'a> {
    width: usize,
    height: usize,
    res: f64,
    inv_res: f64,
    ox: f64,
    oy: f64,
    occupancy: &'a mut [u8],
    known: &'a mut [u8],
    labels: &'a mut [u8],
    written: u64,
    /// Cells the ray walk visited, on the grid or not (the tests' bound on its work).
    #[cfg(test)]
    steps: u64,
}

impl<'a> Canvas<'a> {
    fn new(map: &'a mut LocalMap) -> Self {
        let (spec, occupancy, known, labels) = map.bands_mut();
        Canvas {
            width: spec.width as usize,
            height: spec.height as usize,
            res: spec.resolution,
            inv_res: 1.0 / spec.resolution,
            ox: spec.origin_x,
            oy: spec.origin_y,
            occupancy,
            known,
            labels,
            written: 0,
            #[cfg(test)]
            steps: 0,
        }
    }

    /// Rows whose centre y lies in `[y_lo, y_hi]`.
    #[inline]
    fn rows(&self, y_lo: f64, y_hi: f64) -> Range<usize> {
        let lo = ((y_lo - self.oy) * self.inv_res - 0.5).ceil().max(0.0);
        let hi = ((y_hi - self.oy) * self.inv_res - 0.5).floor() + 1.0;
        let hi = hi.min(self.height as f64);
        if !greater(hi, lo) {
            return 0..0;
        }
        lo as usize..hi as usize
    }

    /// Fills the cells of row `iy` whose centre x lies in `[x_lo, x_hi]`.
    #[inline]
    fn span(&mut self, iy: usize, x_lo: f64, x_hi: f64, value: u8, label: Option<u8>) {
        if greater(x_lo, x_hi) || x_lo.is_nan() || x_hi.is_nan() {
            return;
        }
        let lo = ((x_lo - self.ox) * self.inv_res - 0.5).ceil().max(0.0);
        let hi = (((x_hi - self.ox) * self.inv_res - 0.5).floor() + 1.0).min(self.width as f64);
        if !greater(hi, lo) {
            return;
        }
        let row = iy * self.width;
        let cells = row + lo as usize..row + hi as usize;
        self.written += cells.len() as u64;
        self.occupancy[cells.clone()].fill(value);
        self.known[cells.clone()].fill(1);
        if let Some(l) = label {
            self.labels[cells].fill(l);
        }
    }

    /// Paints the cells of a shape given, per row centre `y`, up to two x intervals relative to
    /// `cx` (empty intervals have lo > hi).
    #[inline]
    fn shape(
        &mut self,
        cx: f64,
        cy: f64,
        y_range: V,
        value: u8,
        label: Option<u8>,
        mut row: impl FnMut(f64) -> [V; 2],
    ) {
        for iy in self.rows(y_range.0, y_range.1) {
            let dy = self.oy + (iy as f64 + 0.5) * self.res - cy;
            for (lo, hi) in row(dy) {
                self.span(iy, cx + lo, cx + hi, value, label);
            }
        }
    }

    /// Free cone of radius `r` from `p` along `u` with half angle given by (cos, sin).
    fn cone(&mut self, p: V, u: V, half: V, r: f64, label: Option<u8>) {
        let left = rotate(u, half.0, half.1);
        let right = rotate(u, half.0, -half.1);
        let y_range = sector_y_extent(p, u, half.0, left, right, r);
        let (r2, edges) = (r * r, cone_edges(left, right));
        self.shape(p.0, p.1, y_range, FREE, label, |dy| {
            [sector_row(dy, r2, &edges), NONE]
        });
    }

    /// Occupied arc of the cone at range `r`, `w` thick on each side.
    fn arc(&mut self, p: V, u: V, half: V, r: f64, w: f64, label: Option<u8>) {
        let left = rotate(u, half.0, half.1);
        let right = rotate(u, half.0, -half.1);
        let r_out = r + w;
        let r_in = (r - w).max(0.0);
        let y_range = sector_y_extent(p, u, half.0, left, right, r_out);
        let (ro2, ri2, edges) = (r_out * r_out, r_in * r_in, cone_edges(left, right));
        self.shape(p.0, p.1, y_range, OCCUPIED, label, |dy| {
            let outer = sector_row(dy, ro2, &edges);
            let inner = disc_row(dy, ri2);
            if inner.0 > inner.1 {
                [outer, NONE]
            } else {
                [
                    (outer.0, outer.1.min(inner.0)),
                    (outer.0.max(inner.1), outer.1),
                ]
            }
        });
    }

    /// Grid traversal (Amanatides–Woo) of the segment from `p` along unit `u` for `len`, painting
    /// every cell it crosses free, and the cell at its end occupied when `hit`.
    ///
    /// The walk is bounded by the grid, not by the segment: it starts at the segment's first cell on
    /// the grid (the start cell, or where the segment enters the grid) and stops when it leaves the
    /// grid, so a ray costs at most `width + height` steps however long it is. A ray from a point
    /// that is not finite paints nothing.
    fn ray(&mut self, p: V, u: V, len: f64, hit: bool, label: Option<u8>) {
        let gx = (p.0 - self.ox) * self.inv_res;
        let gy = (p.1 - self.oy) * self.inv_res;
        let glen = len * self.inv_res;
        if ![gx, gy, glen, u.0, u.1].iter().all(|v| v.is_finite()) {
            return;
        }
        let step_x: i64 = if u.0 > 0.0 { 1 } else { -1 };
        let step_y: i64 = if u.1 > 0.0 { 1 } else { -1 };
        let next = |g: f64, i: i64, d: f64| -> (f64, f64) {
            if d > 0.0 {
                (((i + 1) as f64 - g) / d, 1.0 / d)
            } else if d < 0.0 {
                ((g - i as f64) / -d, -1.0 / d)
            } else {
                (f64::INFINITY, f64::INFINITY)
            }
        };
        let end = (p.0 + u.0 * len, p.1 + u.1 * len);
        let end_cell = (
            ((end.0 - self.ox) * self.inv_res).floor() as i64,
            ((end.1 - self.oy) * self.inv_res).floor() as i64,
        );
        let start = (gx.floor(), gy.floor());
        let first = if self.on_grid(start.0, start.1) {
            Some((start.0 as i64, start.1 as i64))
        } else if (start.0 as i64, start.1 as i64) == end_cell {
            // Ends where it starts, off the grid (rounding can put the end of a ray that grazes
            // an edge there); the walk from the start stopped at once.
            None
        } else {
            self.entry_cell(gx, gy, u, glen)
        };
        if let Some((mut ix, mut iy)) = first {
            // `next` measures from `p` for any cell on the segment, so a walk that starts where the
            // segment enters the grid steps exactly as one that walked there from `p`.
            let (mut tx, dtx) = next(gx, ix, u.0);
            let (mut ty, dty) = next(gy, iy, u.1);
            // A segment of length L crosses at most 2·L + 2 cells; on the grid each step moves one
            // cell along x or y, away from where it started, so the walk is off it within
            // width + height steps, and once off it never comes back.
            let steps = ((2.0 * glen + 3.0) as usize).min(self.width + self.height + 2);
            for _ in 0..steps {
                #[cfg(test)]
                {
                    self.steps += 1;
                }
                if (ix, iy) == end_cell || !self.on_grid(ix as f64, iy as f64) {
                    break;
                }
                self.cell(ix, iy, FREE, label);
                if tx.min(ty) > glen {
                    break;
                }
                if tx < ty {
                    tx += dtx;
                    ix += step_x;
                } else {
                    ty += dty;
                    iy += step_y;
                }
            }
        }
        if hit {
            self.cell(end_cell.0, end_cell.1, OCCUPIED, label);
        } else {
            self.cell(end_cell.0, end_cell.1, FREE, label);
        }
    }

    /// Whether the cell of integral grid coordinates `(ix, iy)` is on the grid.
    #[inline]
    fn on_grid(&self, ix: f64, iy: f64) -> bool {
        ix >= 0.0 && iy >= 0.0 && ix < self.width as f64 && iy < self.height as f64
    }

    /// The first cell on the grid of the segment from the off-grid grid point `(gx, gy)` along
    /// `u` for `glen` cells (Liang–Barsky clipping to the grid rectangle), or `None` when the
    /// segment never enters a cell of the grid.
    ///
    /// Cells own their lower and left edges (a cell is the floor of a point), so a point on the
    /// rectangle's upper or right edge is on the grid only if it moves inwards from there, as a
    /// walk from the start would find.
    fn entry_cell(&self, gx: f64, gy: f64, u: V, glen: f64) -> Option<(i64, i64)> {
        let (w, h) = (self.width as f64, self.height as f64);
        let axes = [(gx, u.0, w), (gy, u.1, h)];
        let (mut t0, mut t1) = (0.0f64, glen);
        // The axis whose edge the segment crosses last on its way in, if it starts outside.
        let mut across = None;
        for (axis, &(g, d, size)) in axes.iter().enumerate() {
            if d == 0.0 {
                // Parallel to this axis's edges: within the grid's span of it throughout, or never.
                if !(0.0 <= g && g < size) {
                    return None;
                }
            } else {
                let (a, b) = (-g / d, (size - g) / d);
                if a.min(b) > t0 {
                    t0 = a.min(b);
                    across = Some(axis);
                }
                t1 = t1.min(a.max(b));
            }
        }
        // Both are finite or infinite, never NaN: every input is finite and no divisor is 0.
        if t0 > t1 {
            return None;
        }
        let cell = |axis: usize| -> Option<i64> {
            let (g, d, size) = axes[axis];
            let last = size as i64 - 1;
            if across == Some(axis) {
                // Through this axis's edge: the first cell inside in the direction of travel.
                return Some(if d > 0.0 { 0 } else { last });
            }
            // Within the span up to rounding; a point on an edge is on the grid when it moves in.
            let c = (g + d * t0).floor();
            if c < 0.0 {
                (d > 0.0).then_some(0)
            } else if c >= size {
                (d < 0.0).then_some(last)
            } else {
                Some(c as i64)
            }
        };
        Some((cell(0)?, cell(1)?))
    }

    #[inline]
    fn cell(&mut self, ix: i64, iy: i64, value: u8, label: Option<u8>) {
        if ix >= 0 && iy >= 0 && (ix as usize) < self.width && (iy as usize) < self.height {
            let i = iy as usize * self.width + ix as usize;
            self.occupancy[i] = value;
            self.known[i] = 1;
            if let Some(l) = label {
                self.labels[i] = l;
            }
            self.written += 1;
        }
    }
}

/// y extent of the cone sector from `p` along `u` (half angle cosine `cos_half`) cut at `r`.
#[inline]
fn sector_y_extent(p: V, u: V, cos_half: f64, left: V, right: V, r: f64) -> V {
    let lo = p.1.min(p.1 + r * left.1).min(p.1 + r * right.1);
    let hi = p.1.max(p.1 + r * left.1).max(p.1 + r * right.1);
    // The arc reaches straight up (down) when that direction lies inside the cone.
    let hi = if u.1 >= cos_half { p.1 + r } else { hi };
    let lo = if -u.1 >= cos_half { p.1 - r } else { lo };
    (lo, hi)
}

impl Painter {
    pub fn new(spec: &RobotSpec) -> Result<Self, SpecError> {
        spec.validate()?;
        let mount = |ox: f64, oy: f64, heading: f64, half: f64, max_range: f64| {
            let (sin, cos) = math::sin_cos(heading);
            let (sin_half, cos_half) = math::sin_cos(half);
            Mount {
                offset_x: ox,
                offset_y: oy,
                cos,
                sin,
                cos_half,
                sin_half,
                max_range,
            }
        };
        let configs = spec
            .configs
            .iter()
            .map(|c| PreparedConfig {
                radius: c.radius,
                sonars: c
                    .sonars
                    .iter()
                    .map(|s| {
                        mount(
                            s.offset_x,
                            s.offset_y,
                            s.heading,
                            s.beam_width / 2.0,
                            s.max_range,
                        )
                    })
                    .collect(),
                lasers: c
                    .lasers
                    .iter()
                    .map(|l| mount(l.offset_x, l.offset_y, l.heading, 0.0, l.max_range))
                    .collect(),
                contact: c.contact.map(|k| (k.width, k.depth)),
                echo_half_thickness: c.echo_half_thickness,
            })
            .collect();
        Ok(Painter { configs })
    }

    /// Clears `map` and paints the whole log.
    pub fn paint_log(&self, log: &MdlLog, mode: PaintMode, map: &mut LocalMap) -> PaintStats {
        map.clear();
        self.paint_range(log, 0..log.len(), mode, map)
    }

    /// Paints statements `range` of the log over what `map` already holds (incremental painting).
    pub fn paint_range(
        &self,
        log: &MdlLog,
        range: Range<usize>,
        mode: PaintMode,
        map: &mut LocalMap,
    ) -> PaintStats {
        let mut canvas = Canvas::new(map);
        let mut stats = PaintStats::default();
        match mode {
            PaintMode::Raw => {
                let end = range.end.min(log.len());
                let start = range.start.min(end);
                for m in &log.statements()[start..end] {
                    self.paint_one(m, None, &mut canvas, &mut stats);
                }
            }
            PaintMode::Corrected => {
                for (m, c) in log.corrected(range) {
                    self.paint_one(m, Some(c), &mut canvas, &mut stats);
                }
            }
        }
        stats.cells_written = canvas.written;
        stats
    }

    /// Paints a single statement, raw (`correction = None`) or with its reaction and brush
    /// corrections and the given pose correction.
    pub fn paint_statement(
        &self,
        mds: &Mds,
        correction: Option<PoseCorrection>,
        map: &mut LocalMap,
    ) -> PaintStats {
        let mut canvas = Canvas::new(map);
        let mut stats = PaintStats::default();
        self.paint_one(mds, correction, &mut canvas, &mut stats);
        stats.cells_written = canvas.written;
        stats
    }

    fn paint_one(
        &self,
        m: &Mds,
        correction: Option<PoseCorrection>,
        canvas: &mut Canvas<'_>,
        stats: &mut PaintStats,
    ) {
        let Some(ar) = &m.action_reaction else {
            stats.painted += 1;
            return;
        };
        if m.brush.kind == BrushKind::Null {
            stats.painted += 1;
            return;
        }
        let (Some(loc), Some(rot), Some(cfg)) = (
            m.position.location,
            m.position.rotation,
            self.configs
                .get(m.position.config.map_or(0, |c| c.0 as usize)),
        ) else {
            stats.skipped += 1;
            return;
        };
        let c = correction.unwrap_or(PoseCorrection::ZERO);
        let pos = (loc.x + c.dx, loc.y + c.dy);
        let (sin, cos) = math::sin_cos(rot + c.dtheta);
        let u = (cos, sin);
        let label = m.brush.label.map(|l| l.0);
        // Reaction and brush corrections only apply when painting corrected.
        let reaction = correction.and(m.corfac.reaction);
        let cutoff = correction
            .and(m.corfac.brush)
            .and_then(|b| b.max_range)
            .unwrap_or(f64::INFINITY);
        let fix_range = |r: f64| reaction.map_or(r, |k| r * k.scale + k.offset);
        let min_w = 0.71 * canvas.res; // every cell an arc point falls in has its centre this close

        match (m.brush.kind, ar) {
            (BrushKind::SonarArc, ActionReaction::SonarRing { ranges }) => {
                let beams = cfg.sonars.iter().zip(ranges.iter());
                for (mnt, range) in beams.clone() {
                    let (p, dir) = mount_pose(pos, u, mnt);
                    let max = mnt.max_range.min(cutoff);
                    let r = range.map(fix_range).filter(|&r| r > 0.0 && r <= max);
                    canvas.cone(
                        p,
                        dir,
                        (mnt.cos_half, mnt.sin_half),
                        r.unwrap_or(max),
                        label,
                    );
                }
                let w = cfg.echo_half_thickness.max(min_w);
                for (mnt, range) in beams {
                    let max = mnt.max_range.min(cutoff);
                    if let Some(r) = range.map(fix_range).filter(|&r| r > 0.0 && r <= max) {
                        let (p, dir) = mount_pose(pos, u, mnt);
                        canvas.arc(p, dir, (mnt.cos_half, mnt.sin_half), r, w, label);
                    }
                }
            }
            (BrushKind::Laser, ActionReaction::Laser { mount, range }) => {
                let Some(mnt) = cfg.lasers.get(*mount as usize) else {
                    stats.skipped += 1;
                    return;
                };
                let (p, dir) = mount_pose(pos, u, mnt);
                let max = mnt.max_range.min(cutoff);
                match range.map(fix_range).filter(|&r| r > 0.0 && r <= max) {
                    Some(r) => canvas.ray(p, dir, r, true, label),
                    None => canvas.ray(p, dir, max, false, label),
                }
            }
            (BrushKind::Contact, ActionReaction::Contact { hit }) => {
                if let (true, Some((width, depth))) = (*hit, cfg.contact) {
                    let (t_lo, t_hi, half_w) = (cfg.radius, cfg.radius + depth, width / 2.0);
                    let ys = [t_lo, t_hi].map(|t| {
                        let a = pos.1 + u.1 * t + u.0 * half_w;
                        let b = pos.1 + u.1 * t - u.0 * half_w;
                        (a.min(b), a.max(b))
                    });
                    let y_range = (ys[0].0.min(ys[1].0), ys[0].1.max(ys[1].1));
                    let edges = band_edges(u, t_lo, t_hi, half_w);
                    canvas.shape(pos.0, pos.1, y_range, OCCUPIED, label, |dy| {
                        [band_row(dy, &edges), NONE]
                    });
                }
            }
            (
                BrushKind::Footprint,
                ActionReaction::Move {
                    commanded,
                    reported,
                },
            ) => {
                // Signed: a negative move backs up.
                let d = reported.unwrap_or(*commanded);
                let rho = cfg.radius;
                let end = (u.0 * d, u.1 * d); // relative to pos
                let (t_lo, t_hi) = (d.min(0.0), d.max(0.0));
                let y_range = (pos.1 + end.1.min(0.0) - rho, pos.1 + end.1.max(0.0) + rho);
                let (r2, edges) = (rho * rho, band_edges(u, t_lo, t_hi, rho));
                canvas.shape(pos.0, pos.1, y_range, FREE, label, |dy| {
                    let a = disc_row(dy, r2);
                    let b = disc_row(dy - end.1, r2);
                    let b = (b.0 + end.0, b.1 + end.0);
                    let band = band_row(dy, &edges);
                    [union(union(a, b), band), NONE]
                });
            }
            // A brush that does not fit its reaction cannot be interpreted.
            _ => {
                stats.skipped += 1;
                return;
            }
        }
        stats.painted += 1;
    }
}

/// World position and beam direction of a mount on a body at `pos` heading `u`.
#[inline]
fn mount_pose(pos: V, u: V, m: &Mount) -> (V, V) {
    let off = rotate((m.offset_x, m.offset_y), u.0, u.1);
    let dir = rotate((m.cos, m.sin), u.0, u.1);
    ((pos.0 + off.0, pos.1 + off.1), dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    use crate::splitmix::SplitMix64 as SplitMix;

    /// The walk as it was before it was bounded by the grid: from the start cell, for as many
    /// steps as the segment's length allows, whether on the grid or not.
    fn reference_ray(c: &mut Canvas<'_>, p: V, u: V, len: f64, hit: bool, label: Option<u8>) {
        let gx = (p.0 - c.ox) * c.inv_res;
        let gy = (p.1 - c.oy) * c.inv_res;
        let glen = len * c.inv_res;
        let (mut ix, mut iy) = (gx.floor() as i64, gy.floor() as i64);
        let step_x: i64 = if u.0 > 0.0 { 1 } else { -1 };
        let step_y: i64 = if u.1 > 0.0 { 1 } else { -1 };
        let next = |g: f64, i: i64, d: f64| -> (f64, f64) {
            if d > 0.0 {
                (((i + 1) as f64 - g) / d, 1.0 / d)
            } else if d < 0.0 {
                ((g - i as f64) / -d, -1.0 / d)
            } else {
                (f64::INFINITY, f64::INFINITY)
            }
        };
        let (mut tx, dtx) = next(gx, ix, u.0);
        let (mut ty, dty) = next(gy, iy, u.1);
        let end = (p.0 + u.0 * len, p.1 + u.1 * len);
        let end_cell = (
            ((end.0 - c.ox) * c.inv_res).floor() as i64,
            ((end.1 - c.oy) * c.inv_res).floor() as i64,
        );
        for _ in 0..(2.0 * glen + 3.0) as usize {
            if (ix, iy) == end_cell {
                break;
            }
            c.cell(ix, iy, FREE, label);
            if tx.min(ty) > glen {
                break;
            }
            if tx < ty {
                tx += dtx;
                ix += step_x;
            } else {
                ty += dty;
                iy += step_y;
            }
        }
        c.cell(
            end_cell.0,
            end_cell.1,
            if hit { OCCUPIED } else { FREE },
            label,
        );
    }

    fn grid() -> GridSpec {
        // Not square, not at the origin, not one unit a cell: every term of the clipping counts.
        GridSpec::new(37, 23, 0.25, -3.0, 1.5).unwrap()
    }

    /// Paints one ray with `walk` on a fresh map; the map and the walk's steps.
    fn painted(
        walk: fn(&mut Canvas<'_>, V, V, f64, bool, Option<u8>),
        p: V,
        u: V,
        len: f64,
        hit: bool,
    ) -> (LocalMap, u64, u64) {
        let mut map = LocalMap::new(grid()).unwrap();
        let mut c = Canvas::new(&mut map);
        walk(&mut c, p, u, len, hit, Some(3));
        let (steps, written) = (c.steps, c.written);
        (map, steps, written)
    }

    fn ray(c: &mut Canvas<'_>, p: V, u: V, len: f64, hit: bool, label: Option<u8>) {
        c.ray(p, u, len, hit, label)
    }

    /// The bound the walk must keep: one step per column and row of the grid, and a few more.
    fn bound() -> u64 {
        let g = grid();
        u64::from(g.width + g.height + 2)
    }

    #[test]
    fn a_long_ray_walks_no_further_than_the_grid() {
        let g = grid();
        let (x1, y1) = g.far_corner();
        let inside = (0.5 * (g.origin_x + x1), 0.5 * (g.origin_y + y1));
        for (p, u, len) in [
            // From the middle, far past the edge (before: 2·10⁷ / 0.25 steps).
            (inside, (0.6, 0.8), 1e7),
            (inside, (-1.0, 0.0), 1e7),
            (inside, (0.0, 1.0), 1e7),
            // From far off the grid, through it and far past it.
            ((-1e6, 2.0), (1.0, 0.0), 2e6),
            ((inside.0, -1e6), (0.0, 1.0), 2e6),
            // From far off the grid and missing it.
            ((-1e6, -1e6), (-0.6, 0.8), 1e7),
            ((-1e6, 2.0), (0.0, 1.0), 1e7),
        ] {
            let (map, steps, written) = painted(ray, p, u, len, false);
            assert!(
                steps <= bound(),
                "{p:?} along {u:?} for {len}: {steps} steps"
            );
            assert!(written <= bound());
            // What it painted is the part of the ray on the grid.
            let short = 4.0 * (x1 - g.origin_x + y1 - g.origin_y);
            let (want, _, _) = painted(reference_ray, p, u, short, false);
            if p == inside {
                assert_eq!(map.known(), want.known(), "{p:?} along {u:?}");
            }
        }
    }

    #[test]
    fn the_clipped_walk_paints_what_the_unclipped_walk_painted() {
        // Rays that start on, next to and well off the grid, of every length up to a few grid
        // sizes (where walking from the start is still cheap), axis-aligned and diagonal ones
        // among them: the walk that skips to the grid paints exactly the cells, values and labels
        // the walk from the start did.
        let g = grid();
        let (x1, y1) = g.far_corner();
        let (w, h) = (x1 - g.origin_x, y1 - g.origin_y);
        let mut rng = SplitMix(14);
        let mut differ = Vec::new();
        let mut off_grid_starts = 0;
        for case in 0..20_000 {
            let reach = if case % 2 == 0 { 0.1 } else { 2.0 };
            let mut p = (
                rng.range(g.origin_x - reach * w, x1 + reach * w),
                rng.range(g.origin_y - reach * h, y1 + reach * h),
            );
            // Starts exactly on the grid's edges and on cell boundaries beside them.
            match case % 7 {
                1 => p.0 = [g.origin_x, x1, g.origin_x - g.resolution][case % 3],
                2 => p.1 = [g.origin_y, y1, y1 + g.resolution][case % 3],
                _ => {}
            }
            let theta = match case % 5 {
                0 => (rng.next_u64() % 8) as f64 * std::f64::consts::FRAC_PI_4,
                _ => rng.range(-std::f64::consts::PI, std::f64::consts::PI),
            };
            let u = (math::cos(theta), math::sin(theta));
            let len = rng.range(0.0, 4.0 * (w + h));
            let hit = case % 3 == 0;
            let (a, steps, written_a) = painted(ray, p, u, len, hit);
            let (b, _, written_b) = painted(reference_ray, p, u, len, hit);
            assert!(steps <= bound());
            if g.cell_of(p.0, p.1).is_none() {
                off_grid_starts += 1;
            }
            if a != b || written_a != written_b {
                differ.push((p, theta, len));
            }
        }
        assert!(off_grid_starts > 5_000, "{off_grid_starts}");
        assert!(
            differ.is_empty(),
            "{} rays differ, e.g. {:?}",
            differ.len(),
            &differ[..differ.len().min(5)]
        );
    }

    #[test]
    fn rays_with_extreme_values_paint_in_bounded_steps() {
        let g = grid();
        let big = [
            0.0,
            1.0,
            -1.0,
            1e12,
            -1e12,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
        ];
        let odd = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let mut values: Vec<f64> = big.into_iter().chain(odd).collect();
        values.push(g.origin_x + 1.0);
        for &x in &values {
            for &y in &values {
                for &len in &values {
                    for u in [(1.0, 0.0), (0.0, -1.0), (0.6, 0.8), (f64::NAN, 0.0)] {
                        let (map, steps, _) = painted(ray, (x, y), u, len, true);
                        assert!(steps <= bound(), "({x}, {y}) along {u:?} for {len}");
                        assert!(map.known().iter().all(|&k| k <= 1));
                    }
                }
            }
        }
    }
}
