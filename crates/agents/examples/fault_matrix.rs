//! Prints the fault matrix of docs/testing.md: experiment two with three robots
//! (`exp2-3robots-full`) under each fault, seeds 400–429, with every mission checked as the test checks it (it ends, reports
//! its faults, loses no map a dead robot sent, keeps the radio's counters whole).
//!
//! `cargo run --release -p mdl-agents --example fault_matrix [-- --threads N] [--missions]`
//!
//! `--missions` also lists every mission (cell, seed, faults, end, duration, survivors' coverage).
//!
//! The table is the same for any thread count: each mission is seeded and run alone.

#[path = "../tests/support/fault_matrix.rs"]
mod fault_matrix;

use std::collections::BTreeMap;
use std::sync::Mutex;

use fault_matrix::{check, scenario, Cell, Outcome, SEEDS};
use mdl_agents::stats::{mean_ci, mean_se, t975};
use mdl_agents::{run, EndReason};

fn run_all(jobs: Vec<(Cell, u64, f64)>, threads: usize) -> BTreeMap<(usize, u64), Outcome> {
    let queue = Mutex::new(jobs.into_iter());
    let out = Mutex::new(BTreeMap::new());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let Some((cell, seed, window)) = queue.lock().unwrap().next() else {
                    break;
                };
                let s = scenario(cell, seed, window);
                let r = run(&s).unwrap_or_else(|e| panic!("{}: seed {seed}: {e}", s.name));
                let o = check(&s, &r).unwrap_or_else(|e| panic!("{}: seed {seed}: {e}", s.name));
                let index = Cell::ALL.iter().position(|&c| c == cell).unwrap();
                out.lock().unwrap().insert((index, seed), o);
            });
        }
    });
    out.into_inner().unwrap()
}

fn main() {
    let mut threads = 2;
    let mut missions = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--missions" => missions = true,
            "--threads" => {
                threads = args
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|&n| n >= 1)
                    .unwrap_or_else(|| {
                        eprintln!("--threads needs a whole number >= 1");
                        std::process::exit(2)
                    })
            }
            other => {
                eprintln!(
                    "unknown argument {other}; usage: fault_matrix [--threads N] [--missions]"
                );
                std::process::exit(2)
            }
        }
    }
    // The fault-free missions first: each seed's fault times are drawn from its duration.
    let clean = run_all(SEEDS.map(|s| (Cell::None, s, 0.0)).collect(), threads);
    let window: BTreeMap<u64, f64> = clean.iter().map(|(&(_, s), o)| (s, o.duration)).collect();
    let faulted = run_all(
        Cell::ALL[1..]
            .iter()
            .flat_map(|&c| SEEDS.map(move |s| (c, s)))
            .map(|(c, s)| (c, s, window[&s]))
            .collect(),
        threads,
    );
    let all: BTreeMap<(usize, u64), Outcome> = clean.into_iter().chain(faulted).collect();
    if missions {
        for (&(index, seed), o) in &all {
            let faults: Vec<String> = o
                .faults
                .iter()
                .map(|f| format!("{:?} {} at {} s", f.kind, f.robot, f.time))
                .collect();
            println!(
                "{:<40} seed {seed}: {:?} after {:.1} s, survivors {:?} know {:.3}{}",
                Cell::ALL[index].label(),
                o.end,
                o.duration,
                o.survivors,
                o.free_known,
                if faults.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", faults.join(", "))
                }
            );
        }
        println!();
    }

    println!(
        "| fault | missions | survivors' free space known (mean ± 95 % CI) | survivors' Cov (mean ± 95 % CI) | ended: coverage / completed / time limit / all dead | mean duration (s) | faults applied |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (index, cell) in Cell::ALL.iter().enumerate() {
        let rows: Vec<&Outcome> = all
            .range((index, 0)..=(index, u64::MAX))
            .map(|(_, o)| o)
            .collect();
        let (fk, fk_se, with_survivors) =
            mean_se(&rows.iter().map(|o| o.free_known).collect::<Vec<_>>());
        let fk_ci = t975(with_survivors.saturating_sub(1)) * fk_se;
        let (cov, cov_ci) = mean_ci(&rows.iter().map(|o| o.cov).collect::<Vec<_>>());
        let ended = |e: EndReason| rows.iter().filter(|o| o.end == e).count();
        let duration = rows.iter().map(|o| o.duration).sum::<f64>() / rows.len() as f64;
        let applied: usize = rows.iter().map(|o| o.faults.len()).sum();
        let survivors = if with_survivors == rows.len() {
            String::new()
        } else {
            format!(" ({with_survivors} with survivors)")
        };
        println!(
            "| {} | {}{survivors} | {:.3} ± {:.3} | {:.0} ± {:.0} | {} / {} / {} / {} | {:.0} | {} |",
            cell.label(),
            rows.len(),
            fk,
            fk_ci,
            cov,
            cov_ci,
            ended(EndReason::CoverageReached),
            ended(EndReason::Completed),
            ended(EndReason::TimeLimit),
            ended(EndReason::AllRobotsDead),
            duration,
            applied,
        );
    }
}
