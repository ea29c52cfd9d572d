//! The viewer's shared look: robot colours, how it prints mission time, and the robot chooser
//! that every robot's panel carries.
//!
//! It is separate so that the controls, the map panels and the inspector, which all use these,
//! take them from one place below them rather than from each other.

use egui::Color32;

/// Robot colours for paths and markers.
const ROBOT_COLOURS: [Color32; 8] = [
    Color32::from_rgb(220, 50, 47),
    Color32::from_rgb(38, 139, 210),
    Color32::from_rgb(133, 153, 0),
    Color32::from_rgb(211, 54, 130),
    Color32::from_rgb(203, 75, 22),
    Color32::from_rgb(42, 161, 152),
    Color32::from_rgb(108, 113, 196),
    Color32::from_rgb(181, 137, 0),
];

pub(super) fn robot_colour(i: usize) -> Color32 {
    ROBOT_COLOURS[i % ROBOT_COLOURS.len()]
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
