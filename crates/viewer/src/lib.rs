//! `mdl-viewer` owns the egui/eframe application (native and wasm32) that shows a mission: the
//! environment with every robot's true and believed path, each robot's local map raw or corrected,
//! global maps, the coverage map against the truth (Fig. 46), the statement inspector and a time
//! scrubber that repaints every map from its log at the chosen tick (§4.1's "travel back in time"),
//! with corrections on or off and any TDT. Missions run in the app or come from `mdlsim run
//! --record` recordings. It only reads what `mdl-agents`, `mdl-sim` and `mdl-core` produce and must
//! never be a dependency of any of them, nor of the CLI.

pub mod app;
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
