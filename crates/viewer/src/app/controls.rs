//! The viewer's controls: the source bar (preset, file, status, the shortcuts' help), the time
//! bar (play, speed, the scrubber, corrections and TDT) and the side panel (which panels show,
//! the coverage numbers at this time and the legend).
//!
//! They are separate from the map panels and the inspector because they only set the viewer's
//! state and print numbers already computed; they draw no map.

use egui::{Sense, Stroke, Vec2};
use mdl_core::tdt::TdtKind;

use super::style::{robot_colour, seconds_text};
use super::ViewerApp;
use crate::colours::{self, Swatch, LEGEND};
use crate::timeline::TimedMap;

impl ViewerApp {
    pub(super) fn sources_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("mdlview");
            egui::ComboBox::from_label("Preset")
                .selected_text(self.preset.clone())
                .show_ui(ui, |ui| {
                    for name in mdl_agents::preset_names() {
                        ui.selectable_value(&mut self.preset, name.to_string(), name);
                    }
                });
            let busy = self.is_loading();
            if ui
                .add_enabled(!busy, egui::Button::new("Run preset"))
                .clicked()
            {
                self.request_preset();
            }
            #[cfg(not(target_arch = "wasm32"))]
            {
                ui.separator();
                let label = ui.label("File");
                ui.add(
                    egui::TextEdit::singleline(&mut self.path)
                        .hint_text("scenario.toml or recording.mcap")
                        .desired_width(260.0),
                )
                .labelled_by(label.id);
                if ui.add_enabled(!busy, egui::Button::new("Open")).clicked() {
                    self.request_path();
                }
            }
            #[cfg(target_arch = "wasm32")]
            {
                ui.separator();
                if ui
                    .add_enabled(!busy, egui::Button::new("Open file…"))
                    .on_hover_text("A scenario (.toml) or a recording (.mcap) from this computer")
                    .clicked()
                {
                    self.pick_file(ui.ctx());
                }
            }
            ui.separator();
            ui.weak("or drop a .toml scenario or .mcap recording here");
            ui.separator();
            if ui
                .selectable_label(self.help, "Shortcuts (?)")
                .on_hover_text("The keyboard shortcuts")
                .clicked()
            {
                self.help = !self.help;
            }
        });
        // One line of widgets' height whatever it shows, so the maps do not move as it changes.
        ui.horizontal(|ui| {
            ui.set_min_height(ui.spacing().interact_size.y);
            if self.pending.is_some() {
                self.load_progress_ui(ui);
                return;
            }
            match &self.status {
                Ok(s) => ui.label(s),
                Err(e) => ui.colored_label(colours::ERROR_TEXT, format!("Error: {e}")),
            };
        });
    }

    /// The load under way: a mission's clock against its time limit as a bar, or what is being
    /// read; and the Cancel button.
    fn load_progress_ui(&mut self, ui: &mut egui::Ui) {
        let source = self.pending.as_ref().map_or("", |p| p.source.as_str());
        match self.load_progress() {
            Some((clock, Some(limit))) => {
                ui.label(format!("Running {source}"));
                // The time limit is the only end known in advance: many missions end sooner,
                // when every robot is done, so the bar can jump to the end.
                let text = format!(
                    "{} of at most {} of mission clock",
                    seconds_text(clock),
                    seconds_text(limit)
                );
                ui.add(
                    egui::ProgressBar::new((clock / limit).clamp(0.0, 1.0) as f32)
                        .desired_width(360.0)
                        .text(text),
                )
                .on_hover_text(
                    "Many missions end before their time limit, when every robot is done",
                );
            }
            Some((_, None)) => {
                ui.label(format!("Starting {source}…"));
            }
            None => {
                ui.label(format!("Reading {source}…"));
            }
        }
        if ui
            .button("Cancel")
            .on_hover_text("Stop the run; the mission shown stays")
            .clicked()
        {
            self.cancel_load();
        }
    }

    pub(super) fn time_ui(&mut self, ui: &mut egui::Ui) {
        let Some(end) = self.loaded.as_ref().map(|l| l.mission.duration) else {
            ui.label("No mission loaded.");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                self.toggle_playing();
            }
            ui.label("Speed");
            for s in [10.0, 50.0, 200.0, 1000.0] {
                ui.selectable_value(&mut self.speed, s, format!("{s}×"));
            }
            ui.separator();
            ui.spacing_mut().slider_width = (ui.available_width() - 420.0).max(150.0);
            ui.add(
                egui::Slider::new(&mut self.time, 0.0..=end)
                    .text("Time")
                    .suffix(" s"),
            );
            ui.separator();
            ui.checkbox(&mut self.corrections, "Corrections");
            ui.label("TDT");
            for name in TdtKind::NAMES {
                ui.selectable_value(&mut self.tdt_name, name.to_string(), name);
            }
        });
        if let Some(l) = &self.loaded {
            let (done, want) = l
                .maps
                .iter()
                .map(TimedMap::progress)
                .fold((0, 0), |a, p| (a.0 + p.0, a.1 + p.1));
            // Always a line, so the maps below do not move when a repaint starts or ends.
            if done < want {
                ui.weak(format!("repainting {done} / {want} statements…"));
            } else {
                ui.weak("every map shows this time");
            }
        }
    }

    pub(super) fn side_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Panels");
        ui.checkbox(&mut self.panels.environment, "Environment");
        ui.checkbox(&mut self.panels.local, "Local map");
        ui.checkbox(&mut self.panels.global, "Global map");
        ui.checkbox(&mut self.panels.coverage, "Coverage map");
        ui.checkbox(&mut self.panels.statements, "Statements");
        ui.checkbox(&mut self.panels.plots, "Plots over time")
            .on_hover_text("Known cells, fixes, Cov and position error of every robot (P)");
        ui.checkbox(&mut self.linked_views, "Link pan and zoom")
            .on_hover_text("Every map pans and zooms together");
        ui.separator();
        ui.heading("Coverage at this time");
        let mode = if self.corrections {
            format!("corrected, {}", self.tdt_name)
        } else {
            "raw".to_string()
        };
        ui.label(format!(
            "Local maps, {mode}. Cov (Eq. 36) is lower-better, and so is the position error \
             (mean distance, world units, from each statement to where the robot truly was)."
        ));
        if let Some(l) = &self.loaded {
            for (i, row) in l.coverage.iter().enumerate() {
                // Greyed while the map repaints or its numbers are from an earlier frame.
                let settled =
                    l.maps[i].is_settled() && row.is_some_and(|c| c.version == l.maps[i].version());
                let text = match row {
                    Some(c) => {
                        let mut text = format!(
                            "robot {i}: Cov {:.1}, known {} cells, {} agree",
                            c.paper_coverage, c.known_cells, c.agreeing_cells
                        );
                        if let Some(e) = c.position_error {
                            text.push_str(&format!(", position error {e:.3}"));
                        }
                        text
                    }
                    None => format!("robot {i}: painting…"),
                };
                let text = egui::RichText::new(text).color(robot_colour(i));
                if settled {
                    ui.label(text);
                } else {
                    ui.label(text.weak());
                }
            }
        }
        ui.separator();
        ui.heading("Legend");
        legend(ui);
    }
}

/// A legend square for `swatch` and its name. The square is outlined in the theme's strongest text
/// colour so it stands out from the panel in the dark and the light theme alike (a black square on
/// the dark panel, a white one on the light panel); a translucent class is shown over what the map
/// draws it over, so it looks as it does there.
fn swatch(ui: &mut egui::Ui, swatch: Swatch, text: &str) {
    ui.horizontal(|ui| {
        let (rect, _) = ui.allocate_exact_size(Vec2::splat(14.0), Sense::hover());
        let painter = ui.painter();
        if let Some(under) = swatch.drawn_over() {
            painter.rect_filled(rect, 2.0, under);
        }
        painter.rect_filled(rect, 2.0, swatch.colour());
        painter.rect_stroke(
            rect,
            2.0,
            Stroke::new(1.5, colours::swatch_outline(ui.visuals())),
            egui::StrokeKind::Inside,
        );
        ui.label(text);
    });
}

fn legend(ui: &mut egui::Ui) {
    for (section, entries) in LEGEND {
        ui.label(*section);
        for &(class, text) in *entries {
            swatch(ui, class, text);
        }
    }
    ui.label("Paths: solid true, dashed believed; filled disc true pose, ring believed pose.");
}
