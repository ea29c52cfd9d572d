//! Which points the world occupies at one instant: the frozen [`Occupancy`] view, point queries,
//! and the ground-truth grid rasterised from it by scanline. Separate from the world's types
//! because it is the one place that turns outlines into occupied space.

use super::spec::WorldSpec;
use crate::geometry::PreparedPolygon;
use crate::raster::Scanline;
use mdl_core::{GridError, GridSpec, TruthGrid, FREE, OCCUPIED};

/// A frozen view of which points are occupied at one instant: wall, bounds and every obstacle's
/// outline with its bounding box, computed once so many queries (a truth grid, placement checks)
/// cost a few comparisons each.
#[derive(Debug, Clone)]
pub struct Occupancy {
    width: f64,
    height: f64,
    wall: f64,
    polygons: Vec<PreparedPolygon>,
}

impl Occupancy {
    /// Whether (x, y) is outside the bounds, in the wall band or inside an obstacle. A point on the
    /// wall's inner face is free; a NaN coordinate counts as occupied.
    #[inline]
    pub fn is_occupied(&self, x: f64, y: f64) -> bool {
        if !(x >= 0.0 && x <= self.width && y >= 0.0 && y <= self.height) {
            return true;
        }
        let w = self.wall;
        if w > 0.0 && (x < w || x > self.width - w || y < w || y > self.height - w) {
            return true;
        }
        self.polygons.iter().any(|p| p.contains(x, y))
    }

    /// The part of [`Occupancy::is_occupied`]'s bounds and wall rules that looks at x alone: `x` is
    /// outside `[0, width]` or in the left or right wall band. Together with
    /// [`Occupancy::frame_y`] it is exactly the rule there, split because
    /// `!(a && b) == !a || !b` and `w > 0 && (p || q) == (w > 0 && p) || (w > 0 && q)`.
    fn frame_x(&self, x: f64) -> bool {
        let w = self.wall;
        !(x >= 0.0 && x <= self.width) || (w > 0.0 && (x < w || x > self.width - w))
    }

    /// [`Occupancy::frame_x`] for y: outside `[0, height]` or in the bottom or top wall band.
    fn frame_y(&self, y: f64) -> bool {
        let w = self.wall;
        !(y >= 0.0 && y <= self.height) || (w > 0.0 && (y < w || y > self.height - w))
    }

    /// [`Occupancy::is_occupied`] at every cell centre of `spec`, the same bits as asking cell by
    /// cell, in time proportional to the edges times the rows they cross plus the cells rather
    /// than cells times outline points (see [`crate::raster`]). A row whose centre line is in the
    /// wall or outside the bounds is occupied whole; any other row starts as a copy of the wall and
    /// bounds columns and gets the polygons' inside runs filled in.
    fn rasterise(&self, spec: GridSpec) -> Result<TruthGrid, GridError> {
        spec.validate()?;
        let width = spec.width as usize;
        let frame_row: Vec<u8> = (0..spec.width)
            .map(|ix| {
                if self.frame_x(spec.cell_center(ix, 0).0) {
                    OCCUPIED
                } else {
                    FREE
                }
            })
            .collect();
        let mut occupied = vec![FREE; spec.cells()];
        let mut scanline = Scanline::new(spec, &self.polygons);
        for (iy, row) in (0..spec.height).zip(occupied.chunks_exact_mut(width)) {
            let whole = self.frame_y(spec.cell_center(0, iy).1);
            let runs = scanline.row(iy, !whole);
            if whole {
                row.fill(OCCUPIED);
                continue;
            }
            row.copy_from_slice(&frame_row);
            for &(start, end) in runs {
                row[start as usize..end as usize].fill(OCCUPIED);
            }
        }
        Ok(TruthGrid { spec, occupied })
    }
}

impl WorldSpec {
    /// Occupancy at time `t`, prepared for many queries.
    pub fn occupancy_at(&self, t: f64) -> Occupancy {
        let polygons = self
            .static_outlines()
            .into_iter()
            .chain(self.moving.iter().map(|m| m.outline_at(t)))
            .map(PreparedPolygon::new)
            .collect();
        Occupancy {
            width: self.width,
            height: self.height,
            wall: self.wall_thickness,
            polygons,
        }
    }

