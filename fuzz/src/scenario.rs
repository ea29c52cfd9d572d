//! Scenario files and `--set` overrides.

use std::sync::OnceLock;

use mdl_agents::overrides::{self, Override};
use mdl_agents::{Scenario, PRESETS};
use mdl_sim::world::Shape;

/// Longest scenario text tried: the shipped scenarios are under 3 KiB.
pub const MAX_BYTES: usize = 16 * 1024;
/// Simulated seconds a fuzzed mission runs at most (its `time_limit` is lowered to this): with the
/// default command times about 30 commands a robot, as the 30 ticks of the lock-step clock were. A
/// scenario that sets its command times to the 1 ms floor gets up to 30 000.
pub const MAX_SECONDS: f64 = 30.0;
/// Robots in a fuzzed mission.
pub const MAX_ROBOTS: usize = 4;
/// Cells of a fuzzed mission's map: the paper world at its resolution is 100 × 100.
pub const MAX_CELLS: usize = 160 * 160;
/// Obstacles, moving obstacles, terrain patches, faults and placed waypoints, each.
pub const MAX_ITEMS: usize = 16;
/// Points of one polygon or of one moving obstacle's path.
pub const MAX_POINTS: usize = 64;
/// Configurations and sensor mounts of one robot's explicit spec.
pub const MAX_MOUNTS: usize = 64;

/// Why a scenario is too big to fuzz, or `None` when it is within every bound. These are sizes of
/// lists a file spells out (every item costs the fuzzer bytes), not numeric keys: a number like
/// `body.sonars` or `radio.latency` is the code's to bound, and the fuzzer's to try.
fn too_big(s: &Scenario) -> Option<&'static str> {
    let w = &s.world;
    let points = |shape: &Shape| match shape {
        Shape::Polygon { points } => points.len(),
        _ => 0,
    };
    if s.robots.len() > MAX_ROBOTS {
        return Some("robots");
    }
    if [
        w.obstacles.len(),
        w.moving.len(),
        w.terrain.len(),
        s.faults.len(),
        s.waypoints.placed.len(),
    ]
    .into_iter()
    .any(|n| n > MAX_ITEMS)
    {
        return Some("items");
    }
    if w.obstacles.iter().any(|o| points(&o.shape) > MAX_POINTS)
        || w.moving
            .iter()
            .any(|m| points(&m.shape) > MAX_POINTS || m.path.len() > MAX_POINTS)
    {
        return Some("points");
    }
    for r in &s.robots {
        if let Some(spec) = &r.spec {
            let mounts: usize = spec
                .configs
                .iter()
                .map(|c| 1 + c.sonars.len() + c.lasers.len())
                .sum();
            if mounts > MAX_MOUNTS {
                return Some("mounts");
            }
        }
    }
    match s.grid() {
        Ok(g) if g.cells() > MAX_CELLS => Some("cells"),
        _ => None,
    }
}

/// Target `scenario_run`: the bytes as a scenario file, parsed and validated by
/// `Scenario::from_toml_str`, then run by `mdl_agents::run` for at most [`MAX_SECONDS`] simulated
/// seconds.
pub fn scenario_run(data: &[u8]) {
    if data.len() > MAX_BYTES {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Deserialise once without validating, to apply the size bounds before anything is built
    // from the scenario (validation builds the world).
    if let Ok(raw) = toml::from_str::<Scenario>(text) {
        if too_big(&raw).is_some() {
            return;
        }
    }
    let mut scenario = match Scenario::from_toml_str(text) {
        Ok(s) => s,
        Err(e) => {
            // Formatting the error is part of the path a user sees.
            let _ = e.to_string();
            return;
        }
    };
    scenario.time_limit = scenario.time_limit.min(MAX_SECONDS);
    if let Err(e) = mdl_agents::run(&scenario) {
        let _ = e.to_string();
    }
}

/// Longest override input tried.
pub const MAX_OVERRIDE_BYTES: usize = 2048;
/// Overrides applied together at most.
pub const MAX_OVERRIDES: usize = 8;

fn presets() -> &'static [Scenario] {
    static PARSED: OnceLock<Vec<Scenario>> = OnceLock::new();
    PARSED.get_or_init(|| {
        PRESETS
            .iter()
            .map(|(name, text)| {
                Scenario::from_toml_str(text)
                    .unwrap_or_else(|e| panic!("preset {name} does not validate: {e}"))
            })
            .collect()
    })
}

/// Target `overrides_apply`: the first byte picks a shipped preset, the rest is UTF-8 text with one
/// `key=value` override a line, parsed by `Override::parse` and applied together by
/// `overrides::apply`. A scenario the overrides produce must also survive being written as TOML
/// and read back (what `export`, recordings and the viewer do with it), unchanged.
pub fn overrides_apply(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    if data.len() > MAX_OVERRIDE_BYTES {
        return;
    }
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let base = &presets()[usize::from(pick) % PRESETS.len()];
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() > MAX_OVERRIDES {
        return;
    }
    let mut parsed = Vec::new();
    for line in lines {
        match Override::parse(line) {
            Ok(o) => parsed.push(o),
            Err(e) => {
                let _ = e.to_string();
                return;
            }
        }
    }
    match overrides::apply(base, &parsed) {
        Ok(s) => {
            let written = s.to_toml_string();
            let again = Scenario::from_toml_str(&written).unwrap_or_else(|e| {
                panic!("a scenario `overrides::apply` accepted does not read back: {e}\n{written}")
            });
            // Compared as text: a NaN in a field validation does not look at is not equal to
            // itself, but it is written the same way twice.
            assert_eq!(
                again.to_toml_string(),
                written,
                "the scenario changed on being written and read back"
            );
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}
