//! `mdl-viewer` owns the egui/eframe application (native and wasm32) that shows environments, local,
//! global and coverage maps, the statement inspector and the time scrubber. It only reads what
//! `mdl-agents` and `mdl-core` produce and must never be a dependency of them.
//!
//! Not built yet: this crate is a placeholder until its issue is worked.
