//! The canvas: a map's three bands and its grid geometry for one painting call, filling the row
//! spans of a shape and walking rays cell by cell (Amanatides–Woo, bounded by the grid). Separate
//! from the painter, which decides what to paint, because this is where cells are written; the ray
//! walk's tests are here too, since they need the canvas's internals.

use std::ops::Range;

use super::shapes::{cone_edges, disc_row, rotate, sector_row, sector_y_extent, NONE, V};
use crate::grid::{LocalMap, FREE, OCCUPIED};

/// `a > b`, false when either is NaN: a span with a NaN end is empty.
#[inline]
fn greater(a: f64, b: f64) -> bool {
    matches!(a.partial_cmp(&b), Some(std::cmp::Ordering::Greater))
}

/// The three bands as mutable slices plus the grid geometry, for one painting call.
pub(super) struct Canvas<'a> {
    width: usize,
    height: usize,
    pub(super) res: f64,
    inv_res: f64,
    ox: f64,
    oy: f64,
    occupancy: &'a mut [u8],
    known: &'a mut [u8],
    labels: &'a mut [u8],
    pub(super) written: u64,
    /// Cells the ray walk visited, on the grid or not (the tests' bound on its work).
    #[cfg(test)]
    steps: u64,
}

impl<'a> Canvas<'a> {
    pub(super) fn new(map: &'a mut LocalMap) -> Self {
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
    pub(super) fn shape(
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
    pub(super) fn cone(&mut self, p: V, u: V, half: V, r: f64, label: Option<u8>) {
        let left = rotate(u, half.0, half.1);
        let right = rotate(u, half.0, -half.1);
        let y_range = sector_y_extent(p, u, half.0, left, right, r);
        let (r2, edges) = (r * r, cone_edges(left, right));
        self.shape(p.0, p.1, y_range, FREE, label, |dy| {
            [sector_row(dy, r2, &edges), NONE]
        });
    }

    /// Occupied arc of the cone at range `r`, `w` thick on each side.
    pub(super) fn arc(&mut self, p: V, u: V, half: V, r: f64, w: f64, label: Option<u8>) {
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
    pub(super) fn ray(&mut self, p: V, u: V, len: f64, hit: bool, label: Option<u8>) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::math;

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
