//! Sweeps from Python, in three steps so that they can be spread over processes and machines
//! (the Ray backend of `python/mdlsim/_sweep.py`): [`sweep_plan`] checks the sweep and says how
//! many jobs it has, [`sweep_jobs`] runs one range of jobs and returns its rows as JSON (which
//! round-trips every float to the same bits), and [`sweep_finish`] checks that the ranges tile
//! the sweep, joins them in job order and writes the result files through `mdl-report`, the
//! CLI's own writers. A local sweep is the same three steps with one range.

use std::ops::Range;
use std::path::PathBuf;

use mdl_agents::overrides::OverrideError;
use mdl_agents::sweep::columns::{columns, Value};
use mdl_agents::sweep::{
    keep_nothing, GridFile, GridRow, Job, JobRunner, MissionHook, Progress, RunRow, SweepError,
};
use mdl_agents::Scenario;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::{chain, from_toml, input_error, load_scenario, override_of};

fn sweep_error(e: SweepError) -> PyErr {
    match &e {
        SweepError::Override(OverrideError::Invalid { arg, why, .. }) => {
            input_error(format!("set: cannot apply `{arg}`: {why}"))
        }
        SweepError::GridPoint {
            point,
            source: OverrideError::Invalid { arg, why, .. },
        } => input_error(format!("grid point {point}: cannot apply `{arg}`: {why}")),
        // Writing a mission's maps failed: the disk's fault, not the sweep's.
        SweepError::Hook { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        _ => input_error(chain(&e)),
    }
}

/// A sweep as the Python arguments describe it, parsed and checked.
enum Plan {
    /// The dissertation's experiments.
    Paper {
        seeds: u64,
        set: Vec<mdl_agents::Override>,
    },
    /// A user's grid over a base scenario.
    Grid {
        grid: GridFile,
        base: Box<Scenario>,
        seeds: u64,
        set: Vec<mdl_agents::Override>,
    },
}

/// The rows of a range of jobs.
enum Rows {
    Paper(Vec<RunRow>),
    Grid(Vec<GridRow>),
}

impl Plan {
    /// Parses the arguments every step takes alike and checks every override, so that each step
    /// fails the same way on a bad sweep.
    fn new(
        grid_text: Option<&str>,
        grid_name: &str,
        grid_dir: Option<PathBuf>,
        seeds: Option<u64>,
        set: &[(String, Bound<'_, PyAny>)],
    ) -> PyResult<Plan> {
        if seeds == Some(0) {
            return Err(input_error("seeds = 0: must be at least 1"));
        }
        let set = set
            .iter()
            .map(|(k, v)| override_of(k, v))
            .collect::<PyResult<Vec<_>>>()?;
        match grid_text {
            None => {
                mdl_agents::sweep::check_overrides(&set).map_err(sweep_error)?;
                Ok(Plan::Paper {
                    seeds: seeds.unwrap_or(30),
                    set,
                })
            }
            Some(text) => {
                let grid = GridFile::parse(text, grid_name).map_err(sweep_error)?;
                let base = load_scenario(&grid.base, grid_dir.as_deref())
                    .map_err(|e| input_error(format!("grid {grid_name}: base: {e}")))?;
                grid.scenarios(&base, &set).map_err(sweep_error)?;
                let seeds = seeds.or(grid.seeds).unwrap_or(30);
                Ok(Plan::Grid {
                    grid,
                    base: Box::new(base),
                    seeds,
                    set,
                })
            }
        }
    }

    fn seeds(&self) -> u64 {
        match self {
            Plan::Paper { seeds, .. } | Plan::Grid { seeds, .. } => *seeds,
        }
    }

    fn jobs(&self) -> usize {
        match self {
            Plan::Paper { seeds, .. } => mdl_agents::sweep_job_count(*seeds),
            Plan::Grid { grid, seeds, .. } => grid.job_count(*seeds),
        }
    }

    /// Rows per job: one per TDT every mission is scored with.
    fn rows_per_job(&self) -> usize {
        match self {
            Plan::Paper { .. } => mdl_agents::sweep::PAPER_ROWS_PER_JOB,
            Plan::Grid { grid, .. } => grid.tdts.len().max(1),
        }
    }

    fn run(&self, jobs: Range<usize>, runner: &JobRunner<'_>) -> Result<Rows, SweepError> {
        Ok(match self {
            Plan::Paper { seeds, set } => {
                Rows::Paper(mdl_agents::run_sweep_jobs(*seeds, jobs, runner, set)?)
            }
            Plan::Grid {
                grid,
                base,
                seeds,
                set,
            } => Rows::Grid(mdl_agents::run_grid_jobs(
                grid, base, *seeds, jobs, runner, set,
            )?),
        })
    }

    /// The directory of one mission's maps under `maps`: `cell-<c>-seed-<s>` for the
    /// dissertation's sweep, `point-<p>-seed-<s>` for a grid.
    fn mission_dir(&self, maps: &std::path::Path, job: Job) -> PathBuf {
        let what = match self {
            Plan::Paper { .. } => "cell",
            Plan::Grid { .. } => "point",
        };
        maps.join(format!("{what}-{}-seed-{}", job.cell, job.seed))
    }

    /// Decodes the rows [`sweep_jobs`] returned for `jobs`, checking that there is one per job
    /// and TDT.
    fn decode(&self, jobs: &Range<usize>, json: &str) -> PyResult<Rows> {
        let bad =
            |why: String| input_error(format!("rows of jobs {}..{}: {why}", jobs.start, jobs.end));
        let rows = match self {
            Plan::Paper { .. } => {
                Rows::Paper(serde_json::from_str(json).map_err(|e| bad(e.to_string()))?)
            }
            Plan::Grid { .. } => {
                Rows::Grid(serde_json::from_str(json).map_err(|e| bad(e.to_string()))?)
            }
        };
        let (n, want) = (rows.len(), jobs.len() * self.rows_per_job());
        if n != want {
            return Err(bad(format!(
                "{n} rows, expected {want} ({} per job)",
                self.rows_per_job()
            )));
        }
        Ok(rows)
    }
}

impl Rows {
    fn len(&self) -> usize {
        match self {
            Rows::Paper(r) => r.len(),
            Rows::Grid(r) => r.len(),
        }
    }

    fn json(&self) -> serde_json::Result<String> {
        match self {
            Rows::Paper(r) => serde_json::to_string(r),
            Rows::Grid(r) => serde_json::to_string(r),
        }
    }
}

/// Checks a sweep and returns `(jobs, seeds, rows_per_job)`: job `k` is cell (or grid point)
/// `k // seeds` at seed `k % seeds`.
#[pyfunction]
#[pyo3(signature = (grid_text, grid_name, grid_dir, seeds, set))]
pub fn sweep_plan(
    grid_text: Option<&str>,
    grid_name: &str,
    grid_dir: Option<PathBuf>,
    seeds: Option<u64>,
    set: Vec<(String, Bound<'_, PyAny>)>,
) -> PyResult<(usize, u64, usize)> {
    let plan = Plan::new(grid_text, grid_name, grid_dir, seeds, &set)?;
    Ok((plan.jobs(), plan.seeds(), plan.rows_per_job()))
}

/// Runs jobs `start..end` of a sweep on `threads` threads with the GIL released and returns their
/// rows as JSON. `progress`, if given, is called with `(done, total)` of this range after each
/// mission. `maps`, if given, receives every mission's maps as ROS map_server maps, one
/// directory a mission (`mdl_report::ros_map::write_mission_maps`).
#[pyfunction]
#[pyo3(signature = (grid_text, grid_name, grid_dir, seeds, set, start, end, threads, progress=None, maps=None))]
#[allow(clippy::too_many_arguments)] // the sweep's description, the range, and how to run it
pub fn sweep_jobs(
    py: Python<'_>,
    grid_text: Option<&str>,
    grid_name: &str,
    grid_dir: Option<PathBuf>,
    seeds: Option<u64>,
    set: Vec<(String, Bound<'_, PyAny>)>,
    start: usize,
    end: usize,
    threads: usize,
    progress: Option<Py<PyAny>>,
    maps: Option<PathBuf>,
) -> PyResult<String> {
    if threads == 0 {
        return Err(input_error("threads = 0: must be at least 1"));
    }
    let plan = Plan::new(grid_text, grid_name, grid_dir, seeds, &set)?;
    let report = |p: Progress| {
        if let Some(callback) = &progress {
            Python::attach(|py| {
                if let Err(e) = callback.call1(py, (p.done, p.total)) {
                    e.write_unraisable(py, Some(callback.bind(py)));
                }
            });
        }
    };
    let write_maps = |job: Job, result: &mdl_agents::MissionResult| {
        let dir = plan.mission_dir(maps.as_deref().expect("only called with maps"), job);
        mdl_report::ros_map::write_mission_maps(&dir, result)
            .map(drop)
            .map_err(|e| format!("maps: {e:#}"))
    };
    let keep: MissionHook<'_> = if maps.is_some() {
        &write_maps
    } else {
        &keep_nothing
    };
    let rows = crate::interruptibly(py, |stop| {
        let runner = JobRunner::on(threads)
            .with_progress(&report)
            .keeping(keep)
            .stopping(stop);
        plan.run(start..end, &runner)
    })?
    .map_err(sweep_error)?;
    rows.json()
        .map_err(|e| input_error(format!("rows of jobs {start}..{end}: {e}")))
}

/// Joins the rows of `chunks` (`(start, end, rows_json)`, in any order) into the whole sweep's
/// rows, in job order; writes `runs.csv`, `runs.json`, `tables.txt` (and for the dissertation's
/// sweep the figures) into `out` if it is given. Returns the rows as dicts, as `runs.json` has
/// them, and the tables (None without `out`). With `partial`, the chunks may leave jobs out (an
/// interrupted sweep) and nothing is written.
#[pyfunction]
#[pyo3(signature = (grid_text, grid_name, grid_dir, seeds, set, chunks, out, partial=false))]
#[allow(clippy::too_many_arguments)] // the sweep's description, its rows, and where they go
pub fn sweep_finish<'py>(
    py: Python<'py>,
    grid_text: Option<&str>,
    grid_name: &str,
    grid_dir: Option<PathBuf>,
    seeds: Option<u64>,
    set: Vec<(String, Bound<'py, PyAny>)>,
    mut chunks: Vec<(usize, usize, String)>,
    out: Option<PathBuf>,
    partial: bool,
) -> PyResult<(Bound<'py, PyList>, Option<String>)> {
    let plan = Plan::new(grid_text, grid_name, grid_dir, seeds, &set)?;
    if partial && out.is_some() {
        return Err(input_error("out: a partial sweep writes no files"));
    }
    chunks.sort_by_key(|c| (c.0, c.1));
    let mut next = 0;
    for (start, end, _) in &chunks {
        let follows = if partial {
            *start >= next
        } else {
            *start == next
        };
        if !follows || end <= start || *end > plan.jobs() {
            return Err(input_error(format!(
                "chunks: jobs {start}..{end} do not follow jobs ..{next}; every job of 0..{} must be in exactly one chunk",
                plan.jobs()
            )));
        }
        next = *end;
    }
    if !partial && next != plan.jobs() {
        return Err(input_error(format!(
            "chunks: they end at job {next}, the sweep has jobs 0..{}",
            plan.jobs()
        )));
    }
    let mut paper = Vec::new();
    let mut grid_rows = Vec::new();
    for (start, end, json) in &chunks {
        match plan.decode(&(*start..*end), json)? {
            Rows::Paper(r) => paper.extend(r),
            Rows::Grid(r) => grid_rows.extend(r),
        }
    }
    let written = |r: anyhow::Result<String>| {
        r.map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{e:#}")))
    };
    let rows = PyList::empty(py);
    let tables = match &plan {
        Plan::Paper { seeds, .. } => {
            for r in &paper {
                rows.append(run_row(py, r)?)?;
            }
            match &out {
                Some(dir) => Some(written(mdl_report::write_sweep(dir, &paper, *seeds))?),
                None => None,
            }
        }
        Plan::Grid { grid, seeds, .. } => {
            for r in &grid_rows {
                rows.append(grid_row(py, grid, r)?)?;
            }
            match &out {
                Some(dir) => Some(written(mdl_report::write_grid(
                    dir, grid, &grid_rows, *seeds,
                ))?),
                None => None,
            }
        }
    };
    Ok((rows, tables))
}

/// A row as a dict: its columns as the CSV has them ([`columns`]), numbers as numbers and an
/// absent value as None.
fn set_columns<T: serde::Serialize>(d: &Bound<'_, PyDict>, row: &T) -> PyResult<()> {
    let cols = columns(row).map_err(|e| input_error(e.to_string()))?;
    for (name, value) in cols {
        match value {
            Value::Text(t) => d.set_item(name, t)?,
            Value::Int(i) => d.set_item(name, i)?,
            Value::Float(f) => d.set_item(name, f)?,
            Value::Missing => d.set_item(name, d.py().None())?,
        }
    }
    Ok(())
}

fn run_row<'py>(py: Python<'py>, r: &RunRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    set_columns(&d, r)?;
    Ok(d)
}

fn grid_row<'py>(py: Python<'py>, grid: &GridFile, r: &GridRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("point", r.point)?;
    for (a, v) in grid.axis.iter().zip(&r.values) {
        d.set_item(&a.key, from_toml(py, v)?)?;
    }
    d.set_item("seed", r.seed)?;
    d.set_item("tdt", &r.tdt)?;
    set_columns(&d, &r.score)?;
    Ok(d)
}