    /// Whether (x, y) is occupied at time `t`: outside the bounds, in the wall band, inside a
    /// static obstacle or inside a moving obstacle where it is at `t`. For many points use
    /// [`WorldSpec::occupancy_at`] once instead.
    pub fn is_occupied(&self, x: f64, y: f64, t: f64) -> bool {
        self.occupancy_at(t).is_occupied(x, y)
    }

    /// Ground truth on `spec` at time `t`: each cell is occupied if its centre is (by
    /// [`Occupancy::is_occupied`], bit for bit), computed row by row with a scanline so that
    /// large outlines on large grids stay cheap.
    pub fn truth(&self, spec: GridSpec, t: f64) -> Result<TruthGrid, GridError> {
        self.occupancy_at(t).rasterise(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::fixtures::{at, path_point, rect, world_with};
    use crate::world::{MovingObstacle, ObstacleSpec, PaperShape, Shape};
    use mdl_core::math;
    use proptest::prelude::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn is_occupied_inside_and_outside_each_shape() {
        let single = |s| WorldSpec::paper_single(s);
        type Points = &'static [(f64, f64)];
        let cases: [(PaperShape, Points, Points); 4] = [
            (
                PaperShape::Rectangle,
                &[(50.0, 50.0), (69.0, 61.0), (31.0, 39.0)],
                &[(71.0, 50.0), (50.0, 63.0), (29.0, 37.0)],
            ),
            (
                // (x/20)² + (y/13)²: 0.84 inside, 1.15 outside.
                PaperShape::Ellipse,
                &[(62.0, 59.0), (69.0, 50.0), (50.0, 62.0)],
                &[(65.0, 60.0), (71.0, 50.0), (50.0, 63.5)],
            ),
            (
                // Near the acute corner: the edge from (22, −6) to (−9, 12) passes y = −3.68 at
                // x = 18, so (18, −5) is inside and (18, −3) outside.
                PaperShape::Triangle,
                &[(50.0, 50.0), (68.0, 45.0), (42.0, 60.0)],
                &[(68.0, 47.0), (38.0, 60.0), (50.0, 43.0)],
            ),
            (
                // Dent top at y = R·(0.7 − 0.3) = 7.2, shoulder at x = ±9 near y = 10.9, bottom at
                // −12.6. (50, 58) is inside the plain ellipse but in the dent.
                PaperShape::Potato,
                &[(50.0, 56.0), (41.0, 59.0), (50.0, 38.0), (67.0, 50.0)],
                &[(50.0, 58.0), (50.0, 37.0), (69.0, 50.0)],
            ),
        ];
        for (shape, inside, outside) in cases {
            let w = single(shape);
            for &(x, y) in inside {
                assert!(
                    w.is_occupied(x, y, 0.0),
                    "{shape:?} ({x}, {y}) should be inside"
                );
            }
            for &(x, y) in outside {
                assert!(
                    !w.is_occupied(x, y, 0.0),
                    "{shape:?} ({x}, {y}) should be free"
                );
            }
        }
        // A notched polygon: the notch above (5, 4) is free.
        let notch = Shape::Polygon {
            points: vec![
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 10.0],
                [5.0, 4.0],
                [0.0, 10.0],
            ],
        };
        let w = world_with(vec![at(notch, 20.0, 70.0)]);
        assert!(w.is_occupied(22.0, 72.0, 0.0));
        assert!(w.is_occupied(21.0, 78.0, 0.0));
        assert!(!w.is_occupied(25.0, 78.0, 0.0));
        assert!(!w.is_occupied(31.0, 75.0, 0.0));
    }

    #[test]
    fn wall_band_and_outside_bounds() {
        let mut w = WorldSpec::new(100.0, 50.0);
        w.wall_thickness = 2.0;
        for (x, y) in [(1.0, 25.0), (98.5, 25.0), (50.0, 0.5), (50.0, 49.0)] {
            assert!(w.is_occupied(x, y, 0.0), "({x}, {y}) is in the wall");
        }
        for (x, y) in [(2.5, 25.0), (97.5, 25.0), (50.0, 2.5), (50.0, 47.5)] {
            assert!(!w.is_occupied(x, y, 0.0), "({x}, {y}) is inside the wall");
        }
        for (x, y) in [(-0.1, 25.0), (100.1, 25.0), (50.0, -3.0), (50.0, 51.0)] {
            assert!(w.is_occupied(x, y, 0.0), "({x}, {y}) is outside the bounds");
        }
        assert!(w.is_occupied(f64::NAN, 25.0, 0.0));
        w.wall_thickness = 0.0;
        assert!(!w.is_occupied(0.1, 0.1, 0.0));
        assert!(w.is_occupied(-0.1, 0.1, 0.0));
    }

    #[test]
    fn truth_of_rectangle_counts_cells_by_hand() {
        // 100 × 100 at 0.5 per cell (200 × 200): cell centres at 0.25 + 0.5·i. The wall (x < 1 or
        // x > 99) takes 2 cells on each side: 200² − 196² = 1584 cells. A 10 × 4 rectangle
        // centred at (30, 20) spans x 25..35 (columns 50..=69) and y 18..22 (rows 36..=43):
        // 20 × 8 = 160 cells.
        let w = world_with(vec![at(rect(10.0, 4.0), 30.0, 20.0)]);
        let spec = GridSpec::square(100.0, 200).unwrap();
        let truth = w.truth(spec, 0.0).unwrap();
        let occupied = |ix, iy| truth.occupied[spec.index(ix, iy)] == mdl_core::OCCUPIED;
        let count = truth.occupied.iter().filter(|&&v| v == 255).count();
        assert_eq!(count, 1584 + 160);
        assert!(truth.occupied.iter().all(|&v| v == 0 || v == 255));
        // Corners of the rectangle and the cells just beyond them.
        assert!(occupied(50, 36) && occupied(69, 36) && occupied(50, 43) && occupied(69, 43));
        assert!(!occupied(49, 36) && !occupied(70, 43) && !occupied(50, 35) && !occupied(69, 44));
        // Row 0 is at the bottom: the mirrored rows (156..=163) are free.
        assert!(!occupied(60, 159));
        // Wall band: columns/rows 0, 1 and 198, 199.
        assert!(occupied(1, 100) && !occupied(2, 100) && occupied(198, 100) && !occupied(197, 100));
        assert!(occupied(100, 0) && occupied(100, 199) && !occupied(100, 2));
    }

    #[test]
    fn truth_of_centred_rectangle_at_1000_squared() {
        // 0.1 per cell: the 40 × 24 rectangle at (50, 50) covers columns 300..=699 and rows
        // 380..=619, 400 × 240 = 96000 cells; the wall 10 cells a side, 1000² − 980² = 39600.
        let w = WorldSpec::paper_single(PaperShape::Rectangle);
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let start = std::time::Instant::now();
        let truth = w.truth(spec, 0.0).unwrap();
        eprintln!("1000² truth took {:?}", start.elapsed());
        let count = truth.occupied.iter().filter(|&&v| v == 255).count();
        assert_eq!(count, 96_000 + 39_600);
        assert_eq!(truth.occupied[spec.index(300, 380)], 255);
        assert_eq!(truth.occupied[spec.index(299, 380)], 0);
        assert_eq!(truth.occupied[spec.index(699, 619)], 255);
        assert_eq!(truth.occupied[spec.index(699, 620)], 0);
    }

    /// The truth as it was first computed, and as the scanline must reproduce bit for bit: every
    /// cell centre asked of [`Occupancy::is_occupied`] in turn.
    fn per_cell_truth(w: &WorldSpec, spec: GridSpec, t: f64) -> TruthGrid {
        let occupancy = w.occupancy_at(t);
        TruthGrid::from_fn(spec, |x, y| occupancy.is_occupied(x, y)).unwrap()
    }

    /// Asserts that the scanline truth equals the per-cell one, naming the first cell that differs.
    fn assert_truth_matches_per_cell(w: &WorldSpec, spec: GridSpec, t: f64) {
        let fast = w.truth(spec, t).unwrap();
        let slow = per_cell_truth(w, spec, t);
        if let Some(i) = (0..spec.cells()).find(|&i| fast.occupied[i] != slow.occupied[i]) {
            let (ix, iy) = (
                (i % spec.width as usize) as u32,
                (i / spec.width as usize) as u32,
            );
            let (x, y) = spec.cell_center(ix, iy);
            panic!(
                "cell ({ix}, {iy}) at ({x:?}, {y:?}): scanline {} vs per cell {} on {spec:?}",
                fast.occupied[i], slow.occupied[i]
            );
        }
        assert_eq!(fast, slow);
    }

    #[test]
    fn truth_matches_per_cell_on_paper_worlds_at_their_grid_and_finer() {
        let mut worlds: Vec<WorldSpec> = PaperShape::ALL
            .iter()
            .map(|&s| WorldSpec::paper_single(s))
            .collect();
        worlds.push(WorldSpec::paper_three_objects());
        for w in &worlds {
            for cells in [100, 200, 300, 400] {
                let res = 100.0 / cells as f64;
                // Origin 0 puts centres at odd multiples of res/2; shifting by half a cell puts
                // them on the integers, so on the rectangles' and triangles' edges and corners.
                for origin in [0.0, -res / 2.0] {
                    let spec = GridSpec::new(cells, cells, res, origin, origin).unwrap();
                    assert_truth_matches_per_cell(w, spec, 0.0);
                }
            }
        }
    }

    #[test]
    fn truth_matches_per_cell_on_centres_exactly_on_edges_and_vertices() {
        // Integer outlines, unrotated so they stay exact, sampled at 1, 2 and 4 cells a unit with
        // centres on .5, on the integers and on the quarters: every kind of tie between a centre
        // and an edge, a vertex, a horizontal edge and the wall's faces.
        let notch = Shape::Polygon {
            points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [3.0, 2.0], [0.0, 6.0]],
        };
        let diamond = Shape::Polygon {
            points: vec![[0.0, -3.0], [3.0, 0.0], [0.0, 3.0], [-3.0, 0.0]],
        };
        let comb = Shape::Polygon {
            points: vec![
                [0.0, 0.0],
                [7.0, 0.0],
                [7.0, 5.0],
                [6.0, 5.0],
                [6.0, 1.0],
                [4.0, 1.0],
                [4.0, 5.0],
                [3.0, 5.0],
                [3.0, 1.0],
                [1.0, 1.0],
                [1.0, 5.0],
                [0.0, 5.0],
            ],
        };
        let mut w = WorldSpec::new(30.0, 20.0);
        w.obstacles = vec![
            at(rect(4.0, 2.0), 5.0, 5.0),
            // Overlapping the first, and sharing edges with it.
            at(rect(2.0, 4.0), 7.0, 5.0),
            at(notch, 12.0, 3.0),
            at(diamond, 24.0, 6.0),
            at(comb, 3.0, 11.0),
            at(
                Shape::Triangle {
                    points: [[0.0, 0.0], [5.0, 0.0], [0.0, 3.0]],
                },
                15.0,
                13.0,
            ),
        ];
        assert_eq!(w.validate(), Ok(()));
        for per_unit in [1u32, 2, 4] {
            let res = 1.0 / per_unit as f64;
            for origin in [0.0, -res / 2.0, -res / 4.0, -1.0, -res] {
                for wall in [0.0, 1.0, 0.75] {
                    w.wall_thickness = wall;
                    // One cell more than the world on each side, so rows and columns outside
                    // the bounds and on the bounds themselves are sampled too.
                    let spec = GridSpec::new(
                        32 * per_unit,
                        22 * per_unit,
                        res,
                        origin - 1.0,
                        origin - 1.0,
                    )
                    .unwrap();
                    assert_truth_matches_per_cell(&w, spec, 0.0);
                }
            }
        }
    }

