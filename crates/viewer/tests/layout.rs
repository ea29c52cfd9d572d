//! The layout of the map panels, checked from what the viewer renders (the accessibility tree's
//! widget rects, as kittest reads them) at three window sizes and for every set of panels the
//! viewer offers: the maps are square, inside the window, clear of each other, of the side and
//! top and bottom panels and of the statements column, and nearly as large as the space allows;
//! the statements column's own lines are not cut; and hovering or clicking a cell (which opens its
//! provenance below the maps) or picking a statement moves no map.

use egui::{Rect, Vec2};
use egui_kittest::kittest::{NodeT as _, Queryable};
use egui_kittest::{Harness, Node};
use mdl_viewer::app::Panels;
use mdl_viewer::app::{CentralLayout, GAP, STATEMENTS_MIN_WIDTH};
use mdl_viewer::ViewerApp;

const SIZES: [[f32; 2]; 3] = [[1024.0, 700.0], [1440.0, 900.0], [1920.0, 1080.0]];

/// Rects compared after a round trip through the accessibility tree (physical pixels, f64).
const TOLERANCE: f32 = 0.5;

/// The viewer at `size` with the two-robot preset loaded, painted and scored.
fn loaded(size: [f32; 2]) -> Harness<'static, ViewerApp> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_max_steps(64)
        .build_ui_state(
            |ui, app: &mut ViewerApp| app.ui(ui),
            ViewerApp::default()
                .with_foreground_loads()
                .with_paint_budget(u64::MAX),
        );
    h.get_by_label("Run preset").click();
    for _ in 0..200 {
        h.run();
        if !h.state().is_loading() && h.state().is_settled() {
            h.run();
            assert!(h.state().error().is_none(), "{:?}", h.state().error());
            return h;
        }
    }
    panic!("the viewer did not settle");
}

/// The panels of bit pattern `mask` (environment, local, global, coverage, statements), with the
/// plots below them or not.
fn panels(mask: u32, plots: bool) -> Panels {
    Panels {
        environment: mask & 1 != 0,
        local: mask & 2 != 0,
        global: mask & 4 != 0,
        coverage: mask & 8 != 0,
        statements: mask & 16 != 0,
        plots,
    }
}

/// The names of the map views `p` shows, in order.
fn map_names(p: &Panels) -> Vec<&'static str> {
    [
        (p.environment, "Environment view"),
        (p.local, "Local map view"),
        (p.global, "Global map view"),
        (p.coverage, "Coverage map view"),
    ]
    .into_iter()
    .filter_map(|(on, name)| on.then_some(name))
    .collect()
}

/// The largest side `maps` squares can have in `area`, each under a header `header` tall, in any
/// grid of rows and columns with `GAP` between them: worked out here, apart from the viewer.
fn largest_square(area: Vec2, maps: usize, header: f32) -> f32 {
    (1..=maps)
        .map(|rows| {
            let cols = maps.div_ceil(rows) as f32;
            let rows = rows as f32;
            let w = (area.x - GAP * (cols - 1.0)) / cols;
            let h = (area.y - rows * header - GAP * (rows - 1.0)) / rows;
            w.min(h)
        })
        .fold(0.0, f32::max)
}

/// A node's name, or a label's text (which AccessKit holds as its value).
fn text_of(n: &egui_kittest::kittest::AccessKitNode<'_>) -> Option<String> {
    n.label().or_else(|| n.value())
}

fn near(a: Rect, b: Rect) -> bool {
    (a.min - b.min).length() <= TOLERANCE && (a.max - b.max).length() <= TOLERANCE
}

/// Whether `a` and `b` share more than a sliver of area.
fn overlap(a: Rect, b: Rect) -> bool {
    a.shrink(TOLERANCE).intersects(b.shrink(TOLERANCE))
}

