//! `mdlsim sweep`: the dissertation's experiments on the built-in scenarios, every cell over N seeds,
//! printed beside Tables 9–13 and written as CSV and JSON of every run.
//!
//! Every mission is run once with the linear TDT and re-corrected with the stepped and the
//! distance-scaled stepped TDTs (the same raw record, as §4.6 intends). Jobs are numbered before
//! any thread starts and results are stored by job number, so the output is the same for any thread
//! count.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mdl_agents::{run, MissionResult, Scenario};
use mdl_core::metrics::coverage_gain_pct;
use mdl_core::tdt::TdtKind;
use mdl_sim::world::PaperShape;
use serde::Serialize;

use crate::overrides::{apply, Override};

/// The dissertation's numbers, transcribed (Tables 9–13).
const PAPER_TABLES: &str = include_str!("../data/paper-tables.csv");

/// Movement error levels of both experiments.
pub const MOVEMENT_LEVELS: [f64; 5] = [0.150, 0.175, 0.200, 0.225, 0.250];

/// One cell of the sweep: an experiment at one error setting.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    experiment: u8,
    /// Experiment one's shape; `None` for experiment two.
    shape: Option<PaperShape>,
    robots: usize,
    pos_rot: f64,
    movement: f64,
}

impl Cell {
    fn scenario(&self, seed: u64) -> Scenario {
        match self.shape {
            Some(shape) => {
                Scenario::paper_experiment_one(shape, self.pos_rot, self.movement, "linear", seed)
            }
            None => Scenario::paper_experiment_two(
                self.robots,
                self.pos_rot,
                self.movement,
                "linear",
                seed,
            ),
        }
    }

    fn shape_name(&self) -> &'static str {
        match self.shape {
            Some(PaperShape::Rectangle) => "rectangle",
            Some(PaperShape::Ellipse) => "ellipse",
            Some(PaperShape::Triangle) => "triangle",
            Some(PaperShape::Potato) => "potato",
            None => "three-objects",
        }
    }
}

/// One mission under one TDT.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    pub experiment: u8,
    pub shape: &'static str,
    pub robots: usize,
    pub pos_rot_error: f64,
    pub movement_error: f64,
    pub seed: u64,
    pub tdt: &'static str,
    pub end: String,
    pub ticks: u64,
    /// Mean over the robots' local maps.
    pub cov_raw: f64,
    pub cov_corrected: f64,
    pub gain_abs: f64,
    pub gain_pct: f64,
}

fn cells() -> Vec<Cell> {
    let mut v = Vec::new();
    for shape in [
        PaperShape::Rectangle,
        PaperShape::Ellipse,
        PaperShape::Triangle,
    ] {
        for pos_rot in [0.0, 2.0] {
            for movement in MOVEMENT_LEVELS {
                v.push(Cell {
                    experiment: 1,
                    shape: Some(shape),
                    robots: 1,
                    pos_rot,
                    movement,
                });
            }
        }
    }
    for pos_rot in [0.0, 2.0] {
        for movement in MOVEMENT_LEVELS {
            v.push(Cell {
                experiment: 2,
                shape: None,
                robots: 2,
                pos_rot,
                movement,
            });
        }
    }
    v
}

const ENGINES: [(&str, TdtKind); 3] = [
    ("linear", TdtKind::LINEAR),
    ("stepped", TdtKind::Stepped),
    ("scaled-stepped", TdtKind::ScaledStepped),
];

fn rows_of(cell: &Cell, seed: u64, mut result: MissionResult) -> Result<Vec<RunRow>> {
    let mut rows = Vec::new();
    for (name, engine) in ENGINES {
        result.recorrect(&engine)?;
        let n = result.robots.len() as f64;
        let cov_raw = result
            .robots
            .iter()
            .map(|r| r.metrics_raw.paper_coverage)
            .sum::<f64>()
            / n;
        let cov_corrected = result
            .robots
            .iter()
            .map(|r| r.metrics_corrected.paper_coverage)
            .sum::<f64>()
            / n;
        rows.push(RunRow {
            experiment: cell.experiment,
            shape: cell.shape_name(),
            robots: cell.robots,
            pos_rot_error: cell.pos_rot,
            movement_error: cell.movement,
            seed,
            tdt: name,
            end: format!("{:?}", result.end),
            ticks: result.ticks,
            cov_raw,
            cov_corrected,
            gain_abs: cov_raw - cov_corrected,
            gain_pct: coverage_gain_pct(cov_raw, cov_corrected).unwrap_or(0.0),
        });
    }
    Ok(rows)
}

/// Runs every cell for seeds `0..seeds` on `threads` threads.
///
/// `overrides` (`--set`) are applied to every scenario before it runs; they are checked on the
/// first scenario before any thread starts.
pub fn run_sweep(
    seeds: u64,
    threads: usize,
    progress: bool,
    overrides: &[Override],
) -> Result<Vec<RunRow>> {
    let jobs: Vec<(Cell, u64)> = cells()
        .into_iter()
        .flat_map(|c| (0..seeds).map(move |s| (c, s)))
        .collect();
    if let Some(&(cell, seed)) = jobs.first() {
        apply(&cell.scenario(seed), overrides)?;
    }
    let bar = if progress {
        ProgressBar::new(jobs.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} missions, {elapsed} elapsed, ~{eta} left",
        )
        .expect("a valid template"),
    );
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Vec<RunRow>>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(cell, seed)) = jobs.get(k) else {
                    break;
                };
                let rows = apply(&cell.scenario(seed), overrides)
                    .and_then(|s| run(&s).map_err(anyhow::Error::from))
                    .and_then(|r| rows_of(&cell, seed, r));
                results.lock().expect("no thread panics holding it")[k] = Some(rows);
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    let mut rows = Vec::new();
    for r in results.into_inner().expect("threads are done") {
        rows.extend(r.expect("every job ran")?);
    }
    Ok(rows)
}

