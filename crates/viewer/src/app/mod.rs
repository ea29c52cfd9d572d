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
//! child that sees the state's fields; `load`, `loaded`, `series` and `style` are what they
//! share, and import nothing of the rest but each other.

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

/// How often the window is redrawn while a load runs elsewhere, to move its progress bar and pick
/// up its result: often enough to look live, rarely enough to leave the cores to the mission.
const LOAD_POLL: Duration = Duration::from_millis(100);

/// What a load under way comes to: the mission, or (a file read or fetched in the browser) what
/// to load next.
enum Arrival {
    Mission(Box<Mission>),
    // Only the browser reads files and addresses asynchronously.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    Request(LoadRequest),
}

/// A file picked in the browser, read: what to load, or why it cannot be.
#[cfg(target_arch = "wasm32")]
type Picked = Result<LoadRequest, String>;

/// A load under way on a worker thread (native), in the mission worker (web) or in a browser
/// task (a file being read or fetched, web).
struct PendingLoad {
    /// Where the mission comes from, for the status line.
    source: String,
    /// What the load ends with.
    result: mpsc::Receiver<Result<Arrival, String>>,
    /// A running mission's clock and stop flag; `None` for a recording being read.
    control: Option<Arc<RunControl>>,
    /// What runs it, if it must be stopped when the load is dropped (cancelled or superseded): the
    /// browser's mission worker, terminated on drop.
    _running: Option<Box<dyn std::any::Any>>,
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