/// Every check of one screen; the failures, each naming `what`.
fn check_screen(h: &Harness<'static, ViewerApp>, size: [f32; 2], p: &Panels) -> Vec<String> {
    let what = format!("{}×{} {p:?}", size[0], size[1]);
    let mut failures = Vec::new();
    let mut fail = |s: String| failures.push(format!("{what}: {s}"));
    let Some(layout) = h.state().layout().cloned() else {
        return vec![format!("{what}: no layout")];
    };
    let window = Rect::from_min_size(egui::Pos2::ZERO, Vec2::from(size));
    let names = map_names(p);
    let shown: Vec<&str> = layout.maps.iter().map(|m| m.name).collect();
    if shown != names {
        fail(format!("maps {shown:?}, want {names:?}"));
    }
    // The maps as rendered.
    let mut maps: Vec<(&str, Rect)> = Vec::new();
    for slot in &layout.maps {
        match h.query_by_label(slot.name) {
            Some(node) => {
                let r = node.rect();
                if !near(r, slot.map) {
                    fail(format!(
                        "{} drawn at {r:?}, laid out at {:?}",
                        slot.name, slot.map
                    ));
                }
                maps.push((slot.name, r));
            }
            None => fail(format!("{} is not on screen", slot.name)),
        }
    }
    // Square, inside the window, apart.
    for (i, &(name, r)) in maps.iter().enumerate() {
        if (r.width() - r.height()).abs() > TOLERANCE {
            fail(format!("{name} is {} × {}", r.width(), r.height()));
        }
        if !window.expand(TOLERANCE).contains_rect(r) {
            fail(format!("{name} at {r:?} is outside the window"));
        }
        for &(other, s) in &maps[i + 1..] {
            if overlap(r, s) {
                fail(format!("{name} {r:?} overlaps {other} {s:?}"));
            }
        }
    }
    // Inside the central panel, clear of every other (the source and time bars, the side panel,
    // the cell read-outs, the plots), as the frame drew them.
    let panes = h.state().panel_rects().to_vec();
    let want: Vec<&str> = ["sources", "time", "side", "cell"]
        .into_iter()
        .chain(p.plots.then_some("plots"))
        .chain(["central"])
        .collect();
    let got: Vec<&str> = panes.iter().map(|(name, _)| *name).collect();
    if got != want {
        fail(format!("panels {got:?}, want {want:?}"));
    }
    for &(pane, at) in &panes {
        if !window.expand(TOLERANCE).contains_rect(at) {
            fail(format!("the {pane} panel {at:?} is outside the window"));
        }
        for &(name, r) in &maps {
            if pane == "central" && !at.expand(TOLERANCE).contains_rect(r) {
                fail(format!(
                    "{name} {r:?} is not inside the central panel {at:?}"
                ));
            }
            if pane != "central" && overlap(r, at) {
                fail(format!("{name} {r:?} overlaps the {pane} panel {at:?}"));
            }
        }
    }
    // And clear of every widget drawn, but itself: the rendered tree's named widgets.
    for node in h.root().children_recursive() {
        let node = node.accesskit_node();
        let (Some(label), Some(b)) = (text_of(&node), node.bounding_box()) else {
            continue;
        };
        let r = Rect::from_min_max(
            egui::pos2(b.x0 as f32, b.y0 as f32),
            egui::pos2(b.x1 as f32, b.y1 as f32),
        );
        for &(name, m) in &maps {
            if label != name && overlap(r, m) {
                fail(format!("{name} {m:?} overlaps `{label}` at {r:?}"));
            }
        }
    }
    // The statements column: clear of the maps, inside the window, at least its least width.
    let column = layout.statements;
    match (p.statements, column) {
        (true, None) => fail("the statements column is not on screen".into()),
        (false, Some(_)) => fail("a statements column is shown though switched off".into()),
        (true, Some(column)) => {
            if !window.expand(TOLERANCE).contains_rect(column) {
                fail(format!(
                    "the statements column {column:?} is outside the window"
                ));
            }
            let least = STATEMENTS_MIN_WIDTH.min(layout.area.width() * 0.5);
            if column.width() + TOLERANCE < least {
                fail(format!("the statements column is {} wide", column.width()));
            }
            for &(name, r) in &maps {
                if overlap(r, column) {
                    fail(format!(
                        "{name} {r:?} overlaps the statements column {column:?}"
                    ));
                }
            }
            for cut in statements_cut(h, column) {
                fail(cut);
            }
        }
        (false, None) => {}
    }
    // As large as the space allows, or nearly: each map at least 80 % of the largest square any
    // grid of that many maps could have in the central area beside the statements column.
    if let Some(slot) = layout.maps.first() {
        let header = slot.header.height();
        let column = if p.statements {
            STATEMENTS_MIN_WIDTH.min(layout.area.width() * 0.5) + GAP
        } else {
            0.0
        };
        let room = Vec2::new(layout.area.width() - column, layout.area.height());
        let largest = largest_square(room, maps.len(), header);
        for &(name, r) in &maps {
            if r.width() < 0.8 * largest {
                fail(format!(
                    "{name} is {} wide, under 80 % of the {largest} that fit",
                    r.width()
                ));
            }
        }
    }
    failures
}

