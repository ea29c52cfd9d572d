//! Every colour the viewer draws with, and the legend built from them: map cells in the CLI's
//! colours ([`mdl_core::palette`]), the overlays drawn over the maps, the UI's own marks, and the
//! robots' colours.
//!
//! They live in one place so that a map and its legend cannot disagree (both take a class's colour
//! from [`Swatch::colour`]) and so that one test can check every one of them is a valid
//! premultiplied egui colour: egui's `Color32` is premultiplied, and a channel above alpha (as
//! `from_rgba_premultiplied(120, 80, 10, 70)` once was for terrain) blends as a different colour
//! over each background, so the same class looked pale yellow on the map and brown in the legend.
//! Translucent colours are built with `Color32::from_rgba_unmultiplied_const` (`from_rgba_unmultiplied` in const
//! form), which cannot make one.

use egui::Color32;
use mdl_core::palette::{self, Rgb};

/// A colour of [`mdl_core::palette`] (opaque, so always valid) for the screen.
pub const fn from_palette([r, g, b]: Rgb) -> Color32 {
    Color32::from_rgb(r, g, b)
}

/// A cell the map does not know.
pub const UNKNOWN: Color32 = from_palette(palette::UNKNOWN);
/// A known free cell (and free truth).
pub const FREE: Color32 = from_palette(palette::FREE);
/// A known occupied cell (and occupied truth).
pub const OCCUPIED_COLOUR: Color32 = from_palette(palette::OCCUPIED_COLOUR);
/// Coverage map: the map agrees with the truth.
pub const AGREE: Color32 = from_palette(palette::AGREE);
/// Coverage map: the map disagrees with the truth.
pub const DISAGREE: Color32 = from_palette(palette::DISAGREE);
/// Coverage map: the map does not know the cell.
pub const COVERAGE_UNKNOWN: Color32 = from_palette(palette::COVERAGE_UNKNOWN);
/// Cells the selected statement painted, over the local map (translucent: the map shows through).
pub const HIGHLIGHT: Color32 = Color32::from_rgba_unmultiplied_const(255, 51, 255, 200);
/// Terrain patches over the environment (translucent: the truth shows through).
pub const TERRAIN: Color32 = Color32::from_rgba_unmultiplied_const(140, 90, 20, 120);
/// A terrain patch's traction label.
pub const TERRAIN_TEXT: Color32 = Color32::from_rgb(90, 50, 0);
/// A waypoint's diamond.
pub const WAYPOINT: Color32 = Color32::from_rgb(255, 170, 0);
/// A waypoint's name beside its diamond.
pub const WAYPOINT_TEXT: Color32 = Color32::from_rgb(160, 90, 0);
/// Outlines drawn on the map (waypoint diamonds) and a robot's heading stroke.
pub const MAP_INK: Color32 = Color32::BLACK;
/// Behind a map picture, where the zoomed or panned picture does not reach.
pub const MAP_BACKGROUND: Color32 = Color32::from_gray(40);
/// The cell under the pointer, and the clicked cell on the local map.
pub const POINTER_MARK: Color32 = Color32::YELLOW;
/// The status line's error text.
pub const ERROR_TEXT: Color32 = Color32::from_rgb(200, 30, 30);

/// Robot colours for paths, markers and their coverage lines, by robot index (repeating).
pub const ROBOTS: [Color32; 8] = [
    Color32::from_rgb(220, 50, 47),
    Color32::from_rgb(38, 139, 210),
    Color32::from_rgb(133, 153, 0),
    Color32::from_rgb(211, 54, 130),
    Color32::from_rgb(203, 75, 22),
    Color32::from_rgb(42, 161, 152),
    Color32::from_rgb(108, 113, 196),
    Color32::from_rgb(181, 137, 0),
];

/// Robot `i`'s colour.
pub fn robot(i: usize) -> Color32 {
    ROBOTS[i % ROBOTS.len()]
}

/// Every colour the viewer draws with, by name: what the validity test walks.
pub fn all() -> Vec<(&'static str, Color32)> {
    let mut all = vec![
        ("UNKNOWN", UNKNOWN),
        ("FREE", FREE),
        ("OCCUPIED_COLOUR", OCCUPIED_COLOUR),
        ("AGREE", AGREE),
        ("DISAGREE", DISAGREE),
        ("COVERAGE_UNKNOWN", COVERAGE_UNKNOWN),
        ("HIGHLIGHT", HIGHLIGHT),
        ("TERRAIN", TERRAIN),
        ("TERRAIN_TEXT", TERRAIN_TEXT),
        ("WAYPOINT", WAYPOINT),
        ("WAYPOINT_TEXT", WAYPOINT_TEXT),
        ("MAP_INK", MAP_INK),
        ("MAP_BACKGROUND", MAP_BACKGROUND),
        ("POINTER_MARK", POINTER_MARK),
        ("ERROR_TEXT", ERROR_TEXT),
    ];
    all.extend(ROBOTS.iter().map(|&c| ("ROBOTS", c)));
    all
}

