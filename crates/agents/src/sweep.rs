//! Sweeps: the dissertation's experiments on the built-in scenarios ([`run_sweep`]) and
//! user-defined grids of scenario keys × seeds ([`run_grid`]), run in parallel.
//!
//! Every paper mission is run once with the linear TDT and re-corrected with the stepped and the
//! distance-scaled stepped TDTs (the same raw record, as §4.6 intends). Jobs are numbered before
//! any thread starts and results are stored by job number, so the rows are the same for any thread
//! count. A sweep can also be run a range of jobs at a time ([`run_sweep_jobs`], [`run_grid_jobs`]),
//! on other processes or machines: the rows of consecutive ranges, concatenated, are the rows of
//! the whole sweep, and they round-trip through serde (JSON included) bit for bit. Printing, files
//! and progress bars belong to the front ends: they pass a progress callback and get typed errors.

pub mod columns;

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use mdl_core::metrics::coverage_gain_pct;
use mdl_core::paint::PaintMode;
use mdl_core::tdt::{TdtError, TdtKind};
use mdl_sim::world::PaperShape;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::overrides::{apply, Override, OverrideError};
use crate::runner::{run_until, EndReason, MissionResult, TRUE_POSES};
use crate::scenario::{Scenario, ScenarioError};

/// Why a sweep or a grid file was refused or failed.
#[derive(Debug, Error)]
pub enum SweepError {
    /// An override (`--set`) was refused.
    #[error(transparent)]
    Override(#[from] OverrideError),
    /// A scenario was refused, or a mission failed or was stopped.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A TDT name of the grid is not a TDT.
    #[error(transparent)]
    Tdt(#[from] TdtError),
    /// A grid point's overrides do not give a valid scenario.
    #[error("grid point {point}")]
    GridPoint {
        /// The point's index, in [`GridFile::points`] order.
        point: usize,
        /// Why its overrides were refused.
        #[source]
        source: OverrideError,
    },
    /// A grid file that does not parse or is inconsistent; `why` names the line or the key.
    #[error("grid file {file}: {why}")]
    GridFile {
        /// The grid file as the user named it.
        file: String,
        /// What is wrong, naming the line or the key.
        why: String,
    },
    /// A front end's [`MissionHook`] failed on a job's mission.
    #[error("job {job} (cell {cell}, seed {seed}): {why}")]
    Hook {
        /// The job's number.
        job: usize,
        /// The job's cell (paper sweep) or grid point.
        cell: usize,
        /// The job's seed.
        seed: u64,
        /// The hook's message.
        why: String,
    },
    /// A range of jobs that is empty, reversed or reaches past the sweep's last job.
    #[error("jobs {start}..{end}: the sweep has jobs 0..{total}; a range must lie inside it and hold at least one")]
    JobRange {
        /// The first job asked for.
        start: usize,
        /// One past the last job asked for.
        end: usize,
        /// How many jobs the sweep has.
        total: usize,
    },
}

/// How far a sweep is: called once per finished mission, from the worker threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Missions finished so far (in no particular order of calls across threads).
    pub done: usize,
    /// Missions this run will finish: the jobs of the range being run.
    pub total: usize,
}

/// A progress callback that ignores every report.
pub fn no_progress(_: Progress) {}

/// One job of a sweep: its number, its cell (grid point) and its seed. Job `index` is cell
/// `index / seeds` at seed `index % seeds`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    /// The job's number in the whole sweep, from 0.
    pub index: usize,
    /// Its cell (paper sweep) or grid point: `index / seeds`.
    pub cell: usize,
    /// Its seed: `index % seeds`.
    pub seed: u64,
}

impl Job {
    fn of(index: usize, seeds: u64) -> Job {
        Job {
            index,
            cell: index / seeds as usize,
            seed: (index % seeds as usize) as u64,
        }
    }

    fn failed(self, why: String) -> SweepError {
        SweepError::Hook {
            job: self.index,
            cell: self.cell,
            seed: self.seed,
            why,
        }
    }
}

/// Called from the worker threads with every mission of a sweep as it ran, before any
/// re-correction: where a front end keeps what the rows leave out (its maps, say). An error fails
/// the job.
pub type MissionHook<'a> = &'a (dyn Fn(Job, &MissionResult) -> Result<(), String> + Sync);

/// A [`MissionHook`] that keeps nothing.
pub fn keep_nothing(_: Job, _: &MissionResult) -> Result<(), String> {
    Ok(())
}

