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
