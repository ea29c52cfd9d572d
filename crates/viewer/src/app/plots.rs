//! The plots panel: every robot's known cells, fixes, Cov and position error over the mission
//! clock, drawn from the series computed once per mission ([`super::series`]), with the scrubbed
//! time as a vertical line; a click or a drag on a plot moves the scrubber there.
//!
//! It is separate from the map panels because it draws numbers, not maps, and from the series
//! because drawing must stay cheap: it only turns the stored rows into lines.

use egui::{Role, WidgetInfo};
use egui_plot::{Line, LineStyle, Plot, VLine};
use mdl_core::tdt::Tdt as _;

use super::loaded::CoverageRow;
use super::series::RobotSeries;
use super::style::robot_colour;
use super::ViewerApp;

/// What one plot shows.
#[derive(Debug, Clone, Copy)]
enum Quantity {
    KnownCells,
    Fixes,
    Cov,
    PositionError,
}

impl Quantity {
    const ALL: [Quantity; 4] = [
        Quantity::KnownCells,
        Quantity::Fixes,
        Quantity::Cov,
        Quantity::PositionError,
    ];

    fn title(self) -> &'static str {
        match self {
            Quantity::KnownCells => "Known cells",
            Quantity::Fixes => "Fixes so far",
            Quantity::Cov => "Cov (Eq. 36)",
            Quantity::PositionError => "Position error",
        }
    }

    /// The quantity in a coverage row; `None` for the fixes, which no row holds, and for a
    /// position error without ground truth.
    fn of(self, row: &CoverageRow) -> Option<f64> {
        match self {
            Quantity::KnownCells => Some(row.known_cells as f64),
            Quantity::Fixes => None,
            Quantity::Cov => Some(row.paper_coverage),
            Quantity::PositionError => row.position_error,
        }
    }
}

/// The points of a step function that holds `values[k]` from `times[k]` until the next instant
/// (the last one until `end`), skipping the instants without a value. `values` may be shorter
/// than `times` while the series are being computed.
fn steps(times: &[f64], values: impl Iterator<Item = Option<f64>>, end: f64) -> Vec<[f64; 2]> {
    let mut points = Vec::new();
    for (k, value) in values.enumerate() {
        let (Some(value), Some(&from)) = (value, times.get(k)) else {
            continue;
        };
        let until = times.get(k + 1).copied().unwrap_or(end).max(from);
        points.push([from, value]);
        points.push([until, value]);
    }
    points
}

/// One robot's lines on the plot of `quantity`: corrected solid, raw dashed (the fixes, which do
/// not depend on the mode, solid).
fn lines(quantity: Quantity, i: usize, series: &RobotSeries, end: f64) -> Vec<Line<'static>> {
    let colour = robot_colour(i);
    let times = &series.times;
    if let Quantity::Fixes = quantity {
        let fixes = series.fixes.iter().map(|&f| Some(f as f64));
        return vec![Line::new(format!("robot {i}"), steps(times, fixes, end)).color(colour)];
    }
    let corrected = series.corrected.iter().map(|r| quantity.of(r));
    let raw = series.raw.iter().map(|r| quantity.of(r));
    vec![
        Line::new(format!("robot {i}"), steps(times, corrected, end)).color(colour),
        Line::new(format!("robot {i} raw"), steps(times, raw, end))
            .color(colour)
            .style(LineStyle::dashed_dense()),
    ]
}

impl ViewerApp {
    pub(super) fn plots_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else {
            ui.label("No mission loaded.");
            return;
        };
        let Some(series) = &l.series else {
            ui.weak("Computing the plots…");
            return;
        };
        let end = l.mission.duration;
        ui.horizontal_wrapped(|ui| {
            ui.strong("Plots");
            ui.label(format!(
                "Each robot in its colour over the mission clock (s): solid corrected with {}, \
                 dashed raw. The vertical line is the scrubbed time; click or drag on a plot to \
                 move it there.",
                series.tdt().name()
            ));
            let (done, want) = series.progress();
            if done < want {
                ui.weak(format!("computing {done} / {want} points…"));
            }
        });
        let now = self.time;
        let cursor = ui.visuals().text_color();
        let mut jump = None;
        ui.columns(Quantity::ALL.len(), |cols| {
            for (ui, quantity) in cols.iter_mut().zip(Quantity::ALL) {
                ui.strong(quantity.title());
                let shown = Plot::new(quantity.title())
                    // The time axis always spans the mission, and the pointer is the scrubber.
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .allow_boxed_zoom(false)
                    .allow_double_click_reset(false)
                    .include_x(0.0)
                    .include_x(end)
                    .include_y(0.0)
                    .link_cursor(egui::Id::unique("plots time"), [true, false])
                    .show(ui, |plot| {
                        for (i, robot) in series.robots().iter().enumerate() {
                            for line in lines(quantity, i, robot, end) {
                                plot.line(line);
                            }
                        }
                        plot.vline(VLine::new("scrubbed time", now).color(cursor));
                    });
                let response = &shown.response;
                response.widget_info(|| {
                    WidgetInfo::labeled(
                        Role::Canvas,
                        true,
                        format!("{} over time", quantity.title()),
                    )
                });
                if response.clicked() || response.dragged() {
                    if let Some(pos) = response.interact_pointer_pos() {
                        jump = Some(shown.transform.value_from_position(pos).x);
                    }
                }
            }
        });
        if let Some(time) = jump {
            // Clamped to the mission by the next frame's advance, as the slider's values are.
            self.time = time;
        }
    }
}
