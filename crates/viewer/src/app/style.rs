//! The viewer's shared look: robot colours, how it prints mission time, and the robot chooser
//! that every robot's panel carries.
//!
//! It is separate so that the controls, the map panels and the inspector, which all use these,
//! take them from one place below them rather than from each other.

use egui::Color32;

/// Robot `i`'s colour for paths and markers ([`crate::colours::ROBOTS`]).
pub(super) fn robot_colour(i: usize) -> Color32 {
    crate::colours::robot(i)
}

/// An instant or a span of mission clock as the viewer prints it: seconds, to the millisecond.
pub(super) fn seconds_text(s: f64) -> String {
    format!("{s:.3} s")
}

/// A robot chooser named by the panel title `title` (for screen readers and UI tests).
pub(super) fn robot_picker(
    ui: &mut egui::Ui,
    title: &egui::Response,
    id: &str,
    robots: usize,
    value: &mut usize,
) {
    egui::ComboBox::from_id_salt(id)
        .selected_text(format!("robot {value}"))
        .show_ui(ui, |ui| {
            for i in 0..robots {
                ui.selectable_value(value, i, format!("robot {i}"));
            }
        })
        .response
        .labelled_by(title.id);
}
