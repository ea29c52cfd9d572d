//! What the viewer is asked to load: a scenario, given or as TOML text, or a recording's bytes,
//! and how a file is told apart by its name.
//!
//! It is separate from the viewer's state because it is plain data that runs or reads a mission
//! anywhere: on a worker thread (native), in the browser's mission worker or on the page, or in a
//! test without a window.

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

    /// The scenario to run and where it came from, parsed from its text if need be; or the
    /// request itself back when it reads a recording. Errors are for the user: a bad scenario.
    #[cfg(target_arch = "wasm32")]
    pub(super) fn into_run(self) -> Result<Result<(String, Scenario), LoadRequest>, String> {
        match self {
            LoadRequest::Scenario { source, scenario } => Ok(Ok((source, *scenario))),
            LoadRequest::ScenarioText { source, text } => Scenario::from_toml_str(&text)
                .map(|scenario| Ok((source.clone(), scenario)))
                .map_err(|e| format!("{source}: {e}")),
            recording @ LoadRequest::Recording { .. } => Ok(Err(recording)),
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

/// What the web page's address asks it to open ([`address_request`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AddressRequest {
    /// A shipped preset, by name.
    Preset(String),
    /// A scenario file (TOML) at this URL, to fetch and run.
    ScenarioUrl(String),
    /// A recording (MCAP) at this URL, to fetch and read.
    RecordingUrl(String),
}

/// What the page's address asks for: its query's (decoded) `params` and its `hash` (with or
/// without the `#`). `?scenario=NAME` names a preset, `?scenario=URL` a scenario file (a URL is
/// anything with a `/` or ending in `.toml`), `?recording=URL` a recording; without either,
/// `#NAME` names a preset. `None` when the address names nothing; an error, for the user, when it
/// names a preset that does not exist (with every preset's name and the nearest one) or asks for
/// two things. Other parameters are left to the page.
pub fn address_request(
    params: &[(String, String)],
    hash: &str,
) -> Result<Option<AddressRequest>, String> {
    let param = |key: &str| {
        params
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.trim())
            .filter(|v| !v.is_empty())
    };
    let preset = |name: &str| match mdl_agents::preset(name) {
        Some(_) => Ok(Some(AddressRequest::Preset(name.to_string()))),
        // A misspelt preset: the scenario loader lists the presets and names the nearest.
        None => Err(match Scenario::load(name) {
            Err(e) => e.to_string(),
            Ok(_) => format!("`{name}` is not a preset"),
        }),
    };
    match (param("scenario"), param("recording")) {
        (Some(_), Some(_)) => {
            Err("the address asks for a scenario and a recording: give one of them".into())
        }
        (None, Some(url)) => Ok(Some(AddressRequest::RecordingUrl(url.to_string()))),
        (Some(name), None) => {
            if mdl_agents::preset(name).is_none()
                && (name.contains('/') || name.to_ascii_lowercase().ends_with(".toml"))
            {
                Ok(Some(AddressRequest::ScenarioUrl(name.to_string())))
            } else {
                preset(name)
            }
        }
        (None, None) => match hash.trim_start_matches('#').trim() {
            "" => Ok(None),
            name => preset(name),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ask(query: &[(&str, &str)], hash: &str) -> Result<Option<AddressRequest>, String> {
        let params: Vec<(String, String)> = query
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        address_request(&params, hash)
    }

    #[test]
    fn the_address_names_a_preset_a_scenario_file_or_a_recording() {
        use AddressRequest::*;
        let preset = |n: &str| Ok(Some(Preset(n.into())));
        assert_eq!(
            ask(&[("scenario", "exp1-potato")], ""),
            preset("exp1-potato")
        );
        assert_eq!(ask(&[], "#exp1-potato"), preset("exp1-potato"));
        assert_eq!(ask(&[], "exp1-potato"), preset("exp1-potato"));
        assert_eq!(ask(&[], "#"), Ok(None));
        assert_eq!(ask(&[("figures", "")], ""), Ok(None));
        // The query wins over the hash.
        assert_eq!(
            ask(&[("scenario", "exp1-potato")], "#exp2-2robots-full"),
            preset("exp1-potato")
        );
        assert_eq!(
            ask(&[("scenario", "data/mine.TOML")], ""),
            Ok(Some(ScenarioUrl("data/mine.TOML".into())))
        );
        assert_eq!(
            ask(&[("scenario", "https://example.org/s?v=1")], ""),
            Ok(Some(ScenarioUrl("https://example.org/s?v=1".into())))
        );
        assert_eq!(
            ask(&[("recording", "run.mcap")], "#exp1-potato"),
            Ok(Some(RecordingUrl("run.mcap".into())))
        );
    }

    #[test]
    fn a_misspelt_preset_or_a_double_request_is_an_error_naming_the_fix() {
        for (query, hash) in [
            (&[("scenario", "exp2-2robot-full")][..], ""),
            (&[][..], "#exp2-2robot-full"),
        ] {
            let err = ask(query, hash).unwrap_err();
            assert!(err.contains("did you mean `exp2-2robots-full`?"), "{err}");
            assert!(
                err.contains("exp1-potato"),
                "the presets are not listed: {err}"
            );
        }
        let err = ask(&[("scenario", "exp1-potato"), ("recording", "a.mcap")], "").unwrap_err();
        assert!(err.contains("give one of them"), "{err}");
    }
}
