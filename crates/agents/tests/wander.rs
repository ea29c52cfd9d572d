//! The UROSYS test programs run, map, and stay deterministic.

use mdl_agents::programs::{ProgramName, ProgramSpec};
use mdl_agents::{run, EndReason, Scenario};
use mdl_sim::world::PaperShape;

fn wander(name: ProgramName, seed: u64) -> Scenario {
    let mut s = Scenario::paper_experiment_one(PaperShape::Ellipse, 2.0, 0.1, "linear", seed);
    s.program = ProgramSpec::new(name);
    s.time_limit = 3000.0;
    s
}

#[test]
fn wander_and_attracted_wander_map_the_world_until_the_time_limit() {
    for name in [ProgramName::Wander, ProgramName::AttractedWander] {
        let a = run(&wander(name, 3)).unwrap();
        assert_eq!(a.end, EndReason::TimeLimit);
        let r = &a.robots[0];
        assert!(
            r.counters.moves > 200 && r.counters.scans > 200,
            "{name:?}: {:?}",
            r.counters
        );
        // 3000 s of wandering (some 600 scan-and-step cycles) map a good part of the world.
        assert!(
            r.metrics_raw.known_cells > 4000,
            "{name:?}: {:?}",
            r.metrics_raw
        );
        let b = run(&wander(name, 3)).unwrap();
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
    }
}
