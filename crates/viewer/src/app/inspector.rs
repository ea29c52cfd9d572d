//! The statement inspector and the cell read-outs: the selected robot's statements, filtered,
//! with their corrections at this time; the cell under the pointer; and the statements that
//! painted a clicked cell (its provenance), from which a statement can be picked.
//!
//! They are separate from the map panels because they show the log as text, through
//! [`crate::inspect`], and only pick what the panels highlight.

use super::loaded::PanelKind;
use super::style::{robot_picker, seconds_text};
use super::ViewerApp;
use crate::inspect;

impl ViewerApp {
    /// The cell read-outs, in a scroll area filling the panel: what they say never resizes the
    /// panel, so the maps above stay where they are when a cell is hovered or clicked.
    pub(super) fn cell_ui(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical()
            .id_salt("cell read-outs")
            .auto_shrink(false)
            .show(ui, |ui| self.cell_readouts(ui));
    }

    fn cell_readouts(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else { return };
        let grid = l.mission.grid;
        match self.hover {
            Some((kind, (ix, iy))) => {
                let i = grid.index(ix, iy);
                let (x, y) = grid.cell_center(ix, iy);
                let truth = if l.mission.truth.occupied[i] >= 128 {
                    "occupied"
                } else {
                    "free"
                };
                let what = match kind {
                    PanelKind::Environment => format!("truth {truth}"),
                    PanelKind::Local | PanelKind::Coverage => {
                        let r = if kind == PanelKind::Local {
                            self.local_robot
                        } else {
                            self.coverage_robot
                        };
                        let m = l.maps[r].map();
                        let label = match m.labels()[i] {
                            0 => "none".to_string(),
                            k => format!("#{k}"),
                        };
                        let agree = match l.mission.truth.agreement(m.view(), i) {
                            Some(true) => "agrees with the truth",
                            Some(false) => "disagrees with the truth",
                            None => "unknown",
                        };
                        format!(
                            "robot {r}: value {}, known {}, label {label}; truth {truth}; {agree}",
                            m.occupancy()[i],
                            if m.known()[i] != 0 { "yes" } else { "no" }
                        )
                    }
                    PanelKind::Global => match &l.global {
                        Some((_, g)) => format!(
                            "robot {}'s global: value {}, known {}; truth {truth}",
                            self.global_robot,
                            g.occupancy[i],
                            if g.known[i] != 0 { "yes" } else { "no" }
                        ),
                        None => String::new(),
                    },
                };
                ui.label(format!("cell ({ix}, {iy}) at ({x:.2}, {y:.2}): {what}"));
            }
            None => {
                ui.weak("Hover a map for its cell; click a local or coverage map for the statements that painted the cell. Drag to pan, scroll to zoom, double-click to reset.");
            }
        }
        if let Some((robot, (ix, iy), entries)) = &self.provenance {
            ui.label(format!(
                "Cell ({ix}, {iy}) of robot {robot}'s local map was painted by {} statement(s), in order (the last one decides):",
                entries.len()
            ));
            let mut pick = None;
            for e in entries {
                let cf = e
                    .correction
                    .map_or("raw".to_string(), inspect::correction_summary);
                let value = if e.value >= 128 { "occupied" } else { "free" };
                let text = format!(
                    "#{} t={} {} -> {value}; CorFac {cf}",
                    e.index,
                    seconds_text(e.time),
                    e.summary
                );
                if ui
                    .selectable_label(self.selected == Some(e.index), text)
                    .clicked()
                {
                    pick = Some(e.index);
                }
            }
            if let Some(p) = pick {
                self.inspector_robot = *robot;
                self.selected = Some(p);
            }
        }
    }

    pub(super) fn statements_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else { return };
        let robots = l.mission.robots.len();
        // Wrapped, and the filter as wide as the column, so a narrow column cuts no text.
        ui.horizontal_wrapped(|ui| {
            let title = ui.strong("Statements");
            robot_picker(
                ui,
                &title,
                "inspector robot",
                robots,
                &mut self.inspector_robot,
            );
        });
        ui.horizontal(|ui| {
            let label = ui.label("Filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.filter)
                    .hint_text("move, sonar, waypoint…")
                    .desired_width(ui.available_width()),
            )
            .labelled_by(label.id);
        });
        let Some(l) = &self.loaded else { return };
        let r = self.inspector_robot.min(robots.saturating_sub(1));
        let track = &l.mission.robots[r];
        let at_time = l.maps[r].log();
        let n = at_time.len();
        let filter = self.filter.to_lowercase();
        let mode = self.mode();
        let rows: Vec<usize> = (0..track.log.len())
            .filter(|&i| {
                filter.is_empty() || {
                    let m = &track.log.statements()[i];
                    let text = format!(
                        "{} {}",
                        inspect::action_summary(m),
                        inspect::brush_name(m.brush.kind)
                    );
                    text.to_lowercase().contains(&filter)
                }
            })
            .collect();
        ui.weak(format!(
            "{} of {} statements; {n} up to this time (later ones greyed). Columns: index, time, position, A/R, brush, CorFac",
            rows.len(),
            track.log.len()
        ));
        let mut pick = None;
        let row_height = ui.text_style_height(&egui::TextStyle::Body);
        egui::ScrollArea::both()
            .id_salt("statements")
            .auto_shrink(false)
            .show_rows(ui, row_height, rows.len(), |ui, range| {
                // One line per statement, so show_rows can place rows without laying out all of them.
                ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
                for &i in &rows[range] {
                    let m = &track.log.statements()[i];
                    let cf = if i < n {
                        match inspect::correction_of(at_time, i, mode) {
                            Some(c) => inspect::correction_summary(c),
                            None => "raw".into(),
                        }
                    } else {
                        "–".into()
                    };
                    let text = format!(
                        "#{i} t={} {} {} [{}] CorFac {cf}",
                        seconds_text(m.time.0),
                        inspect::position_summary(m),
                        inspect::action_summary(m),
                        inspect::brush_name(m.brush.kind)
                    );
                    let text = if i < n {
                        egui::RichText::new(text)
                    } else {
                        egui::RichText::new(text).weak()
                    };
                    let text = text.monospace();
                    if ui
                        .selectable_label(self.selected == Some(i), text)
                        .clicked()
                    {
                        pick = Some(i);
                    }
                }
            });
        if let Some(p) = pick {
            self.selected = if self.selected == Some(p) {
                None
            } else {
                Some(p)
            };
            self.local_robot = r;
        }
    }
}