/// How a range of sweep jobs is run: on how many threads, who hears of each finished mission,
/// what is kept of it, and when to stop.
#[derive(Clone, Copy)]
pub struct JobRunner<'a> {
    /// Worker threads (0 counts as 1); the rows do not depend on it.
    pub threads: usize,
    /// Told of every finished mission, from the worker threads.
    pub progress: &'a (dyn Fn(Progress) + Sync),
    /// Shown every mission as it ran: what a front end keeps of it.
    pub keep: MissionHook<'a>,
    /// Asked before every job and at every instant of every mission (a front end's Ctrl-C); once
    /// it says so, no job starts and running missions end with [`ScenarioError::Stopped`].
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

fn never() -> bool {
    false
}

impl JobRunner<'static> {
    /// `threads` threads, no progress, nothing kept, never stopped.
    pub fn on(threads: usize) -> Self {
        JobRunner {
            threads,
            progress: &no_progress,
            keep: &keep_nothing,
            stop: &never,
        }
    }
}

impl<'a> JobRunner<'a> {
    /// The same runner, reporting each finished mission to `progress`.
    pub fn with_progress(self, progress: &'a (dyn Fn(Progress) + Sync)) -> Self {
        JobRunner { progress, ..self }
    }

    /// The same runner, showing every mission to `keep`.
    pub fn keeping(self, keep: MissionHook<'a>) -> Self {
        JobRunner { keep, ..self }
    }

    /// The same runner, stopped once `stop` says so.
    pub fn stopping(self, stop: &'a (dyn Fn() -> bool + Sync)) -> Self {
        JobRunner { stop, ..self }
    }

    /// Runs one job's mission, stoppable, and shows it to `keep`.
    fn mission(&self, job: Job, s: &Scenario) -> Result<MissionResult, SweepError> {
        let result = run_until(s, self.stop)?;
        (self.keep)(job, &result).map_err(|why| job.failed(why))?;
        Ok(result)
    }
}

/// Movement error levels of both experiments.
pub const MOVEMENT_LEVELS: [f64; 5] = [0.150, 0.175, 0.200, 0.225, 0.250];

/// The cells of the dissertation's maps, both experiments' (100 × 100): the `p` of Eq. 43.
pub fn paper_map_cells() -> usize {
    Scenario::paper_experiment_one(PaperShape::Rectangle, 0.0, 0.15, "linear", 0)
        .grid()
        .expect("the paper scenario's grid is valid")
        .cells()
}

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

/// How one mission scored under one TDT: the columns every sweep row ends with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// What ended the mission (`completed`, `time_limit`, …).
    pub end: EndReason,
    /// The mission's simulated duration, seconds.
    pub duration: f64,
    /// Paper coverage (Eq. 36) of the raw local maps, mean over the robots.
    pub cov_raw: f64,
    /// Paper coverage of the corrected local maps, mean over the robots.
    pub cov_corrected: f64,
    /// `cov_raw − cov_corrected`.
    pub gain_abs: f64,
    /// `gain_abs` as a percentage of `cov_raw` (0 when `cov_raw` is 0).
    pub gain_pct: f64,
    /// Position error of the raw statements (world units), mean over the robots that recorded
    /// any ([`mdl_core::metrics::position_error`]).
    pub pos_err_raw: Option<f64>,
    /// The same for the corrected statements: what the TDT achieved.
    pub pos_err_corrected: Option<f64>,
}

impl Score {
    /// The score of `result` as it is corrected now.
    pub fn of(result: &MissionResult) -> Score {
        let (cov_raw, cov_corrected) = mean_coverage(result);
        Score {
            end: result.end,
            duration: result.duration,
            cov_raw,
            cov_corrected,
            gain_abs: cov_raw - cov_corrected,
            gain_pct: coverage_gain_pct(cov_raw, cov_corrected).unwrap_or(0.0),
            pos_err_raw: result.mean_position_error(PaintMode::Raw),
            pos_err_corrected: result.mean_position_error(PaintMode::Corrected),
        }
    }
}

/// One paper-sweep mission under one TDT.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// The dissertation's experiment: 1 (object trace, §5.2.1) or 2 (space-fill, §5.2.2).
    pub experiment: u8,
    /// Experiment one's object (`rectangle`, `potato`, `triangle`, `ellipse`), or
    /// `three-objects` for experiment two.
    pub shape: String,
    /// Robots in the mission: 1 in experiment one, 2 or 3 in experiment two.
    pub robots: usize,
    /// Both the position error range (world units) and the rotation error range (degrees): 0 or
    /// 2, the dissertation's "Pos/Rot" 0/0 and 2/2.
    pub pos_rot_error: f64,
    /// Movement error `M`, the traction loss per unit moved (one of [`MOVEMENT_LEVELS`]).
    pub movement_error: f64,
    /// The mission seed.
    pub seed: u64,
    /// The TDT the score is corrected with: `linear`, `stepped` or `scaled-stepped`.
    pub tdt: String,
    /// How the mission scored under that TDT.
    #[serde(flatten)]
    pub score: Score,
}

