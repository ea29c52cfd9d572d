//! `mdlworker`: the web page's mission worker. index.html has trunk build it as a Web Worker
//! (`data-type="worker"`, with a loader shim); the page starts one per mission and terminates it
//! to cancel. It says it is ready, takes one scenario (JSON, `mdl_viewer::app::remote`), runs it
//! off the page's thread and posts the mission clock as it goes and then the run:
//!
//! - `{kind: "ready"}` once it listens;
//! - `{kind: "progress", clock, limit}` (seconds) at the first instant and every 200th of the
//!   time limit;
//! - `{kind: "done", parts, bands}`: the run's parts as JSON, its grid bands as `Uint8Array`s
//!   (transferred, not copied);
//! - `{kind: "error", message}` when the scenario is refused.
//!
//! Natively there is nothing for it to do.

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("mdlworker runs missions for the viewer's web page (a Web Worker); run `mdlview`");
    std::process::exit(2);
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use js_sys::{Array, Object, Reflect, Uint8Array};
    use mdl_viewer::app::remote;
    use wasm_bindgen::prelude::*;
    use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

    let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let message = |kind: &str, fields: &[(&str, JsValue)]| {
        let m = Object::new();
        let _ = Reflect::set(&m, &"kind".into(), &kind.into());
        for (k, v) in fields {
            let _ = Reflect::set(&m, &(*k).into(), v);
        }
        m
    };
    let out = scope.clone();
    let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
        let run = e
            .data()
            .as_string()
            .ok_or_else(|| "the worker was sent no scenario".to_string())
            .and_then(|text| remote::decode_request(&text))
            .and_then(|scenario| {
                remote::run_posted(&scenario, &|clock, limit| {
                    let m = message(
                        "progress",
                        &[("clock", clock.into()), ("limit", limit.into())],
                    );
                    let _ = out.post_message(&m);
                })
            });
        let posted = match run {
            Ok(posted) => {
                let bands = Array::new();
                let transfer = Array::new();
                for band in &posted.bands {
                    let b = Uint8Array::from(&band[..]);
                    transfer.push(&b.buffer());
                    bands.push(&b);
                }
                let m = message(
                    "done",
                    &[
                        ("parts", posted.parts.as_str().into()),
                        ("bands", bands.into()),
                    ],
                );
                out.post_message_with_transfer(&m, &transfer)
            }
            Err(e) => out.post_message(&message("error", &[("message", e.into())])),
        };
        if let Err(e) = posted {
            web_sys::console::error_2(&"mdlworker could not post its answer:".into(), &e);
        }
    });
    scope.set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
    // The worker lives until the page terminates it, and the handler with it.
    onmessage.forget();
    let _ = scope.post_message(&message("ready", &[]));
}
