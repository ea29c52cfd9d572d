//! SVG plots of a sweep in the style of the dissertation's figures: Figures 37–39 (experiment
//! one, % improvement by shape), 40–42 (absolute gain by shape), 43–45 (Eq. 43's normalised gain by
//! shape), 52–53 (experiment two, absolute gain by error set and by TDT), 54 (its normalised gain)
//! and 55 (Eq. 44's NGOTLF). Our means are solid lines with 95 % CI error bars, the dissertation's
//! values (where its tables give them) dashed lines. Beside Fig. 53, a figure compares the TDTs on
//! the statements' position error, which the dissertation did not measure; beside Fig. 38, the
//! ellipse, this project's extra shape; experiment two's figures are drawn for 3 robots as well.
//!
//! Only plotters' SVG backend is used: text is written as SVG `<text>`, so no font files are read.
//! Plotters' SVG backend has no dash style, so the dissertation's series are drawn in colours of
//! their own and given `stroke-dasharray` afterwards; every series (and its legend sample) is one
//! `<polyline>`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;

use mdl_agents::sweep::{RunRow, MOVEMENT_LEVELS};

use crate::tables::{nearer_than, paper_value, CellKey, Gain, TEAMS};

/// Colours of our series; the dissertation's series use the same colour with the blue channel one
/// lower, so they can be found in the SVG text and dashed.
const OURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

fn paper_colour(c: RGBColor) -> RGBColor {
    RGBColor(c.0, c.1, c.2 - 1)
}

/// One line of a figure: our mean ± CI per movement error, and the dissertation's values.
struct Series {
    label: String,
    ours: Vec<(f64, f64, f64)>,
    paper: Vec<(f64, f64)>,
}

struct Figure {
    file: String,
    title: String,
    y_desc: &'static str,
    /// Decimals of the y axis labels.
    y_decimals: usize,
    series: Vec<Series>,
}

fn pos_rot_name(pos_rot: f64) -> &'static str {
    if pos_rot == 0.0 {
        "0/0"
    } else {
        "2/2"
    }
}

fn figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    let mut figs = experiment_one_figures(rows, seeds);
    figs.extend(experiment_two_figures(rows, seeds));
    figs.extend(engine_figures(rows, seeds));
    figs
}

/// The correction engines side by side on the statements' position error, full error set:
/// experiment one on the potato and experiment two with 2 robots (the true-poses reference is 0
/// here by construction, so it is left out).
fn engine_figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    let series = |key: &dyn Fn(&'static str) -> CellKey<'static>| -> Vec<Series> {
        mdl_agents::sweep::ENGINES
            .into_iter()
            .map(|tdt| {
                let k = key(tdt);
                let ours = MOVEMENT_LEVELS
                    .into_iter()
                    .filter_map(|m| {
                        let v: Vec<f64> = k
                            .rows(rows, m)
                            .iter()
                            .filter_map(|r| r.score.pos_err_corrected)
                            .collect();
                        (!v.is_empty()).then(|| {
                            let (mean, ci) = mdl_agents::stats::mean_ci(&v);
                            (m, mean, ci)
                        })
                    })
                    .collect();
                Series {
                    label: tdt.into(),
                    ours,
                    paper: Vec::new(),
                }
            })
            .collect()
    };
    vec![
        Figure {
            file: "engines-exp1-potato.svg".into(),
            title: format!(
                "Correction engines: experiment one, potato, full error set ({seeds} seeds, 95 % CI)"
            ),
            y_desc: "mean corrected position error (world units)",
            y_decimals: 2,
            series: series(&|tdt| CellKey::one("potato", 2.0, tdt)),
        },
        Figure {
            file: "engines-exp2.svg".into(),
            title: format!(
                "Correction engines: experiment two, 2 robots, full error set ({seeds} seeds, 95 % CI)"
            ),
            y_desc: "mean corrected position error (world units)",
            y_decimals: 2,
            series: series(&|tdt| CellKey::two(2, 2.0, tdt)),
        },
    ]
}

/// One series: our mean `gain` ± 95 % CI per movement error of the cell `key`, beside the
/// dissertation's values from `table`, if it has one for the cell.
fn gain_series(
    rows: &[RunRow],
    key: CellKey<'_>,
    gain: Gain,
    table: Option<u8>,
    label: String,
) -> Series {
    let mut ours = Vec::new();
    let mut paper = Vec::new();
    for m in MOVEMENT_LEVELS {
        if !key.rows(rows, m).is_empty() {
            let (mean, ci) = key.mean_ci(rows, m, gain);
            ours.push((m, mean, ci));
        }
        if let Some(p) = table.and_then(|t| paper_value(t, key.shape, key.pos_rot, m, key.tdt)) {
            paper.push((m, p));
        }
    }
    Series { label, ours, paper }
}

