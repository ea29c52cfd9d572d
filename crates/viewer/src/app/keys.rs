//! The viewer's keyboard shortcuts and the help window that lists them.
//!
//! They are separate from the controls because they act on the state from anywhere in the window,
//! before anything is drawn, and read no widget; the help window is here so that the keys and
//! their description live side by side.

use egui::{Key, Modifiers};
use mdl_core::tdt::TdtKind;

use super::ViewerApp;

/// The keys that pick a TDT, in the order of the time bar's TDT buttons ([`TdtKind::NAMES`]).
const TDT_KEYS: [Key; 9] = [
    Key::Num1,
    Key::Num2,
    Key::Num3,
    Key::Num4,
    Key::Num5,
    Key::Num6,
    Key::Num7,
    Key::Num8,
    Key::Num9,
];

/// The shortcuts as the help window lists them: the keys, and what they do.
fn shortcut_rows() -> Vec<(String, String)> {
    let tdts: Vec<String> = TdtKind::NAMES
        .iter()
        .zip(TDT_KEYS)
        .enumerate()
        .map(|(i, (name, _))| format!("{} {name}", i + 1))
        .collect();
    let row = |keys: &str, what: &str| (keys.to_string(), what.to_string());
    vec![
        row("Space", "play / pause"),
        row(
            "Left / Right arrow",
            "step the time back / forward to the previous / next instant a statement was taken",
        ),
        (
            format!("1 – {}", tdts.len()),
            format!("TDT: {}", tdts.join(", ")),
        ),
        row("C", "corrections on / off"),
        row("P", "plots on / off"),
        row("? or H", "show / hide this help"),
    ]
}

impl ViewerApp {
    /// Acts on this frame's shortcut keys. None fires while a widget has the keyboard: a text
    /// field being typed in, or a slider or button reached with Tab, which takes the arrows and
    /// the space bar itself. Keys with Ctrl or Cmd held are left to others (copy, paste…).
    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |key| ctx.input_mut(|i| i.consume_key(Modifiers::NONE, key));
        // `|`, not `||`: both keys are consumed, so pressing both in one frame toggles once.
        if pressed(Key::Questionmark) | pressed(Key::H) {
            self.help = !self.help;
        }
        if pressed(Key::P) {
            self.panels.plots = !self.panels.plots;
        }
        if pressed(Key::C) {
            self.corrections = !self.corrections;
        }
        for (&key, name) in TDT_KEYS.iter().zip(TdtKind::NAMES) {
            if pressed(key) {
                self.tdt_name = name.to_string();
            }
        }
        if pressed(Key::Space) {
            self.toggle_playing();
        }
        if pressed(Key::ArrowRight) {
            self.step_time(true);
        }
        if pressed(Key::ArrowLeft) {
            self.step_time(false);
        }
    }

    /// The help window, while it is open.
    pub(super) fn help_ui(&mut self, ctx: &egui::Context) {
        let mut open = self.help;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                    for (keys, what) in shortcut_rows() {
                        ui.strong(keys);
                        ui.label(what);
                        ui.end_row();
                    }
                });
                ui.weak("They do nothing while a text field has the keyboard (click elsewhere).");
            });
        self.help = open;
    }
}
