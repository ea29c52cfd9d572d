//! SVG plots of a sweep in the style of the dissertation's Figures 37–39 (experiment one, % improvement
//! by shape) and 52–53 (experiment two, absolute gain by error set and by TDT): our means as solid
//! lines with 95 % CI error bars, the dissertation's values as dashed lines. A sixth figure, beside
//! Fig. 53, compares the TDTs on the statements' position error, which the dissertation did not
//! measure.
//!
//! Only plotters' SVG backend is used: text is written as SVG `<text>`, so no font files are read.
//! Plotters' SVG backend has no dash style, so the dissertation's series are drawn in colours of
//! their own and given `stroke-dasharray` afterwards; every series (and its legend sample) is one
//! `<polyline>`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;

use mdl_agents::sweep::{RunRow, MOVEMENT_LEVELS};

use mdl_agents::stats::mean_ci;

use crate::tables::{cell_rows, nearer_than, paper_value};

/// Colours of our series; the dissertation's series use the same colour with the blue channel one
/// lower, so they can be found in the SVG text and dashed.
const OURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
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
    file: &'static str,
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
    figs
}

/// The sweep cells one series runs through, one per movement error.
struct Cells<'a> {
    experiment: u8,
    shape: &'a str,
    pos_rot: f64,
    tdt: &'a str,
}

/// One series: our mean gain (`pct`: in % of the raw coverage, else absolute) ± 95 % CI per
/// movement error, beside the dissertation's values from `table`.
fn gain_series(rows: &[RunRow], cells: Cells<'_>, pct: bool, table: u8, label: String) -> Series {
    let Cells {
        experiment,
        shape,
        pos_rot,
        tdt,
    } = cells;
    let mut ours = Vec::new();
    let mut paper = Vec::new();
    for m in MOVEMENT_LEVELS {
        let v: Vec<f64> = cell_rows(rows, experiment, shape, pos_rot, m, tdt)
            .into_iter()
            .map(|r| {
                if pct {
                    r.score.gain_pct
                } else {
                    r.score.gain_abs
                }
            })
            .collect();
        if !v.is_empty() {
            let (mean, ci) = mean_ci(&v);
            ours.push((m, mean, ci));
        }
        if let Some(p) = paper_value(table, shape, pos_rot, m, tdt) {
            paper.push((m, p));
        }
    }
    Series { label, ours, paper }
}

/// Figures 37–39: experiment one's % improvement by shape, both error settings.
fn experiment_one_figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    [
        ("fig37-rectangle.svg", 9u8, "rectangle", 37),
        ("fig38-ellipse.svg", 10, "ellipse", 38),
        ("fig39-triangle.svg", 11, "triangle", 39),
    ]
    .into_iter()
    .map(|(file, table, shape, fig)| Figure {
        file,
        title: format!("Fig. {fig}: experiment one, {shape}, linear TDT ({seeds} seeds, 95 % CI)"),
        y_desc: "mean % improvement of coverage",
        y_decimals: 0,
        series: [0.0, 2.0]
            .into_iter()
            .map(|pos_rot| {
                let cells = Cells {
                    experiment: 1,
                    shape,
                    pos_rot,
                    tdt: "linear",
                };
                let label = format!("pos/rot {}", pos_rot_name(pos_rot));
                gain_series(rows, cells, true, table, label)
            })
            .collect(),
    })
    .collect()
}

/// Figures 52–53 (experiment two's absolute gain by error set and by TDT) and the position-error
/// figure beside Fig. 53.
fn experiment_two_figures(rows: &[RunRow], seeds: u64) -> Vec<Figure> {
    let team = |pos_rot: f64, tdt: &'static str| Cells {
        experiment: 2,
        shape: "three-objects",
        pos_rot,
        tdt,
    };
    vec![
        Figure {
            file: "fig52-exp2-error-sets.svg",
            title: format!(
                "Fig. 52: experiment two, 2 robots, linear TDT ({seeds} seeds, 95 % CI)"
            ),
            y_desc: "mean absolute coverage gain per local map",
            y_decimals: 0,
            series: [(0.0, "traction"), (2.0, "full set")]
                .into_iter()
                .map(|(pr, name)| gain_series(rows, team(pr, "linear"), false, 12, name.into()))
                .collect(),
        },
        Figure {
            file: "fig53-exp2-tdts.svg",
            title: format!(
                "Fig. 53: experiment two, 2 robots, full error set, by TDT ({seeds} seeds)"
            ),
            y_desc: "mean absolute coverage gain per local map",
            y_decimals: 0,
            series: ["linear", "stepped", "scaled-stepped"]
                .into_iter()
                .map(|tdt| {
                    let table = if tdt == "linear" { 12 } else { 13 };
                    gain_series(rows, team(2.0, tdt), false, table, tdt.into())
                })
                .collect(),
        },
        Figure {
            file: "fig53-exp2-tdts-position.svg",
            title: format!(
                "Beside Fig. 53: position error, nearer than linear, paired by seed ({seeds} seeds, 95 % CI)"
            ),
            y_desc: "statements nearer the true path than linear (world units)",
            y_decimals: 3,
            series: ["linear", "stepped", "scaled-stepped"]
                .into_iter()
                .map(|tdt| Series {
                    label: tdt.into(),
                    ours: nearer_than(rows, "linear", tdt),
                    paper: Vec::new(),
                })
                .collect(),
        },
    ]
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

/// Writes the six figures into `dir` and returns their paths.
pub fn write_plots(dir: &Path, rows: &[RunRow], seeds: u64) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut paths = Vec::new();
    for fig in figures(rows, seeds) {
        let path = dir.join(fig.file);
        let svg = render(&fig)?;
        std::fs::write(&path, svg).with_context(|| format!("cannot write {}", path.display()))?;
        paths.push(path);
    }
    Ok(paths)
}
