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

use anyhow::{anyhow, bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mdl_agents::{run, MissionResult, Scenario};
use mdl_core::metrics::coverage_gain_pct;
use mdl_core::tdt::TdtKind;
use mdl_sim::world::PaperShape;
use serde::{Deserialize, Serialize};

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

/// Raw and corrected paper coverage, each the mean over the robots' local maps.
fn coverage(result: &MissionResult) -> (f64, f64) {
    let n = result.robots.len() as f64;
    let raw = result
        .robots
        .iter()
        .map(|r| r.metrics_raw.paper_coverage)
        .sum::<f64>()
        / n;
    let corrected = result
        .robots
        .iter()
        .map(|r| r.metrics_corrected.paper_coverage)
        .sum::<f64>()
        / n;
    (raw, corrected)
}

fn rows_of(cell: &Cell, seed: u64, mut result: MissionResult) -> Result<Vec<RunRow>> {
    let mut rows = Vec::new();
    for (name, engine) in ENGINES {
        // The mission ran with the linear TDT; only the other engines need a re-correction.
        if result.tdt != name {
            result.recorrect(&engine)?;
        }
        let (cov_raw, cov_corrected) = coverage(&result);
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
    let per_job = run_jobs(&jobs, threads, progress, |&(cell, seed)| {
        apply(&cell.scenario(seed), overrides)
            .and_then(|s| run(&s).map_err(anyhow::Error::from))
            .and_then(|r| rows_of(&cell, seed, r))
    })?;
    Ok(per_job.into_iter().flatten().collect())
}

/// Runs `f` on every job on `threads` threads and returns the results in job order (so the output
/// does not depend on the thread count); the first failing job's error, in job order, is returned.
fn run_jobs<J: Sync, R: Send>(
    jobs: &[J],
    threads: usize,
    progress: bool,
    f: impl Fn(&J) -> Result<R> + Sync,
) -> Result<Vec<R>> {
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
    let results: Mutex<Vec<Option<Result<R>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(k) else {
                    break;
                };
                let r = f(job);
                results.lock().expect("no thread panics holding it")[k] = Some(r);
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    results
        .into_inner()
        .expect("threads are done")
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

/// Mean and the half-width of a 95 % confidence interval (normal approximation).
pub(crate) fn mean_ci(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (m, f64::NAN);
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, 1.96 * (var / n).sqrt())
}

/// The dissertation's value for a table cell, if it has one.
pub(crate) fn paper_value(
    table: u8,
    shape: &str,
    pos_rot: f64,
    movement: f64,
    tdt: &str,
) -> Option<f64> {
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

/// A user-defined sweep grid (`mdlsim sweep --grid FILE.toml`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    /// A preset name or a scenario file path (relative paths are tried from the grid file's
    /// directory too).
    pub base: String,
    /// Seeds per grid point (0..N); `--seeds` overrides it. Default 30.
    #[serde(default)]
    pub seeds: Option<u64>,
    /// TDTs every mission is (re-)corrected with; empty: the scenario's own `tdt`.
    #[serde(default)]
    pub tdts: Vec<String>,
    /// The axes; the grid is their cartesian product (the first axis varies slowest).
    #[serde(default)]
    pub axis: Vec<Axis>,
}

/// One axis of a grid: a scenario key (as for `--set`) and the values it takes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    pub key: String,
    pub values: Vec<toml::Value>,
}

impl GridFile {
    /// Parses and checks a grid file; errors are one line naming the file (and the line).
    pub fn parse(text: &str, file: &str) -> Result<GridFile> {
        let grid: GridFile = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!(" line {line}:")
                })
                .unwrap_or_default();
            let msg = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
            anyhow!("grid file {file}:{at} {msg}")
        })?;
        if grid.seeds == Some(0) {
            bail!("grid file {file}: seeds must be at least 1, got 0");
        }
        let mut seen = Vec::new();
        for a in &grid.axis {
            if a.values.is_empty() {
                bail!("grid file {file}: axis `{}` has no values", a.key);
            }
            if a.key.trim() == "seed" {
                bail!("grid file {file}: axis `seed` is not allowed; seeds come from `seeds`");
            }
            if seen.contains(&a.key) {
                bail!("grid file {file}: axis `{}` is given twice", a.key);
            }
            seen.push(a.key.clone());
        }
        for t in &grid.tdts {
            if TdtKind::from_name(t).is_err() {
                bail!(
                    "grid file {file}: tdts: `{t}` is not a TDT; valid names are {}",
                    TdtKind::NAMES.join(", ")
                );
            }
        }
        Ok(grid)
    }

    /// Every grid point: one value index per axis, the first axis varying slowest.
    fn points(&self) -> Vec<Vec<usize>> {
        let mut points = vec![Vec::new()];
        for a in &self.axis {
            points = points
                .into_iter()
                .flat_map(|p| {
                    (0..a.values.len()).map(move |i| {
                        let mut q = p.clone();
                        q.push(i);
                        q
                    })
                })
                .collect();
        }
        points
    }

    /// The overrides of one grid point.
    fn overrides(&self, point: &[usize]) -> Result<Vec<Override>> {
        self.axis
            .iter()
            .zip(point)
            .map(|(a, &i)| {
                let v = &a.values[i];
                let o = Override::parse(&format!("{}={}", a.key, value_text(v)))?;
                Ok(Override {
                    value: v.clone(),
                    ..o
                })
            })
            .collect()
    }
}

