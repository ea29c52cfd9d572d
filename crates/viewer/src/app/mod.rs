//! The viewer's window: sources and load progress, controls, the map panels, the statement inspector,
//! the cell read-outs, the plots over time and the keyboard shortcuts. [`ViewerApp::ui`] draws everything into one `Ui`, so eframe (native and
//! web) and the UI tests drive the same code.
//!
//! This module owns the viewer's state ([`ViewerApp`]), its public handle for the binary, the web
//! page, the tests and the benchmarks, and what happens each frame before anything is drawn: a
//! finished load is installed and the maps and coverage numbers move to the scrubbed time. The
//! drawing is split along the window's own parts: `controls` (the source and time bars and the
//! side panel), `panels` (the map panels, placed by `layout`), `inspector` (the statement list and the cell
//! read-outs), `plots` (the plots panel) and `keys` (the shortcuts and their help window), each a
//! child that sees the state's fields; `requests` runs and reads what is asked for away from the
//! frame (a worker thread, the browser's mission worker, a dropped file) and hands it over;
//! `load`, `loaded`, `series` and `style` are what they share, and import nothing of the rest but
//! each other.

mod controls;
mod figures;
mod inspector;
mod keys;
mod layout;
mod load;
mod loaded;
mod panels;
mod plots;
pub mod remote;
mod requests;
mod series;
mod style;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use figures::{figure_differences, Collected, Figure, FigureCollector};
pub use layout::{CentralLayout, MapSlot, GAP, STATEMENTS_MIN_WIDTH};
pub use load::{address_request, AddressRequest, LoadRequest};
pub use loaded::CoverageRow;
#[cfg(test)]
pub(crate) use panels::{terrain_fill, waypoint_fill};
pub use series::RobotSeries;

use std::collections::HashMap;
use std::sync::{mpsc, Arc};
use std::time::Duration;

use egui::Vec2;
use mdl_core::paint::PaintMode;
use mdl_core::tdt::{Tdt as _, TdtKind};
use mdl_core::LocalMap;

use crate::inspect::PaintedBy;
use crate::mission::{Mission, RunControl};
use crate::timeline::TimedMap;
use loaded::{Loaded, PanelKind, SCORE_CELL_COST};
use requests::PendingLoad;
#[cfg(target_arch = "wasm32")]
use requests::Picked;
use series::Series;
use style::seconds_text;

/// Cell writes the painter may spend per frame, over all robots: a few milliseconds of painting
/// on one core, so playing and scrubbing stay smooth on a 1000 × 1000 map.
pub const DEFAULT_PAINT_BUDGET: u64 = 6_000_000;

/// Cells of coverage arithmetic per frame, as a fraction of the paint budget: a scored cell costs
/// about [`SCORE_CELL_COST`] cell writes, so a third of the paint budget (two 1000 × 1000 maps a
/// frame) costs about as much as the painting. Rows not refreshed in a frame wait for the next.
const COVERAGE_SHARE_OF_BUDGET: u64 = SCORE_CELL_COST;

/// Which panels are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Panels {
    /// The truth with terrain, waypoints and every robot's true and believed path.
    pub environment: bool,
    /// The chosen robot's local map at the scrubbed time, raw or corrected.
    pub local: bool,
    /// The chosen robot's global map: at the mission's end its own, before it the fusion of the
    /// local maps of the robots it had heard from. Off at first.
    pub global: bool,
    /// The chosen robot's coverage map against the truth (Fig. 46).
    pub coverage: bool,
    /// The statement inspector: the chosen robot's statements with their corrections.
    pub statements: bool,
    /// The plots over time, below the maps. Off at first: their series are only computed once
    /// they are shown.
    pub plots: bool,
}

/// Pan and zoom of one map panel.
#[derive(Debug, Clone, Copy)]
struct PanZoom {
    zoom: f32,
    pan: Vec2,
}

impl Default for PanZoom {
    fn default() -> Self {
        PanZoom {
            zoom: 1.0,
            pan: Vec2::ZERO,
        }
    }
}