/// The statements column's lines above its list that do not fit its width: its title, robot
/// chooser, filter label and field and the summary line must all lie inside it.
fn statements_cut(h: &Harness<'static, ViewerApp>, column: Rect) -> Vec<String> {
    let inside = |n: &Node<'_>| column.expand(TOLERANCE).contains(n.rect().center());
    let mut cut = Vec::new();
    let mut looked = 0;
    // By predicate, not by label: a label query leaves out the labels that name other widgets.
    let header_nodes = h
        .query_all_by(|n| {
            text_of(n).is_some_and(|l| {
                l == "Statements" || l == "Filter" || l.contains("up to this time")
            })
        })
        .filter(inside);
    for n in header_nodes {
        looked += 1;
        let r = n.rect();
        if !column.expand(TOLERANCE).contains_rect(r) {
            cut.push(format!(
                "`{}` at {r:?} is cut by the statements column {column:?}",
                text_of(&n.accesskit_node()).unwrap_or_default()
            ));
        }
    }
    // Title, chooser, filter label, filter field, summary.
    if looked < 5 {
        cut.push(format!(
            "only {looked} of the statements column's 5 header widgets found"
        ));
    }
    cut
}

/// Sets the panels and lets the viewer draw them.
fn show(h: &mut Harness<'static, ViewerApp>, p: Panels) {
    h.state_mut().panels = p;
    // The first frame lays out, the next draws what that laid out (a combo box's width, the
    // plots' first series).
    h.run();
    h.run();
}

#[test]
fn every_set_of_panels_at_every_size_gives_square_maps_that_fit_and_do_not_overlap() {
    let mut failures = Vec::new();
    let mut screens = 0;
    for size in SIZES {
        let mut h = loaded(size);
        for mask in 1..32 {
            for plots in [false, true] {
                let p = panels(mask, plots);
                show(&mut h, p);
                failures.extend(check_screen(&h, size, &p));
                screens += 1;
            }
        }
    }
    assert_eq!(screens, 3 * 31 * 2);
    assert!(
        failures.is_empty(),
        "{} failure(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_maps_fill_most_of_a_large_window() {
    // Not only nearly the largest squares the viewer's own split allows: at 1920 × 1080 with the
    // default panels (three maps and the statements) the maps take most of the central width.
    let mut h = loaded([1920.0, 1080.0]);
    show(&mut h, ViewerApp::default().panels);
    let layout: CentralLayout = h.state().layout().cloned().unwrap();
    assert_eq!(layout.maps.len(), 3);
    let used: f32 = layout.maps.iter().map(|m| m.map.width()).sum();
    assert!(
        used >= 0.7 * layout.area.width(),
        "the maps take {used} of {} points",
        layout.area.width()
    );
}

/// Every map view's rect and the statements column's, as rendered.
/// Drags the environment map from its centre by `by`.
fn drag_environment(h: &mut Harness<'static, ViewerApp>, by: Vec2) {
    let env = h.get_by_label("Environment view").rect();
    h.drag_at(env.center());
    h.run();
    h.hover_at(env.center() + by);
    h.run();
    h.drop_at(env.center() + by);
    h.run();
}

/// A primary-button press and release at `at`.
fn click(h: &mut Harness<'static, ViewerApp>, at: egui::Pos2) {
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }
}

fn rendered(h: &Harness<'static, ViewerApp>) -> Vec<(String, Rect)> {
    let mut rects: Vec<(String, Rect)> = [
        "Environment view",
        "Local map view",
        "Global map view",
        "Coverage map view",
    ]
    .into_iter()
    .filter_map(|name| Some((name.to_string(), h.query_by_label(name)?.rect())))
    .collect();
    // The column's own node has no rect; its widgets have.
    let column = h.state().layout().and_then(|l| l.statements);
    rects.extend(column.map(|c| ("statements column".to_string(), c)));
    for label in ["Statements", "Filter"] {
        let in_column = h
            .query_all_by(|n| text_of(n).is_some_and(|l| l == label))
            .map(|n| n.rect())
            .filter(|r| column.is_some_and(|c| c.contains(r.center())));
        rects.extend(in_column.map(|r| (format!("`{label}` in the column"), r)));
    }
    rects
}