/// What one kind of experiment-one figure shows.
struct Kind {
    gain: Gain,
    y_desc: &'static str,
    y_decimals: usize,
}

/// Figures 37–45: experiment one by shape — % improvement (with the dissertation's Tables 9–11),
/// absolute gain and Eq. 43's normalised gain — both error settings, linear TDT.
fn experiment_one_figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    let percent = Kind {
        gain: Gain::Percent,
        y_desc: "mean % improvement of coverage",
        y_decimals: 0,
    };
    let absolute = Kind {
        gain: Gain::Absolute,
        y_desc: "mean absolute coverage gain (cells)",
        y_decimals: 0,
    };
    let normalised = Kind {
        gain: Gain::Normalised,
        y_desc: "mean normalised gain (Eq. 43)",
        y_decimals: 4,
    };
    // (file, figure, shape, the table with the dissertation's values, what it shows)
    let list: [(&str, &str, &str, Option<u8>, &Kind); 10] = [
        ("fig37-rectangle", "Fig. 37", "rectangle", Some(9), &percent),
        ("fig38-potato", "Fig. 38", "potato", Some(10), &percent),
        ("fig39-triangle", "Fig. 39", "triangle", Some(11), &percent),
        (
            "beside-fig38-ellipse",
            "Beside Fig. 38",
            "ellipse",
            None,
            &percent,
        ),
        (
            "fig40-potato-absolute",
            "Fig. 40",
            "potato",
            None,
            &absolute,
        ),
        (
            "fig41-triangle-absolute",
            "Fig. 41",
            "triangle",
            None,
            &absolute,
        ),
        (
            "fig42-rectangle-absolute",
            "Fig. 42",
            "rectangle",
            None,
            &absolute,
        ),
        (
            "fig43-rectangle-normalised",
            "Fig. 43",
            "rectangle",
            None,
            &normalised,
        ),
        (
            "fig44-potato-normalised",
            "Fig. 44",
            "potato",
            None,
            &normalised,
        ),
        (
            "fig45-triangle-normalised",
            "Fig. 45",
            "triangle",
            None,
            &normalised,
        ),
    ];
    list.into_iter()
        .map(|(file, fig, shape, table, kind)| Figure {
            file: format!("{file}.svg"),
            title: format!("{fig}: experiment one, {shape}, linear TDT ({seeds} seeds, 95 % CI)"),
            y_desc: kind.y_desc,
            y_decimals: kind.y_decimals,
            series: [0.0, 2.0]
                .into_iter()
                .map(|pos_rot| {
                    let label = format!("pos/rot {}", pos_rot_name(pos_rot));
                    let key = CellKey::one(shape, pos_rot, "linear");
                    gain_series(rows, key, kind.gain, table, label)
                })
                .collect(),
        })
        .collect()
}

/// The dissertation's tables of experiment two are of 2 robots.
fn team_table(robots: usize, table: u8) -> Option<u8> {
    (robots == 2).then_some(table)
}

/// Figures 52–55 of experiment two: absolute gain by error set (2 and 3 robots), normalised gain
/// (Eq. 43) and NGOTLF (Eq. 44) likewise, and per team size the absolute gain by TDT and the
/// position-error comparison beside it.
fn experiment_two_figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    let by_error_set = |gain: Gain| -> Vec<Series> {
        TEAMS
            .into_iter()
            .flat_map(|robots| {
                [(0.0, "traction"), (2.0, "full set")].map(|(pr, name)| {
                    let key = CellKey::two(robots, pr, "linear");
                    let table = if gain == Gain::Absolute {
                        team_table(robots, 12)
                    } else {
                        None
                    };
                    gain_series(rows, key, gain, table, format!("{robots} robots, {name}"))
                })
            })
            .collect()
    };
    let mut figs = vec![
        Figure {
            file: "fig52-exp2-error-sets.svg".into(),
            title: format!("Fig. 52: experiment two, linear TDT ({seeds} seeds, 95 % CI)"),
            y_desc: "mean absolute coverage gain per local map",
            y_decimals: 0,
            series: by_error_set(Gain::Absolute),
        },
        Figure {
            file: "fig54-exp2-normalised.svg".into(),
            title: format!(
                "Fig. 54: experiment two, normalised gain (Eq. 43), linear TDT ({seeds} seeds)"
            ),
            y_desc: "mean normalised gain (Eq. 43)",
            y_decimals: 4,
            series: by_error_set(Gain::Normalised),
        },
        Figure {
            file: "fig55-exp2-ngotlf.svg".into(),
            title: format!("Fig. 55: experiment two, NGOTLF (Eq. 44), linear TDT ({seeds} seeds)"),
            y_desc: "normalised gain over traction loss factor",
            y_decimals: 3,
            series: by_error_set(Gain::PerTractionLoss),
        },
    ];
    for robots in TEAMS {
        let suffix = if robots == 2 { "" } else { "-3robots" };
        figs.push(Figure {
            file: format!("fig53-exp2-tdts{suffix}.svg"),
            title: format!(
                "Fig. 53: experiment two, {robots} robots, full error set, by TDT ({seeds} seeds)"
            ),
            y_desc: "mean absolute coverage gain per local map",
            y_decimals: 0,
            series: ["linear", "stepped", "scaled-stepped"]
                .into_iter()
                .map(|tdt| {
                    let table = team_table(robots, if tdt == "linear" { 12 } else { 13 });
                    let key = CellKey::two(robots, 2.0, tdt);
                    gain_series(rows, key, Gain::Absolute, table, tdt.into())
                })
                .collect(),
        });
        figs.push(Figure {
            file: format!("fig53-exp2-tdts-position{suffix}.svg"),
            title: format!(
                "Beside Fig. 53: {robots} robots, position error, nearer than linear, paired by seed ({seeds} seeds, 95 % CI)"
            ),
            y_desc: "statements nearer the true path than linear (world units)",
            y_decimals: 3,
            series: ["linear", "stepped", "scaled-stepped"]
                .into_iter()
                .map(|tdt| Series {
                    label: tdt.into(),
                    ours: nearer_than(rows, robots, "linear", tdt),
                    paper: Vec::new(),
                })
                .collect(),
        });
    }
    figs
}