    #[test]
    fn truth_matches_per_cell_on_non_finite_input() {
        // The truth of a world that was never validated, and of grids whose far centres overflow
        // to infinity, still follows is_occupied's rules: a NaN vertex never counts as a
        // crossing, a NaN bound or wall occupies what its comparisons say.
        let mut w = world_with(vec![at(rect(10.0, 10.0), 30.0, 30.0)]);
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [10.0, f64::NAN], [10.0, 10.0], [0.0, 10.0]],
            },
            60.0,
            60.0,
        ));
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![[0.0, 0.0], [f64::INFINITY, 5.0], [0.0, 10.0]],
            },
            60.0,
            20.0,
        ));
        w.obstacles.push(at(
            Shape::Polygon {
                points: vec![
                    [0.0, 0.0],
                    [5.0, f64::NEG_INFINITY],
                    [10.0, 0.0],
                    [5.0, 5.0],
                ],
            },
            10.0,
            80.0,
        ));
        let grids = [
            GridSpec::square(100.0, 50).unwrap(),
            GridSpec::new(40, 40, 1e307, -1e308, -1e308).unwrap(),
            GridSpec::new(40, 40, 4.0, -20.0, -20.0).unwrap(),
        ];
        for spec in grids {
            assert_truth_matches_per_cell(&w, spec, 0.0);
            let mut odd = w.clone();
            odd.wall_thickness = f64::NAN;
            assert_truth_matches_per_cell(&odd, spec, 0.0);
            odd.width = f64::NAN;
            assert_truth_matches_per_cell(&odd, spec, 0.0);
        }
    }

    #[test]
    fn truth_keeps_the_bounding_box_test_where_rounding_puts_a_crossing_beyond_it() {
        // Two triangles (found by search) with an edge whose rounded crossing lands just outside
        // the polygon's x range, one past its right end by two ulps, one past its left end. At a
        // centre between the box and that crossing the crossing number alone says "inside"; the
        // bounding box in front of it (PreparedPolygon::contains) says "outside", and so must the
        // truth.
        let right = vec![
            [63.06461730582791, 67.16999479937711],
            [14.980714288603156, 78.42943062664033],
            [14.0, 50.0],
        ];
        let right_probe = [63.06461730582791f64.next_up(), 67.16999479937711];
        let left = vec![
            [12.27183577765186, 86.146537467723],
            [73.46766845928934, 18.64169346533813],
            [80.0, 88.0],
        ];
        let left_probe = [12.271835777651859, 86.14653746772298];
        for (points, [x, y]) in [(right, right_probe), (left, left_probe)] {
            assert!(crate::geometry::point_in_polygon(&points, x, y));
            let w = world_with(vec![at(Shape::Polygon { points }, 0.0, 0.0)]);
            assert!(!w.is_occupied(x, y, 0.0));
            let res = 1.0 / 1024.0 / 1024.0;
            for n in [1, 3] {
                let half = (n as f64 / 2.0) * res;
                let spec = GridSpec::new(n, n, res, x - half, y - half).unwrap();
                assert_eq!(spec.cell_center(n / 2, n / 2), (x, y));
                assert_truth_matches_per_cell(&w, spec, 0.0);
                assert_eq!(
                    w.truth(spec, 0.0).unwrap().occupied[spec.index(n / 2, n / 2)],
                    0
                );
            }
        }
    }

    #[test]
    fn truth_of_a_large_outline_visits_each_edge_only_on_its_rows() {
        // A 10⁵-point circle over 1000 × 1000 cells: asked cell by cell this is ~10¹¹ steps (the
        // hang of issue 14). The scanline computes one crossing per edge and row it crosses, which
        // for a convex outline is two a row.
        let n = 100_000;
        let radius = 45.0;
        let points: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let (s, c) = math::sin_cos(TAU * k as f64 / n as f64);
                [radius * c, radius * s]
            })
            .collect();
        let w = world_with(vec![at(Shape::Polygon { points }, 50.0, 50.0)]);
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let before = crate::raster::CROSSINGS_COMPUTED.with(|c| c.get());
        let truth = w.truth(spec, 0.0).unwrap();
        let computed = crate::raster::CROSSINGS_COMPUTED.with(|c| c.get()) - before;
        // Rows whose centre lies strictly inside the circle's height: 5.05 ..= 94.95.
        let rows = (0..1000)
            .filter(|&iy| (spec.cell_center(0, iy).1 - 50.0).abs() < radius)
            .count() as u64;
        assert_eq!(computed, 2 * rows);
        // And the cells it marks are those of the circle (area π·45² / 0.01 cells, give or take
        // the cells the outline passes through) plus the wall's 39,600.
        let count = truth.occupied.iter().filter(|&&v| v == OCCUPIED).count() as f64;
        let disc = PI * radius * radius / 0.01;
        assert!(
            (count - 39_600.0 - disc).abs() < 2.0 * TAU * radius / 0.1,
            "{count}"
        );
        // Spot checks against the per-cell rule, near the outline where ties would show.
        let occupancy = w.occupancy_at(0.0);
        for iy in (0..1000).step_by(97) {
            for ix in (0..1000).step_by(13) {
                let (x, y) = spec.cell_center(ix, iy);
                let expect = occupancy.is_occupied(x, y);
                assert_eq!(truth.occupied[spec.index(ix, iy)] == OCCUPIED, expect);
            }
        }
    }

    /// Not a check but a measurement (hence ignored): the scanline against the per-cell path it
    /// replaced, on experiment two's world and on a 10⁵-point circle, both at 1000 × 1000 cells.
    /// The per-cell path on the big circle would take minutes, so it is timed on 10³- and
    /// 10⁴-point circles and scaled by the points, its cost per cell inside the circle's box.
    /// Run with `cargo test --release -p mdl-sim --lib time_truth -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn time_truth_scanline_against_per_cell() {
        use std::time::{Duration, Instant};
        fn best(mut f: impl FnMut()) -> Duration {
            (0..3)
                .map(|_| {
                    let start = Instant::now();
                    f();
                    start.elapsed()
                })
                .min()
                .unwrap()
        }
        let circle = |n: usize| {
            let points = (0..n)
                .map(|k| {
                    let (s, c) = math::sin_cos(TAU * k as f64 / n as f64);
                    [45.0 * c, 45.0 * s]
                })
                .collect();
            world_with(vec![at(Shape::Polygon { points }, 50.0, 50.0)])
        };
        let spec = GridSpec::square(100.0, 1000).unwrap();
        let exp2 = WorldSpec::paper_three_objects();
        let new = best(|| drop(exp2.truth(spec, 0.0).unwrap()));
        let old = best(|| drop(per_cell_truth(&exp2, spec, 0.0)));
        eprintln!("experiment two, 1000²: per cell {old:?}, scanline {new:?}");
        for n in [1_000, 10_000] {
            let w = circle(n);
            let new = best(|| drop(w.truth(spec, 0.0).unwrap()));
            // Seconds each: once is enough.
            let start = Instant::now();
            drop(per_cell_truth(&w, spec, 0.0));
            let old = start.elapsed();
            eprintln!(
                "{n}-point circle, 1000²: per cell {old:?} (so ~{:?} at 10⁵ points), scanline {new:?}",
                old * (100_000 / n) as u32
            );
        }
        let w = circle(100_000);
        let new = best(|| drop(w.truth(spec, 0.0).unwrap()));
        eprintln!("100000-point circle, 1000²: scanline {new:?}");
    }

    /// A shape for the comparison tests: every kind, integer-cornered ones among them so cell
    /// centres land on edges and vertices, and arbitrary vertex lists (simple or not — the crossing
    /// number is defined for any) including repeated points and horizontal edges.
    fn arb_shape() -> impl Strategy<Value = Shape> {
        let int_point = || prop::array::uniform2((-6i8..=6).prop_map(f64::from));
        prop_oneof![
            (1u8..=12, 1u8..=12).prop_map(|(w, h)| rect(f64::from(w), f64::from(h))),
            (0.3f64..12.0, 0.3f64..12.0).prop_map(|(w, h)| rect(w, h)),
            prop::array::uniform3(int_point()).prop_map(|points| Shape::Triangle { points }),
            prop::array::uniform3(prop::array::uniform2(-6.0f64..6.0))
                .prop_map(|points| Shape::Triangle { points }),
            (0.3f64..8.0, 0.3f64..8.0).prop_map(|(rx, ry)| Shape::Ellipse { rx, ry }),
            (1u8..=8, 1u8..=8).prop_map(|(rx, ry)| Shape::Ellipse {
                rx: f64::from(rx),
                ry: f64::from(ry)
            }),
            (0.3f64..8.0, 0.0f64..0.6).prop_map(|(radius, dent)| Shape::Potato { radius, dent }),
            prop::collection::vec(int_point(), 3..14).prop_map(|points| Shape::Polygon { points }),
            prop::collection::vec(prop::array::uniform2(-6.0f64..6.0), 3..14)
                .prop_map(|points| Shape::Polygon { points }),
            // Star-shaped, so simple, with many vertices.
            prop::collection::vec((0.05f64..1.0, 1.0f64..7.0), 5..60).prop_map(|spokes| {
                let total: f64 = spokes.iter().map(|s| s.0).sum();
                let mut angle = 0.0;
                let points = spokes
                    .iter()
                    .map(|&(gap, r)| {
                        angle += TAU * gap / total;
                        [r * math::cos(angle), r * math::sin(angle)]
                    })
                    .collect();
                Shape::Polygon { points }
            }),
        ]
    }

    /// A position: on the integers, on the halves, or anywhere.
    fn arb_coordinate(max: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            (0..=max as i32).prop_map(f64::from),
            (0..=2 * max as i32).prop_map(|k| f64::from(k) / 2.0),
            0.0..max,
        ]
    }

    fn arb_rotation() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(90.0),
            Just(180.0),
            Just(-90.0),
            Just(45.0),
            -360.0f64..360.0,
        ]
    }

    fn arb_obstacle(side: f64) -> impl Strategy<Value = ObstacleSpec> {
        (
            arb_shape(),
            arb_coordinate(side),
            arb_coordinate(side),
            arb_rotation(),
        )
            .prop_map(|(shape, x, y, rotation_deg)| ObstacleSpec {
                shape,
                x,
                y,
                rotation_deg,
            })
    }

    /// A cell size for the comparison tests: 1, 2, 3 or 4 cells a unit, or anything.
    fn arb_resolution() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(1.0),
            Just(0.5),
            Just(0.25),
            Just(1.0 / 3.0),
            0.1f64..2.0
        ]
    }

    /// A grid origin in cells: centres on the halves (0), on the integers (−½), on the quarters
    /// (−¼), or anywhere.
    fn arb_shift() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(-0.5), Just(-0.25), Just(-1.0), -2.0f64..1.0]
    }

    proptest! {
        #[test]
        fn truth_matches_per_cell_on_random_worlds(
            side in (8u8..=30).prop_map(f64::from),
            obstacles in proptest::collection::vec(arb_obstacle(30.0), 0..7),
            wall in prop_oneof![Just(0.0), Just(1.0), Just(0.5), 0.0f64..3.0],
            moving in proptest::option::of((arb_shape(), arb_coordinate(30.0), arb_coordinate(30.0), arb_rotation())),
            t in 0.0f64..10.0,
            res in arb_resolution(),
            shift in (arb_shift(), arb_shift()),
            extra in 0u32..3,
        ) {
            // Obstacles may reach past the bounds or overlap one another: the rule is the same.
            let mut w = WorldSpec::new(side, side);
            w.wall_thickness = wall;
            w.obstacles = obstacles;
            if let Some((shape, x, y, rot)) = moving {
                w.moving.push(MovingObstacle {
                    shape,
                    path: vec![
                        path_point(0.0, side / 2.0, side / 2.0, 0.0),
                        path_point(10.0, x, y, rot),
                    ],
                    looped: false,
                });
            }
            // The grid covers the world and a little beyond, so the bounds and the rows and
            // columns outside them are sampled too.
            let (ox, oy) = (shift.0 * res, shift.1 * res);
            let cells = |o: f64| (((side - o) / res).ceil() as u32 + extra).clamp(1, 200);
            let spec = GridSpec::new(cells(ox), cells(oy), res, ox, oy).unwrap();
            let fast = w.truth(spec, t).unwrap();
            let slow = per_cell_truth(&w, spec, t);
            prop_assert!(fast == slow, "scanline and per-cell truth differ on {:?}", spec);
        }
    }
}
