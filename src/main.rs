//! `mdlsim`, the command line: thin wiring of argument parsing, reports and pictures over the
//! library crates. Nothing here is needed to use the library.

mod export;
mod output;
mod paint_example;
mod progress;
mod record;
mod render;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use mdl_agents::overrides;
use mdl_agents::PRESETS;
use mdl_core::metrics::MapMetrics;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use mdl_core::{GridSpec, LocalMap, RobotSpec};
use output::{outln, prepare_dir, prepare_file};

#[derive(Parser)]
#[command(
    name = "mdlsim",
    version,
    about = "Cooperative multi-robot mapping with after-the-fact map correction"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the dissertation's experiments (Tables 9–13) on the built-in scenarios and print
    /// our numbers beside its own; write every run as CSV and JSON.
    Sweep {
        /// Seeds per cell (0..N); default 30, or the grid file's `seeds`.
        #[arg(long)]
        seeds: Option<u64>,
        /// Worker threads (default: every core). The numbers do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Run a user-defined grid instead: a TOML file naming a base scenario, seeds, axes of
        /// scenario keys and values, and TDTs (see docs/cli.md). No plots are written for a grid.
        #[arg(long, value_name = "FILE.toml")]
        grid: Option<PathBuf>,
        /// Directory for runs.csv, runs.json, tables.txt and the SVG plots (fig37–39, fig52–53).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a scenario key (dotted TOML path, e.g. `radio.loss=0.1`) in every built-in
        /// scenario before it runs; repeatable. The runs.csv columns keep the cell's nominal
        /// settings.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run one mission from a shipped preset or a scenario file and print its summary.
    Run {
        /// A preset name (see `mdlsim presets`) or a path to a scenario TOML file.
        scenario: String,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Print the result's summary as one JSON object.
        #[arg(long)]
        json: bool,
        /// Override a scenario key by its dotted TOML path, e.g. `errors.movement_error=0.2`,
        /// `robots.0.start.x=12`, `waypoints.origin=[50,8]`; repeatable, applied in order.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Write PNGs of the truth, every robot's raw and corrected local map, robot 0's global
        /// map and its coverage map into this directory.
        #[arg(long, value_name = "DIR")]
        png: Option<PathBuf>,
        /// Write the mission as an MCAP recording (JSON channels: every robot's statements,
        /// perceived poses, fixes, final true pose and map snapshots as foxglove.Grid; the truth;
        /// the radio counters). Log time is the mission's simulated time.
        #[arg(long, value_name = "FILE.mcap")]
        record: Option<PathBuf>,
    },
    /// Run one mission and write one of its maps as a ROS map_server map (PGM + YAML) and as PNG.
    Export {
        /// A preset name (see `mdlsim presets`) or a path to a scenario TOML file.
        scenario: String,
        /// Which map: the corrected local map, the raw local map, the fused global map, or the
        /// global map's agreement with the truth.
        #[arg(long, value_enum)]
        map: export::MapKind,
        /// Whose map (robots are numbered from 0).
        #[arg(long, default_value_t = 0)]
        robot: usize,
        /// Directory for MAP-ROBOT.pgm, .yaml and .png, one set per map (created if missing).
        #[arg(long, default_value = "out/export")]
        out: PathBuf,
        /// Override a scenario key by its dotted TOML path; repeatable (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the shipped scenario presets.
    Presets,
    /// Replay the rectangle journey of §4.9 with a known drift; write the raw map, the corrected
    /// map and both over the truth as PNG, and print how much the correction helped.
    PaintExample {
        /// Directory the pictures are written to (created if missing).
        #[arg(long, default_value = "out/paint-example")]
        out: PathBuf,
        /// Scale of the built-in drift (1 = default: 12 % slip along the bottom leg, 1–2 % on two others, one corner turned 1° too far).
        #[arg(long, default_value_t = 1.0)]
        drift: f64,
        /// Map cells per side of the 100 × 100 world.
        #[arg(long, default_value_t = 200)]
        cells: u32,
        /// TDT used for the correction: linear, linear-positions, stepped, scaled-stepped, log,
        /// traction.
        #[arg(long, default_value = "linear")]
        tdt: String,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_error(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output went away (`mdlsim … | head`): nothing is wrong on our side and
        // nobody is left to tell. 141 is what a shell reports for a program ended by SIGPIPE, the
        // conventional way out of this (a pipeline under `pipefail` still sees the cut).
        Err(e)
            if e.downcast_ref::<output::StdoutError>()
                .is_some_and(output::StdoutError::is_broken_pipe) =>
        {
            ExitCode::from(141)
        }
        Err(e) => {
            output::note(&format!("error: {}", output::error_text(&e)));
            ExitCode::FAILURE
        }
    }
}

/// Help and version go to stdout as clap prints them; a usage error becomes one line (clap's
/// message and its tip, if any) on stderr, exit code 2.
fn clap_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // Help or version that cannot be written to stdout is handled as any other result (a
        // broken pipe quietly, anything else as an error); the usage on a missing subcommand
        // goes to stderr, where a failure has nowhere to be reported.
        match e.print() {
            Err(err) if !e.use_stderr() => {
                let err = output::StdoutError(err);
                if err.is_broken_pipe() {
                    return ExitCode::from(141);
                }
                output::note(&format!("error: {}", output::error_text(&err.into())));
                return ExitCode::FAILURE;
            }
            _ => {}
        }
        return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        };
    }
    let text = e.render().to_string();
    let line = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    let line = line.trim_start_matches("error: ");
    output::note(&format!("error: {line} (see `mdlsim --help`)"));
    ExitCode::from(2)
}

