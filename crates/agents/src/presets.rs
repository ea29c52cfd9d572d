//! The shipped scenarios (`scenarios/paper/*.toml`), by name, compiled in so every front end (the
//! CLI, the Python module, grid files' `base`) offers the same list without reading files.

use crate::scenario::{Scenario, ScenarioError};

/// Every shipped scenario: its name and its TOML text, paper experiments first.
pub const PRESETS: [(&str, &str); 9] = [
    (
        "exp1-rectangle",
        include_str!("../../../scenarios/paper/exp1-rectangle.toml"),
    ),
    (
        "exp1-ellipse",
        include_str!("../../../scenarios/paper/exp1-ellipse.toml"),
    ),
    (
        "exp1-triangle",
        include_str!("../../../scenarios/paper/exp1-triangle.toml"),
    ),
    (
        "exp1-potato",
        include_str!("../../../scenarios/paper/exp1-potato.toml"),
    ),
    (
        "exp2-2robots-traction",
        include_str!("../../../scenarios/paper/exp2-2robots-traction.toml"),
    ),
    (
        "exp2-2robots-full",
        include_str!("../../../scenarios/paper/exp2-2robots-full.toml"),
    ),
    (
        "exp2-3robots-traction",
        include_str!("../../../scenarios/paper/exp2-3robots-traction.toml"),
    ),
    (
        "exp2-3robots-full",
        include_str!("../../../scenarios/paper/exp2-3robots-full.toml"),
    ),
    (
        "heterogeneous-gap",
        include_str!("../../../scenarios/paper/heterogeneous-gap.toml"),
    ),
];

/// The preset names, in [`PRESETS`] order.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of preset `name`, if there is one.
pub fn preset_text(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Preset `name`, parsed and validated; `None` when there is no such preset.
pub fn preset(name: &str) -> Option<Result<Scenario, ScenarioError>> {
    preset_text(name).map(Scenario::from_toml_str)
}

// Here rather than in scenario.rs, which the presets build on: a scenario is a preset or a file.
impl Scenario {
    /// What the front ends (the CLI, the Python module) mean by a scenario's name: a shipped
    /// preset ([`PRESETS`]) of that name, else the scenario file at that path.
    pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
        if let Some(preset) = preset(name_or_path) {
            return preset;
        }
        let path = std::path::Path::new(name_or_path);
        if path.exists() {
            return Scenario::from_file(path);
        }
        let hint = crate::scenario::nearest(name_or_path, preset_names())
            .map_or(String::new(), |p| format!("; did you mean `{p}`?"));
        Err(ScenarioError::NotFound {
            name: name_or_path.to_string(),
            presets: preset_names().join(", "),
            hint,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_takes_a_preset_then_a_file_and_names_both_when_neither() {
        let preset = Scenario::load("exp1-potato").unwrap();
        assert_eq!(
            preset,
            Scenario::from_toml_str(preset_text("exp1-potato").unwrap()).unwrap()
        );
        let dir = std::env::temp_dir().join(format!("mdlsim-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("mine.toml");
        let mut text = preset_text("exp1-potato").unwrap().to_string();
        text = text.replacen("seed = 0", "seed = 41", 1);
        std::fs::write(&file, &text).unwrap();
        let loaded = Scenario::load(file.to_str().unwrap()).unwrap();
        assert_eq!(loaded.seed, 41);
        std::fs::remove_dir_all(&dir).unwrap();
        let err = Scenario::load("no-such-thing").unwrap_err().to_string();
        assert!(
            err.starts_with("`no-such-thing` is neither a preset (exp1-rectangle"),
            "{err}"
        );
        assert!(err.ends_with("nor a scenario file"), "{err}");
        // A near miss names the preset it probably meant.
        let err = Scenario::load("exp2-2robts-full").unwrap_err().to_string();
        assert!(
            err.ends_with("nor a scenario file; did you mean `exp2-2robots-full`?"),
            "{err}"
        );
    }
}
