//! What the viewer is asked to load: a scenario, given or as TOML text, or a recording's bytes,
//! and how a file is told apart by its name.
//!
//! It is separate from the viewer's state because it is plain data that runs or reads a mission
//! anywhere: on a worker thread (native), in a browser task, or in a test without a window.

use std::sync::Arc;

use mdl_agents::Scenario;

use crate::mission::{Mission, RunControl};

/// What to load.
pub enum LoadRequest {
    /// A scenario already parsed (a preset, or a file the path field named), to run.
    Scenario {
        /// Where it came from, for the status line and [`Mission::source`] (a preset name, a path).
        source: String,
        /// The scenario to run.
        scenario: Box<Scenario>,
    },
    /// A scenario file's TOML text (a `.toml` opened or dropped), to parse and run.
    ScenarioText {
        /// The file's name, for the status line, errors and [`Mission::source`].
        source: String,
        /// The file's contents.
        text: String,
    },
    /// A recording's bytes (a `.mcap` opened or dropped), to read.
    Recording {
        /// The file's name, for the status line, errors and [`Mission::source`].
        source: String,
        /// The whole MCAP file.
        bytes: Vec<u8>,
    },
}

impl LoadRequest {
    /// Runs or reads the mission. Errors are for the user: a bad file, a bad scenario.
    pub fn load(self) -> Result<Mission, String> {
        self.load_controlled(&Arc::new(RunControl::default()))
    }

    /// As [`LoadRequest::load`], a mission run reporting its clock to `control` and stopping when
    /// it is cancelled ([`Mission::run_controlled`]); a recording is read as it is.
    pub fn load_controlled(self, control: &Arc<RunControl>) -> Result<Mission, String> {
        match self {
            LoadRequest::Scenario { source, scenario } => {
                Mission::run_controlled(&source, *scenario, control)
            }
            LoadRequest::ScenarioText { source, text } => {
                let scenario =
                    Scenario::from_toml_str(&text).map_err(|e| format!("{source}: {e}"))?;
                Mission::run_controlled(&source, scenario, control)
            }
            LoadRequest::Recording { source, bytes } => crate::recording::read(&source, &bytes),
        }
    }

    /// Where the request came from (a preset's name, a file's), for the status line.
    pub fn source(&self) -> &str {
        match self {
            LoadRequest::Scenario { source, .. }
            | LoadRequest::ScenarioText { source, .. }
            | LoadRequest::Recording { source, .. } => source,
        }
    }

    /// Whether loading runs a mission (which reports progress and can be stopped), rather than
    /// reading a recording.
    pub fn runs_a_mission(&self) -> bool {
        !matches!(self, LoadRequest::Recording { .. })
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
