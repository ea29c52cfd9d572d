//! Where the map panels and the statements column go in the central panel: every map square and
//! as large as the space allows, laid out in the grid of rows and columns that makes them largest,
//! each under a header of fixed height (its title, robot chooser and caption), and the statements
//! column to their right with at least [`STATEMENTS_MIN_WIDTH`] and whatever width the maps leave.
//!
//! It is pure geometry, apart from the drawing, so the layout depends on nothing but the central
//! panel's rect and which panels are on: what a panel shows (a caption's length, a clicked cell,
//! the statement list) can never move a map.

use egui::{Pos2, Rect, Vec2};

/// The statements column's least width, points: its title and robot chooser, the filter field and
/// its summary line fit on their lines at this width (the statement rows scroll sideways).
pub const STATEMENTS_MIN_WIDTH: f32 = 320.0;

/// Space between two map panels, and between the maps and the statements column, points.
pub const GAP: f32 = 8.0;

/// One map panel's place: its header above its square map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSlot {
    /// The panel's name, as its map's accessible label ("Local map view") says it.
    pub name: &'static str,
    /// The title line and caption above the map.
    pub header: Rect,
    /// The map itself: square.
    pub map: Rect,
}

/// The central panel's parts for one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct CentralLayout {
    /// The central panel's inner rect the parts are laid out in.
    pub area: Rect,
    /// The map panels shown, in the order of the Panels list.
    pub maps: Vec<MapSlot>,
    /// The statements column, if shown.
    pub statements: Option<Rect>,
}

/// How much larger another row must make the maps to be taken: a grid with an empty slot (three
/// maps in two rows) for a few points more looks worse than one row.
const MORE_ROWS_GAIN: f32 = 1.05;

/// The rows and columns that give `maps` squares of one size, each under a header of
/// `header_height`, the largest side in `area` (`GAP` between them), unless fewer rows give
/// squares nearly as large ([`MORE_ROWS_GAIN`]); and that side, rounded down to whole points so
/// the squares stay inside `area`.
pub fn best_grid(area: Vec2, maps: usize, header_height: f32) -> (usize, usize, f32) {
    let mut best = (1, maps.max(1), 0.0);
    for rows in 1..=maps {
        let cols = maps.div_ceil(rows);
        let width = (area.x - GAP * (cols as f32 - 1.0)) / cols as f32;
        let height =
            (area.y - rows as f32 * header_height - GAP * (rows as f32 - 1.0)) / rows as f32;
        let side = width.min(height).max(0.0).floor();
        if side > best.2 * MORE_ROWS_GAIN {
            best = (rows, cols, side);
        }
    }
    best
}