/// The sweep's cells: experiment one on each shape of §5.2.1 (rectangle, potato — Table 10's
/// "Ellipsoid" — and triangle) and on the ellipse, an extra shape of this project's; experiment
/// two with 2 and 3 robots (the dissertation tabulates 2 and reports that 3 made no difference).
/// Each at both error sets and every movement error level.
fn cells() -> Vec<Cell> {
    let mut v = Vec::new();
    for shape in [
        PaperShape::Rectangle,
        PaperShape::Potato,
        PaperShape::Triangle,
        PaperShape::Ellipse,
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
    for robots in [2, 3] {
        for pos_rot in [0.0, 2.0] {
            for movement in MOVEMENT_LEVELS {
                v.push(Cell {
                    experiment: 2,
                    shape: None,
                    robots,
                    pos_rot,
                    movement,
                });
            }
        }
    }
    v
}

/// The engines every mission of the dissertation's sweep is corrected with: its three TDTs, then
/// this project's heading-aware and smoothing engines (`mdl_core::pose_fit`).
pub const ENGINES: [&str; 5] = [
    "linear",
    "stepped",
    "scaled-stepped",
    "heading",
    "smoothing",
];

/// Rows each mission of the dissertation's sweep gives: one per engine of [`ENGINES`], then the
/// true-poses reference ([`crate::runner::TRUE_POSES`]).
pub const PAPER_ROWS_PER_JOB: usize = ENGINES.len() + 1;

/// Raw and corrected paper coverage, each the mean over the robots' local maps: the `cov_raw` and
/// `cov_corrected` of a sweep row.
fn mean_coverage(result: &MissionResult) -> (f64, f64) {
    let n = result.robots.len().max(1) as f64;
    let mean = |cov: fn(&crate::RobotResult) -> f64| result.robots.iter().map(cov).sum::<f64>() / n;
    (
        mean(|r| r.metrics_raw.paper_coverage),
        mean(|r| r.metrics_corrected.paper_coverage),
    )
}

fn rows_of(
    cell: &Cell,
    scenario: &Scenario,
    mut result: MissionResult,
) -> Result<Vec<RunRow>, SweepError> {
    let seed = scenario.seed;
    let mut rows = Vec::new();
    let mut models = None;
    // After the engines, the reference none can beat: every statement at its true pose.
    for name in ENGINES.into_iter().chain([TRUE_POSES]) {
        if name == TRUE_POSES {
            result.correct_to_truth()?;
        } else if result.tdt != name {
            // The mission ran with the linear TDT; only the other engines need a re-correction.
            result.recorrect_each(&scenario.engines(name, &mut models)?)?;
        }
        rows.push(RunRow {
            experiment: cell.experiment,
            shape: cell.shape_name().to_string(),
            robots: cell.robots,
            pos_rot_error: cell.pos_rot,
            movement_error: cell.movement,
            seed,
            tdt: name.to_string(),
            score: Score::of(&result),
        });
    }
    Ok(rows)
}

/// The jobs of the dissertation's sweep over seeds `0..seeds`: one per cell and seed, job
/// `k` being cell `k / seeds` at seed `k % seeds`.
fn paper_jobs(seeds: u64) -> Vec<(Cell, u64)> {
    cells()
        .into_iter()
        .flat_map(|c| (0..seeds).map(move |s| (c, s)))
        .collect()
}

/// How many jobs (missions) the dissertation's sweep over `seeds` seeds has; each gives one row
/// per TDT (linear, stepped, scaled-stepped).
pub fn sweep_job_count(seeds: u64) -> usize {
    cells().len() * seeds as usize
}

/// Checks that `jobs` is a non-empty range inside `0..total`.
fn check_range(jobs: &Range<usize>, total: usize) -> Result<(), SweepError> {
    if jobs.start < jobs.end && jobs.end <= total {
        Ok(())
    } else {
        Err(SweepError::JobRange {
            start: jobs.start,
            end: jobs.end,
            total,
        })
    }
}

/// Checks `overrides` (`--set`) on the first mission of the dissertation's sweep, so that a bad
/// key fails before any mission runs.
pub fn check_overrides(overrides: &[Override]) -> Result<(), SweepError> {
    apply(&cells()[0].scenario(0), overrides)?;
    Ok(())
}

/// Runs every cell for seeds `0..seeds` on `threads` threads (0 counts as 1).
///
/// `overrides` (`--set`) are applied to every scenario before it runs; they are checked on the
/// first scenario before any thread starts.
pub fn run_sweep(
    seeds: u64,
    threads: usize,
    progress: &(dyn Fn(Progress) + Sync),
    overrides: &[Override],
) -> Result<Vec<RunRow>, SweepError> {
    if seeds == 0 {
        return Ok(Vec::new());
    }
    let runner = JobRunner::on(threads).with_progress(progress);
    run_sweep_jobs(seeds, 0..sweep_job_count(seeds), &runner, overrides)
}

/// Runs the jobs `jobs` of the dissertation's sweep over `seeds` seeds (see [`sweep_job_count`])
/// and returns their rows, in job order: the same rows [`run_sweep`] gives for those jobs. The
/// runner's `keep` sees every mission before its rows are scored.
pub fn run_sweep_jobs(
    seeds: u64,
    jobs: Range<usize>,
    runner: &JobRunner<'_>,
    overrides: &[Override],
) -> Result<Vec<RunRow>, SweepError> {
    let all = paper_jobs(seeds);
    check_range(&jobs, all.len())?;
    check_overrides(overrides)?;
    let numbered: Vec<(usize, (Cell, u64))> = jobs.clone().zip(all[jobs].iter().copied()).collect();
    let per_job = run_jobs(&numbered, runner, |&(index, (cell, seed))| {
        let s = apply(&cell.scenario(seed), overrides)?;
        let result = runner.mission(Job::of(index, seeds), &s)?;
        rows_of(&cell, &s, result)
    })?;
    Ok(per_job.into_iter().flatten().collect())
}

/// Runs `f` on every job on the runner's threads and returns the results in job order (so the
/// output does not depend on the thread count); the first failing job's error, in job order, is
/// returned. Once the runner's `stop` says so no job starts; a job that did not run is then a
/// [`ScenarioError::Stopped`] at 0 s.
fn run_jobs<J: Sync, R: Send>(
    jobs: &[J],
    runner: &JobRunner<'_>,
    f: impl Fn(&J) -> Result<R, SweepError> + Sync,
) -> Result<Vec<R>, SweepError> {
    let (threads, progress) = (runner.threads, runner.progress);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<R, SweepError>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                if (runner.stop)() {
                    break;
                }
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(k) else {
                    break;
                };
                let r = f(job);
                results.lock().expect("no thread panics holding it")[k] = Some(r);
                progress(Progress {
                    done: done.fetch_add(1, Ordering::Relaxed) + 1,
                    total: jobs.len(),
                });
            });
        }
    });
    results
        .into_inner()
        .expect("threads are done")
        .into_iter()
        .map(|r| {
            r.unwrap_or(Err(SweepError::Scenario(ScenarioError::Stopped {
                at: 0.0,
            })))
        })
        .collect()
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
    /// A scenario key, dotted as for `--set` (`errors.movement_error`); not `seed`.
    pub key: String,
    /// The values it takes, in order; at least one.
    pub values: Vec<toml::Value>,
}

