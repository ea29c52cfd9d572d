//! `mdlview`: the viewer as a desktop program (`mdlview [PRESET | SCENARIO.toml | RECORDING.mcap]`)
//! and, built for wasm32 by trunk, as a web page drawing into the canvas `mdl_viewer_canvas`: it
//! opens what its address names (`?scenario=PRESET-or-URL`, `?recording=URL`, `#PRESET`;
//! docs/viewer.md) and runs missions in the mission worker (`mdlworker`).

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    let arg = std::env::args().nth(1);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title("mdlview"),
        ..Default::default()
    };
    eframe::run_native(
        "mdlview",
        options,
        Box::new(move |_cc| Ok(Box::new(mdl_viewer::ViewerApp::from_arg(arg.as_deref())))),
    )
}

/// The page's address: its query's parameters, decoded, and its hash.
#[cfg(target_arch = "wasm32")]
fn address(window: &web_sys::Window) -> (Vec<(String, String)>, String) {
    use wasm_bindgen::JsCast as _;
    let location = window.location();
    let search = location.search().unwrap_or_default();
    let mut params = Vec::new();
    if let Ok(query) = web_sys::UrlSearchParams::new_with_str(&search) {
        if let Ok(Some(entries)) = js_sys::try_iter(&query) {
            for entry in entries.flatten() {
                if let Ok(pair) = entry.dyn_into::<js_sys::Array>() {
                    let text = |k: u32| pair.get(k).as_string().unwrap_or_default();
                    params.push((text(0), text(1)));
                }
            }
        }
    }
    (params, location.hash().unwrap_or_default())
}

/// The viewer in the page. With `?figures=URL` it also gathers every figure it shows of the
/// mission (corrected, then raw) and reports them ([`mdl_viewer::app::web::publish_report`]), with
/// what the page's long-task observer saw, for scripts/test-viewer.sh's one-truth check; with
/// `?timing=URL` it reports only the latter, once the mission is shown and its maps final (or
/// the load cancelled: `?cancel_at=SECONDS` presses Cancel once the mission clock has got there).
#[cfg(target_arch = "wasm32")]
struct WebViewer {
    app: mdl_viewer::ViewerApp,
    /// Where to post the report and, for `?figures`, the collector; `None` once reported or
    /// when the address asks for neither.
    report: Option<(String, Option<mdl_viewer::app::FigureCollector>)>,
    /// Page times (ms) the report names: the first frame, and the first frame with the mission
    /// shown.
    marks: Vec<(&'static str, f64)>,
    /// With `?cancel_at=SECONDS` (for the test): the mission clock at which the page presses
    /// Cancel, as the button does.
    cancel_at: Option<f64>,
    /// The longest the viewer's own frame (`ViewerApp::ui`, without drawing on the GPU) took,
    /// ms: while loading, and after.
    longest_ui: [f64; 2],
}

#[cfg(target_arch = "wasm32")]
impl eframe::App for WebViewer {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        use mdl_viewer::app::{web, Collected};
        let started = web::page_time_ms();
        self.app.ui(ui);
        let took = web::page_time_ms() - started;
        let slot = usize::from(!self.app.is_loading());
        self.longest_ui[slot] = self.longest_ui[slot].max(took);
        let Some((url, collector)) = &mut self.report else {
            return;
        };
        if self.marks.is_empty() {
            self.marks.push(("first_frame_ms", web::page_time_ms()));
        }
        if let (Some(at), Some((clock, _))) = (self.cancel_at, self.app.load_progress()) {
            if clock >= at {
                self.app.cancel_load();
                self.cancel_at = None;
                self.marks.push(("cancelled_ms", web::page_time_ms()));
            }
        }
        if self.marks.len() == 1 && !self.app.is_loading() {
            self.marks.push(("shown_ms", web::page_time_ms()));
        }
        let polled = match collector {
            Some(collector) => collector.poll(&mut self.app),
            None if self.app.is_loading() => Collected::Waiting,
            None => match self.app.error() {
                Some(e) => Collected::Failed(e.to_string()),
                None if self.app.is_settled() => Collected::Done(Vec::new()),
                None => Collected::Waiting,
            },
        };
        let (figures, error) = match polled {
            Collected::Waiting => {
                // While a mission runs the viewer polls it a few times a second itself.
                if !self.app.is_loading() {
                    ui.ctx().request_repaint();
                }
                return;
            }
            Collected::Done(figures) => (figures, None),
            Collected::Failed(e) => (Vec::new(), Some(e)),
        };
        let mut report = serde_json::json!({
            "figures": figures.iter().map(|f| f.to_json()).collect::<Vec<_>>(),
            "error": error,
            "long_tasks": web::long_tasks(),
            "done_ms": web::page_time_ms(),
        });
        report["status"] = self.app.status().into();
        report["longest_ui_ms_loading"] = self.longest_ui[0].into();
        report["longest_ui_ms_shown"] = self.longest_ui[1].into();
        for (mark, ms) in &self.marks {
            report[*mark] = (*ms).into();
        }
        web::publish_report(&report.to_string(), url);
        self.report = None;
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use mdl_viewer::app::{address_request, AddressRequest};
    use wasm_bindgen::JsCast as _;
    wasm_bindgen_futures::spawn_local(async {
        let Some(window) = web_sys::window() else {
            return;
        };
        let canvas = window
            .document()
            .and_then(|d| d.get_element_by_id("mdl_viewer_canvas"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok());
        let Some(canvas) = canvas else {
            web_sys::console::error_1(&"index.html has no canvas `mdl_viewer_canvas`".into());
            return;
        };
        let (params, hash) = address(&window);
        let param = |key: &str| {
            params
                .iter()
                .rev()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.clone())
        };
        let report = match (param("figures"), param("timing")) {
            (Some(url), _) => Some((url, Some(mdl_viewer::app::FigureCollector::new()))),
            (None, Some(url)) => Some((url, None)),
            (None, None) => None,
        };
        // `?worker=0`: the mission runs on the page's thread, as before the worker (to compare).
        let cancel_at = param("cancel_at").and_then(|v| v.parse::<f64>().ok());
        let page_thread = param("worker").is_some_and(|v| matches!(v.as_str(), "0" | "off" | "no"));
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(move |cc| {
                    let mut app = mdl_viewer::ViewerApp::default();
                    if page_thread {
                        app = app.with_foreground_loads();
                    }
                    // The page opens on a preset so a visitor sees maps at once.
                    match address_request(&params, &hash) {
                        Ok(Some(AddressRequest::Preset(name))) => app.open_preset(&name),
                        Ok(Some(AddressRequest::ScenarioUrl(url))) => {
                            app.fetch(&cc.egui_ctx, &url, false)
                        }
                        Ok(Some(AddressRequest::RecordingUrl(url))) => {
                            app.fetch(&cc.egui_ctx, &url, true)
                        }
                        Ok(None) => app.open_preset("exp2-2robots-full"),
                        Err(e) => app.show_error(e),
                    }
                    Ok(Box::new(WebViewer {
                        app,
                        report,
                        marks: Vec::new(),
                        cancel_at,
                        longest_ui: [0.0; 2],
                    }))
                }),
            )
            .await;
        if let Err(e) = started {
            web_sys::console::error_1(&e);
        }
    });
}