/// Lays out the maps named `names` (in order) and, if `statements`, the statements column in
/// `area`; each map under a header `header_height` tall.
pub fn central_layout(
    area: Rect,
    names: &[&'static str],
    statements: bool,
    header_height: f32,
) -> CentralLayout {
    // NaN or a negative size (a window smaller than its side panels) lays everything out empty.
    let area = if area.is_finite() && area.is_positive() {
        area
    } else {
        Rect::from_min_size(
            if area.min.is_finite() {
                area.min
            } else {
                Pos2::ZERO
            },
            Vec2::ZERO,
        )
    };
    if names.is_empty() {
        return CentralLayout {
            area,
            maps: Vec::new(),
            statements: statements.then_some(area),
        };
    }
    // The statements column keeps its least width (at most half a narrow panel); the maps get the
    // rest, and the column then grows into whatever width the maps do not fill.
    let column = if statements {
        STATEMENTS_MIN_WIDTH.min(area.width() * 0.5) + GAP
    } else {
        0.0
    };
    let for_maps = Vec2::new((area.width() - column).max(0.0), area.height());
    let (_, cols, side) = best_grid(for_maps, names.len(), header_height);
    if side <= 0.0 {
        // No room for a map: every slot is empty, at the panel's corner; the column takes it all.
        let empty = Rect::from_min_size(area.min, Vec2::ZERO);
        return CentralLayout {
            area,
            maps: names
                .iter()
                .map(|&name| MapSlot {
                    name,
                    header: empty,
                    map: empty,
                })
                .collect(),
            statements: statements.then_some(area),
        };
    }
    let block_width = (cols as f32 * side + GAP * (cols as f32 - 1.0)).max(0.0);
    // Without the statements column the maps are centred; with it they sit left of it.
    let left = if statements {
        area.min.x
    } else {
        area.min.x + ((area.width() - block_width) / 2.0).max(0.0).floor()
    };
    let maps = names
        .iter()
        .enumerate()
        .map(|(i, &name)| {
            let (row, col) = ((i / cols) as f32, (i % cols) as f32);
            let x = left + col * (side + GAP);
            let y = area.min.y + row * (header_height + side + GAP);
            MapSlot {
                name,
                header: Rect::from_min_size(Pos2::new(x, y), Vec2::new(side, header_height)),
                map: Rect::from_min_size(Pos2::new(x, y + header_height), Vec2::splat(side)),
            }
        })
        .collect();
    let statements = statements.then(|| {
        Rect::from_min_max(
            Pos2::new((left + block_width + GAP).min(area.max.x), area.min.y),
            area.max,
        )
    });
    CentralLayout {
        area,
        maps,
        statements,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: [&str; 4] = ["a", "b", "c", "d"];

    fn check(layout: &CentralLayout) {
        let all: Vec<Rect> = layout
            .maps
            .iter()
            .flat_map(|m| [m.header, m.map])
            .chain(layout.statements)
            .collect();
        for (i, a) in all.iter().enumerate() {
            assert!(
                layout.area.expand(0.01).contains_rect(*a),
                "{a:?} outside {:?}",
                layout.area
            );
            for b in &all[i + 1..] {
                assert!(!a.intersects(b.shrink(0.01)), "{a:?} overlaps {b:?}");
            }
        }
        for m in &layout.maps {
            assert_eq!(m.map.width(), m.map.height(), "{m:?}");
        }
    }

    #[test]
    fn maps_are_square_apart_and_inside_for_every_count_and_size() {
        for size in [
            [200.0, 150.0],
            [758.0, 480.0],
            [1650.0, 860.0],
            [3000.0, 400.0],
        ] {
            let area = Rect::from_min_size(Pos2::new(250.0, 60.0), Vec2::from(size));
            for n in 0..=4 {
                for statements in [false, true] {
                    let layout = central_layout(area, &NAMES[..n], statements, 40.0);
                    check(&layout);
                    if statements {
                        let column = layout.statements.unwrap();
                        assert!(column.width() >= STATEMENTS_MIN_WIDTH.min(size[0] * 0.5));
                    }
                }
            }
        }
    }

    #[test]
    fn three_maps_take_one_row_unless_two_rows_make_them_clearly_larger() {
        // 1000 × 560: one row 328, two rows (one slot empty) 232.
        assert_eq!(best_grid(Vec2::new(1000.0, 560.0), 3, 40.0), (1, 3, 328.0));
        // 686 × 540: one row 223, two rows 226, under 5 % more: one row.
        assert_eq!(best_grid(Vec2::new(686.0, 540.0), 3, 40.0), (1, 3, 223.0));
        // 686 × 700: one row 223, two rows 306: two rows.
        assert_eq!(best_grid(Vec2::new(686.0, 700.0), 3, 40.0), (2, 2, 306.0));
    }

    #[test]
    fn four_maps_in_a_tall_panel_take_two_rows() {
        // 800 × 800: one row gives 194-point squares, two rows 356.
        let (rows, cols, side) = best_grid(Vec2::new(800.0, 800.0), 4, 40.0);
        assert_eq!((rows, cols), (2, 2));
        assert_eq!(side, 356.0);
    }

    #[test]
    fn a_panel_too_small_or_not_a_number_lays_out_empty_maps_inside_it() {
        for area in [
            Rect::from_min_size(Pos2::ZERO, Vec2::new(10.0, 10.0)),
            Rect::from_min_max(Pos2::new(5.0, 5.0), Pos2::new(1.0, 1.0)),
            Rect::from_min_size(Pos2::ZERO, Vec2::new(f32::NAN, 100.0)),
        ] {
            for statements in [false, true] {
                let layout = central_layout(area, &NAMES, statements, 40.0);
                assert!(layout.area.is_finite(), "{area:?}");
                for m in &layout.maps {
                    assert_eq!(m.map.size(), Vec2::ZERO, "{area:?}: {m:?}");
                    assert!(layout.area.contains_rect(m.map), "{area:?}: {m:?}");
                }
                assert_eq!(layout.statements.is_some(), statements);
            }
        }
    }
}