/// The viewer's state.
pub struct ViewerApp {
    preset: String,
    path: String,
    status: Result<String, String>,
    pending: Option<PendingLoad>,
    /// A load to run on this thread at the start of the next frame, so that "running…" shows
    /// first: every load in the tests, a recording read in the browser, and a mission in a
    /// browser without the mission worker.
    deferred: Option<LoadRequest>,
    loaded: Option<Loaded>,
    /// The scrubbed instant, seconds of mission clock.
    time: f64,
    playing: bool,
    /// Seconds of mission clock per second of playback.
    speed: f64,
    corrections: bool,
    tdt_name: String,
    /// Which panels are shown (the Panels checkboxes).
    pub panels: Panels,
    local_robot: usize,
    global_robot: usize,
    coverage_robot: usize,
    inspector_robot: usize,
    filter: String,
    selected: Option<usize>,
    provenance: Option<(usize, (u32, u32), Vec<PaintedBy>)>,
    hover: Option<(PanelKind, (u32, u32))>,
    /// Each map panel's pan and zoom, by panel; under `None` the one all share when linked.
    view: HashMap<Option<PanelKind>, PanZoom>,
    /// Whether every map panel pans and zooms together (the "Link pan and zoom" checkbox).
    linked_views: bool,
    /// Where the last frame put the map panels and the statements column.
    layout: Option<CentralLayout>,
    /// Where the last frame put the window's panels, by name.
    panel_rects: Vec<(&'static str, egui::Rect)>,
    paint_budget: u64,
    /// Whether loads run off the UI thread (on a worker thread natively, in the mission worker
    /// in the browser), or on it (tests).
    background_loads: bool,
    /// Where files picked or fetched in the browser come back.
    #[cfg(target_arch = "wasm32")]
    inbox: (mpsc::Sender<Picked>, mpsc::Receiver<Picked>),
    /// Whether the keyboard shortcuts' help window is open.
    help: bool,
}

impl Default for ViewerApp {
    fn default() -> Self {
        ViewerApp {
            preset: "exp2-2robots-full".into(),
            path: String::new(),
            status: Ok("Pick a preset and press Run, or open a scenario or recording.".into()),
            pending: None,
            deferred: None,
            loaded: None,
            time: 0.0,
            playing: false,
            speed: 50.0,
            corrections: true,
            tdt_name: "linear".into(),
            panels: Panels {
                environment: true,
                local: true,
                global: false,
                coverage: true,
                statements: true,
                plots: false,
            },
            local_robot: 0,
            global_robot: 0,
            coverage_robot: 0,
            inspector_robot: 0,
            filter: String::new(),
            selected: None,
            provenance: None,
            hover: None,
            view: HashMap::new(),
            linked_views: false,
            layout: None,
            panel_rects: Vec::new(),
            paint_budget: DEFAULT_PAINT_BUDGET,
            background_loads: true,
            #[cfg(target_arch = "wasm32")]
            inbox: mpsc::channel(),
            help: false,
        }
    }
}

impl ViewerApp {
    /// The app as the native binary starts it: `arg` is a preset name, a scenario file or a
    /// recording, or nothing.
    pub fn from_arg(arg: Option<&str>) -> Self {
        let mut app = ViewerApp::default();
        match arg {
            None => {}
            Some(name) if mdl_agents::preset(name).is_some() => {
                app.preset = name.to_string();
                app.request_preset();
            }
            Some(path) => app.open_path(path),
        }
        app
    }

    /// Runs the preset `name`, as choosing it and pressing **Run preset** does; an unknown name
    /// is an error naming the presets.
    pub fn open_preset(&mut self, name: &str) {
        self.preset = name.to_string();
        self.request_preset();
    }

    /// Shows `message` as the error in the source bar (what the page's address asked for could
    /// not be opened).
    pub fn show_error(&mut self, message: String) {
        self.status = Err(message);
    }

    /// Opens `path` as the path field does (natively): a scenario file, a recording, or a
    /// preset's name.
    pub fn open_path(&mut self, path: &str) {
        self.path = path.to_string();
        self.request_path();
    }

    /// Loads on the UI thread (for tests: no worker thread to wait for).
    pub fn with_foreground_loads(mut self) -> Self {
        self.background_loads = false;
        self
    }

    /// Sets the cell writes the painter may spend per frame over all robots (at least 1; the
    /// default is [`DEFAULT_PAINT_BUDGET`]); the coverage rows' and plots' shares follow from it.
    pub fn with_paint_budget(mut self, budget: u64) -> Self {
        self.paint_budget = budget.max(1);
        self
    }

