//! The viewer's window: sources, controls, the map panels side by side, the statement inspector
//! and the cell read-outs. [`ViewerApp::ui`] draws everything into one `Ui`, so eframe (native and
//! web) and the UI tests drive the same code.

use std::collections::HashMap;
use std::sync::mpsc;

use egui::{Color32, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions, Vec2};
use mdl_agents::Scenario;
use mdl_core::fusion::{AgentId, Fusion};
use mdl_core::metrics::{paper_coverage, position_error};
use mdl_core::paint::PaintMode;
use mdl_core::tdt::{Tdt as _, TdtKind};
use mdl_core::{GlobalMap, LocalMap};

use crate::inspect::{self, PaintedBy};
use crate::mission::Mission;
use crate::pictures;
use crate::timeline::TimedMap;
use mdl_core::math;

/// Cell writes the painter may spend per frame, over all robots: a few milliseconds of painting
/// on one core, so playing and scrubbing stay smooth on a 1000 × 1000 map.
pub const DEFAULT_PAINT_BUDGET: u64 = 6_000_000;

/// Cells of coverage arithmetic per frame, as a fraction of the paint budget: scoring a map reads
/// each cell three times (map, known, truth), so a third of the paint budget (two 1000 × 1000 maps
/// a frame) costs about as much as the painting. Rows not refreshed in a frame wait for the next.
const COVERAGE_SHARE_OF_BUDGET: u64 = 3;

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

fn robot_colour(i: usize) -> Color32 {
    ROBOT_COLOURS[i % ROBOT_COLOURS.len()]
}

/// What to load.
pub enum LoadRequest {
    Scenario {
        source: String,
        scenario: Box<Scenario>,
    },
    ScenarioText {
        source: String,
        text: String,
    },
    Recording {
        source: String,
        bytes: Vec<u8>,
    },
}

impl LoadRequest {
    /// Runs or reads the mission. Errors are for the user: a bad file, a bad scenario.
    pub fn load(self) -> Result<Mission, String> {
        match self {
            LoadRequest::Scenario { source, scenario } => Mission::run(&source, *scenario),
            LoadRequest::ScenarioText { source, text } => {
                let scenario =
                    Scenario::from_toml_str(&text).map_err(|e| format!("{source}: {e}"))?;
                Mission::run(&source, scenario)
            }
            LoadRequest::Recording { source, bytes } => crate::recording::read(&source, &bytes),
        }
    }

    /// A request for the file `name` with contents `bytes`, chosen by its extension.
    pub fn for_file(name: &str, bytes: Vec<u8>) -> Result<LoadRequest, String> {
        let lower = name.to_ascii_lowercase();
        if lower.ends_with(".mcap") {
            Ok(LoadRequest::Recording {
                source: name.to_string(),
                bytes,
            })
        } else if lower.ends_with(".toml") {
            let text = String::from_utf8(bytes)
                .map_err(|_| format!("{name} is not UTF-8 text, so not a scenario file"))?;
            Ok(LoadRequest::ScenarioText {
                source: name.to_string(),
                text,
            })
        } else {
            Err(format!(
                "{name}: open a scenario (.toml) or a recording (.mcap)"
            ))
        }
    }
}

/// Which panels are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Panels {
    pub environment: bool,
    pub local: bool,
    pub global: bool,
    pub coverage: bool,
    pub statements: bool,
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

/// Coverage numbers of one robot's local map at the scrubbed time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageRow {
    pub version: u64,
    pub paper_coverage: f64,
    pub known_cells: usize,
    pub agreeing_cells: usize,
    /// The statements' position error (mdl-core's `metrics::position_error`) of the log as it
    /// stands at the scrubbed time, in the shown mode: mean distance, world units, from where the
    /// log places each statement to where the robot truly was. `None` without ground truth (an
    /// older recording) or before any statement with a location.
    pub position_error: Option<f64>,
}

