//! The browser's side of the viewer (wasm32 only): the mission worker that runs a mission off the
//! page's thread, the file picker, fetching a scenario or recording named in the page's address,
//! and handing the one-truth test its figures.
//!
//! It is separate from the rest of the viewer because it is all JavaScript glue; what the page and
//! its worker say to each other is in `remote`, which native tests check.

use std::sync::mpsc::Sender;
use std::sync::Arc;

use js_sys::{Array, Reflect, Uint8Array};
use mdl_agents::Scenario;
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;
use web_sys::{ErrorEvent, MessageEvent, Worker};

use super::remote::{self, PostedRun};
use super::requests::Arrival;
use super::{LoadRequest, ViewerApp};
use crate::mission::{Mission, RunControl};

/// A JavaScript error as text.
fn js_text(e: &JsValue) -> String {
    e.as_string()
        .or_else(|| {
            e.dyn_ref::<js_sys::Error>()
                .map(|e| String::from(e.message()))
        })
        .unwrap_or_else(|| format!("{e:?}"))
}

/// A mission running in a Web Worker (the `mdlworker` bin). Dropping it terminates the worker at
/// once, wherever the mission had got to: Cancel, or a newer load superseding it.
pub(super) struct MissionWorker {
    worker: Worker,
    _onmessage: Closure<dyn FnMut(MessageEvent)>,
    _onerror: Closure<dyn FnMut(ErrorEvent)>,
}

impl Drop for MissionWorker {
    fn drop(&mut self) {
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
        self.worker.terminate();
    }
}

/// Starts `scenario` in a new mission worker: the worker says it is ready, is sent the scenario,
/// and posts the mission clock as it goes (into `control`) and at last the run, which becomes the
/// mission sent to `tx` (or an error). The page's thread only builds the [`Mission`] from the
/// run's parts.
pub(super) fn start_mission(
    source: &str,
    scenario: &Scenario,
    control: &Arc<RunControl>,
    tx: Sender<Result<Arrival, String>>,
) -> Result<MissionWorker, String> {
    let request = remote::encode_request(scenario)?;
    let worker = Worker::new(remote::WORKER_SCRIPT).map_err(|e| js_text(&e))?;
    control.started(scenario.time_limit);
    let control = Arc::clone(control);
    let mut scenario = Some(scenario.clone());
    let source = source.to_string();
    let to_worker = worker.clone();
    let failed = tx.clone();
    let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
        let data = e.data();
        let get = |key: &str| Reflect::get(&data, &JsValue::from_str(key)).ok();
        let text = |key: &str| get(key).and_then(|v| v.as_string());
        let outcome = match text("kind").as_deref() {
            Some("ready") => match to_worker.post_message(&JsValue::from_str(&request)) {
                Ok(()) => return,
                Err(e) => Err(format!(
                    "cannot send the scenario to the mission worker: {}",
                    js_text(&e)
                )),
            },
            Some("progress") => {
                if let Some(clock) = get("clock").and_then(|v| v.as_f64()) {
                    control.reached(clock);
                }
                return;
            }
            Some("done") => {
                let bands = get("bands")
                    .map(|b| {
                        Array::from(&b)
                            .iter()
                            .map(|band| Uint8Array::new(&band).to_vec())
                            .collect()
                    })
                    .unwrap_or_default();
                let posted = PostedRun {
                    parts: text("parts").unwrap_or_default(),
                    bands,
                };
                let started = page_time_ms();
                let mission = match scenario.take() {
                    Some(scenario) => posted
                        .into_parts()
                        .and_then(|run| Mission::from_parts(&source, scenario, run))
                        .map(|m| Arrival::Mission(Box::new(m))),
                    None => Err("the mission worker sent its run twice".into()),
                };
                web_sys::console::log_1(
                    &format!(
                        "mdlview: the mission worker's run taken in {:.0} ms",
                        page_time_ms() - started
                    )
                    .into(),
                );
                mission
            }
            Some("error") => Err(text("message").unwrap_or_else(|| "the mission failed".into())),
            _ => Err("the mission worker sent a message the page does not know".into()),
        };
        let _ = tx.send(outcome);
    });
    let onerror = Closure::<dyn FnMut(ErrorEvent)>::new(move |e: ErrorEvent| {
        e.prevent_default();
        let _ = failed.send(Err(format!(
            "the mission worker ({}) failed: {}",
            remote::WORKER_SCRIPT,
            e.message()
        )));
    });
    worker.set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
    worker.set_onerror(Some(onerror.as_ref().unchecked_ref()));
    Ok(MissionWorker {
        worker,
        _onmessage: onmessage,
        _onerror: onerror,
    })
}

/// The bytes at `url`, fetched. Errors name the address and the HTTP status.
async fn fetch_bytes(url: &str) -> Result<Vec<u8>, String> {
    let window = web_sys::window().ok_or("no window")?;
    let response = JsFuture::from(window.fetch_with_str(url))
        .await
        .map_err(|e| format!("cannot fetch {url}: {}", js_text(&e)))?;
    let response: web_sys::Response = response
        .dyn_into()
        .map_err(|_| format!("cannot fetch {url}: no response"))?;
    if !response.ok() {
        return Err(format!(
            "cannot fetch {url}: HTTP {} {}",
            response.status(),
            response.status_text()
        ));
    }
    let buffer = response
        .array_buffer()
        .map_err(|e| format!("cannot read {url}: {}", js_text(&e)))?;
    let buffer = JsFuture::from(buffer)
        .await
        .map_err(|e| format!("cannot read {url}: {}", js_text(&e)))?;
    Ok(Uint8Array::new(&buffer).to_vec())
}