impl GridFile {
    /// Parses and checks a grid file; errors are one line naming the file (`file`, as the user
    /// knows it) and the line.
    pub fn parse(text: &str, file: &str) -> Result<GridFile, SweepError> {
        let fail = |why: String| SweepError::GridFile {
            file: file.to_string(),
            why,
        };
        let grid: GridFile = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!("line {line}: ")
                })
                .unwrap_or_default();
            let msg = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
            fail(format!("{at}{msg}"))
        })?;
        if grid.seeds == Some(0) {
            return Err(fail("seeds must be at least 1, got 0".into()));
        }
        let mut seen = Vec::new();
        for a in &grid.axis {
            if a.values.is_empty() {
                return Err(fail(format!("axis `{}` has no values", a.key)));
            }
            if a.key.trim() == "seed" {
                return Err(fail(
                    "axis `seed` is not allowed; seeds come from `seeds`".into(),
                ));
            }
            if seen.contains(&a.key) {
                return Err(fail(format!("axis `{}` is given twice", a.key)));
            }
            seen.push(a.key.clone());
        }
        for t in &grid.tdts {
            if TdtKind::from_name(t).is_err() {
                return Err(fail(format!(
                    "tdts: `{t}` is not a TDT; valid names are {}",
                    TdtKind::NAMES.join(", ")
                )));
            }
        }
        Ok(grid)
    }

    /// Every grid point: one value index per axis, the first axis varying slowest.
    pub fn points(&self) -> Vec<Vec<usize>> {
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
    fn overrides(&self, point: &[usize]) -> Result<Vec<Override>, OverrideError> {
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
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// One mission of a grid under one TDT.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridRow {
    /// The grid point's index, in [`GridFile::points`] order.
    pub point: usize,
    /// The value of each axis, in the grid file's order.
    pub values: Vec<toml::Value>,
    /// The mission seed.
    pub seed: u64,
    /// The TDT the score is corrected with: one of the grid's `tdts`, or the scenario's own.
    pub tdt: String,
    /// How the mission scored under that TDT.
    pub score: Score,
}

/// Runs every grid point × seeds `0..seeds` on `threads` threads (0 counts as 1). `set` overrides
/// are applied to the base scenario before the point's own. Every point is checked before any
/// thread starts.
pub fn run_grid(
    grid: &GridFile,
    base: &Scenario,
    seeds: u64,
    threads: usize,
    progress: &(dyn Fn(Progress) + Sync),
    set: &[Override],
) -> Result<Vec<GridRow>, SweepError> {
    if seeds == 0 {
        return Ok(Vec::new());
    }
    let jobs = grid.job_count(seeds);
    let runner = JobRunner::on(threads).with_progress(progress);
    run_grid_jobs(grid, base, seeds, 0..jobs, &runner, set)
}

impl GridFile {
    /// The scenario of every grid point, in point order: `base` with `set` applied, then the
    /// point's own values. Fails on the first point whose overrides are refused.
    pub fn scenarios(
        &self,
        base: &Scenario,
        set: &[Override],
    ) -> Result<Vec<Scenario>, SweepError> {
        let mut scenarios = Vec::new();
        for (k, p) in self.points().iter().enumerate() {
            let mut o = set.to_vec();
            o.extend(self.overrides(p)?);
            let s = apply(base, &o).map_err(|source| SweepError::GridPoint { point: k, source })?;
            scenarios.push(s);
        }
        Ok(scenarios)
    }

    /// How many jobs (missions) the grid has over `seeds` seeds: job `k` is point `k / seeds` at
    /// seed `k % seeds`; each gives one row per TDT.
    pub fn job_count(&self, seeds: u64) -> usize {
        self.points().len() * seeds as usize
    }
}

/// Runs the jobs `jobs` of a grid over `seeds` seeds (see [`GridFile::job_count`]) and returns
/// their rows in job order: the same rows [`run_grid`] gives for those jobs. Every point is
/// checked, not only those the range touches, so every range of a bad grid fails alike. The
/// runner's `keep` sees every mission before its rows are scored.
pub fn run_grid_jobs(
    grid: &GridFile,
    base: &Scenario,
    seeds: u64,
    jobs: Range<usize>,
    runner: &JobRunner<'_>,
    set: &[Override],
) -> Result<Vec<GridRow>, SweepError> {
    let points = grid.points();
    check_range(&jobs, points.len() * seeds as usize)?;
    let scenarios = grid.scenarios(base, set)?;
    let tdts: Vec<Option<String>> = if grid.tdts.is_empty() {
        vec![None]
    } else {
        grid.tdts
            .iter()
            .map(|t| TdtKind::from_name(t).map(|_| Some(t.clone())))
            .collect::<Result<_, TdtError>>()?
    };
    let jobs: Vec<Job> = jobs.map(|j| Job::of(j, seeds)).collect();
    let per_job = run_jobs(&jobs, runner, |&job| -> Result<_, SweepError> {
        let (k, seed) = (job.cell, job.seed);
        let mut s = scenarios[k].clone();
        s.seed = seed;
        let mut result = runner.mission(job, &s)?;
        let values: Vec<toml::Value> = grid
            .axis
            .iter()
            .zip(&points[k])
            .map(|(a, &i)| a.values[i].clone())
            .collect();
        let mut rows = Vec::new();
        let mut models = None;
        for t in &tdts {
            let name = match t {
                Some(name) => {
                    result.recorrect_each(&s.engines(name, &mut models)?)?;
                    name.clone()
                }
                None => s.tdt.clone(),
            };
            rows.push(GridRow {
                point: k,
                values: values.clone(),
                seed,
                tdt: name,
                score: Score::of(&result),
            });
        }
        Ok(rows)
    })?;
    Ok(per_job.into_iter().flatten().collect())
}
