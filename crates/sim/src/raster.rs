//! Scanline rasterisation of polygons at grid cell centres.
//!
//! Testing every cell centre against every polygon with [`point_in_polygon`] costs cells × points:
//! 10¹¹ operations for a 10⁵-point outline over a 1000 × 1000 grid. A [`Scanline`] instead visits
//! each edge only on the rows whose centre line it crosses, works out where it crosses with the very
//! formula [`point_in_polygon`] uses, and turns the sorted crossings into runs of inside cells. The
//! answer is the same bit for bit as [`PreparedPolygon::contains`] (bounding box, then crossing
//! number) at every centre, including centres exactly on an edge or a vertex, because every decision
//! is one of that test's own floating-point comparisons:
//!
//! - an edge (i, j) crosses row y when `(yi > y) != (yj > y)`, i.e. when `lo ≤ y < hi` for its
//!   lower and higher end, and cell centres rise with the row index, so its rows are one range
//!   found by binary search with those same comparisons;
//! - along a row, centre x is inside when an odd number of crossings have `x < x_cross`; with the
//!   crossings sorted that holds on half-open runs `[c_m, c_m+1)`, and centre x rises with the column
//!   index, so each run's columns are again found by binary search comparing the exact centres;
//! - the run is cut to the box's x range with the box test's own comparisons. That cut is not
//!   idle: the rounded crossing of an edge can land an ulp or two outside its ends, so the crossing
//!   number alone would call a few centres just beyond the box inside. (The box's y range needs no
//!   cut: an edge only crosses rows within its own ends.)
//!
//! Runs of all polygons on a row are merged before they are filled, so overlapping obstacles cost
//! no more than one. Work is O(edges × (rows each crosses + log(height)) + crossings × log(width)
//! + cells), memory O(edges + the crossings of one row): nothing is allocated per cell.
//!
//! [`point_in_polygon`]: crate::geometry::point_in_polygon

use crate::geometry::PreparedPolygon;
use mdl_core::GridSpec;

#[cfg(test)]
thread_local! {
    /// How many crossings [`Scanline::row`] has computed on this thread, so tests can check that
    /// the work follows the edges' rows rather than the cells.
    pub(crate) static CROSSINGS_COMPUTED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// One polygon edge as [`crate::geometry::point_in_polygon`] visits it: vertex `i` and the vertex
/// before it (`j`, cyclically), and the grid rows `[first_row, end_row)` whose centre line it
/// crosses.
#[derive(Debug, Clone, Copy)]
struct Edge {
    polygon: u32,
    i: u32,
    first_row: u32,
    end_row: u32,
}

/// Runs of cells inside any of a set of polygons, produced row by row from the bottom up.
pub(crate) struct Scanline<'a> {
    spec: GridSpec,
    polygons: &'a [PreparedPolygon],
    /// Every edge that crosses at least one row, by first row.
    edges: Vec<Edge>,
    /// Edges not yet active start at `edges[next]`.
    next: usize,
    /// Edges crossing the current row.
    active: Vec<Edge>,
    /// The current row's crossings: (polygon, x).
    crossings: Vec<(u32, f64)>,
    /// The current row's inside runs `[start, end)` in columns, merged on return.
    runs: Vec<(u32, u32)>,
    /// The row the next call to [`Scanline::row`] must ask for.
    row: u32,
}