impl CoverageRow {
    /// Scores the shown map of `map` against the truth: Cov from mdl-core, and in one pass the
    /// known cells and those agreeing with the truth (as the coverage map colours them); and the
    /// position error of the log behind it against the first `log.len()` of `true_locations`.
    fn score(
        map: &TimedMap,
        truth: &mdl_core::TruthGrid,
        true_locations: Option<&[[f64; 2]]>,
    ) -> CoverageRow {
        let view = map.map().view();
        let (mut known, mut agreeing) = (0usize, 0usize);
        for ((&b1, &b2), &e) in view.occupancy.iter().zip(view.known).zip(&truth.occupied) {
            if b2 != 0 {
                known += 1;
                agreeing += usize::from(mdl_core::grid::cell_agrees(b1, e));
            }
        }
        CoverageRow {
            version: map.version(),
            paper_coverage: paper_coverage(view, truth).unwrap_or(f64::NAN),
            known_cells: known,
            agreeing_cells: agreeing,
            position_error: true_locations
                .and_then(|t| t.get(..map.log().len()))
                .and_then(|t| position_error(map.log(), t, map.mode()).ok().flatten()),
        }
    }
}

/// A cell under the pointer or clicked, in one panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum PanelKind {
    Environment,
    Local,
    Global,
    Coverage,
}

/// The cells the selected statement painted, keyed by (robot, statement, map version and mode),
/// with its texture once drawn.
type Footprint = ((usize, usize, u64), LocalMap, Option<TextureHandle>);

/// A loaded mission and everything derived from it.
struct Loaded {
    mission: Mission,
    maps: Vec<TimedMap>,
    coverage: Vec<Option<CoverageRow>>,
    textures: HashMap<(PanelKind, usize), (u64, TextureHandle)>,
    footprint: Option<Footprint>,
    global: Option<(Vec<u64>, GlobalMap)>,
    /// The robot whose coverage row is refreshed first next frame.
    next_score: usize,
}

/// An instant or a span of mission clock as the viewer prints it: seconds, to the millisecond.
fn seconds_text(s: f64) -> String {
    format!("{s:.3} s")
}