/// Whether `c` is a valid premultiplied colour: no colour channel above alpha. egui's blending
/// assumes it; an invalid one shows as a different colour over each background.
pub fn is_valid_premultiplied(c: Color32) -> bool {
    let [r, g, b, a] = c.to_array();
    r <= a && g <= a && b <= a
}

/// A class of what a map shows, as the legend names it. The maps and the legend both take its
/// colour from [`Swatch::colour`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swatch {
    /// A known free cell of a local or global map.
    Free,
    /// A known occupied cell of a local or global map.
    Occupied,
    /// A cell a local or global map does not know.
    Unknown,
    /// A cell the inspector's selected statement painted, over the local map.
    Highlight,
    /// A coverage-map cell that agrees with the truth.
    Agree,
    /// A coverage-map cell that disagrees with the truth.
    Disagree,
    /// A cell the coverage map's local map does not know.
    CoverageUnknown,
    /// An occupied cell of the truth (the environment panel).
    Obstacle,
    /// A terrain patch over the environment.
    Terrain,
    /// A waypoint's diamond on the environment.
    Waypoint,
}

impl Swatch {
    /// The colour the maps draw this class with.
    pub const fn colour(self) -> Color32 {
        match self {
            Swatch::Free => FREE,
            Swatch::Occupied | Swatch::Obstacle => OCCUPIED_COLOUR,
            Swatch::Unknown => UNKNOWN,
            Swatch::Highlight => HIGHLIGHT,
            Swatch::Agree => AGREE,
            Swatch::Disagree => DISAGREE,
            Swatch::CoverageUnknown => COVERAGE_UNKNOWN,
            Swatch::Terrain => TERRAIN,
            Swatch::Waypoint => WAYPOINT,
        }
    }

    /// What a translucent class is drawn over on the map, which its legend square shows under it
    /// too so that it looks as on the map: terrain over free truth, the highlight over free cells.
    /// `None` for an opaque class.
    pub const fn drawn_over(self) -> Option<Color32> {
        match self {
            Swatch::Highlight | Swatch::Terrain => Some(FREE),
            _ => None,
        }
    }
}

/// The legend, as the side panel shows it: sections, each a heading and its classes with their
/// names.
pub const LEGEND: &[(&str, &[(Swatch, &str)])] = &[
    (
        "Local, global maps",
        &[
            (Swatch::Free, "free"),
            (Swatch::Occupied, "occupied (fused: grey levels)"),
            (Swatch::Unknown, "unknown"),
            (Swatch::Highlight, "painted by the selected statement"),
        ],
    ),
    (
        "Coverage (Fig. 46)",
        &[
            (Swatch::Agree, "agrees with the truth"),
            (Swatch::Disagree, "disagrees with the truth"),
            (Swatch::CoverageUnknown, "unknown"),
        ],
    ),
    (
        "Environment",
        &[
            (Swatch::Obstacle, "obstacle (truth)"),
            (Swatch::Terrain, "terrain patch"),
            (Swatch::Waypoint, "waypoint"),
        ],
    ),
];

/// The outline of a legend square in the theme `visuals`: the theme's strongest text colour, which
/// stands out from the panel's background whatever the square's own colour (a black square on the
/// dark theme's near-black panel would vanish without it).
pub fn swatch_outline(visuals: &egui::Visuals) -> Color32 {
    visuals.strong_text_color()
}

/// Relative luminance of an opaque sRGB colour (WCAG 2), 0 black to 1 white.
pub fn luminance(c: Color32) -> f32 {
    let lin = |v: u8| {
        let v = f32::from(v) / 255.0;
        if v <= 0.040_45 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c.r()) + 0.7152 * lin(c.g()) + 0.0722 * lin(c.b())
}

