//! The ground truth of every shipped scenario, rasterised row by row, is the same bit for bit as
//! asking each cell centre of the world's occupancy in turn, at the scenario's own grid and at
//! 2, 3 and 4 times finer ones (whose centres fall on other edges and corners).

use std::path::Path;

#[path = "support/files.rs"]
mod files;

use files::toml_files;
use mdl_agents::{presets::PRESETS, Scenario};
use mdl_core::{GridSpec, TruthGrid};

/// The scenario's truth at its own grid and 2–4 times finer, at the start and the time limit.
fn check(name: &str, scenario: &Scenario) {
    let grid = scenario.grid().unwrap();
    for k in 1..=4u32 {
        let res = grid.resolution / k as f64;
        // As the scenario has it, and shifted by half a cell so that centres land on whole
        // multiples of the cell size, where the outlines' integer corners and edges are.
        for shift in [0.0, -res / 2.0] {
            let spec = GridSpec::new(
                grid.width * k,
                grid.height * k,
                res,
                grid.origin_x + shift,
                grid.origin_y + shift,
            )
            .unwrap();
            for t in [0.0, scenario.time_limit] {
                check_at(name, scenario, spec, t, k);
            }
        }
    }
}

/// The truth at `spec` and time `t` against the per-cell rule it replaced.
fn check_at(name: &str, scenario: &Scenario, spec: GridSpec, t: f64, k: u32) {
    let world = &scenario.world;
    let fast = world.truth(spec, t).unwrap();
    let occupancy = world.occupancy_at(t);
    let slow = TruthGrid::from_fn(spec, |x, y| occupancy.is_occupied(x, y)).unwrap();
    assert!(
        fast == slow,
        "{name}: scanline and per-cell truth differ at {k}× on {spec:?} (t = {t})"
    );
}

#[test]
fn every_shipped_scenario_has_the_per_cell_truth_at_its_grid_and_finer() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let files = toml_files(&dir);
    assert!(files.len() >= 10, "only {} scenario files", files.len());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let s =
            Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        check(&path.display().to_string(), &s);
    }
    // The compiled-in presets are the same files, but check what the front ends actually use.
    for (name, text) in PRESETS {
        check(name, &Scenario::from_toml_str(text).unwrap());
    }
}