/// The first `k` in `0..n` for which `before(k)` is false, given that `before` is true for a
/// (possibly empty) prefix of `0..n` and false after it; `n` if it is never false.
fn first_not(n: u32, before: impl Fn(u32) -> bool) -> u32 {
    let (mut lo, mut hi) = (0u32, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if before(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

impl<'a> Scanline<'a> {
    /// Prepares the edges of `polygons` for rows of `spec` (which must be valid).
    pub(crate) fn new(spec: GridSpec, polygons: &'a [PreparedPolygon]) -> Self {
        let centre_y = |iy: u32| spec.cell_center(0, iy).1;
        let mut edges = Vec::new();
        for (p, poly) in polygons.iter().enumerate() {
            let points = &poly.points;
            let n = points.len();
            for i in 0..n {
                let j = if i == 0 { n - 1 } else { i - 1 };
                let ([xi, yi], [xj, yj]) = (points[i], points[j]);
                // A NaN anywhere makes x_cross NaN, and `x < NaN` never flips the parity: such an
                // edge never counts, whatever the straddle test says.
                if xi.is_nan() || yi.is_nan() || xj.is_nan() || yj.is_nan() {
                    continue;
                }
                let (lo, hi) = (yi.min(yj), yi.max(yj));
                let first_row = first_not(spec.height, |iy| centre_y(iy) < lo);
                let end_row = first_not(spec.height, |iy| centre_y(iy) < hi);
                if first_row < end_row {
                    edges.push(Edge {
                        polygon: p as u32,
                        i: i as u32,
                        first_row,
                        end_row,
                    });
                }
            }
        }
        edges.sort_unstable_by_key(|e| e.first_row);
        Scanline {
            spec,
            polygons,
            edges,
            next: 0,
            active: Vec::new(),
            crossings: Vec::new(),
            runs: Vec::new(),
            row: 0,
        }
    }

    /// Moves to row `iy` (rows must be asked for in order, each once, as the edge list is swept
    /// upwards). With `wanted` false the row's runs are not computed (the caller fills the whole
    /// row anyway) and the result is empty. Otherwise the result is the sorted, disjoint,
    /// non-adjacent column runs `[start, end)` whose centres lie inside at least one polygon.
    ///
    /// # Panics
    /// If `iy` is not the next row.
    pub(crate) fn row(&mut self, iy: u32, wanted: bool) -> &[(u32, u32)] {
        assert_eq!(iy, self.row, "scanline rows must be visited in order");
        self.row += 1;
        while let Some(e) = self.edges.get(self.next).filter(|e| e.first_row <= iy) {
            self.active.push(*e);
            self.next += 1;
        }
        self.active.retain(|e| e.end_row > iy);
        self.runs.clear();
        if !wanted || self.active.is_empty() {
            return &self.runs;
        }
        let spec = self.spec;
        let y = spec.cell_center(0, iy).1;
        self.crossings.clear();
        for e in &self.active {
            let poly = &self.polygons[e.polygon as usize];
            let points = &poly.points;
            let i = e.i as usize;
            let j = if i == 0 { points.len() - 1 } else { i - 1 };
            let ([xi, yi], [xj, yj]) = (points[i], points[j]);
            // Exactly point_in_polygon's expression, so the same bits come out.
            let x_cross = xi + (y - yi) * (xj - xi) / (yj - yi);
            #[cfg(test)]
            CROSSINGS_COMPUTED.with(|c| c.set(c.get() + 1));
            if !x_cross.is_nan() {
                self.crossings.push((e.polygon, x_cross));
            }
        }
        self.crossings
            .sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));

        let centre_x = |ix: u32| spec.cell_center(ix, iy).0;
        let mut rest = &self.crossings[..];
        while let Some(&(p, _)) = rest.first() {
            let k = rest.partition_point(|c| c.0 == p);
            let (group, tail) = rest.split_at(k);
            rest = tail;
            let bbox = &self.polygons[p as usize].bbox;
            // PreparedPolygon::contains tests the box's y range too, but it holds here already:
            // each crossing comes from an edge with lo ≤ y < hi, and the box spans every edge.
            debug_assert!(y >= bbox.min[1] && y <= bbox.max[1]);
            let (bx0, bx1) = (bbox.min[0], bbox.max[0]);
            // A centre at or after crossing m (1-based; m = 0 before the first) and before
            // crossing m + 1 is below k − m of them: inside when that is odd. So m runs over
            // k − 1, k − 3, … ≥ 0, and crossing m + 1 always exists.
            let mut m = (k + 1) % 2;
            while m < k {
                let lower = (m > 0).then(|| group[m - 1].1);
                let upper = group[m].1;
                let start = first_not(spec.width, |ix| {
                    let x = centre_x(ix);
                    !(lower.is_none_or(|c| x >= c) && x >= bx0)
                });
                let end = first_not(spec.width, |ix| {
                    let x = centre_x(ix);
                    x < upper && x <= bx1
                });
                if start < end {
                    self.runs.push((start, end));
                }
                m += 2;
            }
        }
        self.runs.sort_unstable();
        let mut merged = 0;
        for r in 0..self.runs.len() {
            let (start, end) = self.runs[r];
            if merged > 0 && start <= self.runs[merged - 1].1 {
                let last = &mut self.runs[merged - 1].1;
                *last = (*last).max(end);
            } else {
                self.runs[merged] = (start, end);
                merged += 1;
            }
        }
        self.runs.truncate(merged);
        &self.runs
    }
}
