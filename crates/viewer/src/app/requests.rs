//! Loading: a request for a scenario or a recording, run or read away from the frame (a worker
//! thread natively, the mission worker or a browser task on the web) with its progress and
//! Cancel, and what a finished load hands over; files dropped on the window become requests.
//! Split from the viewer's state because it is the one part that deals with threads, channels
//! and the browser.

use super::*;

/// How often the window is redrawn while a load runs elsewhere, to move its progress bar and pick
/// up its result: often enough to look live, rarely enough to leave the cores to the mission.
pub(super) const LOAD_POLL: Duration = Duration::from_millis(100);

/// What a load under way comes to: the mission, or (a file read or fetched in the browser) what
/// to load next.
pub(super) enum Arrival {
    Mission(Box<Mission>),
    // Only the browser reads files and addresses asynchronously.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    Request(LoadRequest),
}

/// A file picked in the browser, read: what to load, or why it cannot be.
#[cfg(target_arch = "wasm32")]
pub(super) type Picked = Result<LoadRequest, String>;

/// A load under way on a worker thread (native), in the mission worker (web) or in a browser
/// task (a file being read or fetched, web).
pub(super) struct PendingLoad {
    /// Where the mission comes from, for the status line.
    pub(super) source: String,
    /// What the load ends with.
    pub(super) result: mpsc::Receiver<Result<Arrival, String>>,
    /// A running mission's clock and stop flag; `None` for a recording being read.
    pub(super) control: Option<Arc<RunControl>>,
    /// What runs it, if it must be stopped when the load is dropped (cancelled or superseded): the
    /// browser's mission worker, terminated on drop.
    pub(super) _running: Option<Box<dyn std::any::Any>>,
}

impl ViewerApp {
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
    pub(super) fn request_superseded(&mut self) {
        if let Some(control) = self.pending.take().and_then(|p| p.control) {
            control.cancel();
        }
        self.deferred = None;
    }

    /// Starts `request` in the browser: a mission in the mission worker, off the page's thread;
    /// a recording (or a mission when no worker can be started) on the page's thread next frame.
    #[cfg(target_arch = "wasm32")]
    pub(super) fn request_in_browser(&mut self, request: LoadRequest) {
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

    pub(super) fn request_preset(&mut self) {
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

    pub(super) fn request_path(&mut self) {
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

    /// Takes what a load produced and moves time on.
    pub(super) fn advance(&mut self, ctx: &egui::Context) {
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

    pub(super) fn take_dropped_files(&mut self, ctx: &egui::Context) {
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
            // Browsers read files asynchronously.
            let status = format!("Reading {name}…");
            self.in_browser_task(ctx, name.clone(), status, async move {
                match file.bytes_async().await {
                    Ok(bytes) => LoadRequest::for_file(&name, bytes).map(Arrival::Request),
                    Err(e) => Err(format!("cannot read {name}: {e}")),
                }
            });
        }
    }

    /// Waits for `task` (a file read, a fetch) in a browser task: meanwhile the source bar shows
    /// `status` and Cancel, and a frame takes what it comes to as it takes a finished mission.
    #[cfg(target_arch = "wasm32")]
    pub(super) fn in_browser_task(
        &mut self,
        ctx: &egui::Context,
        source: String,
        status: String,
        task: impl std::future::Future<Output = Result<Arrival, String>> + 'static,
    ) {
        let (tx, rx) = mpsc::channel();
        self.pending = Some(PendingLoad {
            source,
            result: rx,
            control: None,
            _running: None,
        });
        self.status = Ok(status);
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let _ = tx.send(task.await);
            ctx.request_repaint();
        });
    }
}