    /// The mission shown, `None` until one has been installed; a load under way or failed leaves
    /// the previous one shown.
    pub fn mission(&self) -> Option<&Mission> {
        self.loaded.as_ref().map(|l| &l.mission)
    }

    /// Whether a requested load has not finished yet (running on a worker thread, or waiting for
    /// the next frame).
    pub fn is_loading(&self) -> bool {
        self.pending.is_some() || self.deferred.is_some()
    }

    /// How far the mission being run on the worker thread has got: its clock and its scenario's
    /// time limit, seconds (the limit `None` until the run has started). `None` when no mission
    /// is running there.
    pub fn load_progress(&self) -> Option<(f64, Option<f64>)> {
        let control = self.pending.as_ref()?.control.as_ref()?;
        Some((control.clock(), control.time_limit()))
    }

    /// The scrubbed instant, seconds of mission clock.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether playback is moving the time on (the Play button, the space bar); it stops at the
    /// mission's end.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Whether the maps are shown corrected (the Corrections checkbox).
    pub fn corrections(&self) -> bool {
        self.corrections
    }

    /// The name of the TDT the maps are corrected with (the TDT buttons).
    pub fn tdt_name(&self) -> &str {
        &self.tdt_name
    }

    /// Whether the keyboard shortcuts' help window is open.
    pub fn is_help_open(&self) -> bool {
        self.help
    }

    /// Every robot's series as the plots draw them, once the plots have been shown for this
    /// mission; the corrected rows are those of [`ViewerApp::plots_tdt`].
    pub fn plot_series(&self) -> Option<&[RobotSeries]> {
        Some(self.loaded.as_ref()?.series.as_ref()?.robots())
    }

    /// The name of the TDT the plots' corrected rows are computed with.
    pub fn plots_tdt(&self) -> Option<&str> {
        Some(self.loaded.as_ref()?.series.as_ref()?.tdt().name())
    }

    /// Whether every point of the plots is computed (false before they are first shown).
    pub fn plots_are_complete(&self) -> bool {
        self.loaded
            .as_ref()
            .and_then(|l| l.series.as_ref())
            .is_some_and(|s| s.progress().0 == s.progress().1)
    }

    /// Where the last frame drew the map panels and the statements column; `None` before a
    /// mission is shown.
    pub fn layout(&self) -> Option<&CentralLayout> {
        self.layout.as_ref()
    }