/// Mean and the half-width of a 95 % confidence interval (normal approximation).
fn mean_ci(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (m, f64::NAN);
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, 1.96 * (var / n).sqrt())
}

/// The dissertation's value for a table cell, if it has one.
fn paper_value(table: u8, shape: &str, pos_rot: f64, movement: f64, tdt: &str) -> Option<f64> {
    PAPER_TABLES.lines().skip(1).find_map(|line| {
        let f: Vec<&str> = line.split(',').collect();
        let ok = f.len() == 10
            && f[0].parse::<u8>().ok()? == table
            && f[2] == shape
            && f[4] == if pos_rot == 0.0 { "0/0" } else { "2/2" }
            && (f[5].parse::<f64>().ok()? - movement).abs() < 1e-9
            && f[7] == tdt;
        ok.then(|| f[9].parse().ok()).flatten()
    })
}

/// The tables, ours beside the dissertation's.
pub fn report(rows: &[RunRow], seeds: u64) -> String {
    let mut out = String::new();
    let pick = |exp: u8, shape: &str, pos_rot: f64, movement: f64, tdt: &str| -> Vec<&RunRow> {
        rows.iter()
            .filter(|r| {
                r.experiment == exp
                    && r.shape == shape
                    && r.pos_rot_error == pos_rot
                    && (r.movement_error - movement).abs() < 1e-9
                    && r.tdt == tdt
            })
            .collect()
    };
    for (table, shape) in [(9u8, "rectangle"), (10, "ellipse"), (11, "triangle")] {
        let _ = writeln!(
            out,
            "Table {table} — experiment one, {shape}: mean % improvement of coverage with the linear TDT ({seeds} seeds, ± 95 % CI)"
        );
        let _ = writeln!(
            out,
            "{:<8} {:>7}  {:>22} {:>10}",
            "pos/rot", "MovE", "ours", "paper"
        );
        for pos_rot in [0.0, 2.0] {
            for m in MOVEMENT_LEVELS {
                let v: Vec<f64> = pick(1, shape, pos_rot, m, "linear")
                    .iter()
                    .map(|r| r.gain_pct)
                    .collect();
                let (mean, ci) = mean_ci(&v);
                let paper = paper_value(table, shape, pos_rot, m, "linear")
                    .map_or("-".into(), |p| format!("{p:.3}"));
                let _ = writeln!(
                    out,
                    "{:<8} {:>7.3}  {:>12.3} ± {:>7.3} {:>10}",
                    if pos_rot == 0.0 { "0/0" } else { "2/2" },
                    m,
                    mean,
                    ci,
                    paper
                );
            }
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "Table 12 — experiment two, 2 robots: mean absolute coverage gain per local map, linear TDT ({seeds} seeds)"
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>20} {:>8}  {:>20} {:>8}",
        "MovE", "traction: ours", "paper", "full set: ours", "paper"
    );
    for m in MOVEMENT_LEVELS {
        let mut line = format!("{m:>7.3}");
        for pos_rot in [0.0, 2.0] {
            let v: Vec<f64> = pick(2, "three-objects", pos_rot, m, "linear")
                .iter()
                .map(|r| r.gain_abs)
                .collect();
            let (mean, ci) = mean_ci(&v);
            let paper = paper_value(12, "three-objects", pos_rot, m, "linear")
                .map_or("-".into(), |p| format!("{p:.1}"));
            let _ = write!(line, "  {mean:>11.1} ± {ci:>6.1} {paper:>8}");
        }
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "Table 13 — experiment two, 2 robots, full error set: mean absolute gain by TDT ({seeds} seeds; paper in brackets)"
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>18} {:>18} {:>18}",
        "MovE", "linear", "stepped", "scaled-stepped"
    );
    for m in MOVEMENT_LEVELS {
        let mut line = format!("{m:>7.3}");
        for tdt in ["linear", "stepped", "scaled-stepped"] {
            let v: Vec<f64> = pick(2, "three-objects", 2.0, m, tdt)
                .iter()
                .map(|r| r.gain_abs)
                .collect();
            let (mean, _) = mean_ci(&v);
            let table = if tdt == "linear" { 12 } else { 13 };
            let paper = paper_value(table, "three-objects", 2.0, m, tdt)
                .map_or("-".into(), |p| format!("{p:.1}"));
            let _ = write!(line, "  {mean:>8.1} [{paper:>6}]");
        }
        let _ = writeln!(out, "{line}");
    }
    out
}

/// Writes `runs.csv` and `runs.json` (every run) and `tables.txt` into `dir`.
pub fn write_outputs(dir: &Path, rows: &[RunRow], tables: &str) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut csv = String::from(
        "experiment,shape,robots,pos_rot_error,movement_error,seed,tdt,end,ticks,cov_raw,cov_corrected,gain_abs,gain_pct\n",
    );
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.experiment,
            r.shape,
            r.robots,
            r.pos_rot_error,
            r.movement_error,
            r.seed,
            r.tdt,
            r.end,
            r.ticks,
            r.cov_raw,
            r.cov_corrected,
            r.gain_abs,
            r.gain_pct
        );
    }
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("runs.csv", &csv)?;
    write("runs.json", &serde_json::to_string_pretty(rows)?)?;
    write("tables.txt", tables)?;
    Ok(())
}