/// The y range covering every mean ± CI and every paper value, with a margin.
fn y_range(fig: &Figure) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &fig.series {
        for &(_, m, ci) in &s.ours {
            let ci = if ci.is_finite() { ci } else { 0.0 };
            lo = lo.min(m - ci);
            hi = hi.max(m + ci);
        }
        for &(_, p) in &s.paper {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-6);
    // Headroom for the legend at the upper left (two entries a series), so it covers no data.
    let legend = 0.05 * (2 * fig.series.len()) as f64;
    (lo - 0.08 * span, hi + (0.08 + legend) * span)
}

fn render(fig: &Figure) -> Result<String> {
    let mut svg = String::new();
    let err = |e: &dyn std::fmt::Display| anyhow!("plotting {}: {e}", fig.file);
    {
        let root = SVGBackend::with_string(&mut svg, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (y0, y1) = y_range(fig);
        let mut chart = ChartBuilder::on(&root)
            .caption(&fig.title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0.14f64..0.26f64, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("movement error")
            .y_desc(fig.y_desc)
            .x_labels(6)
            .x_label_formatter(&|x| format!("{x:.3}"))
            .y_label_formatter(&|y| format!("{y:.*}", fig.y_decimals))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(&e))?;
        for (s, &colour) in fig.series.iter().zip(OURS.iter()) {
            let style = colour.stroke_width(2);
            chart
                .draw_series(LineSeries::new(
                    s.ours.iter().map(|&(x, m, _)| (x, m)),
                    style,
                ))
                .map_err(|e| err(&e))?
                .label(format!("{}: ours", s.label))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
            chart
                .draw_series(s.ours.iter().filter(|&&(_, _, ci)| ci.is_finite()).map(
                    |&(x, m, ci)| {
                        ErrorBar::new_vertical(x, m - ci, m, m + ci, colour.stroke_width(1), 8)
                    },
                ))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(
                    s.ours
                        .iter()
                        .map(|&(x, m, _)| Circle::new((x, m), 3, colour.filled())),
                )
                .map_err(|e| err(&e))?;
            if !s.paper.is_empty() {
                let paper = paper_colour(colour).stroke_width(2);
                chart
                    .draw_series(LineSeries::new(s.paper.iter().copied(), paper))
                    .map_err(|e| err(&e))?
                    .label(format!("{}: dissertation", s.label))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], paper));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    for c in OURS {
        let p = paper_colour(c);
        let needle = format!("stroke=\"#{:02X}{:02X}{:02X}\"", p.0, p.1, p.2);
        svg = svg.replace(&needle, &format!("{needle} stroke-dasharray=\"8 5\""));
    }
    Ok(svg)
}

/// Writes the figures into `dir` and returns their paths.
pub fn write_plots(dir: &Path, rows: &[RunRow], seeds: u64) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut paths = Vec::new();
    for fig in figures(rows, seeds) {
        let path = dir.join(&fig.file);
        let svg = render(&fig)?;
        std::fs::write(&path, svg).with_context(|| format!("cannot write {}", path.display()))?;
        paths.push(path);
    }
    Ok(paths)
}