/// A scenario by name or path, with `--set` overrides applied.
fn load_with(name: &str, set: &[String]) -> Result<mdl_agents::Scenario> {
    let overrides = overrides::parse_all(set)?;
    let s = load_scenario(name)?;
    Ok(overrides::apply(&s, &overrides)?)
}

fn load_scenario(name: &str) -> Result<mdl_agents::Scenario> {
    // Sized before it is read: a huge file is refused, not loaded.
    mdl_agents::Scenario::load(name).map_err(|e| match e {
        mdl_agents::ScenarioError::NotFound { .. } => anyhow::Error::new(e),
        e => anyhow::Error::new(e).context(format!("scenario {name}")),
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sweep {
            seeds,
            threads,
            grid,
            out,
            quiet,
            set,
        } => sweep_command(seeds, threads, grid, out, quiet, set),
        Command::Run {
            scenario,
            seed,
            json,
            set,
            png,
            record,
        } => run_command(&scenario, seed, json, &set, png, record),
        Command::Export {
            scenario,
            map,
            robot,
            out,
            set,
        } => export_command(&scenario, map, robot, &out, &set),
        Command::Presets => {
            for (name, _) in PRESETS {
                outln!("{name}")?;
            }
            Ok(())
        }
        Command::PaintExample {
            out,
            drift,
            cells,
            tdt,
        } => paint_example_command(out, drift, cells, &tdt),
    }
}

/// `mdlsim sweep`: the built-in experiments, or a user's grid file.
fn sweep_command(
    seeds: Option<u64>,
    threads: Option<usize>,
    grid: Option<PathBuf>,
    out: PathBuf,
    quiet: bool,
    set: Vec<String>,
) -> Result<()> {
    let overrides = overrides::parse_all(&set)?;
    if seeds == Some(0) {
        bail!("--seeds must be at least 1, got 0");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.unwrap_or(cores);
    if threads == 0 {
        bail!("--threads must be at least 1, got 0");
    }
    let started = std::time::Instant::now();
    if let Some(file) = grid {
        let name = file.display().to_string();
        let size = std::fs::metadata(&file)
            .with_context(|| format!("cannot read grid file {name}"))?
            .len();
        mdl_agents::limits::check_scenario_bytes(size)
            .with_context(|| format!("grid file {name}"))?;
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read grid file {name}"))?;
        let g = mdl_agents::GridFile::parse(&text, &name)?;
        let base = match file.parent().map(|d| d.join(&g.base)) {
            Some(p) if !std::path::Path::new(&g.base).exists() && p.is_file() => {
                load_scenario(&p.display().to_string())?
            }
            _ => load_scenario(&g.base)?,
        };
        let seeds = seeds.or(g.seeds).unwrap_or(30);
        prepare_dir("--out", &out)?;
        let (bar, tick) = progress::progress_bar(!quiet);
        let rows = mdl_agents::run_grid(&g, &base, seeds, threads, &tick, &overrides);
        bar.finish_and_clear();
        let rows = rows?;
        // Files first: they are what a sweep is for, and they must not be lost because
        // nobody reads the tables (`mdlsim sweep | head`).
        let tables = mdl_report::write_grid(&out, &g, &rows, seeds)?;
        outln!("{tables}")?;
        outln!(
            "{} missions in {:.1} s on {threads} threads ({cores} cores); every run in {}",
            rows.len() / g.tdts.len().max(1),
            started.elapsed().as_secs_f64(),
            out.join("runs.csv").display()
        )?;
        return Ok(());
    }
    let seeds = seeds.unwrap_or(30);
    prepare_dir("--out", &out)?;
    let (bar, tick) = progress::progress_bar(!quiet);
    let rows = mdl_agents::run_sweep(seeds, threads, &tick, &overrides);
    bar.finish_and_clear();
    let rows = rows?;
    let tables = mdl_report::write_sweep(&out, &rows, seeds)?;
    outln!("{tables}")?;
    outln!(
        "{} missions in {:.1} s on {threads} threads ({cores} cores); every run in {}",
        mdl_agents::sweep_job_count(seeds),
        started.elapsed().as_secs_f64(),
        out.join("runs.csv").display()
    )?;
    Ok(())
}

/// `mdlsim run`: one mission, its summary, and the pictures and recording asked for.
fn run_command(
    scenario: &str,
    seed: Option<u64>,
    json: bool,
    set: &[String],
    png: Option<PathBuf>,
    record: Option<PathBuf>,
) -> Result<()> {
    let mut s = load_with(scenario, set)?;
    if let Some(seed) = seed {
        s.seed = seed;
    }
    // Every output is checked before the mission, which may take minutes.
    if let Some(dir) = &png {
        prepare_dir("--png", dir)?;
    }
    if let Some(file) = &record {
        prepare_file("--record", file)?;
    }
    // Wall-clock time is read around the mission, never inside it: it only reports the
    // real-time factor.
    let started = std::time::Instant::now();
    let r = mdl_agents::run(&s)?;
    let wall = started.elapsed().as_secs_f64();
    let real_time_factor = r.duration / wall.max(1e-9);
    if let Some(dir) = &png {
        write_run_pictures(dir, &r)?;
    }
    if let Some(file) = &record {
        record::write_recording(file, &s, &r)?;
    }
    print_run_summary(&s, &r, wall, real_time_factor, json)?;
    if let Some(dir) = &png {
        output::note(&format!("wrote pictures into {}", dir.display()));
    }
    if let Some(file) = &record {
        output::note(&format!("wrote recording {}", file.display()));
    }
    Ok(())
}

/// The summary `mdlsim run` prints: one JSON object, or a line and a table per robot.
fn print_run_summary(
    s: &mdl_agents::Scenario,
    r: &mdl_agents::MissionResult,
    wall: f64,
    real_time_factor: f64,
    json: bool,
) -> Result<()> {
    if json {
        let mut summary = mdl_report::summary::mission_summary(&s.name, r);
        summary["wall_s"] = wall.into();
        summary["real_time_factor"] = real_time_factor.into();
        outln!("{summary}")?;
    } else {
        outln!(
            "{}: seed {}, TDT {}, ended {} after {:.1} s of simulated time \
             ({:.1} s wall, {:.0}× real time)",
            s.name,
            r.seed,
            r.tdt,
            r.end,
            r.duration,
            wall,
            real_time_factor
        )?;
        outln!(
            "{:<6} {:>12} {:>12} {:>8} {:>9} {:>9} {:>8} {:>7} {:>6}",
            "robot",
            "Cov raw",
            "Cov corr.",
            "gain",
            "pos raw",
            "pos corr.",
            "moves",
            "scans",
            "fixes"
        )?;
        let units = |e: Option<f64>| e.map_or("-".to_string(), |e| format!("{e:.2}"));
        for (i, x) in r.robots.iter().enumerate() {
            outln!(
                "{:<6} {:>12.1} {:>12.1} {:>8.1} {:>9} {:>9} {:>8} {:>7} {:>6}",
                i,
                x.metrics_raw.paper_coverage,
                x.metrics_corrected.paper_coverage,
                x.coverage_gain(),
                units(x.position_error_raw),
                units(x.position_error_corrected),
                x.counters.moves,
                x.counters.scans,
                x.counters.fixes
            )?;
        }
    }
    Ok(())
}

/// `run --png`: the truth, every robot's raw and corrected local map, robot 0's global map and its
/// coverage map (Fig. 46), each cell a k × k block with k = max(1, 400 / the map's longer side).
fn write_run_pictures(dir: &std::path::Path, r: &mdl_agents::MissionResult) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let spec = &r.truth.spec;
    let k = (400 / spec.width.max(spec.height).max(1) as usize).max(1);
    render::truth_picture(&r.truth)
        .scaled(k)
        .write_png(&dir.join("truth.png"))?;
    for (i, x) in r.robots.iter().enumerate() {
        render::map_picture(x.raw.view())
            .scaled(k)
            .write_png(&dir.join(format!("robot{i}-raw.png")))?;
        render::map_picture(x.corrected.view())
            .scaled(k)
            .write_png(&dir.join(format!("robot{i}-corrected.png")))?;
    }
    if let Some(x) = r.robots.first() {
        render::map_picture(x.global.view())
            .scaled(k)
            .write_png(&dir.join("robot0-global.png"))?;
        render::coverage_picture(x.global.view(), &r.truth)
            .scaled(k)
            .write_png(&dir.join("coverage.png"))?;
    }
    Ok(())
}

fn export_command(
    scenario: &str,
    map: export::MapKind,
    robot: usize,
    out: &std::path::Path,
    set: &[String],
) -> Result<()> {
    let s = load_with(scenario, set)?;
    if robot >= s.robots.len() {
        bail!(
            "--robot {robot}: scenario {scenario} has {} robot(s), numbered from 0",
            s.robots.len()
        );
    }
    prepare_dir("--out", out)?;
    let r = mdl_agents::run(&s)?;
    let x = &r.robots[robot];
    let (view, picture, cells) = match map {
        export::MapKind::Local => (
            x.corrected.view(),
            render::map_picture(x.corrected.view()),
            mdl_report::ros_map::trinary_cells(x.corrected.view()),
        ),
        export::MapKind::LocalRaw => (
            x.raw.view(),
            render::map_picture(x.raw.view()),
            mdl_report::ros_map::trinary_cells(x.raw.view()),
        ),
        export::MapKind::Global => (
            x.global.view(),
            render::map_picture(x.global.view()),
            mdl_report::ros_map::trinary_cells(x.global.view()),
        ),
        export::MapKind::Coverage => (
            x.global.view(),
            render::coverage_picture(x.global.view(), &r.truth),
            r.truth.coverage_cells(x.global.view()),
        ),
    };
    let stem = format!("{}-{robot}", map.name());
    let [pgm, yaml, png] = export::write_map(out, &stem, view.spec, &cells, &picture)?;
    outln!(
        "{}: seed {}, ended {} after {:.1} s; wrote {}, {} and {}",
        s.name,
        r.seed,
        r.end,
        r.duration,
        pgm.display(),
        yaml.display(),
        png.display()
    )?;
    Ok(())
}

fn paint_example_command(out: PathBuf, drift: f64, cells: u32, tdt: &str) -> Result<()> {
    if !(drift.is_finite() && drift >= 0.0) {
        bail!("--drift must be a finite number >= 0, got {drift}");
    }
    let engine = TdtKind::from_name(tdt).context("--tdt")?;
    let grid = GridSpec::square(100.0, cells).context("--cells")?;
    prepare_dir("--out", &out)?;
    let robot = RobotSpec::paper_robot();
    let painter = Painter::new(&robot)?;
    let truth = paint_example::truth(grid);
    let log =
        paint_example::corrected_journey(&robot, paint_example::Drift::scaled(drift), &engine);

    let mut raw = LocalMap::new(grid)?;
    let mut corrected = LocalMap::new(grid)?;
    painter.paint_log(&log, PaintMode::Raw, &mut raw);
    painter.paint_log(&log, PaintMode::Corrected, &mut corrected);
    let m_raw = MapMetrics::compute(raw.view(), &truth)?;
    let m_cor = MapMetrics::compute(corrected.view(), &truth)?;

    let k = (400 / cells as usize).max(1);
    let raw_pic = render::map_picture(raw.view()).scaled(k);
    let cor_pic = render::map_picture(corrected.view()).scaled(k);
    raw_pic.write_png(&out.join("raw.png"))?;
    cor_pic.write_png(&out.join("corrected.png"))?;
    let overlay = render::Picture::side_by_side(
        &[
            render::overlay_picture(raw.view(), &truth).scaled(k),
            render::overlay_picture(corrected.view(), &truth).scaled(k),
        ],
        8,
    );
    overlay.write_png(&out.join("overlay.png"))?;

    let fix = log
        .applied_fixes()
        .last()
        .expect("the journey ends with a fix");
    outln!(
        "rectangle journey of §4.9: {} statements, drift x{drift}, {cells}x{cells} map, TDT {}",
        log.len(),
        engine.name()
    )?;
    outln!(
        "detected error at the fix: dx {:+.3}, dy {:+.3}",
        fix.delta.dx,
        fix.delta.dy
    )?;
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    outln!("{:<34} {:>12} {:>12}", "metric", "raw", "corrected")?;
    outln!(
        "{:<34} {:>12.1} {:>12.1}",
        "coverage Cov (Eq. 36, lower=better)",
        m_raw.paper_coverage,
        m_cor.paper_coverage
    )?;
    outln!(
        "{:<34} {:>12} {:>12}",
        "known-cell accuracy",
        opt(m_raw.known_accuracy),
        opt(m_cor.known_accuracy)
    )?;
    outln!(
        "{:<34} {:>12} {:>12}",
        "occupied IoU",
        opt(m_raw.occupied_iou),
        opt(m_cor.occupied_iou)
    )?;
    outln!(
        "{:<34} {:>12} {:>12}",
        "mean obstacle-to-truth distance",
        opt(m_raw.mean_obstacle_distance),
        opt(m_cor.mean_obstacle_distance)
    )?;
    outln!(
        "wrote {}, {} and {}",
        out.join("raw.png").display(),
        out.join("corrected.png").display(),
        out.join("overlay.png").display()
    )?;
    Ok(())
}