/// A grid value as text: strings bare, everything else in TOML form.
fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// One mission of a grid under one TDT.
#[derive(Debug, Clone)]
pub struct GridRow {
    pub point: usize,
    /// The value of each axis, in the grid file's order.
    pub values: Vec<toml::Value>,
    pub seed: u64,
    pub tdt: String,
    pub end: String,
    pub ticks: u64,
    pub cov_raw: f64,
    pub cov_corrected: f64,
    pub gain_abs: f64,
    pub gain_pct: f64,
}

/// Runs every grid point × seeds `0..seeds` on `threads` threads. `set` overrides are applied to
/// the base scenario before the point's own. Every point is checked before any thread starts.
pub fn run_grid(
    grid: &GridFile,
    base: &Scenario,
    seeds: u64,
    threads: usize,
    progress: bool,
    set: &[Override],
) -> Result<Vec<GridRow>> {
    let points = grid.points();
    let mut scenarios = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let mut o = set.to_vec();
        o.extend(grid.overrides(p)?);
        let s = apply(base, &o).with_context(|| format!("grid point {k}"))?;
        scenarios.push(s);
    }
    let tdts: Vec<Option<(String, TdtKind)>> = if grid.tdts.is_empty() {
        vec![None]
    } else {
        grid.tdts
            .iter()
            .map(|t| Ok(Some((t.clone(), TdtKind::from_name(t)?))))
            .collect::<Result<_>>()?
    };
    let jobs: Vec<(usize, u64)> = (0..points.len())
        .flat_map(|k| (0..seeds).map(move |s| (k, s)))
        .collect();
    let per_job = run_jobs(&jobs, threads, progress, |&(k, seed)| {
        let mut s = scenarios[k].clone();
        s.seed = seed;
        let mut result = run(&s)?;
        let values: Vec<toml::Value> = grid
            .axis
            .iter()
            .zip(&points[k])
            .map(|(a, &i)| a.values[i].clone())
            .collect();
        let mut rows = Vec::new();
        for t in &tdts {
            let name = match t {
                Some((name, kind)) => {
                    result.recorrect(kind)?;
                    name.clone()
                }
                None => s.tdt.clone(),
            };
            let (cov_raw, cov_corrected) = coverage(&result);
            rows.push(GridRow {
                point: k,
                values: values.clone(),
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
    })?;
    Ok(per_job.into_iter().flatten().collect())
}

/// Mean gain (absolute and %) ± 95 % CI per grid point and TDT.
pub fn grid_report(grid: &GridFile, rows: &[GridRow], seeds: u64) -> String {
    let mut out = String::new();
    let n_points = rows.iter().map(|r| r.point + 1).max().unwrap_or(0);
    let _ = writeln!(
        out,
        "Grid over {}: {n_points} points × {seeds} seeds — mean coverage gain per local map (± 95 % CI)",
        grid.base
    );
    let mut groups: Vec<(usize, &str)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.point, r.tdt.as_str())) {
            groups.push((r.point, r.tdt.as_str()));
        }
    }
    let cell = |r: &GridRow, i: usize| value_text(&r.values[i]);
    let widths: Vec<usize> = grid
        .axis
        .iter()
        .enumerate()
        .map(|(i, a)| {
            rows.iter()
                .map(|r| cell(r, i).chars().count())
                .chain([a.key.chars().count()])
                .max()
                .unwrap_or(1)
        })
        .collect();
    let mut head = String::new();
    for (a, w) in grid.axis.iter().zip(&widths) {
        let _ = write!(head, "{:<w$}  ", a.key);
    }
    let _ = writeln!(
        out,
        "{head}{:<14} {:>20} {:>20}",
        "tdt", "gain (abs)", "gain (%)"
    );
    for (point, tdt) in groups {
        let g: Vec<&GridRow> = rows
            .iter()
            .filter(|r| r.point == point && r.tdt == tdt)
            .collect();
        let mut line = String::new();
        for (i, w) in widths.iter().enumerate() {
            let _ = write!(line, "{:<w$}  ", cell(g[0], i));
        }
        let (a, ac) = mean_ci(&g.iter().map(|r| r.gain_abs).collect::<Vec<_>>());
        let (p, pc) = mean_ci(&g.iter().map(|r| r.gain_pct).collect::<Vec<_>>());
        let _ = writeln!(
            out,
            "{line}{tdt:<14} {a:>10.2} ± {ac:>7.2} {p:>10.2} ± {pc:>7.2}"
        );
    }
    out
}