#[test]
fn hovering_or_clicking_a_cell_or_picking_a_statement_moves_no_map() {
    for size in SIZES {
        let mut h = loaded(size);
        // Every panel: four maps in two rows fill the height, so a taller cell panel below
        // would shrink them.
        show(&mut h, panels(31, false));
        let before = rendered(&h);
        let layout = h.state().layout().cloned().unwrap();
        // Four maps, the column, and its title, chooser, filter label and field.
        assert!(before.len() >= 9, "{size:?}: {before:?}");

        // Hover a cell, then click cells of the local and the coverage map: the provenance of
        // each opens below the maps.
        let mut provenance_lines = 0;
        for name in ["Local map view", "Coverage map view"] {
            let map = h.get_by_label(name).rect();
            for (fx, fy) in [(0.5, 0.5), (0.3, 0.7), (0.62, 0.41)] {
                let at = map.min + Vec2::new(map.width() * fx, map.height() * fy);
                h.hover_at(at);
                h.run();
                assert!(
                    h.query_by_label_contains("cell (").is_some(),
                    "{size:?}: hovering {name} reads out no cell"
                );
                click(&mut h, at);
                h.run();
                let opened = h.query_by_label_contains("was painted by").is_some();
                assert!(opened, "{size:?}: clicking {name} opened no provenance");
                provenance_lines =
                    provenance_lines.max(h.query_all_by_label_contains("; CorFac ").count());
                assert_eq!(
                    rendered(&h),
                    before,
                    "{size:?}: a click on {name} moved a panel"
                );
                assert_eq!(
                    h.state().layout(),
                    Some(&layout),
                    "{size:?}: a click on {name} changed the layout"
                );
            }
        }
        // Some clicked cell was painted by several statements: the list below is long enough to
        // have grown a panel sized to its contents.
        assert!(
            provenance_lines >= 3,
            "{size:?}: {provenance_lines} provenance lines"
        );

        // Pick the first statement in the list: its footprint shows on the local map.
        let column = h.state().layout().and_then(|l| l.statements).unwrap();
        let first = h
            .query_all_by_label_contains("#0 t=")
            // Near its left end: a long row runs on past the column, scrolled into view sideways.
            .map(|n| n.rect().left_center() + Vec2::new(10.0, 0.0))
            .find(|p| column.contains(*p));
        let first = first.unwrap_or_else(|| panic!("{size:?}: no statement #0 listed"));
        h.hover_at(first);
        click(&mut h, first);
        h.run();
        assert_eq!(
            rendered(&h),
            before,
            "{size:?}: picking a statement moved a panel"
        );
        h.remove_cursor();
        h.run();
    }
}

#[test]
fn linked_pan_and_zoom_moves_every_map_together() {
    let mut h = loaded([1440.0, 900.0]);
    show(&mut h, panels(1 | 2 | 8 | 16, false));
    h.get_by_label("Link pan and zoom").click();
    h.run();
    assert!(h.state().linked_views());
    // Drag on the environment: the other maps' pictures move with it. What moves is read from
    // the cell under a fixed point of each map.
    let cell_at = |h: &mut Harness<'static, ViewerApp>, name: &str| -> String {
        let map = h.get_by_label(name).rect();
        h.hover_at(map.center());
        h.run();
        h.query_by_label_contains("cell (")
            .and_then(|n| text_of(&n.accesskit_node()))
            .map(|l| l.split(':').next().unwrap_or_default().to_string())
            .unwrap_or_default()
    };
    let before: Vec<String> = ["Local map view", "Coverage map view"]
        .iter()
        .map(|n| cell_at(&mut h, n))
        .collect();
    drag_environment(&mut h, Vec2::new(60.0, 40.0));
    let after: Vec<String> = ["Local map view", "Coverage map view"]
        .iter()
        .map(|n| cell_at(&mut h, n))
        .collect();
    for (b, a) in before.iter().zip(&after) {
        assert!(!b.is_empty() && !a.is_empty(), "no cell read out");
        assert_ne!(b, a, "a drag on the environment left this map where it was");
    }
    // Unlinked, each map has its own view again, and a drag on the environment leaves the
    // others alone.
    h.get_by_label("Link pan and zoom").click();
    h.run();
    assert!(!h.state().linked_views());
    let unlinked_before: Vec<String> = ["Local map view", "Coverage map view"]
        .iter()
        .map(|n| cell_at(&mut h, n))
        .collect();
    drag_environment(&mut h, Vec2::new(-60.0, -40.0));
    let unlinked: Vec<String> = ["Local map view", "Coverage map view"]
        .iter()
        .map(|n| cell_at(&mut h, n))
        .collect();
    assert_eq!(unlinked, unlinked_before);
}
