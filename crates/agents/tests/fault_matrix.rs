//! The fault matrix as a test: experiment two with three robots under each fault (one or two
//! robots killed at random times, 50 % radio loss, 10 % corruption, a robot excluded mid-mission,
//! radio range 40 in the 100 × 100 world). Every mission must end (by its coverage cut-off, its
//! program or its time limit, never a hang), never panic, report its faults, keep its radio's
//! counters whole and lose no map a dead robot sent; see `support/fault_matrix.rs` for exactly what
//! is checked. These are the missions of the table in docs/testing.md (seeds 400–429), which
//! `cargo run --release -p mdl-agents --example fault_matrix` prints: 210 missions of a few hundred
//! simulated seconds, and for each robot killed after its first broadcast the same mission re-run
//! up to that broadcast; 8–20 s in release on one core, depending on the machine's load.

mod support;

use mdl_agents::stats::mean_se;
use support::fault_matrix::{check, scenario, Cell, Outcome, SEEDS};

use mdl_agents::{run, EndReason};

fn outcomes(cell: Cell, windows: &[(u64, f64)]) -> Vec<Outcome> {
    windows
        .iter()
        .map(|&(seed, window)| {
            let s = scenario(cell, seed, window);
            let r = run(&s).unwrap_or_else(|e| panic!("{}: seed {seed}: {e}", s.name));
            check(&s, &r).unwrap_or_else(|e| panic!("{}: seed {seed}: {e}", s.name))
        })
        .collect()
}

#[test]
fn every_fault_ends_reports_itself_and_loses_no_dead_robots_map() {
    let clean: Vec<(u64, Outcome)> = SEEDS
        .map(|seed| (seed, outcomes(Cell::None, &[(seed, 0.0)]).remove(0)))
        .collect();
    let windows: Vec<(u64, f64)> = clean.iter().map(|(s, o)| (*s, o.duration)).collect();
    let baseline = mean_se(&clean.iter().map(|(_, o)| o.free_known).collect::<Vec<_>>()).0;
    for cell in &Cell::ALL[1..] {
        let got = outcomes(*cell, &windows);
        let (free_known, _, with_survivors) =
            mean_se(&got.iter().map(|o| o.free_known).collect::<Vec<_>>());
        eprintln!(
            "{:<40} free known {free_known:.3} (baseline {baseline:.3}), ends {:?}",
            cell.label(),
            got.iter().map(|o| o.end).collect::<Vec<_>>()
        );
        // Faults that must happen do: a kill or exclusion drawn inside the fault-free mission's
        // span lands inside this one too, unless an earlier fault ended it first.
        match cell {
            Cell::KillOne | Cell::Exclude => {
                assert!(got.iter().all(|o| o.faults.len() == 1), "{cell:?}")
            }
            Cell::KillTwo => assert!(got.iter().all(|o| !o.faults.is_empty()), "{cell:?}"),
            _ => assert!(got.iter().all(|o| o.faults.is_empty()), "{cell:?}"),
        }
        // At most two of the three robots die, so someone survives, and the survivors still map.
        assert_eq!(
            with_survivors,
            got.len(),
            "{cell:?}: a mission with no survivor"
        );
        assert!(got.iter().all(|o| o.end != EndReason::AllRobotsDead));
        // The README's table has every cell's mean between 0.91 and 0.96 (the coverage cut-off
        // is 0.95); 0.85 leaves room for a change of behaviour that is not a regression.
        assert!(
            free_known > 0.85,
            "{cell:?}: survivors know {free_known:.3} of the free space"
        );
    }
}
