//! `mdlview`: the viewer as a desktop program (`mdlview [PRESET | SCENARIO.toml | RECORDING.mcap]`)
//! and, built for wasm32 by trunk, as a web page drawing into the canvas `mdl_viewer_canvas`.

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

#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::JsCast as _;
    wasm_bindgen_futures::spawn_local(async {
        let canvas = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("mdl_viewer_canvas"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok());
        let Some(canvas) = canvas else {
            web_sys::console::error_1(&"index.html has no canvas `mdl_viewer_canvas`".into());
            return;
        };
        // The page opens on a preset so a visitor sees maps at once.
        let preset = web_sys::window()
            .and_then(|w| w.location().hash().ok())
            .map(|h| h.trim_start_matches('#').to_string())
            .filter(|h| !h.is_empty())
            .unwrap_or_else(|| "exp2-2robots-full".to_string());
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(move |_cc| Ok(Box::new(mdl_viewer::ViewerApp::from_arg(Some(&preset))))),
            )
            .await;
        if let Err(e) = started {
            web_sys::console::error_1(&e);
        }
    });
}