    /// Stops waiting for the load under way, as the Cancel button does: a mission running on the
    /// worker thread is told to stop (it does at its next instant, and its result is dropped), and
    /// the mission shown before stays shown. Nothing happens when no load is under way.
    pub fn cancel_load(&mut self) {
        self.deferred = None;
        let Some(pending) = self.pending.take() else {
            return;
        };
        let at = match &pending.control {
            Some(control) => {
                control.cancel();
                format!(" at {} of mission clock", seconds_text(control.clock()))
            }
            None => String::new(),
        };
        let shown = match &self.loaded {
            Some(l) => format!("; {} is still shown", l.mission.source),
            None => String::new(),
        };
        self.status = Ok(format!("Cancelled {}{at}{shown}.", pending.source));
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

    /// Starts loading `request`: on a worker thread when loads run in the background (native),
    /// else at the start of the next frame. The mission is shown once loaded; an error goes to the
    /// status line ([`ViewerApp::error`]).
    pub fn request(&mut self, request: LoadRequest) {
        self.status = Ok(if request.runs_a_mission() {
            "Running the mission…".into()
        } else {
            format!("Reading {}…", request.source())
        });
        self.request_superseded();
        if !self.background_loads {
            self.deferred = Some(request);
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (tx, rx) = mpsc::channel();
            let control = Arc::new(RunControl::default());
            self.pending = Some(PendingLoad {
                source: request.source().to_string(),
                result: rx,
                control: request.runs_a_mission().then(|| Arc::clone(&control)),
                _running: None,
            });
            std::thread::spawn(move || {
                // The receiver is gone if the load was cancelled; nobody wants the result then.
                let _ = tx.send(
                    request
                        .load_controlled(&control)
                        .map(|m| Arrival::Mission(Box::new(m))),
                );
            });
        }
        #[cfg(target_arch = "wasm32")]
        self.request_in_browser(request);
    }

    /// Drops the load under way, if any, for a newer one: its mission is stopped, not left
    /// running (dropping it terminates the browser's mission worker).
    fn request_superseded(&mut self) {
        if let Some(control) = self.pending.take().and_then(|p| p.control) {
            control.cancel();
        }
        self.deferred = None;
    }

    /// Starts `request` in the browser: a mission in the mission worker, off the page's thread;
    /// a recording (or a mission when no worker can be started) on the page's thread next frame.
    #[cfg(target_arch = "wasm32")]
    fn request_in_browser(&mut self, request: LoadRequest) {
        let (source, scenario) = match request.into_run() {
            Ok(Ok(run)) => run,
            Ok(Err(recording)) => {
                self.deferred = Some(recording);
                return;
            }
            Err(e) => {
                self.status = Err(e);
                return;
            }
        };
        let (tx, rx) = mpsc::channel();
        let control = Arc::new(RunControl::default());
        match web::start_mission(&source, &scenario, &control, tx) {
            Ok(worker) => {
                self.pending = Some(PendingLoad {
                    source,
                    result: rx,
                    control: Some(control),
                    _running: Some(Box::new(worker)),
                });
            }
            Err(e) => {
                web_sys::console::warn_1(
                    &format!("no mission worker ({e}): the mission runs on the page's thread")
                        .into(),
                );
                self.status = Ok("Running the mission (on the page's thread: no worker)…".into());
                self.deferred = Some(LoadRequest::Scenario {
                    source,
                    scenario: Box::new(scenario),
                });
            }
        }
    }

    fn request_preset(&mut self) {
        match mdl_agents::preset(&self.preset) {
            Some(Ok(scenario)) => self.request(LoadRequest::Scenario {
                source: self.preset.clone(),
                scenario: Box::new(scenario),
            }),
            Some(Err(e)) => self.status = Err(format!("preset {}: {e}", self.preset)),
            // The scenario loader's error lists the presets and names the nearest.
            None => {
                self.status = Err(match mdl_agents::Scenario::load(&self.preset) {
                    Err(e @ mdl_agents::ScenarioError::NotFound { .. }) => e.to_string(),
                    _ => format!("no preset named `{}`", self.preset),
                })
            }
        }
    }

    fn request_path(&mut self) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let path = self.path.trim().to_string();
            match std::fs::read(&path) {
                Ok(bytes) => match LoadRequest::for_file(&path, bytes) {
                    Ok(r) => self.request(r),
                    Err(e) => self.status = Err(e),
                },
                // Not a file: a preset's name typed in, or a misspelt one, which the
                // scenario loader names the nearest preset for.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    match mdl_agents::Scenario::load(&path) {
                        Ok(scenario) => self.request(LoadRequest::Scenario {
                            source: path,
                            scenario: Box::new(scenario),
                        }),
                        Err(e) => self.status = Err(e.to_string()),
                    }
                }
                Err(e) => self.status = Err(format!("cannot read {path}: {e}")),
            }
        }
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

    /// Takes what a load produced and moves time on.
    fn advance(&mut self, ctx: &egui::Context) {
        #[cfg(target_arch = "wasm32")]
        while let Ok(picked) = self.inbox.1.try_recv() {
            match picked {
                Ok(request) => self.request(request),
                Err(e) => self.status = Err(e),
            }
        }
        if let Some(request) = self.deferred.take() {
            if self.status.as_ref().is_ok_and(|s| s.ends_with('…')) {
                match request.load() {
                    Ok(m) => self.install(m),
                    Err(e) => self.status = Err(e),
                }
            }
        }
        if let Some(pending) = &self.pending {
            match pending.result.try_recv() {
                Ok(Ok(Arrival::Mission(m))) => {
                    self.pending = None;
                    self.install(*m);
                }
                Ok(Ok(Arrival::Request(r))) => {
                    self.pending = None;
                    self.request(r);
                }
                Ok(Err(e)) => {
                    self.pending = None;
                    self.status = Err(e);
                }
                // Polled a few times a second, not every frame: the window idles meanwhile.
                Err(mpsc::TryRecvError::Empty) => ctx.request_repaint_after(LOAD_POLL),
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.pending = None;
                    self.status = Err("the mission stopped without a result".into());
                }
            }
        }
        let Some(end) = self.loaded.as_ref().map(|l| l.mission.duration) else {
            return;
        };
        if self.playing {
            let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
            self.time = (self.time + dt * self.speed).min(end);
            if self.time >= end {
                self.playing = false;
            }
            ctx.request_repaint();
        }
        // Clamped to the mission (NaN, which no slider or caller should give, to its start).
        self.time = if self.time.is_nan() {
            0.0
        } else {
            self.time.clamp(0.0, end)
        };
        let (mode, tdt, time, budget) = (self.mode(), self.tdt(), self.time, self.paint_budget);
        let plots = self.panels.plots;
        let Some(l) = &mut self.loaded else { return };
        let robots = l.mission.robots.len().max(1) as u64;
        let mut busy = false;
        let mut painted = 0u64;
        for (i, (track, map)) in l.mission.robots.iter().zip(&mut l.maps).enumerate() {
            // Each robot's own engine: `heading` and `smoothing` weigh by its error model.
            let own = l
                .mission
                .engine(tdt.name(), i)
                .unwrap_or_else(|| tdt.clone());
            map.set_target(track, track.statements_until(time), mode, &own);
            let mut spent = 0u64;
            busy |= map.step_within(&track.painter, budget / robots, &mut spent);
            painted = painted.saturating_add(spent);
        }
        // Score the settled maps whose rows are stale, round robin from where the last frame
        // stopped, until this frame's share of the budget is spent (at least one map a frame).
        let n = l.maps.len();
        let mut spent = 0u64;
        let share = budget / COVERAGE_SHARE_OF_BUDGET;
        for k in 0..n {
            let i = (l.next_score + k) % n;
            let map = &l.maps[i];
            if !map.is_settled() || l.coverage[i].is_some_and(|c| c.version == map.version()) {
                continue;
            }
            if spent > 0 && spent.saturating_add(l.mission.grid.cells() as u64) > share {
                busy = true;
                l.next_score = i;
                break;
            }
            let true_locations = l.mission.robots[i].true_locations.as_deref();
            l.coverage[i] = Some(CoverageRow::score(map, &l.mission.truth, true_locations));
            spent = spent.saturating_add(l.mission.grid.cells() as u64);
            l.next_score = (i + 1) % n;
        }
        // The plots' series get what the map work left of the budget, and only once the maps and
        // their numbers are final, so computing them never slows a scrub or a re-correction.
        if plots && !busy {
            if l.series.is_none() {
                if let Ok(blank) = LocalMap::new(l.mission.grid) {
                    l.series = Some(Series::new(&l.mission, blank, tdt.clone()));
                }
            }
            if let Some(series) = &mut l.series {
                series.set_tdt(&tdt);
                busy |= series.compute(&l.mission, budget.saturating_sub(painted));
            }
        }
        if busy {
            ctx.request_repaint();
        }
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

    fn take_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        let Some(file) = dropped.into_iter().next() else {
            return;
        };
        let name = file.path().display().to_string();
        #[cfg(not(target_arch = "wasm32"))]
        match file
            .bytes()
            .and_then(|bytes| LoadRequest::for_file(&name, bytes))
        {
            Ok(r) => self.request(r),
            Err(e) => self.status = Err(e),
        }
        #[cfg(target_arch = "wasm32")]
        {
            // Browsers read files asynchronously: the request comes back through a channel.
            let (tx, rx) = mpsc::channel();
            self.pending = Some(PendingLoad {
                source: name.clone(),
                result: rx,
                control: None,
                _running: None,
            });
            self.status = Ok(format!("Reading {name}…"));
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let result = match file.bytes_async().await {
                    Ok(bytes) => LoadRequest::for_file(&name, bytes).map(Arrival::Request),
                    Err(e) => Err(format!("cannot read {name}: {e}")),
                };
                let _ = tx.send(result);
                ctx.request_repaint();
            });
        }
    }
}
