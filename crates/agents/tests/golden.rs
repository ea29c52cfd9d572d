//! Golden hashes: one mission of each experiment, hashed over its whole result (every robot's log,
//! maps, metrics and path, as serde_json writes them at full precision), pinned here. The
//! determinism tests compare runs with each other on one machine; these compare them with what
//! every other platform gave, so a platform's maths or a dependency that changes one bit fails
//! here. `make test` runs them natively and on wasm32 (`wasm32-wasip1` under Node's WASI, the
//! browser viewer's arithmetic). A deliberate change of behaviour updates the constants, and its
//! commit says why.

use mdl_agents::{run, Scenario};
use mdl_sim::world::PaperShape;

/// FNV-1a, 64 bits, over the result's JSON text.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn mission_hash(s: &Scenario) -> u64 {
    let result = run(s).unwrap();
    fnv1a(serde_json::to_string(&result).unwrap().as_bytes())
}

#[test]
fn experiment_one_rectangle_full_error_set_seed_0() {
    let s = Scenario::paper_experiment_one(PaperShape::Rectangle, 2.0, 0.25, "linear", 0);
    let got = mission_hash(&s);
    assert_eq!(got, 0xc3eb_988d_c6e7_5f8e, "got {got:#018x}");
}

#[test]
fn experiment_two_three_robots_full_error_set_seed_0() {
    let s = Scenario::paper_experiment_two(3, 2.0, 0.25, "linear", 0);
    let got = mission_hash(&s);
    assert_eq!(got, 0xc3d0_d7fa_bb28_1d14, "got {got:#018x}");
}