/// The bytes of `file`, read.
async fn file_bytes(file: web_sys::File) -> Result<Vec<u8>, String> {
    let name = file.name();
    let buffer = JsFuture::from(file.array_buffer())
        .await
        .map_err(|e| format!("cannot read {name}: {}", js_text(&e)))?;
    Ok(Uint8Array::new(&buffer).to_vec())
}

impl ViewerApp {
    /// Fetches `url` and loads it: as a recording when `recording`, else as a scenario file. The
    /// source bar shows the fetch under way (Cancel stops waiting for it); a failed fetch shows
    /// its error.
    pub fn fetch(&mut self, ctx: &egui::Context, url: &str, recording: bool) {
        self.request_superseded();
        let status = format!("Fetching {url}…");
        let url = url.to_string();
        self.in_browser_task(ctx, url.clone(), status, async move {
            fetch_bytes(&url).await.and_then(|bytes| {
                Ok(Arrival::Request(if recording {
                    LoadRequest::Recording {
                        source: url.clone(),
                        bytes,
                    }
                } else {
                    LoadRequest::ScenarioText {
                        source: url.clone(),
                        text: String::from_utf8(bytes)
                            .map_err(|_| format!("{url} is not UTF-8 text, so not a scenario"))?,
                    }
                }))
            })
        });
    }

    /// Opens the browser's file chooser for a scenario (.toml) or a recording (.mcap); the file
    /// chosen is loaded.
    pub(super) fn pick_file(&mut self, ctx: &egui::Context) {
        let tx = self.inbox.0.clone();
        let ctx = ctx.clone();
        let opened = (|| {
            let document = web_sys::window()
                .and_then(|w| w.document())
                .ok_or("no document")?;
            let input: web_sys::HtmlInputElement = document
                .create_element("input")
                .map_err(|e| js_text(&e))?
                .dyn_into()
                .map_err(|_| "no file input".to_string())?;
            input.set_type("file");
            input.set_accept(".toml,.mcap");
            let chosen = input.clone();
            let onchange = Closure::once_into_js(move || {
                let Some(file) = chosen.files().and_then(|f| f.get(0)) else {
                    return;
                };
                wasm_bindgen_futures::spawn_local(async move {
                    let name = file.name();
                    let request = file_bytes(file)
                        .await
                        .and_then(|bytes| LoadRequest::for_file(&name, bytes));
                    let _ = tx.send(request);
                    ctx.request_repaint();
                });
            });
            input.set_onchange(Some(onchange.unchecked_ref()));
            input.click();
            Ok::<(), String>(())
        })();
        if let Err(e) = opened {
            self.status = Err(format!("cannot open the file chooser: {e}"));
        }
    }
}

/// The page's one-truth report: writes `report` (JSON) to the console on one line prefixed
/// `mdl-figures `, sets the page's title to say it is ready, and when `url` is not empty posts it
/// there.
pub fn publish_report(report: &str, url: &str) {
    web_sys::console::log_1(&format!("mdl-figures {report}").into());
    let Some(window) = web_sys::window() else {
        return;
    };
    if let Some(document) = window.document() {
        document.set_title("mdlview: figures ready");
    }
    if url.is_empty() {
        return;
    }
    let init = web_sys::RequestInit::new();
    init.set_method("POST");
    init.set_body(&JsValue::from_str(report));
    let _ = window.fetch_with_str_and_init(url, &init);
}

/// What index.html's long-task observer has seen of the page's thread so far, as JSON
/// (`{"longest_ms", "count", "total_ms", "tasks"}`, `tasks` the first hundred as `[start,
/// duration]` in milliseconds of page time), or `null` without one.
pub fn long_tasks() -> serde_json::Value {
    let Some(window) = web_sys::window() else {
        return serde_json::Value::Null;
    };
    let seen = Reflect::get(&window, &JsValue::from_str("mdlLongTasks")).unwrap_or(JsValue::NULL);
    let number = |key: &str| {
        Reflect::get(&seen, &JsValue::from_str(key))
            .ok()
            .and_then(|v| v.as_f64())
    };
    match (number("longest"), number("count"), number("total")) {
        (Some(longest), Some(count), Some(total)) => {
            let tasks = Reflect::get(&seen, &JsValue::from_str("tasks"))
                .ok()
                .and_then(|t| js_sys::JSON::stringify(&t).ok())
                .and_then(|t| t.as_string())
                .and_then(|t| serde_json::from_str(&t).ok())
                .unwrap_or(serde_json::Value::Null);
            serde_json::json!({
                "longest_ms": longest, "count": count, "total_ms": total, "tasks": tasks
            })
        }
        _ => serde_json::Value::Null,
    }
}

/// Milliseconds since the page started loading (`performance.now()`).
pub fn page_time_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}