fn csv_field(s: String) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// Writes `runs.csv` and `runs.json` (every run, one column per axis key) and `tables.txt`.
pub fn write_grid_outputs(
    dir: &Path,
    grid: &GridFile,
    rows: &[GridRow],
    tables: &str,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut csv = String::from("point,");
    for a in &grid.axis {
        csv.push_str(&csv_field(a.key.clone()));
        csv.push(',');
    }
    csv.push_str("seed,tdt,end,ticks,cov_raw,cov_corrected,gain_abs,gain_pct\n");
    let mut json = Vec::new();
    for r in rows {
        let _ = write!(csv, "{},", r.point);
        let mut obj = serde_json::Map::new();
        obj.insert("point".into(), r.point.into());
        for (a, v) in grid.axis.iter().zip(&r.values) {
            let _ = write!(csv, "{},", csv_field(value_text(v)));
            obj.insert(a.key.clone(), serde_json::to_value(v)?);
        }
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            r.seed, r.tdt, r.end, r.ticks, r.cov_raw, r.cov_corrected, r.gain_abs, r.gain_pct
        );
        obj.insert("seed".into(), r.seed.into());
        obj.insert("tdt".into(), r.tdt.clone().into());
        obj.insert("end".into(), r.end.clone().into());
        obj.insert("ticks".into(), r.ticks.into());
        for (k, v) in [
            ("cov_raw", r.cov_raw),
            ("cov_corrected", r.cov_corrected),
            ("gain_abs", r.gain_abs),
            ("gain_pct", r.gain_pct),
        ] {
            obj.insert(k.into(), serde_json::to_value(v)?);
        }
        json.push(serde_json::Value::Object(obj));
    }
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("runs.csv", &csv)?;
    write("runs.json", &serde_json::to_string_pretty(&json)?)?;
    write("tables.txt", tables)?;
    Ok(())
}