/// The viewer's state.
pub struct ViewerApp {
    preset: String,
    path: String,
    status: Result<String, String>,
    pending: Option<mpsc::Receiver<Result<Mission, String>>>,
    /// On the web the mission runs on this thread: the request waits one frame so "running…" shows.
    deferred: Option<LoadRequest>,
    loaded: Option<Loaded>,
    /// The scrubbed instant, seconds of mission clock.
    time: f64,
    playing: bool,
    /// Seconds of mission clock per second of playback.
    speed: f64,
    corrections: bool,
    tdt_name: String,
    pub panels: Panels,
    local_robot: usize,
    global_robot: usize,
    coverage_robot: usize,
    inspector_robot: usize,
    filter: String,
    selected: Option<usize>,
    provenance: Option<(usize, (u32, u32), Vec<PaintedBy>)>,
    hover: Option<(PanelKind, (u32, u32))>,
    view: HashMap<PanelKind, PanZoom>,
    paint_budget: u64,
    /// Whether loads run on a worker thread (native) or on the UI thread (web, tests).
    background_loads: bool,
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
            paint_budget: DEFAULT_PAINT_BUDGET,
            background_loads: !cfg!(target_arch = "wasm32"),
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
            Some(path) => {
                app.path = path.to_string();
                app.request_path();
            }
        }
        app
    }

    /// Loads on the UI thread (for tests: no worker thread to wait for).
    pub fn with_foreground_loads(mut self) -> Self {
        self.background_loads = false;
        self
    }

    pub fn with_paint_budget(mut self, budget: u64) -> Self {
        self.paint_budget = budget.max(1);
        self
    }

    pub fn mission(&self) -> Option<&Mission> {
        self.loaded.as_ref().map(|l| &l.mission)
    }

    pub fn is_loading(&self) -> bool {
        self.pending.is_some() || self.deferred.is_some()
    }

    /// The scrubbed instant, seconds of mission clock.
    pub fn time(&self) -> f64 {
        self.time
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

    pub fn request(&mut self, request: LoadRequest) {
        self.status = Ok("Running the mission…".into());
        if self.background_loads {
            let (tx, rx) = mpsc::channel();
            self.pending = Some(rx);
            #[cfg(not(target_arch = "wasm32"))]
            std::thread::spawn(move || {
                let _ = tx.send(request.load());
            });
            #[cfg(target_arch = "wasm32")]
            {
                let _ = tx.send(request.load());
            }
        } else {
            self.deferred = Some(request);
        }
    }

    fn request_preset(&mut self) {
        match mdl_agents::preset(&self.preset) {
            Some(Ok(scenario)) => self.request(LoadRequest::Scenario {
                source: self.preset.clone(),
                scenario: Box::new(scenario),
            }),
            Some(Err(e)) => self.status = Err(format!("preset {}: {e}", self.preset)),
            None => self.status = Err(format!("no preset named `{}`", self.preset)),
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
            mission,
            textures: HashMap::new(),
            footprint: None,
            global: None,
            next_score: 0,
        });
    }

    /// Takes what a load produced and moves time on.
    fn advance(&mut self, ctx: &egui::Context) {
        if let Some(request) = self.deferred.take() {
            if self.status.as_ref().is_ok_and(|s| s.ends_with('…')) && !self.background_loads {
                match request.load() {
                    Ok(m) => self.install(m),
                    Err(e) => self.status = Err(e),
                }
            }
        }
        if let Some(rx) = &self.pending {
            match rx.try_recv() {
                Ok(Ok(m)) => {
                    self.pending = None;
                    self.install(m);
                }
                Ok(Err(e)) => {
                    self.pending = None;
                    self.status = Err(e);
                }
                Err(mpsc::TryRecvError::Empty) => ctx.request_repaint(),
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
        let Some(l) = &mut self.loaded else { return };
        let robots = l.mission.robots.len().max(1) as u64;
        let mut busy = false;
        for (track, map) in l.mission.robots.iter().zip(&mut l.maps) {
            map.set_target(track, track.statements_until(time), mode, &tdt);
            busy |= map.step(&track.painter, budget / robots);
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
        if busy {
            ctx.request_repaint();
        }
    }

    /// Draws the whole viewer.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.take_dropped_files(&ctx);
        self.advance(&ctx);
        egui::Panel::top("sources").show(ui, |ui| self.sources_ui(ui));
        egui::Panel::top("time").show(ui, |ui| self.time_ui(ui));
        egui::Panel::left("panels")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_ui(ui));
            });
        egui::Panel::bottom("cell")
            .resizable(true)
            .default_size(120.0)
            .show(ui, |ui| self.cell_ui(ui));
        egui::CentralPanel::default().show(ui, |ui| self.panels_ui(ui));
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
            // Browsers read files asynchronously: the bytes come back through a channel.
            let (tx, rx) = mpsc::channel();
            self.pending = Some(rx);
            self.status = Ok(format!("Reading {name}…"));
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let result = match file.bytes_async().await {
                    Ok(bytes) => LoadRequest::for_file(&name, bytes).and_then(LoadRequest::load),
                    Err(e) => Err(format!("cannot read {name}: {e}")),
                };
                let _ = tx.send(result);
                ctx.request_repaint();
            });
        }
    }

    fn sources_ui(&mut self, ui: &mut egui::Ui) {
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
            ui.separator();
            ui.weak("or drop a .toml scenario or .mcap recording here");
        });
        match &self.status {
            Ok(s) => ui.label(s),
            Err(e) => ui.colored_label(Color32::from_rgb(200, 30, 30), format!("Error: {e}")),
        };
    }

    fn time_ui(&mut self, ui: &mut egui::Ui) {
        let Some(end) = self.loaded.as_ref().map(|l| l.mission.duration) else {
            ui.label("No mission loaded.");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                if !self.playing && self.time >= end {
                    self.time = 0.0;
                }
                self.playing = !self.playing;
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
            if done < want {
                ui.weak(format!("repainting {done} / {want} statements…"));
            }
        }
    }

    fn side_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Panels");
        ui.checkbox(&mut self.panels.environment, "Environment");
        ui.checkbox(&mut self.panels.local, "Local map");
        ui.checkbox(&mut self.panels.global, "Global map");
        ui.checkbox(&mut self.panels.coverage, "Coverage map");
        ui.checkbox(&mut self.panels.statements, "Statements");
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

    fn panels_ui(&mut self, ui: &mut egui::Ui) {
        if self.loaded.is_none() {
            ui.centered_and_justified(|ui| ui.label("Nothing to show yet."));
            return;
        }
        let mut shown = Vec::new();
        let p = self.panels;
        if p.environment {
            shown.push(Some(PanelKind::Environment));
        }
        if p.local {
            shown.push(Some(PanelKind::Local));
        }
        if p.global {
            shown.push(Some(PanelKind::Global));
        }
        if p.coverage {
            shown.push(Some(PanelKind::Coverage));
        }
        if p.statements {
            shown.push(None);
        }
        if shown.is_empty() {
            ui.label("Every panel is switched off (see Panels on the left).");
            return;
        }
        self.hover = None;
        ui.columns(shown.len(), |cols| {
            for (col, kind) in cols.iter_mut().zip(shown) {
                match kind {
                    Some(kind) => self.map_panel(col, kind),
                    None => self.statements_ui(col),
                }
            }
        });
    }

    /// A robot chooser named by the panel title `title` (for screen readers and UI tests).
    fn robot_picker(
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

    fn map_panel(&mut self, ui: &mut egui::Ui, kind: PanelKind) {
        let robots = self.loaded.as_ref().map_or(0, |l| l.mission.robots.len());
        ui.horizontal(|ui| match kind {
            PanelKind::Environment => {
                ui.strong("Environment");
            }
            PanelKind::Local => {
                let title = ui.strong("Local map");
                Self::robot_picker(ui, &title, "local robot", robots, &mut self.local_robot);
                ui.weak(if self.corrections { "corrected" } else { "raw" });
            }
            PanelKind::Global => {
                let title = ui.strong("Global map");
                Self::robot_picker(ui, &title, "global robot", robots, &mut self.global_robot);
            }
            PanelKind::Coverage => {
                let title = ui.strong("Coverage");
                Self::robot_picker(
                    ui,
                    &title,
                    "coverage robot",
                    robots,
                    &mut self.coverage_robot,
                );
            }
        });
        let robot = match kind {
            PanelKind::Environment => 0,
            PanelKind::Local => self.local_robot,
            PanelKind::Global => self.global_robot,
            PanelKind::Coverage => self.coverage_robot,
        };
        if kind == PanelKind::Global {
            let note = self.global_caption().unwrap_or_default();
            ui.weak(note);
        }
        let Some(texture) = self.texture(ui.ctx(), kind, robot) else {
            return;
        };
        let Some(l) = &self.loaded else { return };
        let grid = l.mission.grid;
        let mut pz = self.view.get(&kind).copied().unwrap_or_default();
        let size = ui.available_size();
        let (response, painter) = ui.allocate_painter(size, Sense::click_and_drag());
        let rect = response.rect;
        // Fit the grid into the panel, then apply the panel's own zoom and pan.
        let fit = (rect.width() / grid.width as f32).min(rect.height() / grid.height as f32);
        if response.dragged() {
            pz.pan += response.drag_delta();
        }
        if response.double_clicked() {
            pz = PanZoom::default();
        }
        let image_rect = |pz: &PanZoom| {
            let s = fit * pz.zoom;
            let img = Vec2::new(grid.width as f32 * s, grid.height as f32 * s);
            Rect::from_center_size(rect.center() + pz.pan, img)
        };
        if let Some(pointer) = response.hover_pos() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y + (i.zoom_delta() - 1.0) * 200.0);
            if scroll != 0.0 {
                let before = image_rect(&pz);
                let factor = (scroll * 0.003).exp();
                let zoom = (pz.zoom * factor).clamp(0.2, 200.0);
                let k = zoom / pz.zoom;
                // Keep the point under the pointer fixed.
                let centre = before.center();
                let new_centre = pointer + (centre - pointer) * k;
                pz.zoom = zoom;
                pz.pan += new_centre - centre;
            }
        }
        let img = image_rect(&pz);
        let painter = painter.with_clip_rect(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(40));
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        painter.image(texture.id(), img, uv, Color32::WHITE);
        let cell_px = img.width() / grid.width as f32;
        let to_screen = |x: f64, y: f64| {
            Pos2::new(
                img.min.x + ((x - grid.origin_x) / grid.resolution) as f32 * cell_px,
                img.max.y - ((y - grid.origin_y) / grid.resolution) as f32 * cell_px,
            )
        };
        let cell_at = |p: Pos2| -> Option<(u32, u32)> {
            let fx = ((p.x - img.min.x) / cell_px).floor();
            let fy = ((img.max.y - p.y) / cell_px).floor();
            (fx >= 0.0 && fy >= 0.0 && fx < grid.width as f32 && fy < grid.height as f32)
                .then_some((fx as u32, fy as u32))
        };
        self.overlays(&painter, kind, robot, &to_screen, cell_px);
        if let Some(cell) = response.hover_pos().and_then(cell_at) {
            self.hover = Some((kind, cell));
            let (x, y) = grid.cell_center(cell.0, cell.1);
            let half = cell_px.max(2.0) / 2.0;
            painter.rect_stroke(
                Rect::from_center_size(to_screen(x, y), Vec2::splat(half * 2.0)),
                0.0,
                Stroke::new(1.0, Color32::YELLOW),
                egui::StrokeKind::Outside,
            );
        }
        if response.clicked() {
            if let Some(cell) = response.interact_pointer_pos().and_then(cell_at) {
                self.click_cell(kind, robot, cell);
            }
        }
        self.view.insert(kind, pz);
    }

    fn global_caption(&self) -> Option<String> {
        let l = self.loaded.as_ref()?;
        let k = self.global_robot;
        if self.time >= l.mission.duration && l.mission.robots.get(k)?.global_at_end.is_some() {
            Some(format!("robot {k}'s own global map at the mission's end"))
        } else {
            Some(format!(
                "Γ of the local maps at this time of robot {k} and the robots it had heard from"
            ))
        }
    }

    /// The texture of a panel, refreshed when what it shows changed.
    fn texture(
        &mut self,
        ctx: &egui::Context,
        kind: PanelKind,
        robot: usize,
    ) -> Option<TextureHandle> {
        let time = self.time;
        let l = self.loaded.as_mut()?;
        let mission = &l.mission;
        let version = match kind {
            PanelKind::Environment => 0,
            PanelKind::Local | PanelKind::Coverage => l.maps.get(robot)?.version(),
            PanelKind::Global => {
                let heard: Vec<u64> = (0..mission.robots.len())
                    .map(|j| {
                        if mission.heard_from(robot as u32, j as u32, time) {
                            l.maps[j].version() + 1
                        } else {
                            0
                        }
                    })
                    .chain([robot as u64, u64::from(time >= mission.duration)])
                    .collect();
                if l.global.as_ref().is_none_or(|(key, _)| *key != heard) {
                    let global = match &mission.robots[robot].global_at_end {
                        Some(g) if time >= mission.duration => g.clone(),
                        _ => {
                            let maps: Vec<(AgentId, &LocalMap)> = heard
                                .iter()
                                .take(mission.robots.len())
                                .enumerate()
                                .filter(|(_, v)| **v != 0)
                                .map(|(j, _)| (AgentId(j as u32), l.maps[j].map()))
                                .collect();
                            // The maps share the mission's grid, so fusing them cannot fail on a
                            // mission that opened; if it did, show nothing rather than panic.
                            Fusion::new()
                                .fuse(mission.grid, &maps)
                                .or_else(|_| GlobalMap::new(mission.grid))
                                .ok()?
                        }
                    };
                    l.global = Some((heard.clone(), global));
                }
                let mut h = std::collections::hash_map::DefaultHasher::new();
                std::hash::Hash::hash(&heard, &mut h);
                std::hash::Hasher::finish(&h)
            }
        };
        if let Some((v, tex)) = l.textures.get(&(kind, robot)) {
            if *v == version {
                return Some(tex.clone());
            }
        }
        let image = match kind {
            PanelKind::Environment => pictures::truth_image(&mission.truth),
            PanelKind::Local => pictures::map_image(l.maps[robot].map().view()),
            PanelKind::Coverage => {
                pictures::coverage_image(l.maps[robot].map().view(), &mission.truth)
            }
            PanelKind::Global => pictures::map_image(l.global.as_ref()?.1.view()),
        };
        let name = format!("{kind:?} {robot}");
        let tex = match l.textures.remove(&(kind, robot)) {
            Some((_, mut tex)) => {
                tex.set(image, TextureOptions::NEAREST);
                tex
            }
            None => ctx.load_texture(name, image, TextureOptions::NEAREST),
        };
        l.textures.insert((kind, robot), (version, tex.clone()));
        Some(tex)
    }

    fn overlays(
        &mut self,
        painter: &egui::Painter,
        kind: PanelKind,
        robot: usize,
        to_screen: &dyn Fn(f64, f64) -> Pos2,
        cell_px: f32,
    ) {
        let time = self.time;
        let mode = self.mode();
        let selected = self.selected;
        let inspector = self.inspector_robot;
        let Some(l) = &mut self.loaded else { return };
        let mission = &l.mission;
        let px_per_unit = cell_px / mission.grid.resolution as f32;
        match kind {
            PanelKind::Environment => {
                for t in mission.terrain() {
                    let r = Rect::from_two_pos(to_screen(t.x0, t.y0), to_screen(t.x1, t.y1));
                    painter.rect_filled(r, 0.0, pictures::TERRAIN);
                    painter.text(
                        r.center(),
                        egui::Align2::CENTER_CENTER,
                        format!("traction {:.2}", t.traction),
                        egui::FontId::proportional(11.0),
                        Color32::from_rgb(90, 50, 0),
                    );
                }
                for (id, x, y) in mission.waypoints_until(time) {
                    let p = to_screen(x, y);
                    let s = 5.0;
                    painter.add(egui::Shape::convex_polygon(
                        vec![
                            p + Vec2::new(0.0, -s),
                            p + Vec2::new(s, 0.0),
                            p + Vec2::new(0.0, s),
                            p + Vec2::new(-s, 0.0),
                        ],
                        Color32::from_rgb(255, 170, 0),
                        Stroke::new(1.0, Color32::BLACK),
                    ));
                    painter.text(
                        p + Vec2::new(6.0, -6.0),
                        egui::Align2::LEFT_BOTTOM,
                        format!("w{id}"),
                        egui::FontId::proportional(11.0),
                        Color32::from_rgb(160, 90, 0),
                    );
                }
                for (i, track) in mission.robots.iter().enumerate() {
                    let colour = robot_colour(i);
                    let upto = track.samples_until(time);
                    let truth: Vec<Pos2> = track.path[..upto]
                        .iter()
                        .map(|p| to_screen(p.true_pose.x, p.true_pose.y))
                        .collect();
                    let believed: Vec<Pos2> = track.path[..upto]
                        .iter()
                        .map(|p| to_screen(p.believed.x, p.believed.y))
                        .collect();
                    painter.add(egui::Shape::line(truth, Stroke::new(2.0, colour)));
                    painter.add(egui::Shape::dashed_line(
                        &believed,
                        Stroke::new(1.5, colour.gamma_multiply(0.8)),
                        6.0,
                        4.0,
                    ));
                    if let Some(p) = track.pose_at(time) {
                        let radius = track.spec.configs.first().map_or(1.0, |c| c.radius);
                        let r = (radius as f32 * px_per_unit).max(3.0);
                        let c = to_screen(p.true_pose.x, p.true_pose.y);
                        painter.circle(c, r, colour.gamma_multiply(0.5), Stroke::new(1.5, colour));
                        let (s, co) = math::sin_cos(p.true_pose.heading);
                        painter.line_segment(
                            [c, c + Vec2::new(co as f32, -s as f32) * r],
                            Stroke::new(2.0, Color32::BLACK),
                        );
                        let b = to_screen(p.believed.x, p.believed.y);
                        painter.circle_stroke(b, r, Stroke::new(1.0, colour));
                    }
                }
                if let Some(m) = selected.and_then(|s| mission.robots.get(inspector)?.log.get(s)) {
                    if let Some(loc) = m.position.location {
                        painter.circle_stroke(
                            to_screen(loc.x, loc.y),
                            6.0,
                            Stroke::new(2.0, pictures::HIGHLIGHT),
                        );
                    }
                }
            }
            PanelKind::Local => {
                if let (Some(s), true) = (selected, robot == inspector) {
                    let map = &l.maps[robot];
                    let key = (robot, s, map.version() ^ (mode as u64) << 60);
                    if l.footprint.as_ref().is_none_or(|f| f.0 != key) {
                        let track = &mission.robots[robot];
                        l.footprint =
                            inspect::footprint(&track.painter, map.log(), s, mode, mission.grid)
                                .map(|m| (key, m, None));
                    }
                    if let Some((_, fp, tex)) = &mut l.footprint {
                        let tex = tex.get_or_insert_with(|| {
                            painter.ctx().load_texture(
                                "footprint",
                                pictures::footprint_image(fp.view()),
                                TextureOptions::NEAREST,
                            )
                        });
                        let g = mission.grid;
                        let (x1, y1) = g.far_corner();
                        let r = Rect::from_two_pos(
                            to_screen(g.origin_x, g.origin_y),
                            to_screen(x1, y1),
                        );
                        painter.image(
                            tex.id(),
                            r,
                            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                            Color32::WHITE,
                        );
                    }
                }
                if let Some(p) = mission.believed_at(robot, time) {
                    painter.circle_stroke(
                        to_screen(p.x, p.y),
                        4.0,
                        Stroke::new(2.0, robot_colour(robot)),
                    );
                }
                if let Some((r, cell, _)) = &self.provenance {
                    if *r == robot {
                        let (x, y) = mission.grid.cell_center(cell.0, cell.1);
                        painter.circle_stroke(
                            to_screen(x, y),
                            5.0,
                            Stroke::new(2.0, Color32::YELLOW),
                        );
                    }
                }
            }
            PanelKind::Global | PanelKind::Coverage => {}
        }
    }

    fn click_cell(&mut self, kind: PanelKind, robot: usize, cell: (u32, u32)) {
        let mode = self.mode();
        let Some(l) = &self.loaded else { return };
        // Provenance is about a local map: the clicked one, or the coverage panel's.
        let robot = match kind {
            PanelKind::Local | PanelKind::Coverage => robot,
            PanelKind::Environment | PanelKind::Global => self.local_robot,
        };
        let track = &l.mission.robots[robot];
        let map = &l.maps[robot];
        let entries = inspect::provenance(
            &track.painter,
            map.log(),
            map.log().len(),
            mode,
            &l.mission.grid,
            cell,
        );
        self.provenance = Some((robot, cell, entries));
    }

    fn cell_ui(&mut self, ui: &mut egui::Ui) {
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
            egui::ScrollArea::vertical()
                .id_salt("provenance")
                .show(ui, |ui| {
                    for e in entries {
                        let cf = e
                            .correction
                            .map_or("raw".to_string(), inspect::correction_summary);
                        let value = if e.value >= 128 { "occupied" } else { "free" };
                        let text = format!(
                            "#{} t={} {} → {value}; CorFac {cf}",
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
                });
            if let Some(p) = pick {
                self.inspector_robot = *robot;
                self.selected = Some(p);
            }
        }
    }

    fn statements_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else { return };
        let robots = l.mission.robots.len();
        ui.horizontal(|ui| {
            let title = ui.strong("Statements");
            Self::robot_picker(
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
                egui::TextEdit::singleline(&mut self.filter).hint_text("move, sonar, waypoint…"),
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

fn swatch(ui: &mut egui::Ui, colour: Color32, text: &str) {
    ui.horizontal(|ui| {
        let (rect, _) = ui.allocate_exact_size(Vec2::splat(12.0), Sense::hover());
        ui.painter().rect_filled(rect, 2.0, colour);
        ui.painter().rect_stroke(
            rect,
            2.0,
            Stroke::new(1.0, Color32::GRAY),
            egui::StrokeKind::Inside,
        );
        ui.label(text);
    });
}

fn legend(ui: &mut egui::Ui) {
    ui.label("Local, global maps");
    swatch(ui, pictures::FREE, "free");
    swatch(
        ui,
        pictures::OCCUPIED_COLOUR,
        "occupied (fused: grey levels)",
    );
    swatch(ui, pictures::UNKNOWN, "unknown");
    swatch(ui, pictures::HIGHLIGHT, "painted by the selected statement");
    ui.label("Coverage (Fig. 46)");
    swatch(ui, pictures::AGREE, "agrees with the truth");
    swatch(ui, pictures::DISAGREE, "disagrees with the truth");
    swatch(ui, pictures::COVERAGE_UNKNOWN, "unknown");
    ui.label("Environment");
    swatch(ui, pictures::OCCUPIED_COLOUR, "obstacle (truth)");
    swatch(ui, pictures::TERRAIN, "terrain patch");
    swatch(ui, Color32::from_rgb(255, 170, 0), "waypoint");
    ui.label("Paths: solid true, dashed believed; filled disc true pose, ring believed pose.");
}
