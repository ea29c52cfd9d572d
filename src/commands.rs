//! The commands behind the subcommands: each loads its scenario (a preset name or a file, with
//! `--set` overrides), runs what it asks for and writes what it promises.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use mdl_agents::overrides;
use mdl_core::metrics::MapMetrics;
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::{Tdt, TdtKind};
use mdl_core::{GridSpec, LocalMap, RobotSpec};

use crate::output::{self, outln, prepare_dir, prepare_file};
use crate::{export, paint_example, progress, record, render};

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

/// `mdlsim sweep`: the built-in experiments, or a user's grid file.
pub(crate) fn sweep_command(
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
pub(crate) fn run_command(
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

pub(crate) fn export_command(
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

pub(crate) fn paint_example_command(out: PathBuf, drift: f64, cells: u32, tdt: &str) -> Result<()> {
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