/// The WCAG 2 contrast ratio of two opaque colours: 1 (the same) to 21 (black on white).
pub fn contrast(a: Color32, b: Color32) -> f32 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mdl_core::{GridSpec, MapView, TruthGrid};

    #[test]
    fn every_colour_the_viewer_draws_with_is_a_valid_premultiplied_colour() {
        let invalid: Vec<String> = all()
            .into_iter()
            .filter(|&(_, c)| !is_valid_premultiplied(c))
            .map(|(name, c)| format!("{name} {:?}", c.to_array()))
            .collect();
        assert!(invalid.is_empty(), "invalid premultiplied: {invalid:?}");
        // And the check can fail: the terrain colour this replaced.
        assert!(!is_valid_premultiplied(Color32::from_rgba_premultiplied(
            120, 80, 10, 70
        )));
    }

    #[test]
    fn no_colour_is_made_outside_this_module() {
        // Every colour comes from here, so the validity test above sees all of them; one made
        // elsewhere would escape it. White (an image's neutral tint) and transparent (nothing
        // drawn) are no colours of their own.
        let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut paths = vec![src];
        let mut offenders = Vec::new();
        while let Some(path) = paths.pop() {
            if path.is_dir() {
                let entries = std::fs::read_dir(&path).unwrap();
                paths.extend(entries.map(|e| e.unwrap().path()));
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") || path.ends_with("colours.rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (n, line) in text.lines().enumerate() {
                let made = line.match_indices("Color32::").any(|(at, m)| {
                    let rest = &line[at + m.len()..];
                    !rest.starts_with("WHITE") && !rest.starts_with("TRANSPARENT")
                });
                if made {
                    offenders.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
                }
            }
        }
        assert!(
            offenders.is_empty(),
            "colours made outside colours.rs: {offenders:#?}"
        );
    }

    /// A 1 × 1 grid.
    fn one_cell() -> GridSpec {
        GridSpec::new(1, 1, 1.0, 0.0, 0.0).unwrap()
    }

    /// The one pixel of a picture.
    fn pixel(image: egui::ColorImage) -> Color32 {
        assert_eq!(image.size, [1, 1]);
        image.pixels[0]
    }

    /// A 1 × 1 truth, occupied or free.
    fn truth(occupied: bool) -> TruthGrid {
        TruthGrid {
            spec: one_cell(),
            occupied: vec![if occupied {
                mdl_core::grid::OCCUPIED
            } else {
                0
            }],
        }
    }

    /// What the map panels draw for `swatch`: the pixel of a picture of a cell of that class, or
    /// for the overlays the colour their drawing code takes.
    fn drawn_on_the_map(swatch: Swatch) -> Color32 {
        use crate::pictures::{coverage_image, footprint_image, map_image, truth_image};
        let spec = one_cell();
        // A 1 × 1 map whose cell is known or not, and if known occupied or free (an unknown cell
        // holds 0).
        let occupancy = [[0u8], [mdl_core::grid::OCCUPIED]];
        let known = [[0u8], [1u8]];
        let map = |is_known: bool, occupied: bool| MapView {
            spec: &spec,
            occupancy: &occupancy[usize::from(occupied && is_known)],
            known: &known[usize::from(is_known)],
        };
        match swatch {
            Swatch::Free => pixel(map_image(map(true, false))),
            Swatch::Occupied => pixel(map_image(map(true, true))),
            Swatch::Unknown => pixel(map_image(map(false, false))),
            Swatch::Highlight => pixel(footprint_image(map(true, true))),
            Swatch::Agree => pixel(coverage_image(map(true, true), &truth(true))),
            Swatch::Disagree => pixel(coverage_image(map(true, false), &truth(true))),
            Swatch::CoverageUnknown => pixel(coverage_image(map(false, false), &truth(true))),
            Swatch::Obstacle => pixel(truth_image(&truth(true))),
            Swatch::Terrain => crate::app::terrain_fill(),
            Swatch::Waypoint => crate::app::waypoint_fill(),
        }
    }

    #[test]
    fn the_legend_shows_each_class_in_the_colour_the_map_draws_it_with() {
        let mut seen = Vec::new();
        for (section, entries) in LEGEND {
            for &(swatch, text) in *entries {
                assert_eq!(
                    swatch.colour(),
                    drawn_on_the_map(swatch),
                    "{section}: `{text}` ({swatch:?})"
                );
                seen.push(swatch);
            }
        }
        // Two classes that must look different on the map look different in the legend.
        assert_ne!(Swatch::Free.colour(), Swatch::Unknown.colour());
        assert_ne!(Swatch::Agree.colour(), Swatch::Disagree.colour());
        for s in [
            Swatch::Terrain,
            Swatch::Waypoint,
            Swatch::Highlight,
            Swatch::Disagree,
        ] {
            assert!(seen.contains(&s), "{s:?} is not in the legend");
        }
    }

    #[test]
    fn every_legend_square_stands_out_from_the_panel_in_both_themes() {
        for (theme, visuals) in [
            ("dark", egui::Visuals::dark()),
            ("light", egui::Visuals::light()),
        ] {
            let outline = swatch_outline(&visuals);
            let background = visuals.panel_fill;
            // WCAG's 3:1 for graphical objects: the outline alone shows where every square is.
            let c = contrast(outline, background);
            assert!(
                c >= 3.0,
                "{theme}: outline contrast {c:.2} against the panel"
            );
        }
        // The test can fail: the fixed grey outline this replaced is too faint on the light theme.
        let light = egui::Visuals::light();
        assert!(contrast(egui::Color32::GRAY, light.panel_fill) < 3.0);
    }

    /// `top` (premultiplied) composited over the opaque `under`, as the GPU blends it.
    fn blend(top: Color32, under: Color32) -> Color32 {
        let a = f32::from(top.a()) / 255.0;
        let ch = |t: u8, u: u8| (f32::from(t) + f32::from(u) * (1.0 - a)).round().min(255.0) as u8;
        Color32::from_rgb(
            ch(top.r(), under.r()),
            ch(top.g(), under.g()),
            ch(top.b(), under.b()),
        )
    }

    #[test]
    fn the_terrain_looks_brown_over_free_ground() {
        // Not the pale yellow the invalid colour blended to: red above green above blue, clearly
        // darker than the free white under it.
        let shown = blend(TERRAIN, FREE);
        assert!(shown.r() > shown.g() && shown.g() > shown.b(), "{shown:?}");
        assert!(contrast(shown, FREE) >= 1.3, "{shown:?}");
    }
}