    /// Where the last frame drew the window's panels, by name: `sources` and `time` (the bars at
    /// the top), `side` (the Panels list, coverage and legend), `cell` (the cell read-outs),
    /// `plots` when shown, and `central` (the maps and the statements column).
    pub fn panel_rects(&self) -> &[(&'static str, egui::Rect)] {
        &self.panel_rects
    }

    /// Whether the map panels pan and zoom together.
    pub fn linked_views(&self) -> bool {
        self.linked_views
    }

    /// The source bar's status line: what is shown or being loaded, or the error.
    pub fn status(&self) -> &str {
        match &self.status {
            Ok(s) | Err(s) => s,
        }
    }

    /// The error shown to the user, if any.
    pub fn error(&self) -> Option<&str> {
        self.status.as_ref().err().map(String::as_str)
    }

    /// Coverage numbers shown for robot `i`.
    pub fn coverage(&self, i: usize) -> Option<CoverageRow> {
        self.loaded.as_ref()?.coverage.get(i).copied().flatten()
    }

    /// Whether every robot's map shows the scrubbed time.
    pub fn is_settled(&self) -> bool {
        self.loaded.as_ref().is_none_or(|l| {
            l.maps
                .iter()
                .zip(&l.coverage)
                .all(|(m, c)| m.is_settled() && c.is_some_and(|c| c.version == m.version()))
        })
    }

    fn mode(&self) -> PaintMode {
        if self.corrections {
            PaintMode::Corrected
        } else {
            PaintMode::Raw
        }
    }

    fn tdt(&self) -> TdtKind {
        TdtKind::from_name(&self.tdt_name).unwrap_or(TdtKind::LINEAR)
    }

    /// Shows `mission` (already run or read).
    pub fn open(&mut self, mission: Mission) {
        self.install(mission);
    }

    /// Moves the scrubber to `time`, seconds of mission clock (clamped to the mission).
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// Plays from where the time is, or from the start if it is at the end; or pauses. The Play
    /// button and the space bar.
    fn toggle_playing(&mut self) {
        let Some(end) = self.loaded.as_ref().map(|l| l.mission.duration) else {
            return;
        };
        if !self.playing && self.time >= end {
            self.time = 0.0;
        }
        self.playing = !self.playing;
    }

    /// Pauses and moves the time to the next instant after it at which some robot took a
    /// statement (or to the mission's end), or with `forward` false to the last one before it (or
    /// to the start): the next or previous change of some map.
    fn step_time(&mut self, forward: bool) {
        let Some(l) = &self.loaded else { return };
        let instants = &l.instants;
        self.time = if forward {
            let next = instants.partition_point(|&t| t <= self.time);
            instants.get(next).copied().unwrap_or(l.mission.duration)
        } else {
            let previous = instants.partition_point(|&t| t < self.time);
            previous.checked_sub(1).map_or(0.0, |k| instants[k])
        };
        self.playing = false;
    }

    /// Switches corrections on or off, as the Corrections checkbox does.
    pub fn set_corrections(&mut self, on: bool) {
        self.corrections = on;
    }

    /// Picks the TDT the maps are corrected with, as the TDT buttons do.
    pub fn set_tdt(&mut self, name: &str) -> Result<(), String> {
        TdtKind::from_name(name).map_err(|e| e.to_string())?;
        self.tdt_name = name.to_string();
        Ok(())
    }

    fn install(&mut self, mission: Mission) {
        let mode = self.mode();
        let tdt = self.tdt();
        let blank = match LocalMap::new(mission.grid) {
            Ok(b) => b,
            Err(e) => {
                self.status = Err(format!("{}: {e}", mission.source));
                return;
            }
        };
        let maps = mission
            .robots
            .iter()
            .map(|_| TimedMap::new(blank.clone(), tdt.clone(), mode))
            .collect();
        self.status = Ok(format!(
            "{}: {} robot(s), {} of mission clock, {} × {} cells",
            mission.source,
            mission.robots.len(),
            seconds_text(mission.duration),
            mission.grid.width,
            mission.grid.height
        ));
        self.tdt_name = mission.tdt.name().to_string();
        if TdtKind::from_name(&self.tdt_name).is_err() {
            self.tdt_name = "linear".into();
        }
        self.time = mission.duration;
        self.playing = false;
        self.selected = None;
        self.provenance = None;
        let n = mission.robots.len();
        for r in [
            &mut self.local_robot,
            &mut self.global_robot,
            &mut self.coverage_robot,
            &mut self.inspector_robot,
        ] {
            *r = (*r).min(n.saturating_sub(1));
        }
        self.loaded = Some(Loaded {
            coverage: vec![None; n],
            maps,
            instants: Loaded::statement_instants(&mission),
            mission,
            textures: HashMap::new(),
            footprint: None,
            global: None,
            next_score: 0,
            series: None,
        });
    }

    /// Draws the whole viewer.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.take_dropped_files(&ctx);
        self.shortcuts(&ctx);
        self.advance(&ctx);
        let mut rects = Vec::with_capacity(6);
        let shown = egui::Panel::top("sources").show(ui, |ui| self.sources_ui(ui));
        rects.push(("sources", shown.response.rect));
        let shown = egui::Panel::top("time").show(ui, |ui| self.time_ui(ui));
        rects.push(("time", shown.response.rect));
        let shown = egui::Panel::left("panels")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .auto_shrink(false)
                    .show(ui, |ui| self.side_ui(ui));
            });
        rects.push(("side", shown.response.rect));
        let shown = egui::Panel::bottom("cell")
            .resizable(true)
            .default_size(120.0)
            .show(ui, |ui| self.cell_ui(ui));
        rects.push(("cell", shown.response.rect));
        if self.panels.plots {
            let shown = egui::Panel::bottom("plots")
                .resizable(true)
                .default_size(240.0)
                .show(ui, |ui| self.plots_ui(ui));
            rects.push(("plots", shown.response.rect));
        }
        let shown = egui::CentralPanel::default().show(ui, |ui| self.panels_ui(ui));
        rects.push(("central", shown.response.rect));
        self.panel_rects = rects;
        self.help_ui(&ctx);
        if self.deferred.is_some() {
            // The deferred load runs at the start of the next frame.
            ctx.request_repaint();
        }
    }
}
