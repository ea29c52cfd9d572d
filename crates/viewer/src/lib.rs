//! `mdl-viewer` owns the egui/eframe application, native and wasm32 from one code base, that shows
//! a mission: the environment with every robot's true and believed path, each robot's local map raw
//! or corrected, global maps, the coverage map against the truth (Fig. 46), the statement inspector
//! with cell provenance, and a time scrubber that repaints every map from its log at the chosen
//! instant of the mission clock, in seconds (§4.1's "travel back in time"), with corrections on or off and any TDT, within a per-frame budget.
//! Missions run in the app or come from `mdlsim run --record` recordings. Of the workspace it
//! depends only on `mdl-core`, `mdl-sim` and `mdl-agents`, and only reads what they produce; it must
//! never depend on the CLI (`mdlsim`) or the Python module, nor need threads or a file system to
//! work (the browser has neither), and nothing in the workspace may depend on it.

#![warn(missing_docs)]

pub mod app;
pub mod colours;
pub mod inspect;
pub mod mission;
pub mod pictures;
pub mod recording;
pub mod timeline;

pub use app::{LoadRequest, ViewerApp};
pub use mission::{Mission, RobotTrack};
pub use timeline::TimedMap;

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ViewerApp::ui(self, ui);
    }
}
